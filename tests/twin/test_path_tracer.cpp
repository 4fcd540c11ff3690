// The Monte Carlo path tracer (twin/path_tracer.hpp) against independent references: capped at
// one scattering it reproduces the single-scattering integrators (aligned, and the ray-marcher
// on a perspective rig with a divergent Dove-rotated projector) within its own error bar; the
// error of the mean falls as 1/sqrt(samples); a homogeneous slab's reflectance and
// transmittance match the single-scattering closed forms (isotropic and Henyey-Greenstein) and,
// for all orders, Chandrasekhar's exact plane albedo of a semi-infinite medium; thread-count
// bit identity; bad options.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/random.hpp"
#include "scene/scene_file.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/path_tracer.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

using hcsl::test::all_lit;
using hcsl::test::make_volume;

namespace {

// A 16^3 aligned test object: a ball of density 1 and a plane of density 0.5 behind it, in
// random-free closed shapes (sigma_t h up to 0.3 per voxel, optical depth ~ 3 across the ball).
scene::Volume test_object() {
  scene::Volume v = make_volume({16, 16, 16}, 1.0, 0.2, 0.1);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        const Vec3 p = Vec3(i, j, k) + 0.5 - Vec3(6.0, 8.0, 8.0);
        float d = glm::length(p) < 5.0 ? 1.0f : 0.0f;
        if (i == 12 && j > 1 && j < 14 && k > 1 && k < 14) d = 0.5f;
        v.materials[0].density.at(i, j, k) = d;
      }
  return v;
}

// One pattern's image: sum_s code_s B(s, p).
std::vector<double> frame(const twin::StripeBasis& b, const std::vector<double>& code) {
  std::vector<double> out;
  b.render(code, out);
  return out;
}

double sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n, Golub-Welsch free).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.resize(n);
  w.resize(n);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[i] = 0.5 * (1.0 - z);
    w[i] = 1.0 / ((1.0 - z * z) * dp * dp);  // 2 / ((1 - z^2) P'^2), halved for [0, 1]
  }
}

// Chandrasekhar's H function for isotropic scattering with albedo w <= 1, by iterating its
// nonlinear integral equation (Chandrasekhar 1950, Radiative Transfer, ch. V)
//   H(mu) = 1 / (1 - (w / 2) mu int_0^1 H(mu') / (mu + mu') dmu')
// on 96 Gauss-Legendre nodes. Checked against its zeroth-moment identity
// int_0^1 H = (2 / w)(1 - sqrt(1 - w)).
double chandrasekhar_h(double w, double mu, int iterations = 400) {
  std::vector<double> x, q;
  gauss_legendre(96, x, q);
  std::vector<double> H(x.size(), 1.0), next(x.size());
  auto at = [&](double m) {
    double integral = 0.0;
    for (std::size_t j = 0; j < x.size(); ++j) integral += q[j] * H[j] / (m + x[j]);
    return 1.0 / (1.0 - 0.5 * w * m * integral);
  };
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < x.size(); ++i) next[i] = at(x[i]);
    H.swap(next);
  }
  double alpha0 = 0.0;
  for (std::size_t j = 0; j < x.size(); ++j) alpha0 += q[j] * H[j];
  CHECK(alpha0 == doctest::Approx(2.0 / w * (1.0 - std::sqrt(1.0 - w))).epsilon(1e-3));
  return at(mu);
}

// A laterally wide homogeneous slab of optical thickness tau, z in [0, nz h].
scene::Volume slab(int lateral, int nz, double tau, double albedo) {
  const double sigma_t = tau / nz;  // h = 1 mm
  scene::Volume v =
      make_volume({lateral, lateral, nz}, 1.0, albedo * sigma_t, (1.0 - albedo) * sigma_t);
  std::fill(v.materials[0].density.values.begin(), v.materials[0].density.values.end(), 1.0f);
  return v;
}

twin::PhotonEscape normal_incidence(const scene::Volume& v, std::uint64_t photons,
                                    const twin::PathTracerOptions& o) {
  const double c = 0.5 * v.voxels[0];
  return twin::trace_photons(v, Vec3(c, c, 0.0), Vec3(0, 0, 1), photons, o);
}

// The perspective rig of tests/twin/test_ray_march.cpp with the volume turned as well.
g::Rig perspective_rig(const scene::Volume& v) {
  g::Rig rig = g::aligned_rig(v.voxels, v.voxel_size_mm, 12, 1, 1e-3);
  rig.camera.projection = g::CameraProjection::pinhole;
  rig.camera.width_px = 20;
  rig.camera.height_px = 16;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 200.0;
  const Vec3 centre(8.0, 8.0, 8.0);
  rig.camera.pose = g::look_at(Vec3(-60, 30, 20), centre, Vec3(0, 0, 1));
  rig.projector.model = g::StripeModel::divergent;
  rig.projector.throw_distance_mm = 80.0;
  rig.projector.stripe_pitch_mm = 1.6;
  rig.projector.dove_angle_deg = 20.0;
  rig.projector.pose = g::look_at(Vec3(10, -20, -70), centre, Vec3(0, 1, 0));
  return rig;
}

}  // namespace

TEST_CASE("path tracer: capped at one scattering it matches the aligned integrator") {
  const scene::Volume v = test_object();
  const g::Rig rig = g::aligned_rig(v.voxels, 1.0, 16, 1, 1e-3);
  const twin::StripeBasis exact = twin::build_aligned_basis(v, 16, twin::AlignedOptions{true});
  for (auto flight : {twin::FreeFlight::delta_tracking, twin::FreeFlight::forced_collision}) {
    const std::string flight_name = twin::to_string(flight);
    CAPTURE(flight_name);
    twin::PathTracerOptions o;
    o.free_flight = flight;
    o.max_scattering_order = 1;
    o.samples_per_superpixel = 256;
    o.seed = 3;
    const twin::PathTracedBasis mc = twin::build_path_traced_basis(v, rig, o);
    const auto a = all_lit(exact), m = all_lit(mc.basis);
    // Per superpixel: z = (MC - exact) / sigma, sigma from the sample variance. For an unbiased
    // estimator the mean of z^2 is 1 (the pixels with light: 256 minus the empty ones).
    double z2 = 0.0, max_z = 0.0, total_var = 0.0;
    int lit = 0;
    for (std::size_t p = 0; p < a.size(); ++p) {
      total_var += mc.all_lit_variance[p];
      if (mc.all_lit_variance[p] <= 0.0) {
        CHECK(m[p] == doctest::Approx(a[p]).epsilon(1e-5));  // no scatterer: both 0
        continue;
      }
      const double z = (m[p] - a[p]) / std::sqrt(mc.all_lit_variance[p]);
      z2 += z * z;
      max_z = std::max(max_z, std::abs(z));
      ++lit;
    }
    z2 /= lit;
    MESSAGE("lit superpixels " << lit << ", mean z^2 " << z2 << ", max |z| " << max_z);
    CHECK(lit > 100);
    CHECK(z2 > 0.7);
    CHECK(z2 < 1.4);
    CHECK(max_z < 5.0);
    // The whole image: within 4 sigma plus the bias bound of storing sigma in float (1e-6
    // relative; the aligned integrator works in double).
    const double sigma = std::sqrt(total_var);
    MESSAGE("all-lit total: MC " << sum(m) << " +- " << sigma << ", aligned " << sum(a));
    CHECK(std::abs(sum(m) - sum(a)) < 4.0 * sigma + 1e-6 * sum(a));
    CHECK(sigma < 0.01 * sum(a));

    // Per stripe: a patterned frame, error bar from 8 independent seeds (batch means).
    std::mt19937_64 rng(11);
    std::vector<double> code(16);
    for (double& c : code) c = static_cast<double>(rng() & 1);
    const double reference = sum(frame(exact, code));
    std::vector<double> batches;
    o.samples_per_superpixel = 32;
    for (std::uint64_t seed = 100; seed < 108; ++seed) {
      o.seed = seed;
      batches.push_back(sum(frame(twin::build_path_traced_basis(v, rig, o).basis, code)));
    }
    double mean = 0.0, var = 0.0;
    const double count = static_cast<double>(batches.size());
    for (double x : batches) mean += x / count;
    for (double x : batches) var += (x - mean) * (x - mean) / (count - 1.0);
    const double se = std::sqrt(var / count);
    MESSAGE("pattern frame total: MC " << mean << " +- " << se << ", aligned " << reference);
    CHECK(std::abs(mean - reference) < 4.0 * se + 1e-6 * reference);
    CHECK(se < 0.02 * reference);
  }
}

TEST_CASE("path tracer: capped at one scattering it matches the ray-marcher on a perspective rig") {
  // The ray-marcher has two discretisation errors the path tracer has not: S x S rays per
  // superpixel, and the light's decay taken at each stripe piece's midpoint (second order in
  // sigma_t l per voxel, ~1 % at sigma_t h = 0.3). Its reference here is the same medium on a
  // 2x finer grid (32^3 of 0.5 mm), and the bias bound per superpixel is
  // |RM(32^3) - RM(16^3)| (three times the Richardson estimate of the fine grid's own error)
  // plus |RM(S = 16) - RM(S = 8)| at 16^3.
  const scene::Volume v = test_object();
  scene::Volume fine_v = make_volume({32, 32, 32}, 0.5, 0.2, 0.1);
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i)
        fine_v.materials[0].density.at(i, j, k) = v.materials[0].density.at(i / 2, j / 2, k / 2);
  const g::Mat3 turn = g::axis_angle_rotation(Vec3(1, 1, 0), 15.0);
  g::Rig rig = perspective_rig(v), fine_rig = perspective_rig(fine_v);
  rig.volume.pose.rotation = turn;
  fine_rig.volume.pose.rotation = turn;
  twin::RayMarchOptions r;
  r.light = scene::LightTransmittance::shadow_ray;
  r.subpixel_samples = 8;
  const auto reference = all_lit(twin::build_ray_march_basis(fine_v, fine_rig, r));
  const auto coarse = all_lit(twin::build_ray_march_basis(v, rig, r));
  r.subpixel_samples = 16;
  const auto coarse16 = all_lit(twin::build_ray_march_basis(v, rig, r));
  twin::PathTracerOptions o;
  o.max_scattering_order = 1;
  o.samples_per_superpixel = 256;
  for (auto flight : {twin::FreeFlight::delta_tracking, twin::FreeFlight::forced_collision}) {
    const std::string flight_name = twin::to_string(flight);
    CAPTURE(flight_name);
    o.free_flight = flight;
    o.seed = 5;
    const twin::PathTracedBasis mc = twin::build_path_traced_basis(v, rig, o);
    const auto m = all_lit(mc.basis);
    double total_var = 0.0, bias = 0.0, z2 = 0.0;
    int lit = 0;
    for (std::size_t p = 0; p < m.size(); ++p) {
      total_var += mc.all_lit_variance[p];
      const double b = std::abs(reference[p] - coarse[p]) + std::abs(coarse16[p] - coarse[p]);
      bias += b;
      if (mc.all_lit_variance[p] > 0.0) {
        const double z = (m[p] - reference[p]) / std::sqrt(mc.all_lit_variance[p] + b * b);
        z2 += z * z;
        ++lit;
      }
    }
    z2 /= std::max(lit, 1);
    const double sigma = std::sqrt(total_var);
    MESSAGE("perspective: MC " << sum(m) << " +- " << sigma << ", ray march 32^3 " << sum(reference)
                               << " (16^3: " << sum(coarse) << ", bias bound " << bias << "), "
                               << lit << " lit superpixels, mean z^2 " << z2);
    CHECK(lit > 50);
    CHECK(z2 < 1.4);
    CHECK(std::abs(sum(m) - sum(reference)) < 4.0 * sigma + bias);
    CHECK(sigma < 0.01 * sum(reference));
  }
}

TEST_CASE("path tracer: the error of the mean falls as one over the square root of the samples") {
  const scene::Volume v = test_object();
  const g::Rig rig = g::aligned_rig(v.voxels, 1.0, 16, 1, 1e-3);
  const auto exact = all_lit(twin::build_aligned_basis(v, 16, twin::AlignedOptions{true}));
  twin::PathTracerOptions o;
  o.max_scattering_order = 1;
  o.seed = 17;
  std::vector<double> log_n, log_err;
  for (int n : {8, 32, 128, 512}) {
    o.samples_per_superpixel = n;
    const auto m = all_lit(twin::build_path_traced_basis(v, rig, o).basis);
    double se = 0.0;
    for (std::size_t p = 0; p < m.size(); ++p) se += (m[p] - exact[p]) * (m[p] - exact[p]);
    log_n.push_back(std::log(n));
    log_err.push_back(0.5 * std::log(se / static_cast<double>(m.size())));
  }
  // Least-squares slope of log RMS error against log samples.
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < log_n.size(); ++i) mx += log_n[i] / 4, my += log_err[i] / 4;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < log_n.size(); ++i) {
    sxy += (log_n[i] - mx) * (log_err[i] - my);
    sxx += (log_n[i] - mx) * (log_n[i] - mx);
  }
  const double slope = sxy / sxx;
  MESSAGE("RMS error slope " << slope);
  CHECK(slope == doctest::Approx(-0.5).epsilon(0.2));  // -0.5 +- 0.1
}

TEST_CASE(
    "path tracer: a slab's single-scattering reflectance and transmittance match the "
    "closed form") {
  // Normal incidence on a slab of optical thickness tau and albedo w, isotropic scattering,
  // one scattering at most (the primary-scattering integrals of van de Hulst 1980, Multiple
  // Light Scattering, integrated over the escaping hemisphere, mu = |cos| of the direction):
  //   R1 = (w / 2) int_0^1 mu / (1 + mu) (1 - exp(-tau (1 + 1/mu))) dmu,
  //   T1 = (w / 2) int_0^1 mu / (1 - mu) (exp(-tau) - exp(-tau / mu)) dmu,  T0 = exp(-tau).
  // Henyey-Greenstein: the same with w/2 replaced by 2 pi w p(-mu) (up) and 2 pi w p(mu) (down).
  // The slab is 512 mm wide and 2 mm thick (256 mean free paths): what leaves through the sides
  // (measured, < 2e-3; a photon that far out collides and is dropped at the cap) is the bias
  // bound.
  std::vector<double> x, q;
  gauss_legendre(64, x, q);
  for (double g_hg : {0.0, 0.6}) {
    const double tau = 1.0, w = 0.8;
    const scene::Volume v = slab(512, 2, tau, w);
    twin::PathTracerOptions o;
    o.max_scattering_order = 1;
    o.seed = 23;
    o.phase = g_hg == 0.0 ? twin::PhaseFunction::isotropic : twin::PhaseFunction::henyey_greenstein;
    o.anisotropy_g = g_hg;
    double r1 = 0.0, t1 = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double mu = x[i];
      const double up = 2.0 * std::numbers::pi * w * twin::phase_density(o.phase, g_hg, -mu);
      const double down = 2.0 * std::numbers::pi * w * twin::phase_density(o.phase, g_hg, mu);
      r1 += q[i] * up * mu / (1.0 + mu) * -std::expm1(-tau * (1.0 + 1.0 / mu));
      t1 += q[i] * down * mu / (1.0 - mu) * (std::exp(-tau) - std::exp(-tau / mu));
    }
    const twin::PhotonEscape e = normal_incidence(v, 400000, o);
    const double sides = e.fraction[0] + e.fraction[1] + e.fraction[2] + e.fraction[3];
    MESSAGE("g " << g_hg << ": R " << e.fraction[4] << " +- " << e.standard_error[4] << " vs " << r1
                 << ", T " << e.fraction[5] << " +- " << e.standard_error[5] << " vs "
                 << t1 + std::exp(-tau) << ", sides " << sides);
    CHECK(sides < 2e-3);
    CHECK(std::abs(e.fraction[4] - r1) < 4.0 * e.standard_error[4] + sides);
    CHECK(std::abs(e.fraction[5] - t1 - std::exp(-tau)) < 4.0 * e.standard_error[5] + sides);
    // Energy: escaped + absorbed + stopped at the cap = 1 (in expectation; no roulette at w 0.8).
    CHECK(sum({e.fraction.begin(), e.fraction.end()}) + e.absorbed + e.beyond_order ==
          doctest::Approx(1.0).epsilon(1e-12));
  }
}

TEST_CASE("path tracer: all orders in a thick slab give Chandrasekhar's plane albedo") {
  // A semi-infinite isotropically scattering medium lit at normal incidence reflects the
  // fraction A(1) = 1 - H(1) sqrt(1 - w) of the light (Chandrasekhar 1950, Radiative Transfer:
  // the plane albedo of a semi-infinite atmosphere), H Chandrasekhar's H function (computed
  // above by its nonlinear integral equation, checked by its zeroth-moment identity and the
  // published H(1) at w = 1). Here tau = 30 (the diffusion length is 1.8 mean free paths at
  // w = 0.9: transmission ~ 1e-7) and 960 mean free paths wide; the bias bound 1e-4 covers both.
  // Russian roulette is on (w^n falls below the threshold 0.25 after 14 scatterings at 0.9).
  for (double w : {0.5, 0.9}) {
    const scene::Volume v = slab(256, 8, 30.0, w);
    twin::PathTracerOptions o;
    o.seed = 29;
    const twin::PhotonEscape e = normal_incidence(v, 200000, o);
    const double albedo = 1.0 - chandrasekhar_h(w, 1.0) * std::sqrt(1.0 - w);
    MESSAGE("w " << w << ": R " << e.fraction[4] << " +- " << e.standard_error[4]
                 << ", Chandrasekhar " << albedo << ", T " << e.fraction[5]);
    CHECK(std::abs(e.fraction[4] - albedo) < 4.0 * e.standard_error[4] + 1e-4);
    CHECK(e.fraction[5] < 1e-4);
    CHECK(e.beyond_order == 0.0);
  }
  // The reference itself against a published value: conservative scattering (w = 1),
  // H(1) = 2.9078 (Chandrasekhar 1950, Radiative Transfer, table of H for w = 1; the iteration
  // converges slowly there, hence the many iterations).
  CHECK(chandrasekhar_h(1.0, 1.0, 4000) == doctest::Approx(2.9078).epsilon(1e-3));
}

TEST_CASE("path tracer: Henyey-Greenstein sampling has mean cosine g and unit integral") {
  std::vector<double> x, q;
  gauss_legendre(200, x, q);
  for (double gg : {-0.7, 0.3, 0.9}) {
    double integral = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i)
      integral += 2.0 * q[i] * 2.0 * std::numbers::pi *
                  twin::phase_density(twin::PhaseFunction::henyey_greenstein, gg, 2.0 * x[i] - 1.0);
    CHECK(integral == doctest::Approx(1.0).epsilon(1e-6));
    Rng rng(7);
    const Vec3 forward = glm::normalize(Vec3(0.3, -0.5, 0.8));
    double mean = 0.0, mean_sq = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const Vec3 d = twin::sample_phase(twin::PhaseFunction::henyey_greenstein, gg, forward,
                                        rng.uniform(), rng.uniform());
      CHECK(glm::length(d) == doctest::Approx(1.0).epsilon(1e-12));
      const double c = glm::dot(d, forward);
      mean += c / n;
      mean_sq += c * c / n;
    }
    const double se = std::sqrt((mean_sq - mean * mean) / n);
    CHECK(std::abs(mean - gg) < 4.0 * se);
  }
}

TEST_CASE("path tracer: one and two threads give identical bits") {
  const scene::Volume v = test_object();
  const g::Rig rig = perspective_rig(v);
  twin::PathTracerOptions o;
  o.samples_per_superpixel = 16;
  o.phase = twin::PhaseFunction::henyey_greenstein;
  o.anisotropy_g = 0.4;
  o.shadow = twin::ShadowTransmittance::ratio_tracking;
  twin::PathTracedBasis one, two, forced_one, forced_two;
  twin::PhotonEscape e1, e2;
  const scene::Volume s = slab(64, 4, 2.0, 0.95);
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = twin::build_path_traced_basis(v, rig, o);
    e1 = normal_incidence(s, 20000, o);
    o.free_flight = twin::FreeFlight::forced_collision;
    forced_one = twin::build_path_traced_basis(v, rig, o);
    o.free_flight = twin::FreeFlight::delta_tracking;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = twin::build_path_traced_basis(v, rig, o);
    e2 = normal_incidence(s, 20000, o);
    o.free_flight = twin::FreeFlight::forced_collision;
    forced_two = twin::build_path_traced_basis(v, rig, o);
  }
  CHECK(forced_one.basis.weight == forced_two.basis.weight);
  CHECK(forced_one.all_lit_variance == forced_two.all_lit_variance);
  CHECK(one.basis.row_start == two.basis.row_start);
  CHECK(one.basis.stripe == two.basis.stripe);
  CHECK(one.basis.weight == two.basis.weight);
  CHECK(one.all_lit_variance == two.all_lit_variance);
  CHECK(one.stats.real_collisions == two.stats.real_collisions);
  CHECK(e1.fraction == e2.fraction);
  CHECK(e1.absorbed == e2.absorbed);
  CHECK(one.basis.nonzeros() > 0);
  CHECK(one.stats.scattering_orders[2] > 0);  // multiple scattering happened
}

TEST_CASE("path tracer: ratio tracking and the voxel walk agree") {
  const scene::Volume v = test_object();
  const g::Rig rig = g::aligned_rig(v.voxels, 1.0, 16, 1, 1e-3);
  twin::PathTracerOptions o;
  o.samples_per_superpixel = 128;
  o.max_scattering_order = 1;
  double totals[2], vars[2];
  for (int m = 0; m < 2; ++m) {
    o.shadow =
        m ? twin::ShadowTransmittance::ratio_tracking : twin::ShadowTransmittance::voxel_walk;
    o.seed = 40 + m;
    const auto r = twin::build_path_traced_basis(v, rig, o);
    totals[m] = sum(all_lit(r.basis));
    vars[m] = sum(r.all_lit_variance);
  }
  CHECK(std::abs(totals[0] - totals[1]) < 4.0 * std::sqrt(vars[0] + vars[1]));
  CHECK(vars[1] > vars[0]);  // ratio tracking adds the transmittance's variance
}

TEST_CASE("path tracer: bad options and degenerate media") {
  const scene::Volume v = test_object();
  const g::Rig rig = g::aligned_rig(v.voxels, 1.0, 16, 1, 1e-3);
  twin::PathTracerOptions o;
  o.samples_per_superpixel = 0;
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, rig, o), ValueError);
  o = {};
  o.max_scattering_order = 0;
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, rig, o), ValueError);
  o = {};
  o.anisotropy_g = 1.0;
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, rig, o), ValueError);
  o = {};
  o.roulette_threshold = 0.0;
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, rig, o), ValueError);
  o = {};
  o.scattering_scale = {1.0, 2.0};
  CHECK_THROWS_AS(twin::build_path_traced_basis(v, rig, o), ValueError);
  CHECK_THROWS_AS(twin::phase_function_from_string("rayleigh"), ValueError);
  CHECK(twin::phase_function_from_string("henyey-greenstein") ==
        twin::PhaseFunction::henyey_greenstein);
  CHECK_THROWS_AS(twin::trace_photons(v, Vec3(-1.0), Vec3(0, 0, 1), 10, {}), ValueError);
  // An empty volume: no collisions, an empty basis, zero variance, finite.
  const scene::Volume empty = make_volume({8, 8, 8}, 1.0, 0.5, 0.5);
  const auto r = twin::build_path_traced_basis(empty, g::aligned_rig(empty.voxels, 1.0, 8, 1, 1e-3),
                                               twin::PathTracerOptions{});
  CHECK(r.basis.nonzeros() == 0);
  CHECK(sum(r.all_lit_variance) == 0.0);
  // A pure absorber: nothing scatters.
  scene::Volume black = slab(16, 4, 3.0, 0.0);
  const auto e = normal_incidence(black, 1000, {});
  CHECK(e.fraction[4] == 0.0);
  CHECK(e.absorbed + e.fraction[5] + e.fraction[0] + e.fraction[1] + e.fraction[2] +
            e.fraction[3] ==
        doctest::Approx(1.0));
}

TEST_CASE(
    "path tracer: a scene file's simulation.multiple_scattering runs it, with the scene's seed, "
    "and bad keys are named") {
  const std::string file = std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json";
  nlohmann::json document = ConfigNode::load_file(file).json();
  document["simulation"]["seed"] = 7;
  document["simulation"]["multiple_scattering"] = {{"paths_per_superpixel", 8},
                                                   {"phase", "henyey-greenstein"},
                                                   {"anisotropy_g", 0.5},
                                                   {"free_flight", "delta-tracking"},
                                                   {"shadow", "ratio-tracking"}};
  scene::SceneOverrides o;
  o.noise = false;
  o.document = document;
  const scene::Scene scene = scene::load_scene(file, o);
  REQUIRE(scene.simulation.multiple_scattering);
  const twin::SimulatedFrames from_file = twin::simulate_frames(scene);
  // The same path tracer set up by hand (the SimulateExtras the library tests use).
  twin::SimulateExtras extras;
  twin::PathTracerOptions p;
  p.samples_per_superpixel = 8;
  p.phase = twin::PhaseFunction::henyey_greenstein;
  p.anisotropy_g = 0.5;
  p.free_flight = twin::FreeFlight::delta_tracking;
  p.shadow = twin::ShadowTransmittance::ratio_tracking;
  p.seed = 7;
  extras.multiple_scattering = p;
  scene::Scene plain = scene;
  plain.simulation.multiple_scattering.reset();
  const twin::SimulatedFrames by_hand = twin::simulate_frames(plain, extras);
  REQUIRE(from_file.frames.size() == by_hand.frames.size());
  for (std::size_t f = 0; f < from_file.frames.size(); ++f)
    CHECK(from_file.frames[f].data == by_hand.frames[f].data);
  REQUIRE(from_file.capture.provenance);
  CHECK(from_file.capture.provenance->integrator == "path-tracer");
  // Not the single-scattering frames (all orders add light).
  const twin::SimulatedFrames single = twin::simulate_frames(plain);
  CHECK(from_file.frames[0].data != single.frames[0].data);

  auto refused = [&](const nlohmann::json& ms) {
    nlohmann::json d = ConfigNode::load_file(file).json();
    d["simulation"]["multiple_scattering"] = ms;
    scene::SceneOverrides bad;
    bad.document = d;
    try {
      (void)scene::load_scene(file, bad);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(refused({{"anisotropy_g", 0.5}}).find("henyey-greenstein phase function only") !=
        std::string::npos);
  CHECK(refused({{"phase", "rayleigh"}}).find("multiple_scattering.phase") != std::string::npos);
  CHECK(refused({{"paths_per_superpixle", 8}}).find("did you mean 'paths_per_superpixel'") !=
        std::string::npos);
  CHECK(refused({{"paths_per_superpixel", 0}}).find("paths_per_superpixel") != std::string::npos);
}
