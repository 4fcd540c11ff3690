// The exact (frustum) footprint model of the light-transport operator (recon/light_transport.hpp)
// and the convex polyhedron it is built on (geometry/convex_polyhedron.hpp): closed-form volumes
// and centroids of cut cubes, conservation under repeated random cuts, the frustum operator as
// the many-ray limit of the point-sampled one (a second method: 1 / S convergence towards it),
// and the per-voxel sum over all superpixels against a direct quadrature of the voxel.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "geometry/convex_polyhedron.hpp"
#include "geometry/rig.hpp"
#include "recon/light_transport.hpp"
#include "tests/recon/small_perspective_rig.hpp"

using namespace hcsl;
using geometry::ConvexPolyhedron;
using geometry::Vec3;

namespace {

ConvexPolyhedron cut(const ConvexPolyhedron& p, const geometry::Plane& plane, bool keep_below) {
  ConvexPolyhedron below, above;
  std::vector<double> d;
  std::vector<Vec3> cap;
  geometry::split(p, plane, 1e-12, &below, &above, d, cap);
  return keep_below ? below : above;
}

Eigen::MatrixXd dense_b(const geometry::Rig& rig, recon::FootprintModel model, int S) {
  recon::LightTransportOptions o;
  o.footprint = model;
  o.subpixel_samples = S;
  return recon::LightTransport::build(rig, o).dense();
}

}  // namespace

TEST_CASE("convex polyhedron: cut cubes have their closed-form volume and centroid") {
  const ConvexPolyhedron cube = ConvexPolyhedron::box({Vec3(0.0), Vec3(1.0)});
  Vec3 c;
  CHECK(cube.moments(c) == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(glm::length(c - Vec3(0.5)) <= 1e-14);
  // The corner tetrahedron x + y + z <= 1: volume 1/6, centroid (1/4, 1/4, 1/4).
  const ConvexPolyhedron tet = cut(cube, {Vec3(1, 1, 1), 1.0}, true);
  CHECK(tet.moments(c) == doctest::Approx(1.0 / 6.0).epsilon(1e-13));
  CHECK(glm::length(c - Vec3(0.25)) <= 1e-13);
  // The rest: 5/6, centroid from (1/2 - (1/6)(1/4)) / (5/6) = 0.55 per axis.
  const ConvexPolyhedron rest = cut(cube, {Vec3(1, 1, 1), 1.0}, false);
  CHECK(rest.moments(c) == doctest::Approx(5.0 / 6.0).epsilon(1e-13));
  CHECK(glm::length(c - Vec3(0.55)) <= 1e-13);
  // A plane through two opposite edges (x + y = 1, through vertices): a prism of volume 1/2,
  // centroid (1/3, 1/3, 1/2).
  const ConvexPolyhedron prism = cut(cube, {Vec3(1, 1, 0), 1.0}, true);
  CHECK(prism.moments(c) == doctest::Approx(0.5).epsilon(1e-13));
  CHECK(glm::length(c - Vec3(1.0 / 3.0, 1.0 / 3.0, 0.5)) <= 1e-13);
  // A plane along a face leaves the cube whole on one side and nothing on the other.
  CHECK(cut(cube, {Vec3(1, 0, 0), 1.0}, true).volume() == doctest::Approx(1.0).epsilon(1e-14));
  CHECK(cut(cube, {Vec3(1, 0, 0), 1.0}, false).empty());
  CHECK(cut(cube, {Vec3(0, 0, 1), -0.5}, true).empty());
}

TEST_CASE("convex polyhedron: repeated random cuts conserve volume and first moment") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0), off(0.2, 1.8);
  std::vector<ConvexPolyhedron> pieces{ConvexPolyhedron::box({Vec3(0.0), Vec3(2.0, 1.0, 1.5)})};
  std::vector<double> d;
  std::vector<Vec3> cap;
  for (int round = 0; round < 6; ++round) {
    const geometry::Plane plane{Vec3(u(rng), u(rng), u(rng)), off(rng) * 0.5};
    std::vector<ConvexPolyhedron> next;
    for (const auto& p : pieces) {
      ConvexPolyhedron below, above;
      geometry::split(p, plane, 1e-12, &below, &above, d, cap);
      if (!below.empty()) next.push_back(below);
      if (!above.empty()) next.push_back(above);
    }
    pieces = next;
  }
  double volume = 0.0;
  Vec3 first(0.0);
  for (const auto& p : pieces) {
    Vec3 c;
    const double v = p.moments(c);
    CHECK(v >= 0.0);
    volume += v;
    first += v * c;
  }
  MESSAGE(pieces.size() << " pieces");
  CHECK(pieces.size() > 6);
  CHECK(volume == doctest::Approx(3.0).epsilon(1e-12));
  CHECK(glm::length(first / volume - Vec3(1.0, 0.5, 0.75)) <= 1e-12);
}

TEST_CASE("light transport: the frustum footprint is the many-ray limit of point samples") {
  const geometry::Rig rig = hcsl::test::small_perspective_rig();
  const Eigen::MatrixXd exact = dense_b(rig, recon::FootprintModel::frustum, 1);
  double previous = HUGE_VAL;
  double last = 0.0;
  for (int S : {2, 4, 8, 16}) {
    const Eigen::MatrixXd sampled = dense_b(rig, recon::FootprintModel::point_samples, S);
    const double d = (sampled - exact).norm() / exact.norm();
    MESSAGE("S = " << S << ": ||B_S - B_frustum|| / ||B_frustum|| = " << d);
    // Converging at about 1 / S (edges inside the footprint): at least 1.6x per doubling.
    CHECK(d <= previous / 1.6);
    previous = d;
    last = d;
  }
  CHECK(last <= 0.05);
  // Row sums (what a uniform volume shows) agree much better than entries (4e-4 measured).
  const Eigen::MatrixXd s16 = dense_b(rig, recon::FootprintModel::point_samples, 16);
  const Eigen::VectorXd rows_exact = exact.rowwise().sum(), rows_16 = s16.rowwise().sum();
  MESSAGE("row sums: " << (rows_16 - rows_exact).norm() / rows_exact.norm());
  CHECK((rows_16 - rows_exact).norm() <= 2e-3 * rows_exact.norm());
}

TEST_CASE(
    "light transport: frustum weights of a voxel summed over superpixels equal its quadrature") {
  // sum_p A_n sum_s B[(p, s), v] = (1 / h) int_v E_rel t / z^3 dV for a voxel seen by the
  // camera whole and lit whole, which a 40^3 midpoint rule over the voxel gives independently.
  const geometry::Rig rig = hcsl::test::small_perspective_rig();
  const Eigen::MatrixXd exact = dense_b(rig, recon::FootprintModel::frustum, 1);
  const double k = rig.camera.pixel_pitch_um * 1e-3 / rig.camera.focal_length_mm;
  const double area = k * k;  // binning 1, no distortion: every footprint's A_n
  const geometry::RigidTransform& pose = rig.volume.pose;
  for (const auto& ijk : {std::array<int, 3>{5, 4, 3}, std::array<int, 3>{7, 6, 5}}) {
    const int v = ijk[0] + 12 * (ijk[1] + 10 * ijk[2]);
    double sum = 0.0;
    for (Eigen::Index r = 0; r < exact.rows(); ++r) sum += exact(r, v);
    sum *= area;
    const int q = 40;
    double reference = 0.0;
    for (int a = 0; a < q; ++a)
      for (int b = 0; b < q; ++b)
        for (int c = 0; c < q; ++c) {
          const Vec3 local(ijk[0] + (a + 0.5) / q, ijk[1] + (b + 0.5) / q, ijk[2] + (c + 0.5) / q);
          const Vec3 x = pose.point(local);
          REQUIRE(rig.projector.stripe_coordinate(x));  // lit
          const Vec3 d = x - rig.camera.pose.translation;
          const double z = glm::dot(d, rig.camera.pose.vector({0, 0, 1}));
          reference += rig.projector.relative_irradiance(x) * glm::length(d) / (z * z * z);
        }
    reference /= static_cast<double>(q) * q * q;  // voxel volume 1 mm^3, h = 1 mm
    MESSAGE("voxel " << v << ": sum " << sum << ", quadrature " << reference);
    CHECK(sum == doctest::Approx(reference).epsilon(1e-4));
  }
}

TEST_CASE("light transport: footprint model names round-trip and an unknown one is refused") {
  for (const auto m : {recon::FootprintModel::frustum, recon::FootprintModel::point_samples})
    CHECK(recon::footprint_model_from_string(recon::to_string(m)) == m);
  CHECK(std::string(recon::to_string(recon::FootprintModel::point_samples)) == "point-samples");
  CHECK_THROWS_WITH_AS(recon::footprint_model_from_string("frustrum"),
                       doctest::Contains("'frustrum': expected 'frustum' or 'point-samples'"),
                       ValueError);
}

TEST_CASE(
    "light transport: with radial distortion the frustum footprint stays the many-ray limit") {
  // The frustum model takes a distorted superpixel as the frustum of its four corner rays (the
  // rays are undistorted exactly, the edges between them straightened). Against point samples,
  // which undistort every ray, the difference at S = 16 with strong barrel distortion (k1 = -8
  // at the corners' r^2 ~ 0.011: a 9 % radial shift, superpixels there 25 % smaller) must stay
  // at the undistorted rig's level: what remains is the samples' own 1 / S error.
  geometry::Rig rig = hcsl::test::small_perspective_rig();
  const Eigen::MatrixXd plain_exact = dense_b(rig, recon::FootprintModel::frustum, 1);
  const Eigen::MatrixXd plain_16 = dense_b(rig, recon::FootprintModel::point_samples, 16);
  const double plain = (plain_16 - plain_exact).norm() / plain_exact.norm();
  rig.camera.radial_k1 = -8.0;
  const Eigen::MatrixXd exact = dense_b(rig, recon::FootprintModel::frustum, 1);
  const Eigen::MatrixXd s8 = dense_b(rig, recon::FootprintModel::point_samples, 8);
  const Eigen::MatrixXd s16 = dense_b(rig, recon::FootprintModel::point_samples, 16);
  const double d8 = (s8 - exact).norm() / exact.norm(), d16 = (s16 - exact).norm() / exact.norm();
  const Eigen::VectorXd rows_exact = exact.rowwise().sum(), rows_16 = s16.rowwise().sum();
  const double rows = (rows_16 - rows_exact).norm() / rows_exact.norm();
  // The distortion moves the footprints: the operators differ from the undistorted ones.
  const double moved = (exact - plain_exact).norm() / plain_exact.norm();
  MESSAGE("distorted: S = 8 " << d8 << ", S = 16 " << d16 << " (undistorted S = 16 " << plain
                              << "), row sums " << rows << ", moved by the distortion " << moved);
  CHECK(moved >= 5.0 * d16);
  CHECK(d16 <= d8 / 1.6);
  CHECK(d16 <= 1.25 * plain);
  CHECK(rows <= 2e-3);
}
