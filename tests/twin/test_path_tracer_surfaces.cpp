// The path tracer with surfaces (twin/path_tracer.hpp, "Surfaces") against independent
// references: capped at one scattering it reproduces the ray-marcher (shadow rays, a finer grid
// and more sub-pixel rays bound its bias) on a small tank scene with glass walls, a table and a
// backdrop; a board alone matches the Lambertian closed form rho / pi E cos(theta_i) pixel by
// pixel (a 16 x 16 quadrature of the footprint); a Lambertian floor under a medium adds light
// at higher orders, resolved by its error bar, whose Monte Carlo error falls as 1/sqrt(N);
// surfaces no path meets change nothing; an albedo spectrum gives each pattern set its own
// band-effective board; thread-count bit identity; the shipped tank scenes run through
// simulate_frames; bad surface optics are named.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "scene/surfaces.hpp"
#include "tests/test_support.hpp"
#include "tests/twin/surface_fixtures.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/path_tracer.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

using hcsl::test::all_lit;
using hcsl::test::at;
using hcsl::test::glass;
using hcsl::test::lambertian;
using hcsl::test::make_volume;
using hcsl::test::surface;
using hcsl::test::translation;

namespace {

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

// A ball of milk (radius 6 mm, sigma_s 0.1 / mm, sigma_a 0.02 / mm: sigma_t h = 0.12) in an
// n^3 grid spanning 16 mm.
scene::Volume ball(int n) {
  const double h = 16.0 / n;
  scene::Volume v = make_volume({n, n, n}, h, 0.1, 0.02);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        // Voxelised on the 16^3 grid (voxel centres), so every n gives the same medium.
        const Vec3 q = (Vec3(i * 16 / n, j * 16 / n, k * 16 / n) + 0.5) - Vec3(8.0);
        v.materials[0].density.at(i, j, k) = glm::length(q) < 6.0 ? 1.0f : 0.0f;
      }
  return v;
}

// The small tank bench: the ball inside a closed-bottom, open-top glass tank (1 mm walls,
// n = 1.5, 19 mm cube around the volume) on a table (z = 20, albedo 0.8) before a backdrop
// (x = 26, albedo 0.9); a pinhole camera at (-50, 12, 2) looking at the tank obliquely (its
// rays cross the walls off normal: Fresnel loss and sideways shift), a divergent projector
// 45 deg above on the camera's side (-z is up). Every camera ray meets a surface.
scene::Surfaces tank_surfaces() {
  return scene::make_surfaces({surface("tank", scene::box_mesh(Vec3(19, 19, 19), {"-z"}),
                                       translation(Vec3(8, 8, 8)), glass(1.0, 1.5)),
                               surface("table", scene::rectangle_mesh(300, 300),
                                       translation(Vec3(8, 8, 20)), lambertian(0.8)),
                               surface("backdrop", scene::rectangle_mesh(300, 300),
                                       at(Vec3(26, 8, 8), Vec3(-1, 0, 0)), lambertian(0.9))});
}

g::Rig tank_rig(const scene::Volume& v) {
  g::Rig rig = g::aligned_rig(v.voxels, v.voxel_size_mm, 16, 1, 1e-3);
  rig.camera.projection = g::CameraProjection::pinhole;
  rig.camera.width_px = 28;
  rig.camera.height_px = 28;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 400.0;
  rig.camera.pose = g::look_at(Vec3(-50, 12, 2), Vec3(8, 8, 10), Vec3(0, 0, -1));
  rig.projector.model = g::StripeModel::divergent;
  rig.projector.throw_distance_mm = 100.0;
  rig.projector.stripe_pitch_mm = 2.5;
  rig.projector.stripe_length_mm = 1e4;
  rig.projector.pose = g::look_at(Vec3(-60, 8, -60), Vec3(8, 8, 8), Vec3(0, 1, 0));
  return rig;
}

// Mean of z^2 over superpixels with light, z = (mc - ref) / sqrt(var + bias^2).
struct Agreement {
  double total_sigma = 0.0, bias = 0.0, z2 = 0.0, max_z = 0.0;
  int lit = 0;
};

Agreement agreement(const twin::PathTracedBasis& mc, const std::vector<double>& reference,
                    const std::vector<double>& bias) {
  const auto m = all_lit(mc.basis);
  Agreement a;
  double var = 0.0;
  for (std::size_t p = 0; p < m.size(); ++p) {
    var += mc.all_lit_variance[p];
    a.bias += bias[p];
    const double denominator = mc.all_lit_variance[p] + bias[p] * bias[p];
    if (!(denominator > 0.0)) continue;
    const double z = (m[p] - reference[p]) / std::sqrt(denominator);
    a.z2 += z * z;
    a.max_z = std::max(a.max_z, std::abs(z));
    ++a.lit;
  }
  a.z2 /= std::max(a.lit, 1);
  a.total_sigma = std::sqrt(var);
  return a;
}

}  // namespace

TEST_CASE("path tracer surfaces: capped at one scattering it matches the ray-marcher in a tank") {
  // The ray-marcher's discretisation (as in test_path_tracer.cpp's perspective case): S x S
  // rays per superpixel and the light's decay at each stripe piece's midpoint. Its reference is
  // the same medium on a 2x finer grid (32^3) at S = 8, with shadow rays; the bias bound per
  // superpixel is |RM(32^3) - RM(16^3)| + |RM(16^3, S = 16) - RM(16^3, S = 8)|.
  const scene::Volume v = ball(16), fine = ball(32);
  const g::Rig rig = tank_rig(v), fine_rig = tank_rig(fine);
  const scene::Surfaces surfaces = tank_surfaces();
  twin::RayMarchOptions r;
  r.light = scene::LightTransmittance::shadow_ray;
  r.subpixel_samples = 8;
  r.surfaces = &surfaces;
  const auto reference = all_lit(twin::build_ray_march_basis(fine, fine_rig, r));
  const auto coarse = all_lit(twin::build_ray_march_basis(v, rig, r));
  r.subpixel_samples = 16;
  const auto coarse16 = all_lit(twin::build_ray_march_basis(v, rig, r));
  std::vector<double> bias(reference.size());
  for (std::size_t p = 0; p < bias.size(); ++p)
    bias[p] = std::abs(reference[p] - coarse[p]) + std::abs(coarse16[p] - coarse[p]);
  twin::PathTracerOptions o;
  o.max_scattering_order = 1;
  o.samples_per_superpixel = 256;
  o.surfaces = &surfaces;
  for (auto flight : {twin::FreeFlight::delta_tracking, twin::FreeFlight::forced_collision}) {
    const std::string flight_name = twin::to_string(flight);
    CAPTURE(flight_name);
    o.free_flight = flight;
    o.seed = 31;
    const twin::PathTracedBasis mc = twin::build_path_traced_basis(v, rig, o);
    const Agreement a = agreement(mc, reference, bias);
    const double total = sum(all_lit(mc.basis));
    MESSAGE("tank, order 1: MC " << total << " +- " << a.total_sigma << ", ray march 32^3 "
                                 << sum(reference) << " (16^3: " << sum(coarse) << ", bias bound "
                                 << a.bias << "), " << a.lit << " lit superpixels, mean z^2 "
                                 << a.z2 << ", max |z| " << a.max_z << ", glass crossings "
                                 << mc.stats.glass_crossings << ", board vertices "
                                 << mc.stats.surface_bounces);
    CHECK(a.lit > 500);
    CHECK(a.z2 < 1.4);
    CHECK(a.z2 > 0.3);
    CHECK(std::abs(total - sum(reference)) < 4.0 * a.total_sigma + a.bias);
    CHECK(a.total_sigma < 0.01 * sum(reference));
    CHECK(mc.stats.glass_crossings > mc.stats.paths);  // most paths cross two walls or more
    CHECK(mc.stats.surface_bounces > mc.stats.paths / 4);
    CHECK(mc.stats.scattering_orders[2] == 0);
  }
}

TEST_CASE("path tracer surfaces: a board alone shows the Lambertian closed form, every order") {
  // An empty volume before a board tilted 20 deg about z, lit by a divergent projector 40 deg
  // off the board's normal. Per superpixel the radiance, in the basis' units (4 pi L / E), is
  // the footprint's mean of 4 rho |N . l| E_rel(x), x the ray's hit on the board plane (in
  // closed form here), l the direction from the pinhole, E_rel = d^2 r / z^3: a 16 x 16
  // midpoint quadrature (its error ~1e-8, far below the MC error). With every order on, a
  // diffuse bounce off a lone plane never comes back: every path has exactly one vertex.
  scene::Volume v = make_volume({4, 32, 32}, 0.5, 0.2, 0.0);
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 32, 1, 1e-3);
  const double theta = 40.0 * M_PI / 180.0, rho = 0.7, d = 100.0;
  const Vec3 centre(10.0, 8.0, 8.0);
  const Vec3 normal = glm::normalize(Vec3(-1.0, std::tan(20.0 * M_PI / 180.0), 0.0));
  rig.projector.model = g::StripeModel::divergent;
  rig.projector.throw_distance_mm = d;
  rig.projector.stripe_pitch_mm = 1.0;
  rig.projector.stripe_length_mm = 1e4;
  rig.projector.pose =
      g::look_at(centre - d * Vec3(std::cos(theta), 0.0, std::sin(theta)), centre, Vec3(0, 1, 0));
  const scene::Surfaces surfaces = scene::make_surfaces(
      {surface("board", scene::rectangle_mesh(200, 200), at(centre, normal), lambertian(rho))});
  twin::PathTracerOptions o;
  o.samples_per_superpixel = 64;
  o.surfaces = &surfaces;
  o.seed = 37;
  const twin::PathTracedBasis mc = twin::build_path_traced_basis(v, rig, o);
  const auto m = all_lit(mc.basis);
  const auto& cam = rig.camera;
  const auto& pro = rig.projector;
  const int Q = 16;
  std::vector<double> expected(m.size(), 0.0), no_bias(m.size(), 0.0);
  double z2 = 0.0, max_z = 0.0, var = 0.0, total = 0.0, reference = 0.0;
  int checked = 0;
  for (int row = 0; row < cam.superpixel_rows(); ++row)
    for (int col = 0; col < cam.superpixel_columns(); ++col) {
      double e = 0.0;
      bool usable = true;
      for (int sy = 0; sy < Q && usable; ++sy)
        for (int sx = 0; sx < Q && usable; ++sx) {
          const g::Ray ray = cam.ray(col + (sx + 0.5) / Q, row + (sy + 0.5) / Q);
          const double t = glm::dot(centre - ray.origin, normal) / glm::dot(ray.direction, normal);
          const Vec3 x = ray.at(t);
          usable = pro.stripe_coordinate(x).has_value();
          const Vec3 l = glm::normalize(x - pro.pose.translation);
          const Vec3 q = pro.pose.inverse().point(x);
          e += 4.0 * rho * std::abs(glm::dot(normal, l)) * d * d * glm::length(q) /
               (q.z * q.z * q.z) / (Q * Q);
        }
      if (!usable) continue;
      const std::size_t p = static_cast<std::size_t>(row) * cam.superpixel_columns() + col;
      REQUIRE(mc.all_lit_variance[p] > 0.0);
      const double z = (m[p] - e) / std::sqrt(mc.all_lit_variance[p]);
      z2 += z * z;
      max_z = std::max(max_z, std::abs(z));
      var += mc.all_lit_variance[p];
      total += m[p];
      reference += e;
      ++checked;
    }
  z2 /= std::max(checked, 1);
  MESSAGE(checked << " board superpixels: mean z^2 " << z2 << ", max |z| " << max_z << ", total "
                  << total << " +- " << std::sqrt(var) << " vs closed form " << reference
                  << " (4 rho cos theta_i = " << 4.0 * rho * std::cos(theta) << ")");
  CHECK(checked > 500);
  CHECK(z2 > 0.7);
  CHECK(z2 < 1.4);
  CHECK(max_z < 5.0);
  CHECK(std::abs(total - reference) < 4.0 * std::sqrt(var));
  CHECK(std::sqrt(var) < 1e-3 * reference);
  // Every path: one vertex (the board), no second one.
  CHECK(mc.stats.scattering_orders[1] == mc.stats.paths);
  CHECK(mc.stats.surface_bounces == mc.stats.paths);
  // Lit from behind (the light on the far side of the board): dark.
  g::Rig behind = rig;
  behind.projector.pose =
      g::look_at(centre + d * Vec3(std::cos(theta), 0.0, -std::sin(theta)), centre, Vec3(0, 1, 0));
  CHECK(twin::build_path_traced_basis(v, behind, o).basis.nonzeros() == 0);
}

TEST_CASE(
    "path tracer surfaces: light from one board onto another matches the form-factor integral") {
  // Second order, no medium: a backdrop B (the plane x = 10, facing the camera, albedo rho_B)
  // is not lit itself (the collimated light travels along +z, parallel to it); a table A
  // (z = 20, x in [0, 10], y in [-10, 26], albedo rho_A) below the camera's view is lit at
  // normal incidence, so its radiance is L_A = rho_A E / pi. The backdrop at y = (10, v, w)
  // then has
  //   L_B(y) = (rho_B / pi) int_A L_A cos(theta_y) cos(theta_x) / r^2 dA
  //          = rho_A rho_B E / pi^2 int int (10 - x)(20 - w) / r^4 dx dv',
  // in the basis' units 4 pi L_B / E (a 100 x 200 midpoint rule over A; its error, ~1e-5
  // relative at the >= 4 mm from A the camera sees, is far below the MC error). Capped at
  // order 2 the path tracer estimates exactly this (camera -> B -> cosine bounce -> A -> next
  // event); capped at 1 it sees nothing.
  scene::Volume v = make_volume({4, 32, 32}, 0.5, 0.2, 0.0);
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 32, 1, 1e-3);
  rig.projector.stripe_pitch_mm = 2.0;
  rig.projector.stripe_length_mm = 1e4;
  const double rho_a = 0.8, rho_b = 0.9;
  const scene::Surfaces surfaces =
      scene::make_surfaces({surface("backdrop", scene::rectangle_mesh(100, 100),
                                    at(Vec3(10, 8, 8), Vec3(-1, 0, 0)), lambertian(rho_b)),
                            surface("table", scene::rectangle_mesh(10, 36),
                                    translation(Vec3(5, 8, 20)), lambertian(rho_a))});
  twin::PathTracerOptions o;
  o.surfaces = &surfaces;
  o.max_scattering_order = 1;
  o.samples_per_superpixel = 4;
  CHECK(twin::build_path_traced_basis(v, rig, o).basis.nonzeros() == 0);
  o.max_scattering_order = 2;
  o.samples_per_superpixel = 256;
  o.seed = 43;
  const twin::PathTracedBasis mc = twin::build_path_traced_basis(v, rig, o);
  const auto m = all_lit(mc.basis);
  const int nx = 100, ny = 200;
  double z2 = 0.0, max_z = 0.0, var = 0.0, total = 0.0, reference = 0.0;
  int lit = 0;
  for (int row = 0; row < rig.camera.superpixel_rows(); ++row)
    for (int col = 0; col < rig.camera.superpixel_columns(); ++col) {
      const g::Ray ray = rig.camera.ray(col + 0.5, row + 0.5);
      const Vec3 y = ray.at((10.0 - ray.origin.x) / ray.direction.x);
      double integral = 0.0;
      for (int a = 0; a < nx; ++a)
        for (int b = 0; b < ny; ++b) {
          const Vec3 x((a + 0.5) * 10.0 / nx, -10.0 + (b + 0.5) * 36.0 / ny, 20.0);
          const Vec3 r = x - y;
          const double r2 = glm::dot(r, r);
          integral += (10.0 - x.x) * (20.0 - y.z) / (r2 * r2);
        }
      integral *= (10.0 / nx) * (36.0 / ny);
      const double expected = 4.0 * rho_a * rho_b / M_PI * integral;
      const std::size_t p = static_cast<std::size_t>(row) * rig.camera.superpixel_columns() + col;
      REQUIRE(mc.all_lit_variance[p] > 0.0);
      const double z = (m[p] - expected) / std::sqrt(mc.all_lit_variance[p]);
      z2 += z * z;
      max_z = std::max(max_z, std::abs(z));
      var += mc.all_lit_variance[p];
      total += m[p];
      reference += expected;
      ++lit;
    }
  z2 /= lit;
  MESSAGE("board to board, order 2: MC " << total << " +- " << std::sqrt(var) << ", form factor "
                                         << reference << ", mean z^2 " << z2 << ", max |z| "
                                         << max_z);
  CHECK(lit == 1024);
  CHECK(std::abs(total - reference) < 4.0 * std::sqrt(var) + 1e-4 * reference);
  CHECK(z2 > 0.7);
  CHECK(z2 < 1.4);
  CHECK(std::sqrt(var) < 0.01 * reference);
}

TEST_CASE(
    "path tracer surfaces: a floor under a medium adds light at higher orders that converges "
    "as one over the square root of the samples") {
  // A 16 x 16 x 4 mm slab (sigma_s 0.3, sigma_a 0.03 / mm: tau 1.3 along the light, albedo
  // 0.91) above a Lambertian floor (z = 6 mm, albedo 0.8), collimated light along +z, a
  // pinhole camera looking down at 40 deg. All orders add the light the floor reflects into
  // the medium, the medium scatters onto the floor, and every longer chain: the extra light
  // E = B_all - B_1 has E(p) >= 0 in expectation in every superpixel. Asserted: its total is
  // positive by more than 4 sigma (sigma from the sample variances of both runs), no
  // superpixel is below -4.5 sigma, and the Monte Carlo error of E, measured from two
  // independent seeds, falls as N^-1/2 (fitted slope -0.5 +- 0.1 over N = 8, 32, 128).
  scene::Volume v = make_volume({16, 16, 4}, 1.0, 0.3, 0.03);
  std::fill(v.materials[0].density.values.begin(), v.materials[0].density.values.end(), 1.0f);
  g::Rig rig = g::aligned_rig(v.voxels, 1.0, 16, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  rig.camera.projection = g::CameraProjection::pinhole;
  rig.camera.width_px = 16;
  rig.camera.height_px = 16;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 600.0;
  rig.camera.pose = g::look_at(Vec3(-30, 8, -25), Vec3(8, 8, 4), Vec3(0, 0, -1));
  const scene::Surfaces surfaces = scene::make_surfaces({surface(
      "floor", scene::rectangle_mesh(400, 400), translation(Vec3(8, 8, 6)), lambertian(0.8))});
  twin::PathTracerOptions o;
  o.surfaces = &surfaces;
  o.free_flight = twin::FreeFlight::forced_collision;
  auto run = [&](int n, std::optional<int> cap, std::uint64_t seed) {
    o.samples_per_superpixel = n;
    o.max_scattering_order = cap;
    o.seed = seed;
    return twin::build_path_traced_basis(v, rig, o);
  };
  {
    const twin::PathTracedBasis all = run(512, std::nullopt, 41), one = run(512, 1, 42);
    const auto a = all_lit(all.basis), b = all_lit(one.basis);
    double extra = 0.0, var = 0.0, min_z = 0.0;
    for (std::size_t p = 0; p < a.size(); ++p) {
      const double v2 = all.all_lit_variance[p] + one.all_lit_variance[p];
      extra += a[p] - b[p];
      var += v2;
      if (v2 > 0.0) min_z = std::min(min_z, (a[p] - b[p]) / std::sqrt(v2));
    }
    MESSAGE("extra light " << extra << " +- " << std::sqrt(var) << " (order 1: " << sum(b)
                           << "), lowest superpixel z " << min_z << ", paths with 2+ vertices "
                           << all.stats.paths - all.stats.scattering_orders[0] -
                                  all.stats.scattering_orders[1]);
    CHECK(extra > 4.0 * std::sqrt(var));
    CHECK(min_z > -4.5);
    CHECK(all.stats.surface_bounces > 0);
  }
  std::vector<double> log_n, log_err;
  for (int n : {8, 32, 128}) {
    std::vector<double> e[2];
    for (int k = 0; k < 2; ++k) {
      const auto a = all_lit(run(n, std::nullopt, 100 + 2 * k).basis);
      const auto b = all_lit(run(n, 1, 101 + 2 * k).basis);
      e[k].resize(a.size());
      for (std::size_t p = 0; p < a.size(); ++p) e[k][p] = a[p] - b[p];
    }
    double ss = 0.0;
    for (std::size_t p = 0; p < e[0].size(); ++p) ss += (e[0][p] - e[1][p]) * (e[0][p] - e[1][p]);
    log_n.push_back(std::log(n));
    log_err.push_back(0.5 * std::log(ss / (2.0 * static_cast<double>(e[0].size()))));
  }
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < log_n.size(); ++i) mx += log_n[i] / 3, my += log_err[i] / 3;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < log_n.size(); ++i) {
    sxy += (log_n[i] - mx) * (log_err[i] - my);
    sxx += (log_n[i] - mx) * (log_n[i] - mx);
  }
  MESSAGE("extra light's MC error slope " << sxy / sxx);
  CHECK(sxy / sxx == doctest::Approx(-0.5).epsilon(0.2));
}

TEST_CASE("path tracer surfaces: surfaces no path meets change nothing") {
  // Order 1 (no path goes on after its first vertex): a box behind the camera and off the
  // light's way is never met, and the basis equals the one without surfaces to rounding (the
  // light path is traced from the world point instead of the volume frame's; the volume is
  // turned so the two differ), stripe for stripe; an empty surface list gives the same bits.
  const scene::Volume v = ball(16);
  g::Rig rig = tank_rig(v);
  rig.volume.pose.rotation = g::axis_angle_rotation(Vec3(1, 1, 0), 15.0);  // frames differ
  const scene::Surfaces far = scene::make_surfaces({surface(
      "far", scene::box_mesh(Vec3(5, 5, 5)), translation(Vec3(-200, 300, 400)), lambertian(0.9))});
  const scene::Surfaces none;
  for (auto flight : {twin::FreeFlight::delta_tracking, twin::FreeFlight::forced_collision}) {
    const std::string flight_name = twin::to_string(flight);
    CAPTURE(flight_name);
    twin::PathTracerOptions o;
    o.max_scattering_order = 1;
    o.samples_per_superpixel = 8;
    o.free_flight = flight;
    const twin::PathTracedBasis reference = twin::build_path_traced_basis(v, rig, o);
    o.surfaces = &none;
    const twin::PathTracedBasis empty = twin::build_path_traced_basis(v, rig, o);
    CHECK(empty.basis.weight == reference.basis.weight);
    CHECK(empty.all_lit_variance == reference.all_lit_variance);
    o.surfaces = &far;
    const twin::PathTracedBasis unseen = twin::build_path_traced_basis(v, rig, o);
    CHECK(unseen.stats.surface_queries > 0);  // the surface path was taken
    CHECK(unseen.stats.surface_bounces == 0);
    REQUIRE(unseen.basis.row_start == reference.basis.row_start);
    CHECK(unseen.basis.stripe == reference.basis.stripe);
    double worst = 0.0;
    for (std::size_t e = 0; e < reference.basis.weight.size(); ++e)
      worst = std::max(worst, std::abs(unseen.basis.weight[e] - reference.basis.weight[e]) /
                                  reference.basis.weight[e]);
    MESSAGE("worst relative difference " << worst);
    CHECK(worst < 1e-9);  // rounding of the frame changes (double)
    CHECK(reference.basis.nonzeros() > 0);
  }
}

TEST_CASE("path tracer surfaces: one and two threads give identical bits with glass and boards") {
  const scene::Volume v = ball(16);
  const g::Rig rig = tank_rig(v);
  const scene::Surfaces surfaces = tank_surfaces();
  for (auto flight : {twin::FreeFlight::delta_tracking, twin::FreeFlight::forced_collision}) {
    twin::PathTracerOptions o;
    o.samples_per_superpixel = 8;
    o.free_flight = flight;
    o.phase = twin::PhaseFunction::henyey_greenstein;
    o.anisotropy_g = 0.4;
    o.shadow = twin::ShadowTransmittance::ratio_tracking;
    o.surfaces = &surfaces;
    twin::PathTracedBasis one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = twin::build_path_traced_basis(v, rig, o);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = twin::build_path_traced_basis(v, rig, o);
    }
    CHECK(one.basis.row_start == two.basis.row_start);
    CHECK(one.basis.stripe == two.basis.stripe);
    CHECK(one.basis.weight == two.basis.weight);
    CHECK(one.all_lit_variance == two.all_lit_variance);
    CHECK(one.stats.surface_bounces == two.stats.surface_bounces);
    CHECK(one.stats.surface_bounces > 0);
    CHECK(one.stats.glass_crossings > 0);
    CHECK(one.stats.scattering_orders[3] > 0);  // board -> medium -> board chains and longer
  }
}

TEST_CASE("path tracer surfaces: the shipped tank scenes run, and bad surface optics are named") {
  // scenes/bench/milk-in-tank-64.json through simulate_frames with the path tracer (1 path per
  // superpixel: a smoke run, not a reference): no refusal, finite non-negative frames, the
  // provenance says so, and every order carries at least the light of order 1 (the totals
  // of the all-lit frame, both from the same run's estimator, within their error).
  const std::string file = std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-64.json";
  scene::SceneOverrides overrides;
  overrides.noise = false;
  const scene::Scene s = scene::load_scene(file, overrides);
  REQUIRE(s.surfaces.list.size() == 3);
  twin::SimulateExtras extras;
  twin::PathTracerOptions p;
  p.samples_per_superpixel = 1;
  p.seed = 3;
  extras.multiple_scattering = p;
  const twin::SimulatedFrames frames = twin::simulate_frames(s, extras);
  REQUIRE(frames.capture.provenance);
  CHECK(frames.capture.provenance->integrator == "path-tracer");
  CHECK(frames.path_tracer.paths == 128u * 128u);  // one pass: the grey tank
  CHECK(frames.path_tracer.surface_bounces > 0);
  CHECK(frames.path_tracer.glass_crossings > 0);
  REQUIRE(!frames.frames.empty());
  double total = 0.0;
  bool finite = true;
  for (const auto& f : frames.frames)
    for (float x : f.data) {
      finite = finite && std::isfinite(x) && x >= 0.0f;
      total += x;
    }
  CHECK(finite);
  CHECK(total > 0.0);
  // The same light at order 1 against the ray-marcher's frames (the scene's S = 2): the
  // Monte Carlo estimate of all orders is not below single scattering's by more than 5 %
  // (its noise at 1 path per superpixel over 32 frames of 16384 superpixels is ~1 %).
  const twin::SimulatedFrames single = twin::simulate_frames(s);
  double single_total = 0.0;
  for (const auto& f : single.frames)
    for (float x : f.data) single_total += x;
  MESSAGE("tank 64, all orders at 1 path per superpixel: frames total "
          << total << ", single scattering " << single_total);
  CHECK(total > 0.95 * single_total);
  // The 128^3 one, straight through the path tracer (1 path per superpixel of its 256 x 256).
  {
    const scene::Scene big = scene::load_scene(
        std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-128.json", overrides);
    twin::PathTracerOptions q = p;
    q.surfaces = &big.surfaces;
    const twin::PathTracedBasis b = twin::build_path_traced_basis(big.volume, big.rig, q);
    CHECK(b.stats.paths == 256u * 256u);
    CHECK(b.stats.surface_bounces > 0);
    CHECK(b.basis.nonzeros() > 0);
    bool ok = true;
    for (double w : b.basis.weight) ok = ok && std::isfinite(w) && w > 0.0;
    CHECK(ok);
  }

  // Bad surface optics: the scene loader names the key (before the path tracer runs), the
  // path tracer names the surface for surfaces built by hand.
  auto refused = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json d = ConfigNode::load_file(file).json();
    d["simulation"]["multiple_scattering"] = {{"paths_per_superpixel", 1}};
    d["surfaces"][0]["material"].erase("glass");
    d["surfaces"][0]["material"][key] = value;
    scene::SceneOverrides bad;
    bad.document = d;
    try {
      (void)scene::load_scene(file, bad);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string low_index = refused("index", 0.9);
  CAPTURE(low_index);
  CHECK(low_index.find("surfaces[0]") != std::string::npos);
  CHECK(low_index.find("index") != std::string::npos);
  scene::Surfaces bad = tank_surfaces();
  bad.list[1].material.albedo = 1.5;
  const scene::Volume v = ball(16);
  twin::PathTracerOptions o;
  o.surfaces = &bad;
  try {
    (void)twin::build_path_traced_basis(v, tank_rig(v), o);
    FAIL("an albedo of 1.5 was accepted");
  } catch (const ValueError& e) {
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(what.find("\"table\"") != std::string::npos);
    CHECK(what.find("albedo") != std::string::npos);
  }
  bad = tank_surfaces();
  bad.list[0].material.refractive_index = 0.8;
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, tank_rig(v), o), ValueError);
}

TEST_CASE("path tracer surfaces: an albedo spectrum gives each pattern set its own board") {
  // A backdrop whose albedo steps at 590-600 nm, red (> 610 nm) and cyan (< 570 nm) sets under
  // the thesis projector design (the scene of test_spectral_surfaces.cpp): simulate_frames
  // runs the path tracer once per set with that set's band-effective albedo rho_j, so each
  // set's frames are bit for bit those of the same scene with a grey board of albedo rho_j
  // (the same seed draws the same paths).
  const std::string design = std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json";
  const std::string text = R"({ "version": 1, "name": "board",
    "volume": { "voxels": [16, 16, 16], "voxel_size_mm": 2.0, "supersampling": 2,
      "pose": { "centre_mm": [0, 0, 0] },
      "materials": [ { "name": "target", "scattering_per_mm": 0.05, "absorption_per_mm": 0.01,
        "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 15.0,
                                   "thickness_mm": 2.0, "size_mm": [12, 12] } ] } } ] },
    "surfaces": [ { "name": "backdrop", "shape": "plane", "size_mm": [300, 300],
      "pose": { "position_mm": [30, 0, 0], "rotation_axis": [0, 1, 0], "rotation_deg": 90 },
      "material": { "type": "lambertian",
                    "albedo_spectrum": [[200, 0.2], [590, 0.2], [600, 0.8], [3000, 0.8]] } } ],
    "projector": { "stripes": 32, "design": ")" +
                           design + R"(",
      "geometry": { "model": "divergent", "throw_distance_mm": 300, "stripe_pitch_mm": 1.6,
        "pose": { "position_mm": [-212.132, 0, -212.132], "look_at_mm": [0, 0, 0], "up": [0, 1, 0] } },
      "pattern_sets": [
        { "name": "red", "patterns": 3, "probability": 0.5, "seed": 3, "exposure_s": 0.05, "band": { "min_nm": 610 } },
        { "name": "cyan", "patterns": 3, "probability": 0.5, "seed": 4, "exposure_s": 0.15, "band": { "max_nm": 570 } } ] },
    "camera": { "model": "pinhole", "width_px": 32, "height_px": 32, "focal_length_mm": 25,
      "pixel_pitch_um": 96, "f_number": 2,
      "pose": { "position_mm": [-300, 0, 0], "look_at_mm": [0, 0, 0], "up": [0, 0, -1] },
      "binning": 1, "noise": false },
    "simulation": { "integrator": "ray-march", "attenuation": true, "seed": 1,
                    "multiple_scattering": { "paths_per_superpixel": 16 } } })";
  test::TempDir dir;
  test::write_text(dir.path / "step.json", text);
  const scene::Scene step = scene::load_scene(dir.path / "step.json");
  const std::vector<double> rho = step.surfaces.list[0].material.albedo_per_set;
  REQUIRE(rho.size() == 2);
  CHECK(rho[0] > 3.0 * rho[1]);
  const twin::SimulatedFrames spectral = twin::simulate_frames(step);
  REQUIRE(spectral.frames.size() == 6);
  CHECK(spectral.path_tracer.paths == 2u * 32u * 32u * 16u);  // one pass per set
  for (std::size_t j = 0; j < 2; ++j) {
    scene::Scene grey = step;
    grey.surfaces.list[0].material.albedo = rho[j];
    grey.surfaces.list[0].material.albedo_per_set.clear();
    const twin::SimulatedFrames g_frames = twin::simulate_frames(grey);
    std::size_t compared = 0;
    for (std::size_t f = 0; f < spectral.frames.size(); ++f) {
      if (spectral.capture.frames[f].set != step.projector.pattern_sets[j].name) continue;
      CAPTURE(f);
      CHECK(spectral.frames[f].data == g_frames.frames[f].data);
      ++compared;
    }
    CHECK(compared == 3);
  }
}
