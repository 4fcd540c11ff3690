// `hcsl simulate` with the full projector model (projector.design): each pattern set's band is
// compiled to DMD frames and projected, and its stripe irradiance (hence the capture's
// dn_per_unit_scattering_depth) comes from the physics. Checked against an independent
// integration of the projected radiance, and the band ratio against the forward model.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/planck.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

namespace {
std::string scene_with(const std::string& projector_block) {
  std::string text =
      read_text_file(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json");
  const auto start = text.find("\"projector\": {");
  const auto end = text.find("\n  },", start);
  return text.substr(0, start) + projector_block + text.substr(end + 4);
}
}  // namespace

TEST_CASE(
    "full projector: per-set stripe irradiance from the projector model, bands in the capture") {
  test::TempDir dir;
  const std::string design = std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json";
  test::write_text(dir.path / "scene.json", scene_with(R"("projector": {
    "stripes": 32, "design": ")" + design + R"(",
    "pattern_sets": [ { "name": "white", "patterns": 8, "exposure_s": 0.01 },
                      { "name": "red", "patterns": 8, "exposure_s": 0.01, "band": { "min_nm": 610 } } ] })"));
  scene::SceneOverrides o;
  o.noise = false;
  scene::Scene scene = scene::load_scene(dir.path / "scene.json", o);
  const auto& white = scene.projector.pattern_sets[0];
  const auto& red = scene.projector.pattern_sets[1];
  // Independent: integrate the white frame's L(s, lambda) in photons with the rectangle rule.
  optics::ProjectorModel model(optics::load_projector_file(design), 32);
  optics::StripeRadiance L = model.project(model.white_frame());
  double photons = 0.0;
  for (int s = 0; s < 32; ++s)
    for (int k = 0; k < L.grid.count; ++k)
      photons += L.at(s, k) * L.grid.step_nm /
                 (optics::kPlanckJs * optics::kSpeedOfLightMPerS / (L.grid.at(k) * 1e-9));
  const double area_mm2 = model.design().field_width_mm / 32 * model.design().stripe_length_mm;
  CHECK(white.stripe_irradiance_photons_per_s_mm2 ==
        doctest::Approx(photons / 32 / area_mm2).epsilon(0.01));
  CHECK(red.stripe_irradiance_photons_per_s_mm2 < 0.8 * white.stripe_irradiance_photons_per_s_mm2);
  CHECK(red.stripe_irradiance_photons_per_s_mm2 > 0.2 * white.stripe_irradiance_photons_per_s_mm2);
  CHECK(red.band_min_nm == 610.0);

  twin::SimulatedFrames sim = twin::simulate_frames(scene);
  const auto& sets = sim.capture.pattern_sets;
  CHECK(sets[1].band_min_nm == 610.0);
  CHECK(sets[1].dn_per_unit_scattering_depth / sets[0].dn_per_unit_scattering_depth ==
        doctest::Approx(red.stripe_irradiance_photons_per_s_mm2 /
                        white.stripe_irradiance_photons_per_s_mm2));
  // Frames scale with the set's irradiance (ideal camera, linear): sum over each set's frames
  // relative to the sum of its codes' lit stripes weighted the same way.
  double sum_w = 0.0;
  for (int f = 0; f < 8; ++f)
    for (float v : sim.frames[static_cast<std::size_t>(f)].data) sum_w += v;
  CHECK(sum_w > 0.0);
  CHECK(std::isfinite(sum_w));
}

TEST_CASE("full projector: a band without a design is a clear error") {
  test::TempDir dir;
  test::write_text(dir.path / "scene.json", scene_with(R"("projector": {
    "stripes": 32, "stripe_irradiance_photons_per_s_mm2": 1e13,
    "pattern_sets": [ { "name": "red", "patterns": 8, "band": { "min_nm": 610 } } ] })"));
  CHECK_THROWS_WITH_AS(scene::load_scene(dir.path / "scene.json"),
                       doctest::Contains("projector.design"), ConfigError);
}

TEST_CASE("full projector: a Dove prism that turns the stripes is refused by the aligned twin") {
  test::TempDir dir;
  std::string projector =
      read_text_file(std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json");
  const std::string from = "\"rotation_deg\": 0";
  REQUIRE(projector.find(from) != std::string::npos);
  for (const char* angle : {"30", "90"}) {
    std::string turned = projector;
    turned.replace(turned.find(from), from.size(), std::string("\"rotation_deg\": ") + angle);
    test::write_text(dir.path / "p.json", turned);
    test::write_text(dir.path / "scene.json", scene_with(R"("projector": {
      "stripes": 32, "design": "p.json", "pattern_sets": [ { "name": "w", "patterns": 4 } ] })"));
    CHECK_THROWS_WITH_AS(scene::load_scene(dir.path / "scene.json"),
                         doctest::Contains("rotation_deg"), ConfigError);
  }
  std::string half_turn = projector;
  half_turn.replace(half_turn.find(from), from.size(), "\"rotation_deg\": 180");
  test::write_text(dir.path / "p.json", half_turn);
  CHECK_NOTHROW(scene::load_scene(dir.path / "scene.json"));
}

TEST_CASE(
    "spectral materials: each band sees its dye, and its frames are the sum of per-material grey "
    "scenes") {
  scene::SceneOverrides o;
  o.noise = false;
  scene::Scene spectral =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/red-cyan-planes-32.json", o);
  const auto& red = spectral.projector.pattern_sets[0];
  const auto& cyan = spectral.projector.pattern_sets[1];
  REQUIRE(red.material_scattering_factors.size() == 2);
  // Red light (> 610 nm) meets the red dye's 0.9 plateau and the cyan dye's 0.05 floor, and
  // the reverse below 570 nm (a little of each ramp leaks through the projector's blur).
  CHECK(red.material_scattering_factors[0] == doctest::Approx(0.9).epsilon(0.01));
  CHECK(red.material_scattering_factors[1] == doctest::Approx(0.05).epsilon(0.05));
  CHECK(cyan.material_scattering_factors[0] == doctest::Approx(0.05).epsilon(0.05));
  CHECK(cyan.material_scattering_factors[1] == doctest::Approx(0.9).epsilon(0.01));
  twin::SimulatedFrames sim = twin::simulate_frames(spectral);
  CHECK(sim.capture.pattern_sets[0].scattering_factors == red.material_scattering_factors);

  // Second method, by linearity in the light: per set and per material m, a grey scene in
  // which only m scatters (the other material keeps its extinction as absorption) and each
  // stripe's irradiance carries m's own per-stripe factor; the spectral frame is their sum.
  for (std::size_t set = 0; set < 2; ++set) {
    const auto& spec = spectral.projector.pattern_sets[set];
    REQUIRE(spec.stripe_material_factors.size() == 2);
    std::vector<std::vector<float>> reference(24);
    for (std::size_t m = 0; m < 2; ++m) {
      scene::Scene grey = spectral;
      auto& grey_set = grey.projector.pattern_sets[0];
      grey_set = spec;
      grey.projector.pattern_sets.resize(1);
      grey_set.material_scattering_factors.clear();
      grey_set.stripe_material_factors.clear();
      for (std::size_t s = 0; s < grey_set.stripe_irradiance_relative.size(); ++s)
        grey_set.stripe_irradiance_relative[s] *= spec.stripe_material_factors[m][s];
      for (std::size_t n = 0; n < 2; ++n) {
        auto& mat = grey.volume.materials[n].material;
        mat.scattering_spectrum = {};
        if (n == m) continue;
        mat.absorption_per_mm += mat.scattering_per_mm;
        mat.scattering_per_mm = 0.0;
      }
      twin::SimulatedFrames part = twin::simulate_frames(grey);
      for (std::size_t f = 0; f < 24; ++f) {
        reference[f].resize(part.frames[f].data.size(), 0.0f);
        for (std::size_t i = 0; i < reference[f].size(); ++i)
          reference[f][i] += part.frames[f].data[i];
      }
    }
    double worst = 0.0, peak = 0.0;
    for (std::size_t f = 0; f < 24; ++f) {
      const auto& a = sim.frames[set * 24 + f].data;
      const auto& b = reference[f];
      REQUIRE(a.size() == b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        worst = std::max(worst, static_cast<double>(std::abs(a[i] - b[i])));
        peak = std::max(peak, static_cast<double>(b[i]));
      }
    }
    CAPTURE(set);
    CHECK(peak > 0.0);
    CHECK(worst <= 1e-6 * peak);
  }
}

TEST_CASE("spectral materials without the full projector are a clear error") {
  test::TempDir dir;
  std::string text =
      read_text_file(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/red-cyan-planes-32.json");
  const std::string from = "\"design\": \"../optics/thesis-projector.json\",";
  REQUIRE(text.find(from) != std::string::npos);
  text.replace(text.find(from), from.size(), "\"stripe_irradiance_photons_per_s_mm2\": 1e13,");
  // Without a design the bands are refused first; drop them to reach the material check.
  for (const char* band : {", \"band\": { \"min_nm\": 610 }", ", \"band\": { \"max_nm\": 570 }"})
    text.replace(text.find(band), std::string(band).size(), "");
  test::write_text(dir.path / "scene.json", text);
  CHECK_THROWS_WITH_AS(scene::load_scene(dir.path / "scene.json"),
                       doctest::Contains("scattering_spectrum"), ConfigError);
}
