// The aligned integrator against closed forms, an independent brute-force quadrature of
// thesis eq. 7, linearity, determinism and the numerical extremes.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "geometry/voxel_transmittance.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/simulate.hpp"

using hcsl::twin::AlignedOptions;
using hcsl::twin::build_aligned_basis;
using hcsl::twin::StripeBasis;
namespace scene = hcsl::scene;

using hcsl::test::make_volume;

namespace {

std::vector<double> one_stripe(int stripes, int lit) {
  std::vector<double> r(stripes, 0.0);
  r[lit] = 1.0;
  return r;
}

double relative_error(double a, double b) {
  return std::fabs(a - b) / std::max(std::fabs(b), 1e-300);
}

// Brute-force eq. 7: midpoint quadrature with `sub` steps per voxel along x and z; optical
// depths summed over the same sub-steps (exact for piecewise-constant voxels), so only the
// exponential inside each sub-step is approximated (error O((sigma h / sub)^2)).
double reference_pixel(const scene::Volume& v, const std::vector<double>& radiance, int j, int k,
                       int sub, bool attenuation) {
  const int nx = v.voxels[0];
  const double h = v.voxel_size_mm, dx = h / sub;
  const int stripes = static_cast<int>(radiance.size());
  auto sigma = [&](int i, int jj, int kk, bool extinction) {
    double s = 0.0;
    for (const auto& m : v.materials)
      s += m.density.at(i, jj, kk) *
           (extinction ? m.material.extinction_per_mm() : m.material.scattering_per_mm);
    return s;
  };
  double total = 0.0;
  for (int vz = 0; vz < sub; ++vz) {
    double z = k * h + (vz + 0.5) * dx;
    double line = 0.0;
    double tau2 = 0.0;
    for (int i = 0; i < nx; ++i) {
      // tau1 at depth z in column i: whole voxels above k, then the part of voxel k above z.
      double tau1 = 0.0;
      for (int kk = 0; kk < k; ++kk) tau1 += sigma(i, j, kk, true) * h;
      tau1 += sigma(i, j, k, true) * (z - k * h);
      double st = sigma(i, j, k, true), ss = sigma(i, j, k, false);
      for (int vx = 0; vx < sub; ++vx) {
        double x = i * h + (vx + 0.5) * dx;
        int stripe = std::min(stripes - 1, static_cast<int>(x / (nx * h) * stripes));
        double t2 = tau2 + st * (vx + 0.5) * dx;
        double transmit = attenuation ? std::exp(-(tau1 + t2)) : 1.0;
        line += radiance[stripe] * ss * transmit * dx;
      }
      tau2 += st * h;
    }
    total += line;
  }
  return total / sub;
}

}  // namespace

TEST_CASE("aligned: homogeneous slab lit by one stripe equals the closed form") {
  const int n = 12;
  const double h = 0.5, sigma_s = 0.8, sigma_a = 0.3, sigma_t = sigma_s + sigma_a;
  const int xa = 3, xb = 9;  // slab occupies voxels [xa, xb) along x, all of y and z
  auto v = make_volume({n, 7, n}, h, sigma_s, sigma_a);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = xa; i < xb; ++i) v.materials[0].density.at(i, j, k) = 1.0f;

  for (int lit : {xa, 5, xb - 1}) {
    for (bool attenuation : {true, false}) {
      StripeBasis basis = build_aligned_basis(v, n, AlignedOptions{attenuation});
      std::vector<double> image;
      basis.render(one_stripe(n, lit), image);
      for (int k = 0; k < n; ++k) {
        double expected;
        if (attenuation) {
          // sigma_s int_{x0}^{x0+h} e^{-sigma_t (x - xa h)} dx * (1/h) int_{kh}^{(k+1)h}
          // e^{-sigma_t z} dz
          double x0 = (lit - xa) * h;
          double along_x = (std::exp(-sigma_t * x0) - std::exp(-sigma_t * (x0 + h))) / sigma_t;
          double along_z =
              (std::exp(-sigma_t * k * h) - std::exp(-sigma_t * (k + 1) * h)) / (sigma_t * h);
          expected = sigma_s * along_x * along_z;
        } else {
          expected = sigma_s * h;
        }
        for (int j = 0; j < 7; ++j)
          CHECK(relative_error(image[static_cast<std::size_t>(k) * 7 + j], expected) < 1e-5);
      }
    }
  }
}

TEST_CASE("aligned: a stripe twice as wide as a voxel integrates over both voxels") {
  const int n = 8;
  const double h = 1.0, sigma_s = 0.5, sigma_t = 0.5;
  auto v = make_volume({n, 1, 4}, h, sigma_s, 0.0);
  for (auto& d : v.materials[0].density.values) d = 1.0f;
  StripeBasis basis = build_aligned_basis(v, n / 2, AlignedOptions{true});
  std::vector<double> image;
  basis.render(one_stripe(n / 2, 1), image);  // stripe 1 covers x in [2h, 4h]
  for (int k = 0; k < 4; ++k) {
    double along_x = (std::exp(-sigma_t * 2 * h) - std::exp(-sigma_t * 4 * h)) / sigma_t;
    double along_z =
        (std::exp(-sigma_t * k * h) - std::exp(-sigma_t * (k + 1) * h)) / (sigma_t * h);
    CHECK(relative_error(image[k], sigma_s * along_x * along_z) < 1e-5);
  }
}

TEST_CASE("aligned: heterogeneous two-material volume agrees with brute-force eq. 7") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto v = make_volume({6, 5, 7}, 0.4, 1.2, 0.4);
  scene::MaterialGrid second;
  second.material = {"ink", 0.3, 1.5};
  second.density = scene::DenseGrid(v.voxels, 0.0f);
  v.materials.push_back(second);
  for (auto& m : v.materials)
    for (auto& d : m.density.values) d = u(rng) < 0.3 ? 0.0f : static_cast<float>(u(rng));
  std::vector<double> radiance(6);
  for (auto& r : radiance) r = u(rng);
  for (bool attenuation : {true, false}) {
    StripeBasis basis = build_aligned_basis(v, 6, AlignedOptions{attenuation});
    std::vector<double> image;
    basis.render(radiance, image);
    double worst = 0.0;
    for (int k = 0; k < 7; ++k)
      for (int j = 0; j < 5; ++j) {
        double ref = reference_pixel(v, radiance, j, k, 48, attenuation);
        worst = std::max(worst, relative_error(image[static_cast<std::size_t>(k) * 5 + j], ref));
      }
    CAPTURE(attenuation);
    CHECK(worst < 1e-4);
  }
}

TEST_CASE("aligned: every stripe lit without attenuation conserves the line integral") {
  // Coverage fractions of each voxel sum to one, whatever N: sum_s B(s,p) = sum_i sigma_s h.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto v = make_volume({10, 3, 4}, 0.7, 0.9, 0.1);
  for (auto& d : v.materials[0].density.values) d = static_cast<float>(u(rng));
  for (int stripes : {2, 3, 7, 10, 33, 512}) {
    StripeBasis basis = build_aligned_basis(v, stripes, AlignedOptions{false});
    std::vector<double> image;
    basis.render(std::vector<double>(stripes, 1.0), image);
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 3; ++j) {
        double sum = 0.0;
        for (int i = 0; i < 10; ++i) sum += v.materials[0].density.at(i, j, k) * 0.9 * 0.7;
        CHECK(relative_error(image[static_cast<std::size_t>(k) * 3 + j], sum) < 1e-12);
      }
  }
}

TEST_CASE("aligned: images are linear in the pattern and zero without density") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto v = make_volume({16, 4, 6}, 1.0, 0.3, 0.2);
  for (auto& d : v.materials[0].density.values) d = static_cast<float>(u(rng));
  StripeBasis basis = build_aligned_basis(v, 16, AlignedOptions{true});
  std::vector<double> a(16, 0.0), b(16, 0.0), ab(16, 0.0);
  for (int s = 0; s < 16; ++s) (s % 3 == 0 ? a : b)[s] = 1.0, ab[s] = 1.0;
  std::vector<double> ia, ib, iab, i2a;
  basis.render(a, ia);
  basis.render(b, ib);
  basis.render(ab, iab);
  std::vector<double> a2(a);
  for (auto& x : a2) x *= 2.5;
  basis.render(a2, i2a);
  for (std::size_t p = 0; p < ia.size(); ++p) {
    CHECK(relative_error(iab[p], ia[p] + ib[p]) < 1e-12);
    CHECK(relative_error(i2a[p], 2.5 * ia[p]) < 1e-12);
  }
  auto empty = make_volume({16, 4, 6}, 1.0, 0.3, 0.2);
  StripeBasis zero = build_aligned_basis(empty, 16, AlignedOptions{true});
  CHECK(zero.nonzeros() == 0);
  std::vector<double> iz;
  zero.render(ab, iz);
  for (double x : iz) CHECK(x == 0.0);
}

namespace {

scene::Scene make_scene(std::array<int, 3> n, int stripes, int patterns, bool noise) {
  scene::Scene s;
  s.name = "test";
  s.volume = make_volume(n, 0.5, 0.4, 0.1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& d : s.volume.materials[0].density.values)
    d = u(rng) < 0.5 ? 0.0f : static_cast<float>(u(rng));
  s.projector.stripes = stripes;
  s.projector.stripe_irradiance_photons_per_s_mm2 = 1e12;
  hcsl::optics::PatternSetSpec set;
  set.codes = hcsl::optics::bernoulli_codes(patterns, stripes, 0.5, 9);
  s.projector.pattern_sets.push_back(set);
  s.camera.noise = noise;
  s.camera.binning = 2;
  s.simulation.seed = 42;
  return s;
}

}  // namespace

TEST_CASE("aligned: frames scale linearly with the stripe irradiance (ideal camera)") {
  auto s = make_scene({8, 6, 5}, 8, 4, false);
  auto a = hcsl::twin::simulate_frames(s);
  s.projector.stripe_irradiance_photons_per_s_mm2 *= 4.0;
  auto b = hcsl::twin::simulate_frames(s);
  REQUIRE(a.frames.size() == 4);
  for (std::size_t f = 0; f < 4; ++f)
    for (std::size_t p = 0; p < a.frames[f].data.size(); ++p)
      CHECK(b.frames[f].data[p] == doctest::Approx(4.0 * a.frames[f].data[p]).epsilon(1e-6));
  // Ideal DN = dn_per_unit_scattering_depth * basis image, replicated over b x b pixels.
  StripeBasis basis = build_aligned_basis(s.volume, 8, AlignedOptions{true});
  std::vector<double> depth;
  const auto& code = s.projector.pattern_sets[0].codes[1];
  basis.render(std::vector<double>(code.begin(), code.end()), depth);
  double scale = hcsl::twin::dn_per_unit_scattering_depth(s, 0.01);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 12; ++c)
      CHECK(b.frames[1].at(r, c) ==
            doctest::Approx(scale * depth[static_cast<std::size_t>(r / 2) * 6 + c / 2])
                .epsilon(1e-6));
}

TEST_CASE("aligned: results are bit-identical for 1 and 2 threads") {
  for (bool noise : {false, true}) {
    auto s = make_scene({24, 10, 12}, 24, 6, noise);
    hcsl::twin::SimulatedFrames one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = hcsl::twin::simulate_frames(s);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = hcsl::twin::simulate_frames(s);
    }
    REQUIRE(one.frames.size() == two.frames.size());
    for (std::size_t f = 0; f < one.frames.size(); ++f)
      CHECK(one.frames[f].data == two.frames[f].data);
    CHECK(one.dark_frames.size() == (noise ? 1u : 0u));
    for (std::size_t f = 0; f < one.dark_frames.size(); ++f)
      CHECK(one.dark_frames[f].data == two.dark_frames[f].data);
  }
}

TEST_CASE("aligned: optical depths from 1e-6 to 1e3 give finite, non-negative images") {
  for (double total_depth : {1e-6, 1e-3, 1.0, 30.0, 745.0, 1e3}) {
    const int n = 16;
    const double h = 1.0;
    // Uniform medium: optical depth across the volume along x (and z) = total_depth.
    auto v = make_volume({n, 2, n}, h, total_depth / (n * h) * 0.5, total_depth / (n * h) * 0.5);
    for (auto& d : v.materials[0].density.values) d = 1.0f;
    StripeBasis basis = build_aligned_basis(v, n, AlignedOptions{true});
    std::vector<double> image;
    basis.render(std::vector<double>(n, 1.0), image);
    bool finite = true, non_negative = true;
    for (double x : image) finite &= std::isfinite(x), non_negative &= x >= 0.0;
    CAPTURE(total_depth);
    CHECK(finite);
    CHECK(non_negative);
    // The first row and column see the light with no loss before the voxel: it never vanishes.
    CHECK(image[0] > 0.0);
    if (total_depth <= 1e-3) {
      // Dilute limit: attenuation changes the result by about the optical depth only.
      StripeBasis dilute = build_aligned_basis(v, n, AlignedOptions{false});
      std::vector<double> id;
      dilute.render(std::vector<double>(n, 1.0), id);
      for (std::size_t p = 0; p < id.size(); ++p)
        CHECK(relative_error(image[p], id[p]) < 2.5 * total_depth);
    }
  }
}

TEST_CASE("aligned: stripe counts from 2 to 512 and a single pattern") {
  for (int stripes : {2, 5, 64, 512}) {
    auto s = make_scene({32, 4, 4}, stripes, 1, true);
    auto sim = hcsl::twin::simulate_frames(s);
    REQUIRE(sim.frames.size() == 1);
    CHECK(sim.frames[0].width == 8);
    CHECK(sim.frames[0].height == 8);
    for (float x : sim.frames[0].data) CHECK((std::isfinite(x) && x >= 0.0f));
  }
}

TEST_CASE("aligned: decay_average is stable at the extremes") {
  CHECK(hcsl::geometry::decay_average(0.0) == 1.0);
  CHECK(hcsl::geometry::decay_average(1e-12) == doctest::Approx(1.0));
  CHECK(hcsl::geometry::decay_average(1.0) == doctest::Approx(1.0 - std::exp(-1.0)));
  CHECK(hcsl::geometry::decay_average(1e6) == doctest::Approx(1e-6));
  CHECK(hcsl::geometry::decay_average(1e300) > 0.0);
}

TEST_CASE("aligned: all-pattern rendering equals pattern-by-pattern rendering") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int stripes : {12, 5}) {  // one stripe per voxel, and stripes spanning several voxels
    auto v = make_volume({12, 9, 11}, 0.5, 0.7, 0.2);
    for (auto& d : v.materials[0].density.values)
      d = u(rng) < 0.4 ? 0.0f : static_cast<float>(u(rng));
    auto codes = hcsl::optics::bernoulli_codes(7, stripes, 0.5, 3);
    std::vector<double> scale = {1, 2, 3, 4, 5, 6, 7};
    StripeBasis basis = build_aligned_basis(v, stripes, AlignedOptions{true});
    std::vector<std::vector<float>> all;
    basis.render_patterns(codes, scale, all);
    REQUIRE(all.size() == 7);
    for (std::size_t m = 0; m < 7; ++m) {
      std::vector<double> image;
      basis.render(std::vector<double>(codes[m].begin(), codes[m].end()), image);
      for (std::size_t p = 0; p < image.size(); ++p)
        CHECK(all[m][p] == doctest::Approx(scale[m] * image[p]).epsilon(1e-6));
    }
  }
}
