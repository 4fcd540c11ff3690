// The response matrix's separability figures (recon/response_matrix.hpp) against independent
// references: closed forms for two materials, and a Monte Carlo of least-squares unmixing for the
// per-material noise amplification; and the warning's threshold on a second set-up (the four
// dyes of the eight-band scene through four of its bands; the first set-up, red/cyan, is in
// test_unmixing_bands.cpp). No inverse crime: the twin renders each stripe with its own
// material factor from supersampled glyphs into float32 frames; recon sees the capture only.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/QR>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "recon/output.hpp"
#include "recon/response_matrix.hpp"
#include "recon/unmixing.hpp"
#include "scene/scene_file.hpp"
#include "tests/recon/set_noise.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

// Two unit responses at cosine c, rows scaled by `rows` (2 sets).
recon::ResponseMatrix two_materials(double c, double row0 = 1.0, double row1 = 1.0) {
  recon::ResponseMatrix r;
  r.materials = {"red", "cyan"};
  r.sets = {"a", "b"};
  r.scattering_per_mm.resize(2, 2);
  const double s = std::sqrt(1.0 - c * c);
  r.scattering_per_mm << row0 * 1.0, row0 * c, row1 * 0.0, row1 * s;
  return r;
}

}  // namespace

TEST_CASE("response matrix: noise amplification of two materials at cosine c is 1/sqrt(1-c^2)") {
  for (double c : {0.0, 0.5, 0.9, 0.99}) {
    CAPTURE(c);
    const recon::Separability s = recon::analyse_separability(two_materials(c));
    CHECK(s.condition_number == doctest::Approx(std::sqrt((1 + c) / (1 - c))).epsilon(1e-9));
    CHECK(s.noise_amplification == doctest::Approx(1.0 / std::sqrt(1.0 - c * c)).epsilon(1e-9));
    CHECK(s.noise_amplification <= s.condition_number * (1.0 + 1e-12));
  }
  // Rank deficient: both infinite.
  const recon::Separability flat = recon::analyse_separability(two_materials(1.0));
  CHECK(std::isinf(flat.condition_number));
  CHECK(std::isinf(flat.noise_amplification));
}

TEST_CASE("response matrix: the whitened condition number weights each set by sqrt(M)/sigma") {
  // Rows scaled by d_j, whitened with sigma_j = d_j (M = 1): the unscaled matrix's kappa,
  // sqrt((1 + c) / (1 - c)) at cosine c; unwhitened the scaling changes it.
  const double c = 0.8;
  const recon::ResponseMatrix scaled = two_materials(c, 1.0, 0.05);
  const double closed = std::sqrt((1 + c) / (1 - c));  // 3
  const double plain = recon::analyse_separability(scaled).condition_number;
  CHECK(plain > 2.0 * closed);
  CHECK(recon::analyse_separability(scaled, 4.5, {1.0, 0.05}, {1.0, 1.0}).condition_number ==
        doctest::Approx(closed).epsilon(1e-9));
  // sigma_j^2 / M_j is what counts: sigma 2 with M 4 is sigma 1 with M 1.
  CHECK(recon::analyse_separability(scaled, 4.5, {2.0, 0.1}, {4.0, 4.0}).condition_number ==
        doctest::Approx(closed).epsilon(1e-9));
  // Equal sigma and M: the plain kappa; a zero or missing sigma (noise-free): the plain kappa.
  CHECK(recon::analyse_separability(scaled, 4.5, {0.3, 0.3}, {24.0, 24.0}).condition_number ==
        doctest::Approx(plain).epsilon(1e-12));
  CHECK(recon::analyse_separability(scaled, 4.5, {0.0, 0.05}, {1.0, 1.0}).condition_number ==
        doctest::Approx(plain).epsilon(1e-12));
  CHECK(recon::analyse_separability(scaled, 4.5, {1.0}, {1.0}).condition_number ==
        doctest::Approx(plain).epsilon(1e-12));
  // The warning follows the whitened figure: separable whitened (3 <= 4.5), not plain.
  CHECK_FALSE(recon::analyse_separability(scaled).separable);
  CHECK(recon::analyse_separability(scaled, 4.5, {1.0, 0.05}, {1.0, 1.0}).separable);
}

TEST_CASE("response matrix: noise amplification matches a Monte Carlo of least-squares unmixing") {
  // A 5 x 3 response with unit columns; unit white noise on y = C x; the least-squares x's
  // standard deviation per material, the largest, against max_k sqrt([(C^T C)^-1]_kk).
  recon::ResponseMatrix r;
  r.materials = {"a", "b", "c"};
  r.scattering_per_mm.resize(5, 3);
  r.scattering_per_mm << 0.9, 0.3, 0.05, 0.5, 0.6, 0.1, 0.2, 0.7, 0.4, 0.05, 0.3, 0.8, 0.02, 0.1,
      0.9;
  const recon::Separability s = recon::analyse_separability(r);
  recon::Matrix c = r.scattering_per_mm;
  for (Eigen::Index k = 0; k < 3; ++k) c.col(k).normalize();
  const Eigen::ColPivHouseholderQR<recon::Matrix> qr(c);
  Rng rng(2026, 13);
  const int draws = 20000;
  Eigen::Vector3d sum2 = Eigen::Vector3d::Zero();
  for (int d = 0; d < draws; ++d) {
    Eigen::VectorXd noise(5);
    for (int j = 0; j < 5; ++j) noise[j] = rng.normal();
    const Eigen::VectorXd x = qr.solve(noise);
    sum2 += x.cwiseProduct(x);
  }
  const double monte_carlo = std::sqrt(sum2.maxCoeff() / draws);
  MESSAGE("amplification ", s.noise_amplification, " Monte Carlo ", monte_carlo, " kappa ",
          s.condition_number);
  CHECK(s.noise_amplification == doctest::Approx(monte_carlo).epsilon(0.03));
  CHECK(s.noise_amplification > 1.0);
  CHECK(s.noise_amplification < s.condition_number);
}

TEST_CASE("response matrix: eight-band four-dye subsets, no error above 10x below the threshold") {
  // The scene's eight sets, noise-free and dilute, plus white Gaussian noise at 30 dB per set
  // (seeded, the bench's equal-SNR model); four-band subsets unmixed with the matching epsilon.
  test::TempDir tmp("separability-eight-bands");
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  const scene::Scene s = scene::load_scene(
      fs::path(HCSL_SOURCE_DIR) / "scenes/spectral/eight-bands-four-dyes-32.json", o);
  twin::SimulatedFrames frames = twin::simulate_frames(s);
  const std::vector<double> sigma = test::add_set_noise(frames, 30.0, 5000);
  twin::write_simulated_capture(s, frames, tmp.path / "c", true);
  const Capture c = read_capture(tmp.path / "c");
  struct Outcome {
    double condition, error;
    bool warned;
  };
  auto unmix = [&](const std::vector<std::string>& sets) {
    double variance = 0.0;
    for (std::size_t j = 0; j < c.pattern_sets.size(); ++j)
      if (std::find(sets.begin(), sets.end(), c.pattern_sets[j].name) != sets.end()) {
        const double d =
            sigma[j] / c.geometry.binning / c.pattern_sets[j].dn_per_unit_scattering_depth;
        variance += static_cast<double>(c.pattern_sets[j].codes.size()) * d * d;
      }
    recon::UnmixingOptions uo;
    uo.sets = sets;
    uo.epsilon = std::sqrt(variance);
    const recon::UnmixingResult u = recon::unmix_capture(c, uo);
    Outcome out{u.report.condition_number, 0.0, false};
    for (const auto& w : u.report.warnings)
      out.warned = out.warned || w.find("cannot separate the materials") != std::string::npos;
    for (std::size_t k = 0; k < s.volume.materials.size(); ++k) {
      const auto& truth = s.volume.materials[k].density;
      REQUIRE(u.materials[k].name == s.volume.materials[k].material.name);
      out.error = std::max(
          out.error, (recon::from_grid(u.materials[k].density) - recon::from_grid(truth)).norm() /
                         recon::from_grid(truth).norm());
    }
    return out;
  };
  const Outcome well = unmix({"b450", "b540", "b600", "b660"});     // kappa 1.78
  const Outcome below = unmix({"b510", "b540", "b630", "b660"});    // kappa 4.37
  const Outcome between = unmix({"b480", "b570", "b630", "b660"});  // kappa 7.08
  const Outcome above = unmix({"b450", "b600", "b630", "b660"});    // kappa 24.7
  MESSAGE("condition ", well.condition, " / ", below.condition, " / ", between.condition, " / ",
          above.condition, ": worst error ", well.error, " / ", below.error, " / ", between.error,
          " / ", above.error);
  CHECK(well.condition < 2.0);
  CHECK_FALSE(well.warned);
  CHECK(below.condition < recon::kMaxSeparableCondition);
  CHECK_FALSE(below.warned);
  CHECK(below.error < 10.0 * well.error);
  // Here the warning is conservative (docs/results.md): warned, yet within 10x.
  CHECK(between.condition > recon::kMaxSeparableCondition);
  CHECK(between.warned);
  CHECK(between.error < 10.0 * well.error);
  CHECK(above.condition > recon::kMaxSeparableCondition);
  CHECK(above.warned);
  CHECK(above.error > 10.0 * well.error);
}
