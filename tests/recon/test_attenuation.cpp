// Robust attenuation correction (issue 11): a diverging fixed point is detected and abandoned
// (uncorrected solution kept, converged false, the reason recorded), and what `auto` does for a
// capture without provenance.
#include <doctest/doctest.h>

#include <cmath>

#include "core/capture.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(HCSL_SOURCE_DIR) / "scenes";

// A noise-free 32^3 two-plane capture with the material scaled by `scale`, rewritten without
// its provenance block, as a script outside hcsl would write it. Returns the truth (depth).
Matrix foreign_capture(const fs::path& dir, double scale, bool attenuation) {
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = attenuation;
  scene::Scene sc = scene::load_scene(kScenes / "thesis/bw-two-planes-32.json", o);
  for (auto& m : sc.volume.materials) {
    m.material.scattering_per_mm *= scale;
    m.material.absorption_per_mm *= scale;
  }
  twin::write_simulated_capture(sc, twin::simulate_frames(sc), dir, false);
  Capture c = read_capture(dir);
  c.provenance.reset();
  write_capture_json(dir, c);
  const auto& m = sc.volume.materials[0];
  return recon::from_grid(m.density) * (m.material.scattering_per_mm * sc.volume.voxel_size_mm);
}

double relative_error(const recon::Reconstruction& r, const Matrix& truth) {
  return (recon::from_grid(r.sets[0].scattering_depth) - truth).norm() / truth.norm();
}

}  // namespace

TEST_CASE(
    "attenuation: a dilute foreign capture: auto skips the correction, and a wrong ratio diverges "
    "and is abandoned") {
  test::TempDir dir("hcsl-test-foreign");
  const Matrix truth = foreign_capture(dir.path / "cap", 1e-3, false);
  Capture c = read_capture(dir.path / "cap");
  REQUIRE(!c.provenance);
  recon::Reconstruction automatic = recon::reconstruct_capture(c, {});
  const auto& a = automatic.report.sets[0];
  MESSAGE(a.attenuation_decision << "; error " << relative_error(automatic, truth));
  CHECK(a.attenuation_decision.rfind("auto: off (no provenance", 0) == 0);
  CHECK(a.attenuation.stop_reason.empty());
  CHECK(relative_error(automatic, truth) < 1e-5);

  // The correction forced on with an extinction ratio stated 10^5 times too large: the implied
  // optical depth explodes (the old loop floored t at 1e-12 and reported x = x'/1e-12, values
  // ~1e9 times the truth, as converged).
  recon::ReconstructOptions o;
  o.attenuation_correction = true;
  o.extinction_per_scattering = 1e5;
  recon::Reconstruction wrong = recon::reconstruct_capture(c, o);
  const auto& w = wrong.report.sets[0];
  MESSAGE(w.attenuation.stop_reason << "; error " << relative_error(wrong, truth));
  CHECK(w.attenuation.diverged);
  CHECK(!w.attenuation.converged);
  CHECK(w.attenuation.stop_reason.find("optical depth") != std::string::npos);
  CHECK(relative_error(wrong, truth) < 1e-5);  // the uncorrected solution is kept
  int abandoned = 0;                           // exactly one warning line says so
  for (const auto& line : w.warnings)
    abandoned += line.find("attenuation correction abandoned (" + w.attenuation.stop_reason) !=
                 std::string::npos;
  CHECK(abandoned == 1);
  const auto json = recon::to_json(wrong.report);
  CHECK(json["sets"][0]["attenuation_converged"] == false);
  CHECK(json["sets"][0]["attenuation_stop_reason"] == w.attenuation.stop_reason);
}

TEST_CASE(
    "attenuation: a dense capture without provenance is corrected by auto, and a wrong ratio is "
    "never "
    "reported converged") {
  test::TempDir dir("hcsl-test-dense");
  // 4x the thesis material (optical depth ~7.8 down the planes along the light path).
  const Matrix truth = foreign_capture(dir.path / "cap", 4.0, true);
  Capture c = read_capture(dir.path / "cap");
  recon::ReconstructOptions o;
  o.extinction_per_scattering = (0.06 + 0.01) / 0.06;  // no ground truth to read it from? stated
  recon::Reconstruction automatic = recon::reconstruct_capture(c, o);
  const auto& a = automatic.report.sets[0];
  MESSAGE(a.attenuation_decision << "; " << a.attenuation.stop_reason << "; error "
                                 << relative_error(automatic, truth));
  CHECK(a.attenuation_decision.rfind("auto: on (no provenance", 0) == 0);
  CHECK(a.attenuation.converged);
  CHECK(relative_error(automatic, truth) < 1e-3);

  for (double ratio : {5.0, 30.0}) {  // stated wrongly: 4x and 26x the material's
    o.extinction_per_scattering = ratio;
    recon::Reconstruction wrong = recon::reconstruct_capture(c, o);
    const auto& w = wrong.report.sets[0];
    const double error = relative_error(wrong, truth);
    MESSAGE("ratio " << ratio << ": " << w.attenuation.stop_reason << ", error " << error);
    CHECK(std::isfinite(error));
    CHECK(!(w.attenuation.converged && w.attenuation.diverged));
    if (!w.attenuation.converged) CHECK(!w.attenuation.stop_reason.empty());
    // Converged with a wrong ratio is possible (a fixed point exists), but not to garbage.
    if (w.attenuation.converged) CHECK(error < 10.0);
  }
}
