// The ray-march integrator against the aligned integrator (every shipped aligned scene), closed
// forms (an oblique homogeneous slab, a dilute sphere), rotation invariance of the whole rig,
// the Dove rotation seen in a frame, pinhole magnification, the extremes and thread-count
// determinism.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "core/errors.hpp"
#include "geometry/voxel_transmittance.hpp"
#include "scene/scene_file.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

using hcsl::test::all_lit;
using hcsl::test::make_volume;

namespace {

// Dense B(s, p) for comparisons.
std::vector<double> dense(const twin::StripeBasis& b) {
  std::vector<double> out(b.pixels() * static_cast<std::size_t>(b.stripes), 0.0);
  for (std::size_t p = 0; p < b.pixels(); ++p)
    for (std::uint32_t e = b.row_start[p]; e < b.row_start[p + 1]; ++e)
      out[p * static_cast<std::size_t>(b.stripes) + b.stripe[e]] += b.weight[e];
  return out;
}

double relative_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-300));
}

double relative_l2(const std::vector<Image>& a, const std::vector<Image>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f)
    for (std::size_t i = 0; i < a[f].data.size(); ++i) {
      const double d = a[f].data[i] - b[f].data[i];
      num += d * d;
      den += static_cast<double>(b[f].data[i]) * b[f].data[i];
    }
  return std::sqrt(num / std::max(den, 1e-300));
}

g::Mat3 random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(-180.0, 180.0);
  return g::axis_angle_rotation(Vec3(n(rng), n(rng), n(rng)), a(rng));
}

}  // namespace

TEST_CASE("ray march: reproduces the aligned integrator on every shipped aligned scene") {
  const std::string root = std::string(HCSL_SOURCE_DIR) + "/scenes/";
  for (const char* file : {"thesis/bw-two-planes-32.json", "thesis/bw-two-planes-128.json",
                           "thesis/red-cyan-planes-32.json", "gu2008/ec-cv-slabs.json"})
    for (bool attenuation : {true, false}) {
      scene::SceneOverrides o;
      o.noise = false;
      o.attenuation = attenuation;
      scene::Scene s = scene::load_scene(root + file, o);
      REQUIRE(s.aligned_layout);
      twin::SimulatedFrames aligned = twin::simulate_frames(s);
      s.simulation.integrator = scene::Integrator::ray_march;
      twin::SimulatedFrames marched = twin::simulate_frames(s);
      const double err = relative_l2(marched.frames, aligned.frames);
      MESSAGE(std::string(file) << " attenuation " << attenuation << ": relative L2 " << err);
      CHECK(err <= 1e-4);
    }
}

TEST_CASE(
    "ray march: a homogeneous slab seen 30 deg off the light's normal matches the closed form") {
  // A slab z in [8h, 16h) filling x and y of a wide volume; collimated light along +z. An
  // orthographic camera on the far side looks back at it along (0, sin 30, -cos 30). Along a
  // camera ray entering the slab at its far face (depth D = 8h), the light's depth is D - t c
  // and the view's path t, so (c = cos 30, sigma = sigma_t):
  //   I = sigma_s exp(-sigma D) (1 - exp(-sigma D (1 - c) / c)) / (sigma (1 - c)).
  const double h = 0.5, sigma_s = 0.06, sigma_a = 0.04, sigma = sigma_s + sigma_a;
  scene::Volume v = make_volume({64, 160, 24}, h, sigma_s, sigma_a);
  for (int k = 8; k < 16; ++k)
    for (int j = 0; j < 160; ++j)
      for (int i = 0; i < 64; ++i) v.materials[0].density.at(i, j, k) = 1.0f;
  g::Rig rig = g::aligned_rig(v.voxels, h, 16, 1, 1e-3);
  rig.projector.stripe_pitch_mm = 64 * h / 16;
  rig.projector.pose.translation = Vec3(16.0, 40.0, -1.0);
  rig.projector.stripe_length_mm = 1e4;
  const double c = std::cos(M_PI / 6.0), s30 = std::sin(M_PI / 6.0);
  const Vec3 centre(16.0, 40.0, 6.0);
  rig.camera.projection = g::CameraProjection::orthographic;
  rig.camera.width_px = 8;
  rig.camera.height_px = 8;
  rig.camera.pixel_pitch_at_object_um = 500.0;
  rig.camera.pose = g::look_at(centre - 100.0 * Vec3(0, s30, -c), centre, Vec3(1, 0, 0));
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions o;
    o.light = light;
    const auto lit = all_lit(twin::build_ray_march_basis(v, rig, o));
    const double D = 8 * h;
    const double expected =
        sigma_s * std::exp(-sigma * D) * -std::expm1(-sigma * D * (1 - c) / c) / (sigma * (1 - c));
    // Per voxel both approximate the light's decay along the oblique piece to second order in
    // its optical depth (sigma h = 0.05 here): the voxel average (cached grid) or the value at
    // the piece's midpoint (shadow ray).
    const double tol = 1e-3;
    for (double value : lit) CHECK(value == doctest::Approx(expected).epsilon(tol));
  }
}

TEST_CASE("ray march: a dilute sphere integrates to its volume") {
  // Dilute: sum over the image of I(p) times the pixel's area at the object = sigma_s times the
  // volume of the voxelised sphere (exactly, up to the sampling of the footprints), and within
  // the voxelisation error of 4/3 pi R^3.
  const int n = 40;
  const double h = 0.25, R = 4.0;
  scene::Volume v = make_volume({n, n, n}, h, 1.0, 0.0);
  double voxel_volume = 0.0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3 p = (Vec3(i, j, k) + 0.5) * h - Vec3(n * h / 2);
        if (glm::length(p) <= R) {
          v.materials[0].density.at(i, j, k) = 1.0f;
          voxel_volume += h * h * h;
        }
      }
  g::Rig rig = g::aligned_rig(v.voxels, h, 40, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  rig.camera.width_px = 64;
  rig.camera.height_px = 64;
  rig.camera.pixel_pitch_at_object_um = 250.0;
  const Vec3 centre(n * h / 2);
  rig.camera.pose =
      g::look_at(centre + 50.0 * glm::normalize(Vec3(1, 2, -0.5)), centre, Vec3(0, 0, 1));
  twin::RayMarchOptions o;
  o.attenuation = false;
  o.subpixel_samples = 4;
  const auto lit = all_lit(twin::build_ray_march_basis(v, rig, o));
  double total = 0.0;
  for (double value : lit) total += value * 0.25 * 0.25;
  CHECK(total == doctest::Approx(voxel_volume).epsilon(2e-3));
  CHECK(total == doctest::Approx(4.0 / 3.0 * M_PI * R * R * R).epsilon(2e-2));
}

TEST_CASE("ray march: rotating the whole rig leaves the frames unchanged") {
  std::mt19937_64 rng(5);
  scene::Volume v = make_volume({24, 20, 16}, 0.5, 0.4, 0.3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& d : v.materials[0].density.values) d = u(rng) < 0.3f ? u(rng) : 0.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 12, 1, 1e-3);
  rig.camera.projection = g::CameraProjection::pinhole;
  rig.camera.width_px = 40;
  rig.camera.height_px = 32;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 100.0;
  const Vec3 centre(6.0, 5.0, 4.0);
  rig.camera.pose = g::look_at(Vec3(-60, 30, 20), centre, Vec3(0, 0, 1));
  rig.projector.model = g::StripeModel::divergent;
  rig.projector.throw_distance_mm = 80.0;
  rig.projector.stripe_pitch_mm = 1.5;
  rig.projector.dove_angle_deg = 20.0;
  rig.projector.pose = g::look_at(Vec3(10, -20, -70), centre, Vec3(0, 1, 0));
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions o;
    o.light = light;
    o.subpixel_samples = 2;
    const auto reference = dense(twin::build_ray_march_basis(v, rig, o));
    const g::RigidTransform turn{random_rotation(rng), Vec3(100.0, -40.0, 7.0)};
    g::Rig turned = rig;
    turned.volume.pose = turn * rig.volume.pose;
    turned.camera.pose = turn * rig.camera.pose;
    turned.projector.pose = turn * rig.projector.pose;
    CHECK(relative_l2(dense(twin::build_ray_march_basis(v, turned, o)), reference) <= 1e-5);
  }
}

TEST_CASE("ray march: a 45 deg Dove prism turns the stripes on a screen by 90 deg") {
  // A thin screen (one voxel layer facing the camera, x = 0) lit from 45 deg elevation by a
  // collimated projector; alternate stripes lit. The direction of the frame's gradient tells the
  // stripes' direction.
  scene::Volume v = make_volume({16, 64, 64}, 0.25, 1.0, 0.0);
  for (int k = 0; k < 64; ++k)
    for (int j = 0; j < 64; ++j) v.materials[0].density.at(0, j, k) = 1.0f;
  auto gradients = [&](double dove_deg) {
    g::Rig rig = g::aligned_rig(v.voxels, 0.25, 16, 1, 1e-3);
    rig.projector.stripe_pitch_mm = 1.0;
    rig.projector.dove_angle_deg = dove_deg;
    const Vec3 centre(0.125, 8.0, 8.0);
    // Light from 45 deg between -x and -z towards the screen; stripe index along y at 0 deg...
    rig.projector.pose =
        g::look_at(centre + 40.0 * glm::normalize(Vec3(-1, 0, -1)), centre, Vec3(0, 0, 1));
    twin::RayMarchOptions o;
    o.attenuation = false;
    const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, o);
    std::vector<std::vector<float>> w{std::vector<float>(16)};
    for (int s = 0; s < 16; ++s) w[0][s] = static_cast<float>(s % 2);
    std::vector<std::vector<float>> out;
    b.render_weighted(w, {1.0}, out);
    double gx = 0.0, gy = 0.0;  // mean |d/dcol| and |d/drow|
    for (int r = 1; r < b.height - 1; ++r)
      for (int c = 1; c < b.width - 1; ++c) {
        const auto at = [&](int rr, int cc) {
          return out[0][static_cast<std::size_t>(rr) * b.width + cc];
        };
        gx += std::abs(at(r, c + 1) - at(r, c - 1));
        gy += std::abs(at(r + 1, c) - at(r - 1, c));
      }
    return std::pair{gx, gy};
  };
  const auto [gx0, gy0] = gradients(0.0);
  const auto [gx45, gy45] = gradients(45.0);
  MESSAGE("0 deg: |d/dcol| " << gx0 << " |d/drow| " << gy0 << "; 45 deg: " << gx45 << " " << gy45);
  // Unrotated the stripes vary along one frame axis only; at 45 deg along the other.
  const bool rows0 = gy0 > 10.0 * gx0, cols0 = gx0 > 10.0 * gy0;
  const bool rows45 = gy45 > 10.0 * gx45, cols45 = gx45 > 10.0 * gy45;
  CHECK((rows0 || cols0));
  CHECK(rows0 == cols45);
  CHECK(cols0 == rows45);
}

TEST_CASE("ray march: a thin plane seen by a pinhole camera appears at the pinhole magnification") {
  // A plane 40 x 24 voxels of 0.25 mm (10 x 6 mm) at Z = 300 mm from a 25 mm lens with 10 um
  // pixels: its edges at c_x +- f W / (2 Z p) = 256 +- 41.67 px, c_y +- 25 px.
  scene::Volume v = make_volume({4, 40, 24}, 0.25, 1.0, 0.0);
  for (int k = 0; k < 24; ++k)
    for (int j = 0; j < 40; ++j) v.materials[0].density.at(1, j, k) = 1.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.25, 4, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  rig.camera.projection = g::CameraProjection::pinhole;
  rig.camera.width_px = 512;
  rig.camera.height_px = 512;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 10.0;
  // The plane's centre line x = 0.375 mm; the camera on the -x side looking along +x.
  const double Z = 300.0;
  rig.camera.pose = g::look_at(Vec3(0.375 - Z, 5.0, 3.0), Vec3(0.375, 5.0, 3.0), Vec3(0, 0, -1));
  twin::RayMarchOptions o;
  o.attenuation = false;
  o.subpixel_samples = 4;
  const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, o);
  const auto lit = all_lit(b);
  // Edges: 50 % crossings along the centre row and column, interpolated linearly.
  auto crossing = [&](bool along_columns, bool rising) {
    double peak = 0.0;
    for (double x : lit) peak = std::max(peak, x);
    for (int q = 1; q < 512; ++q) {
      const auto at = [&](int k) {
        return along_columns ? lit[256u * 512u + static_cast<unsigned>(k)]
                             : lit[static_cast<unsigned>(k) * 512u + 256u];
      };
      const double a = at(q - 1) - 0.5 * peak, c = at(q) - 0.5 * peak;
      if (rising ? (a < 0 && c >= 0) : (a >= 0 && c < 0)) return q - 1 + a / (a - c) + 0.5;
    }
    return -1.0;
  };
  const double w_px = 25.0 * 10.0 / (Z * 0.01), h_px = 25.0 * 6.0 / (Z * 0.01);
  const double left = crossing(true, true), right = crossing(true, false);
  const double top = crossing(false, true), bottom = crossing(false, false);
  CHECK(std::abs((right - left) - w_px) < 0.5);
  CHECK(std::abs((bottom - top) - h_px) < 0.5);
  CHECK(std::abs(0.5 * (left + right) - 256.0) < 0.5);
  CHECK(std::abs(0.5 * (top + bottom) - 256.0) < 0.5);
}

TEST_CASE("ray march: the extremes give finite, non-negative results or clear errors") {
  scene::Volume v = make_volume({12, 12, 12}, 1.0, 1.0, 0.0);
  g::Rig rig = g::aligned_rig(v.voxels, 1.0, 12, 1, 1e-3);
  rig.camera.pose = g::look_at(Vec3(-30, 20, -10), Vec3(6, 6, 6), Vec3(0, 0, 1));
  rig.camera.width_px = 24;
  rig.camera.height_px = 24;
  rig.camera.pixel_pitch_at_object_um = 1000.0;
  rig.projector.pose = g::look_at(Vec3(6, -25, 30), Vec3(6, 6, 6), Vec3(0, 0, 1));
  rig.projector.stripe_length_mm = 1e4;
  twin::RayMarchOptions o;
  // Zero density: zero light, an empty basis.
  CHECK(twin::build_ray_march_basis(v, rig, o).nonzeros() == 0);
  for (double scale : {1e-6, 1e-3, 1.0, 1e3}) {
    for (float& d : v.materials[0].density.values) d = static_cast<float>(scale);
    for (auto light :
         {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
      o.light = light;
      const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, o);
      for (double w : b.weight) {
        CHECK(std::isfinite(w));
        CHECK(w >= 0.0);
      }
    }
  }
  // Rays grazing the box: an orthographic camera whose pixel rays run along the box's faces
  // and edges (the aligned rig with the pixel grid shifted by half a pixel).
  g::Rig grazing = g::aligned_rig(v.voxels, 1.0, 12, 1, 1e-3);
  grazing.camera.principal_point_px = glm::dvec2(6.5, 6.5);
  grazing.camera.width_px = 13;
  grazing.camera.height_px = 13;
  const twin::StripeBasis b = twin::build_ray_march_basis(v, grazing, o);
  for (double w : b.weight) CHECK(std::isfinite(w));
  // A camera inside the volume is refused, naming the camera.
  g::Rig inside = rig;
  inside.camera.projection = g::CameraProjection::pinhole;
  inside.camera.pose.translation = Vec3(6, 6, 6);
  CHECK_THROWS_WITH_AS(twin::build_ray_march_basis(v, inside, o),
                       doctest::Contains("inside the volume"), ValueError);
  // A camera that sees none of the volume, a projector that lights none.
  g::Rig away = rig;
  away.camera.pose = g::look_at(Vec3(-30, 20, -10), Vec3(-60, 40, -20), Vec3(0, 0, 1));
  CHECK_THROWS_WITH_AS(twin::build_ray_march_basis(v, away, o), doctest::Contains("sees none"),
                       ValueError);
  g::Rig dark = rig;
  dark.projector.pose.translation += Vec3(1000, 0, 0);
  CHECK_THROWS_WITH_AS(twin::build_ray_march_basis(v, dark, o), doctest::Contains("lights none"),
                       ValueError);
}

TEST_CASE("ray march: bit-identical for 1 and 2 threads") {
  std::mt19937_64 rng(9);
  scene::Volume v = make_volume({20, 20, 20}, 0.5, 0.5, 0.2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& d : v.materials[0].density.values) d = u(rng) < 0.2f ? u(rng) : 0.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 20, 1, 1e-3);
  rig.camera.pose = g::look_at(Vec3(-30, 20, -10), Vec3(5, 5, 5), Vec3(0, 0, 1));
  rig.camera.width_px = 48;
  rig.camera.height_px = 40;
  rig.camera.pixel_pitch_at_object_um = 400.0;
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions o;
    o.light = light;
    o.subpixel_samples = 2;
    twin::StripeBasis one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = twin::build_ray_march_basis(v, rig, o);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = twin::build_ray_march_basis(v, rig, o);
    }
    CHECK(one.row_start == two.row_start);
    CHECK(one.stripe == two.stripe);
    CHECK(one.weight == two.weight);
  }
}
