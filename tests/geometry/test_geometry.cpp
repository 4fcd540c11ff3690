// The geometry module against closed forms and brute force: poses, box intersection at grazing
// incidence, pinhole projection and magnification, the Dove rotation of the stripes, exact
// stripe coverage of a segment, and the voxel walk.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "geometry/camera.hpp"
#include "geometry/projector.hpp"
#include "geometry/rig.hpp"
#include "geometry/voxel_grid.hpp"
#include "optics/dove_prism.hpp"

namespace g = hcsl::geometry;
using g::Vec3;

namespace {

double max_abs(const g::Mat3& a, const g::Mat3& b) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

g::Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 axis(n(rng), n(rng), n(rng));
  std::uniform_real_distribution<double> a(-180.0, 180.0);
  return g::axis_angle_rotation(axis, a(rng));
}

}  // namespace

TEST_CASE("geometry: look_at gives the camera convention, inverse undoes a pose") {
  // Looking along +x with +z up: columns run along -y, rows (down) along -z.
  const g::RigidTransform pose = g::look_at(Vec3(-5, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 1));
  CHECK(glm::length(pose.vector(Vec3(1, 0, 0)) - Vec3(0, -1, 0)) < 1e-12);
  CHECK(glm::length(pose.vector(Vec3(0, 1, 0)) - Vec3(0, 0, -1)) < 1e-12);
  CHECK(glm::length(pose.vector(Vec3(0, 0, 1)) - Vec3(1, 0, 0)) < 1e-12);
  CHECK(g::rotation_defect(pose.rotation).empty());
  std::mt19937_64 rng(7);
  for (int t = 0; t < 20; ++t) {
    g::RigidTransform a{random_rotation(rng), Vec3(1.5, -2.0, 3.0 * t)};
    const Vec3 p(0.3, -7.0, 11.0);
    CHECK(glm::length(a.inverse().point(a.point(p)) - p) < 1e-12);
    CHECK(max_abs((a * a.inverse()).rotation, g::Mat3(1.0)) < 1e-12);
  }
  CHECK_THROWS_AS(g::look_at(Vec3(0), Vec3(0), Vec3(0, 0, 1)), hcsl::ValueError);
  CHECK_THROWS_AS(g::look_at(Vec3(0), Vec3(0, 0, 1), Vec3(0, 0, 2)), hcsl::ValueError);
}

TEST_CASE("geometry: axis-angle rotation matches the closed form, and defects are named") {
  const g::Mat3 r = g::axis_angle_rotation(Vec3(0, 0, 1), 90.0);
  CHECK(glm::length(r * Vec3(1, 0, 0) - Vec3(0, 1, 0)) < 1e-12);
  g::Mat3 skew(1.0);
  skew[0][1] = 0.01;
  CHECK(g::rotation_defect(skew).find("not orthonormal") != std::string::npos);
  g::Mat3 mirror(1.0);
  mirror[2][2] = -1.0;
  CHECK(g::rotation_defect(mirror).find("reflection") != std::string::npos);
  g::Mat3 nan(1.0);
  nan[1][1] = std::nan("");
  CHECK(!g::rotation_defect(nan).empty());
  // Rows round trip.
  CHECK(max_abs(g::from_rows(g::to_rows(r)), r) == 0.0);
}

TEST_CASE("geometry: box intersection, including rays along faces, edges and corners") {
  const g::Box box{Vec3(0), Vec3(2, 3, 4)};
  auto hit = box.intersect(g::Ray{Vec3(-1, 1, 1), Vec3(1, 0, 0)});
  REQUIRE(hit);
  CHECK(hit->first == doctest::Approx(1.0));
  CHECK(hit->second == doctest::Approx(3.0));
  // Along a face (y = 0): inside the closed box, the full chord.
  hit = box.intersect(g::Ray{Vec3(-1, 0, 1), Vec3(1, 0, 0)});
  REQUIRE(hit);
  CHECK(hit->second - hit->first == doctest::Approx(2.0));
  // Through a corner only: zero length, no hit.
  const Vec3 d = glm::normalize(Vec3(1, 1, 0));
  CHECK(!box.intersect(g::Ray{Vec3(-1, 4, 1), d}));
  // Parallel outside a slab: miss; origin inside: t0 = 0.
  CHECK(!box.intersect(g::Ray{Vec3(-1, 5, 1), Vec3(1, 0, 0)}));
  hit = box.intersect(g::Ray{Vec3(1, 1, 1), Vec3(0, 0, -1)});
  REQUIRE(hit);
  CHECK(hit->first == 0.0);
  CHECK(hit->second == doctest::Approx(1.0));
}

TEST_CASE("geometry: pinhole projection inverts the pixel ray, distortion included") {
  g::CameraGeometry cam;
  cam.projection = g::CameraProjection::pinhole;
  cam.width_px = 640;
  cam.height_px = 480;
  cam.focal_length_mm = 25.0;
  cam.pixel_pitch_um = 5.5;
  cam.radial_k1 = -0.08;
  cam.radial_k2 = 0.01;
  cam.principal_point_px = glm::dvec2(321.5, 238.25);
  cam.pose = g::look_at(Vec3(10, -300, 40), Vec3(0, 0, 0), Vec3(0, 0, 1));
  cam.validate();
  for (double u : {0.0, 17.3, 320.0, 639.9})
    for (double v : {0.0, 240.0, 479.5}) {
      const g::Ray ray = cam.ray(u, v);
      auto px = cam.project(ray.at(123.0));
      REQUIRE(px);
      CHECK(std::abs(px->x - u) < 1e-8);
      CHECK(std::abs(px->y - v) < 1e-8);
    }
  CHECK(!cam.project(Vec3(10, -400, 40)));  // behind the camera
}

TEST_CASE("geometry: pinhole magnification is f / Z") {
  g::CameraGeometry cam;
  cam.projection = g::CameraProjection::pinhole;
  cam.width_px = 1000;
  cam.height_px = 1000;
  cam.focal_length_mm = 25.0;
  cam.pixel_pitch_um = 5.0;
  cam.pose = g::look_at(Vec3(0, 0, -300), Vec3(0, 0, 0), Vec3(0, -1, 0));
  // A point 6 mm off axis at Z = 300 mm lands f X / (Z p) = 25 * 6 / (300 * 0.005) = 100 px off.
  auto px = cam.project(Vec3(6, 0, 0));
  REQUIRE(px);
  CHECK(px->x - 500.0 == doctest::Approx(100.0));
  CHECK(px->y == doctest::Approx(500.0));
  // Etendue: p^2 pi / (4 N^2).
  CHECK(cam.etendue_mm2_sr() == doctest::Approx(0.005 * 0.005 * M_PI / 64.0));
}

TEST_CASE("geometry: the Dove prism turns the stripes by twice its angle (optics' T(theta))") {
  g::ProjectorGeometry p;
  p.stripes = 100;
  p.stripe_pitch_mm = 0.5;
  for (double theta : {0.0, 22.5, 45.0, 90.0, 131.0}) {
    p.dove_angle_deg = theta;
    const auto T = hcsl::optics::dove_image_transform(theta);
    for (const auto& xy : {std::pair{3.0, -2.0}, std::pair{-7.5, 4.25}}) {
      auto s = p.stripe_coordinate(Vec3(xy.first, xy.second, 10.0));
      REQUIRE(s);
      const double x_image = T[0][0] * xy.first + T[0][1] * xy.second;
      CHECK(*s == doctest::Approx(x_image / p.stripe_pitch_mm + 50.0));
    }
  }
  // 45 deg: the stripe index runs along y; 90 deg: along -x (order reversed).
  p.dove_angle_deg = 45.0;
  CHECK(*p.stripe_coordinate(Vec3(0, 1, 0)) - *p.stripe_coordinate(Vec3(0, 0, 0)) ==
        doctest::Approx(2.0));
  CHECK(*p.stripe_coordinate(Vec3(1, 0, 0)) - *p.stripe_coordinate(Vec3(0, 0, 0)) ==
        doctest::Approx(0.0).epsilon(1e-12));
  p.dove_angle_deg = 90.0;
  CHECK(*p.stripe_coordinate(Vec3(1, 0, 0)) - *p.stripe_coordinate(Vec3(0, 0, 0)) ==
        doctest::Approx(-2.0));
}

TEST_CASE("geometry: divergent stripes and the inverse square") {
  g::ProjectorGeometry p;
  p.model = g::StripeModel::divergent;
  p.stripes = 64;
  p.stripe_pitch_mm = 1.0;
  p.throw_distance_mm = 200.0;
  // On the stripe plane, stripe = x / pitch + N / 2; at twice the distance it is half as dense.
  CHECK(*p.stripe_coordinate(Vec3(10, 0, 200)) == doctest::Approx(42.0));
  CHECK(*p.stripe_coordinate(Vec3(10, 0, 400)) == doctest::Approx(37.0));
  CHECK(!p.stripe_coordinate(Vec3(10, 0, -5)));
  CHECK(p.relative_irradiance(Vec3(0, 0, 200)) == doctest::Approx(1.0));
  CHECK(p.relative_irradiance(Vec3(0, 0, 400)) == doctest::Approx(0.25));
  // Off axis: d^2 r / z^3.
  CHECK(
      p.relative_irradiance(Vec3(30, 40, 200)) ==
      doctest::Approx(200.0 * 200.0 * std::sqrt(200.0 * 200.0 + 2500.0) / (200.0 * 200.0 * 200.0)));
  double max_t = 0.0;
  g::Ray back = p.towards_source(Vec3(0, 0, 50), &max_t);
  CHECK(max_t == doctest::Approx(50.0));
  CHECK(back.direction.z == doctest::Approx(-1.0));
}

TEST_CASE("geometry: segment coverage equals brute-force sampling of the stripe coordinate") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int model = 0; model < 2; ++model)
    for (int trial = 0; trial < 40; ++trial) {
      g::ProjectorGeometry p;
      p.model = model ? g::StripeModel::divergent : g::StripeModel::collimated;
      p.stripes = 16;
      p.stripe_pitch_mm = 1.7;
      p.throw_distance_mm = 80.0;
      p.dove_angle_deg = 17.0 * trial;
      if (trial % 3 == 0) p.stripe_length_mm = 15.0;
      p.pose = g::look_at(Vec3(0, 0, -100), Vec3(1, 2, 0), Vec3(0, 1, 0));
      const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
      std::vector<g::StripePiece> pieces;
      p.segment_coverage(a, b, pieces);
      std::vector<double> exact(16, 0.0), sampled(16, 0.0);
      double last = 0.0;
      for (const auto& piece : pieces) {
        CHECK(piece.t0 >= last - 1e-12);
        CHECK(piece.t1 > piece.t0);
        last = piece.t1;
        exact[static_cast<std::size_t>(piece.stripe)] += piece.t1 - piece.t0;
      }
      const int n = 200000;
      for (int k = 0; k < n; ++k) {
        auto s = p.stripe_coordinate(a + (k + 0.5) / n * (b - a));
        if (s) sampled[static_cast<std::size_t>(std::floor(*s))] += 1.0 / n;
      }
      for (int s = 0; s < 16; ++s) CHECK(std::abs(exact[s] - sampled[s]) < 2e-5);
    }
}

TEST_CASE("geometry: the voxel walk is exact and the block mask skips only empty voxels") {
  g::VolumePlacement vol;
  vol.voxels = {20, 13, 9};
  vol.voxel_size_mm = 0.7;
  std::mt19937_64 rng(3);
  vol.pose = g::RigidTransform{random_rotation(rng), Vec3(4, -3, 2)};
  // Occupied: a few scattered voxels.
  auto occupied = [](int i, int j, int k) { return (i * 7 + j * 3 + k * 5) % 23 == 0; };
  const g::BlockMask mask(vol.voxels, occupied);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 centre = vol.to_world(0.5 * Vec3(20, 13, 9) * 0.7);
    const Vec3 dir = glm::normalize(Vec3(u(rng), u(rng), u(rng)));
    const g::Ray ray{centre - 30.0 * dir + Vec3(u(rng), u(rng), u(rng)) * 3.0, dir};
    std::vector<g::VoxelSegment> all, skipped;
    g::walk_voxels(vol, nullptr, ray, 0.0, HUGE_VAL, all);
    g::walk_voxels(vol, &mask, ray, 0.0, HUGE_VAL, skipped);
    double length = 0.0;
    for (const auto& s : all) {
      length += s.t1 - s.t0;
      // The midpoint lies in the voxel the walk names.
      const Vec3 local = vol.to_local(ray).at(0.5 * (s.t0 + s.t1)) / vol.voxel_size_mm;
      CHECK(static_cast<int>(std::floor(local.x)) == s.i);
      CHECK(static_cast<int>(std::floor(local.y)) == s.j);
      CHECK(static_cast<int>(std::floor(local.z)) == s.k);
    }
    auto chord = vol.local_box_mm().intersect(vol.to_local(ray));
    CHECK(length == doctest::Approx(chord ? chord->second - chord->first : 0.0).epsilon(1e-9));
    // Every occupied voxel of the full walk is in the skipping walk, with the same segment.
    std::vector<g::VoxelSegment> occupied_all;
    for (const auto& s : all)
      if (occupied(s.i, s.j, s.k)) occupied_all.push_back(s);
    std::vector<g::VoxelSegment> occupied_skipped;
    for (const auto& s : skipped)
      if (occupied(s.i, s.j, s.k)) occupied_skipped.push_back(s);
    REQUIRE(occupied_all.size() == occupied_skipped.size());
    for (std::size_t n = 0; n < occupied_all.size(); ++n)
      CHECK(std::abs(occupied_all[n].t1 - occupied_skipped[n].t1) < 1e-9);
  }
}

TEST_CASE("geometry: the aligned rig is recognised, and only it") {
  g::Rig rig = g::aligned_rig({32, 24, 16}, 0.25, 32, 2, 1e-3);
  CHECK(g::is_aligned_layout(rig));
  CHECK(rig.camera.width_px == 48);
  CHECK(rig.camera.height_px == 32);
  // The camera's centre pixel ray runs along +x through the volume's centre line.
  const g::Ray r = rig.camera.ray(24.0, 16.0);
  CHECK(glm::length(r.direction - Vec3(1, 0, 0)) < 1e-12);
  CHECK(r.origin.y == doctest::Approx(3.0));
  CHECK(r.origin.z == doctest::Approx(2.0));
  // Stripe s covers x in [s h, (s+1) h] (32 stripes over 32 voxels of 0.25 mm).
  CHECK(*rig.projector.stripe_coordinate(Vec3(0.25 * 5.5, 1.0, 1.0)) == doctest::Approx(5.5));
  g::Rig moved = rig;
  moved.camera.pose.translation.x = -100.0;  // further back along its own axis: still aligned
  CHECK(g::is_aligned_layout(moved));
  moved.projector.dove_angle_deg = 180.0;  // cos 360 = 1: the same stripes
  CHECK(g::is_aligned_layout(moved));
  moved.projector.dove_angle_deg = 90.0;
  CHECK(!g::is_aligned_layout(moved));
  g::Rig tilted = rig;
  tilted.volume.pose.rotation = g::axis_angle_rotation(Vec3(1, 0, 0), 10.0);
  CHECK(!g::is_aligned_layout(tilted));
}
