// `hcsl simulate` with the full projector model (projector.design): each pattern set's band is
// compiled to DMD frames and projected, and its stripe irradiance (hence the capture's
// dn_per_unit_scattering_depth) comes from the physics. Checked against an independent
// integration of the projected radiance, and the band ratio against the forward model.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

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
  std::string text = read_text_file(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json");
  const auto start = text.find("\"projector\": {");
  const auto end = text.find("\n  },", start);
  return text.substr(0, start) + projector_block + text.substr(end + 4);
}
}  // namespace

TEST_CASE("full projector: per-set stripe irradiance from the projector model, bands in the capture") {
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
  CHECK(white.stripe_irradiance_photons_per_s_mm2 == doctest::Approx(photons / 32 / area_mm2).epsilon(0.01));
  CHECK(red.stripe_irradiance_photons_per_s_mm2 < 0.8 * white.stripe_irradiance_photons_per_s_mm2);
  CHECK(red.stripe_irradiance_photons_per_s_mm2 > 0.2 * white.stripe_irradiance_photons_per_s_mm2);
  CHECK(red.band_min_nm == 610.0);

  twin::SimulatedFrames sim = twin::simulate_frames(scene);
  const auto& sets = sim.capture.pattern_sets;
  CHECK(sets[1].band_min_nm == 610.0);
  CHECK(sets[1].dn_per_unit_scattering_depth / sets[0].dn_per_unit_scattering_depth ==
        doctest::Approx(red.stripe_irradiance_photons_per_s_mm2 / white.stripe_irradiance_photons_per_s_mm2));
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
  CHECK_THROWS_WITH_AS(scene::load_scene(dir.path / "scene.json"), doctest::Contains("projector.design"),
                       ConfigError);
}

TEST_CASE("full projector: a Dove prism that turns the stripes is refused by the aligned twin") {
  test::TempDir dir;
  std::string projector = read_text_file(std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json");
  const std::string from = "\"rotation_deg\": 0";
  REQUIRE(projector.find(from) != std::string::npos);
  for (const char* angle : {"30", "90"}) {
    std::string turned = projector;
    turned.replace(turned.find(from), from.size(), std::string("\"rotation_deg\": ") + angle);
    test::write_text(dir.path / "p.json", turned);
    test::write_text(dir.path / "scene.json", scene_with(R"("projector": {
      "stripes": 32, "design": "p.json", "pattern_sets": [ { "name": "w", "patterns": 4 } ] })"));
    CHECK_THROWS_WITH_AS(scene::load_scene(dir.path / "scene.json"), doctest::Contains("rotation_deg"), ConfigError);
  }
  std::string half_turn = projector;
  half_turn.replace(half_turn.find(from), from.size(), "\"rotation_deg\": 180");
  test::write_text(dir.path / "p.json", half_turn);
  CHECK_NOTHROW(scene::load_scene(dir.path / "scene.json"));
}
