// Joint unmixing with attenuation correction (issue 13): per set j the extinction per voxel is
// sigma_t,j = sum_k ext_jk x_k from the capture's own material responses, and the joint problem
// y_j = A_j diag(t_j(x)) sum_k R_jk x_k is solved by the fixed point of recon/attenuation.hpp.
// The twin (aligned integrator, attenuation on) renders each stripe with its own material factor
// from supersampled glyph shapes into float32 EXR frames; recon models each set with one
// band-mean response per material (the fidelity gap), and the exact aligned transmittances.
// Reference: the same scene simulated dilute (no attenuation) at the same noise, and the
// attenuated capture unmixed without the correction.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "recon/attenuation.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "recon/response_matrix.hpp"
#include "recon/unmixing.hpp"
#include "scene/scene_file.hpp"
#include "tests/recon/set_noise.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

struct Errors {
  std::vector<double> per_material;  // relative L2 of each density
  // Mean over the sets of the true transmittance t_j (aligned closed form from the true
  // densities and the capture's extinctions), averaged over each material's support.
  std::vector<double> mean_transmittance;
  recon::UnmixingReport report;
};

// The scene simulated noise-free (attenuation on or off), plus white Gaussian noise at snr_db
// per set when finite (20 log10 ||frames|| / ||noise||, seeded); unmixed with the matching
// epsilon and the attenuation correction as `correct` says (nullopt: auto).
Errors unmix_scene(const std::string& scene_file, bool attenuation, double snr_db,
                   std::optional<bool> correct, const fs::path& dir) {
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = attenuation;
  const scene::Scene s = scene::load_scene(fs::path(HCSL_SOURCE_DIR) / scene_file, o);
  twin::SimulatedFrames frames = twin::simulate_frames(s);
  const std::vector<double> sigma = test::add_set_noise(frames, snr_db, 1313);
  twin::write_simulated_capture(s, frames, dir, true);
  const Capture c = read_capture(dir);
  recon::UnmixingOptions uo;
  uo.epsilon = test::unmixing_epsilon(c, sigma);
  uo.attenuation_correction = correct;
  const recon::UnmixingResult u = recon::unmix_capture(c, uo);
  Errors out;
  out.report = u.report;
  const auto response = recon::read_response_matrix(c);
  REQUIRE(response);
  const auto& n = c.geometry.volume_voxels;
  std::vector<recon::Matrix> t_sets;
  for (Eigen::Index j = 0; j < response->extinction_per_mm.rows(); ++j) {
    recon::Matrix depth = recon::Matrix::Zero(n[0], static_cast<Eigen::Index>(n[1]) * n[2]);
    for (std::size_t k = 0; k < s.volume.materials.size(); ++k)
      depth += response->extinction_per_mm(j, static_cast<Eigen::Index>(k)) *
               c.geometry.voxel_size_mm * recon::from_grid(s.volume.materials[k].density);
    t_sets.push_back(recon::attenuation_factors(depth, n[0], n[1], n[2], 1.0));
  }
  for (std::size_t k = 0; k < s.volume.materials.size(); ++k) {
    REQUIRE(u.materials[k].name == s.volume.materials[k].material.name);
    const recon::Matrix truth = recon::from_grid(s.volume.materials[k].density);
    out.per_material.push_back((recon::from_grid(u.materials[k].density) - truth).norm() /
                               truth.norm());
    double sum = 0.0, count = 0.0;
    for (const auto& t : t_sets)
      for (Eigen::Index v = 0; v < truth.size(); ++v)
        if (truth.data()[v] > 0.0) sum += t.data()[v], count += 1.0;
    out.mean_transmittance.push_back(sum / count);
  }
  return out;
}

std::string list(const std::vector<double>& v) {
  std::string s;
  for (double e : v) s += (s.empty() ? "" : " ") + std::to_string(e);
  return s;
}

// Issue 13's must-show on one scene, noise-free and at 30 dB: each material's error, corrected,
// within 2x the dilute capture's at the same noise (`dimming`: within 2x / t_k, t_k the mean true
// transmittance over material k's support, since the attenuated capture has that much less
// signal from k at the same frame SNR, and noise-free within `floor` where both are at the
// float32 frames' floor), and the uncorrected unmixing at least `uncorrected_factor` worse.
void check_scene(const std::string& scene_file, bool dimming, double floor,
                 double uncorrected_factor) {
  test::TempDir tmp("unmixing-attenuation");
  const double inf = std::numeric_limits<double>::infinity();
  for (double snr : {inf, 30.0}) {
    CAPTURE(snr);
    const Errors dilute = unmix_scene(scene_file, false, snr, std::nullopt, tmp.path / "d");
    const Errors corrected = unmix_scene(scene_file, true, snr, std::nullopt, tmp.path / "a");
    const Errors uncorrected = unmix_scene(scene_file, true, snr, false, tmp.path / "u");
    MESSAGE(scene_file << " at " << snr << " dB: dilute " << list(dilute.per_material)
                       << " | attenuated, corrected " << list(corrected.per_material) << " ("
                       << corrected.report.attenuation.stop_reason << " after "
                       << corrected.report.attenuation.iterations << " iterations) | uncorrected "
                       << list(uncorrected.per_material) << " | mean transmittance "
                       << list(corrected.mean_transmittance));
    CHECK(dilute.report.attenuation_decision.text.rfind("auto: off (the provenance", 0) == 0);
    CHECK(corrected.report.attenuation_decision.text.rfind("auto: on (the provenance", 0) == 0);
    CHECK(corrected.report.attenuation.converged);
    CHECK(uncorrected.report.attenuation.iterations == 0);
    for (std::size_t k = 0; k < dilute.per_material.size(); ++k) {
      CAPTURE(k);
      const double allowed =
          2.0 * dilute.per_material[k] /
          (dimming && std::isfinite(snr) ? corrected.mean_transmittance[k] : 1.0);
      CHECK(corrected.per_material[k] <= std::max(allowed, std::isfinite(snr) ? 0.0 : floor));
      CHECK(uncorrected.per_material[k] >= uncorrected_factor * corrected.per_material[k]);
    }
  }
}

}  // namespace

TEST_CASE(
    "unmixing: red C and cyan V attenuated, each material within 2x its dilute error noise-free "
    "and at 30 dB") {
  // The cyan V lies behind the red C: uncorrected, the red object's extinction dominates the
  // cyan material's error (0.27 unmixed dilute-model before this correction existed).
  check_scene("scenes/thesis/red-c-cyan-v-32.json", false, 0.0, 50.0);
}

TEST_CASE(
    "unmixing: the thesis' eight bands and four dyes attenuated, within 2x the dilute error over "
    "the transmittance") {
  // Four glyph planes at four depths whose letters overlap in the camera's view: the deeper
  // dyes are seen through the others (t_k below 1), so at the same frame SNR their signal is
  // t_k times smaller. Noise-free both are at the float32 floor (<= 1e-4, as the dilute test).
  check_scene("scenes/spectral/eight-bands-four-dyes-32.json", true, 1e-4, 50.0);
}

TEST_CASE("unmixing: the attenuated joint rows are bit-identical for 1 and 2 threads") {
  test::TempDir tmp("unmixing-attenuation-threads");
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = true;
  const scene::Scene s =
      scene::load_scene(fs::path(HCSL_SOURCE_DIR) / "scenes/thesis/red-c-cyan-v-32.json", o);
  twin::write_simulated_capture(s, twin::simulate_frames(s), tmp.path / "c", false);
  const Capture c = read_capture(tmp.path / "c");
  std::vector<recon::UnmixingResult> runs;
  for (int threads : {1, 2}) {
    tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
    runs.push_back(recon::unmix_capture(c));
  }
  REQUIRE(runs[0].report.attenuation.iterations > 1);
  CHECK(runs[0].report.attenuation.iterations == runs[1].report.attenuation.iterations);
  for (std::size_t k = 0; k < runs[0].materials.size(); ++k)
    CHECK(runs[0].materials[k].density.values == runs[1].materials[k].density.values);
}
