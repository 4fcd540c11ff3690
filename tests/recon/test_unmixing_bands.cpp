// Joint unmixing against the choice of bands (recon/unmixing.hpp, recon/response_matrix.hpp):
// the separability warning fires where the red/cyan error exceeds 10x its well-conditioned value
// at equal SNR (the threshold measured by bench/unmixing_band_study; on other set-ups kappa 4.5 is
// a safe bound, not an exact one: docs/results.md), and the thesis'
// eight-band experiment with four dyes.
// No inverse crime: the twin renders each stripe with its own material factor (the lit stripe's
// photon spectrum, crosstalk and band edges) from supersampled glyph shapes into float32 EXR
// frames; recon sees only the capture and one band-mean response per material and set.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/random.hpp"
#include "recon/output.hpp"
#include "recon/response_matrix.hpp"
#include "recon/unmixing.hpp"
#include "recon/unmixing_figures.hpp"
#include "scene/scene_file.hpp"
#include "tests/recon/set_noise.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

struct Unmixed {
  recon::UnmixingResult result;
  double worst_error = 0.0;  // relative L2, the worst material
};

// The scene with two pattern sets of M = 24 (cyan 430-470 nm and `band2`), noise-free and
// dilute, plus white Gaussian noise at 30 dB per set (seeded); unmixed with the matching epsilon.
Unmixed unmix_red_cyan(std::pair<double, double> band2, const fs::path& dir) {
  const fs::path file = fs::path(HCSL_SOURCE_DIR) / "scenes/thesis/red-c-cyan-v-32.json";
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, true, true);
  doc["projector"]["pattern_sets"] = {
      {{"name", "cyan"},
       {"patterns", 24},
       {"seed", 100},
       {"band", {{"min_nm", 430}, {"max_nm", 470}}}},
      {{"name", "second"},
       {"patterns", 24},
       {"seed", 101},
       {"band", {{"min_nm", band2.first}, {"max_nm", band2.second}}}}};
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  o.document = doc;
  const scene::Scene s = scene::load_scene(file, o);
  twin::SimulatedFrames frames = twin::simulate_frames(s);
  const std::vector<double> sigma = test::add_set_noise(frames, 30.0, 77);
  twin::write_simulated_capture(s, frames, dir, true);
  const Capture c = read_capture(dir);
  recon::UnmixingOptions uo;
  uo.epsilon = test::unmixing_epsilon(c, sigma);
  Unmixed out{recon::unmix_capture(c, uo), 0.0};
  for (std::size_t k = 0; k < s.volume.materials.size(); ++k) {
    const auto& truth = s.volume.materials[k].density;
    REQUIRE(out.result.materials[k].name == s.volume.materials[k].material.name);
    out.worst_error = std::max(
        out.worst_error,
        (recon::from_grid(out.result.materials[k].density) - recon::from_grid(truth)).norm() /
            recon::from_grid(truth).norm());
  }
  return out;
}

bool warned(const recon::UnmixingResult& u) {
  for (const auto& w : u.report.warnings)
    if (w.find("cannot separate the materials") != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("unmixing: the separability warning fires where the error exceeds 10x its best") {
  test::TempDir tmp("unmixing-threshold");
  // Well conditioned: the second band where only the red dye scatters.
  const Unmixed well = unmix_red_cyan({600.0, 640.0}, tmp.path / "well");
  // Below the threshold: the second band over the dyes' crossover.
  const Unmixed below = unmix_red_cyan({548.0, 588.0}, tmp.path / "below");
  // Above it: the second band further into where both dyes scatter in the same proportion.
  const Unmixed above = unmix_red_cyan({540.0, 580.0}, tmp.path / "above");
  MESSAGE("condition ", well.result.report.condition_number, " / ",
          below.result.report.condition_number, " / ", above.result.report.condition_number,
          ": worst error ", well.worst_error, " / ", below.worst_error, " / ", above.worst_error);
  CHECK(well.result.report.condition_number < 1.3);
  CHECK_FALSE(warned(well.result));
  CHECK(well.result.report.separable);
  CHECK(below.result.report.condition_number < recon::kMaxSeparableCondition);
  CHECK_FALSE(warned(below.result));
  CHECK(below.worst_error < 10.0 * well.worst_error);
  CHECK(above.result.report.condition_number > recon::kMaxSeparableCondition);
  CHECK(warned(above.result));
  CHECK_FALSE(above.result.report.separable);
  CHECK(above.worst_error > 10.0 * well.worst_error);
}

TEST_CASE("unmixing: the thesis' eight bands separate four overlapping dyes") {
  test::TempDir tmp("unmixing-eight-bands");
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  const scene::Scene s = scene::load_scene(
      fs::path(HCSL_SOURCE_DIR) / "scenes/spectral/eight-bands-four-dyes-32.json", o);
  REQUIRE(s.volume.materials.size() == 4);
  REQUIRE(s.projector.pattern_sets.size() == 8);
  twin::write_simulated_capture(s, twin::simulate_frames(s), tmp.path / "c", false);
  const Capture c = read_capture(tmp.path / "c");
  const recon::UnmixingResult u = recon::unmix_capture(c);
  MESSAGE("condition number ", u.report.condition_number);
  CHECK(u.report.separable);
  CHECK(u.report.condition_number < recon::kMaxSeparableCondition);
  std::vector<const scene::DenseGrid*> recovered, truth;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& t = s.volume.materials[k].density;
    REQUIRE(u.materials[k].name == s.volume.materials[k].material.name);
    const double e = (recon::from_grid(u.materials[k].density) - recon::from_grid(t)).norm() /
                     recon::from_grid(t).norm();
    CAPTURE(u.materials[k].name);
    CHECK(e <= 1e-4);
    recovered.push_back(&u.materials[k].density);
    truth.push_back(&t);
  }
  // Every dye's level inside its own letter, none of it inside the others'.
  const recon::CrosstalkTable x = recon::unmixing_crosstalk(u.report.materials, recovered, truth);
  for (std::size_t k = 0; k < 4; ++k)
    for (std::size_t l = 0; l < 4; ++l) {
      CAPTURE(k);
      CAPTURE(l);
      if (k == l)
        CHECK(x.of[k][l] == doctest::Approx(1.0).epsilon(1e-4));
      else
        CHECK(std::abs(x.of[k][l]) <= 1e-4);
    }
}

TEST_CASE("unmixing: the crosstalk table of hand-made grids") {
  // a: truth 1 on voxels 0-9, recovered 0.9 there and 0.1 on 10-19;
  // b: truth 2 on voxels 10-19, recovered 2.2 there and 0.4 on 0-4.
  scene::DenseGrid ta({20, 1, 1}), tb({20, 1, 1}), ra({20, 1, 1}), rb({20, 1, 1});
  for (int i = 0; i < 10; ++i) {
    ta.values[i] = 1.0f;
    ra.values[i] = 0.9f;
    tb.values[10 + i] = 2.0f;
    ra.values[10 + i] = 0.1f;
    rb.values[10 + i] = 2.2f;
  }
  for (int i = 0; i < 5; ++i) rb.values[i] = 0.4f;
  const recon::CrosstalkTable x = recon::unmixing_crosstalk({"a", "b"}, {&ra, &rb}, {&ta, &tb});
  CHECK(x.of[0][0] == doctest::Approx(0.9).epsilon(1e-6));
  CHECK(x.of[0][1] == doctest::Approx(0.1).epsilon(1e-6));  // 0.1 / 1
  CHECK(x.of[1][1] == doctest::Approx(1.1).epsilon(1e-6));  // 2.2 / 2
  CHECK(x.of[1][0] == doctest::Approx(0.1).epsilon(1e-6));  // mean 0.2 over 0-9, / 2
  CHECK(recon::crosstalk_text(x).find("0.1000") != std::string::npos);
  // A material without truth: its row is NaN ("-"), nothing throws.
  scene::DenseGrid empty({20, 1, 1});
  const recon::CrosstalkTable y = recon::unmixing_crosstalk({"a", "b"}, {&ra, &rb}, {&ta, &empty});
  CHECK(std::isnan(y.of[1][0]));
  CHECK(std::isnan(y.of[0][1]));  // b has no support
  CHECK_THROWS_AS(recon::unmixing_crosstalk({"a"}, {&ra, &rb}, {&ta}), ValueError);
  // The response matrix figure: one PNG, refused when the names do not match R.
  test::TempDir tmp("response-figure");
  recon::Matrix r(2, 2);
  r << 0.05, 0.01, 0.002, 0.04;
  recon::write_response_matrix_figure(tmp.path / "r.png", r, {"red", "cyan"}, {"a", "b"}, 1.3);
  const Image png = read_png(tmp.path / "r.png");
  CHECK(png.width > 100);
  CHECK(png.height > 100);
  CHECK(*std::max_element(png.data.begin(), png.data.end()) == 255.0f);  // the largest R is white
  CHECK_THROWS_AS(
      recon::write_response_matrix_figure(tmp.path / "bad.png", r, {"red"}, {"a", "b"}, 1.3),
      ValueError);
  CHECK_FALSE(fs::exists(tmp.path / "bad.png"));
}
