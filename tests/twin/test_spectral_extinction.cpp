// Spectral extinction in the aligned integrator (twin/aligned_integrator.hpp,
// AlignedOptions::extinction_per_mm; scene keys absorption_per_mm_spectrum and
// scattering_per_mm_spectrum): a grey scene is bit for bit what it was, and a slab that absorbs
// in one band only dims that band's frames behind it by Beer-Lambert, exp(-sigma_a d), and no
// other band's.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

TEST_CASE("twin: explicit grey extinction per band leaves the aligned basis bit-identical") {
  scene::Volume v;
  v.voxels = {12, 10, 9};
  v.voxel_size_mm = 0.5;
  for (int m = 0; m < 2; ++m) {
    scene::MaterialGrid g;
    g.material = {m ? "b" : "a", 0.3 + 0.2 * m, 0.05 * m};
    g.density = scene::DenseGrid(v.voxels, 0.0f);
    for (std::size_t i = 0; i < g.density.values.size(); ++i)
      g.density.values[i] = static_cast<float>(static_cast<double>((i * (7 + m)) % 5) * 0.4);
    v.materials.push_back(std::move(g));
  }
  const twin::StripeBasis grey = twin::build_aligned_basis(v, 12, twin::AlignedOptions{true});
  twin::AlignedOptions explicit_grey{true};
  explicit_grey.extinction_per_mm = {v.materials[0].material.extinction_per_mm(),
                                     v.materials[1].material.extinction_per_mm()};
  const twin::StripeBasis same = twin::build_aligned_basis(v, 12, explicit_grey);
  CHECK(grey.weight == same.weight);
  CHECK(grey.stripe == same.stripe);
  // A different extinction changes it (the option is used).
  explicit_grey.extinction_per_mm[0] *= 2.0;
  CHECK(twin::build_aligned_basis(v, 12, explicit_grey).weight != grey.weight);
}

namespace {

// A grey scattering plane at x = 16 mm behind (along the light, +z) an absorbing slab at
// z in [3, 5] mm that absorbs above 600 nm only; sets > 610 nm and < 570 nm.
std::string slab_scene(bool with_slab, const std::string& integrator = "aligned") {
  const std::string slab = with_slab ? R"({ "type": "plane", "normal_axis": "z", "position_mm": 4.0,
                                      "thickness_mm": 2.0 })"
                                     : "";
  return R"({ "version": 1, "name": "slab",
    "volume": { "voxels": [32, 32, 32], "voxel_size_mm": 1.0, "supersampling": 2, "materials": [
      { "name": "target", "scattering_per_mm": 0.05,
        "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 16.5,
                                   "thickness_mm": 1.0 } ] } },
      { "name": "filter", "scattering_per_mm": 0.0,
        "absorption_per_mm_spectrum": [[340, 0.0], [590, 0.0], [600, 0.2], [800, 0.2]],
        "density": { "shapes": [ )" +
         slab + R"( ] } } ] },
    "projector": { "stripes": 32, "design": ")" +
         std::string(HCSL_SOURCE_DIR) + R"(/scenes/optics/thesis-projector.json",
      "pattern_sets": [
        { "name": "red", "patterns": 4, "probability": 0.5, "seed": 3, "exposure_s": 0.05, "band": { "min_nm": 610 } },
        { "name": "cyan", "patterns": 4, "probability": 0.5, "seed": 4, "exposure_s": 0.15, "band": { "max_nm": 570 } } ] },
    "camera": { "binning": 1, "noise": false },
    "simulation": { "integrator": ")" +
         integrator + R"(", "attenuation": true, "seed": 1 } })";
}

}  // namespace

TEST_CASE("twin: a slab absorbing in one band dims only that band's frames, by Beer-Lambert") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  test::write_text(dir.path / "clear.json", slab_scene(false));
  const scene::Scene with = scene::load_scene(dir.path / "slab.json");
  const scene::Scene without = scene::load_scene(dir.path / "clear.json");
  const twin::SimulatedFrames a = twin::simulate_frames(with);
  const twin::SimulatedFrames b = twin::simulate_frames(without);
  // The capture carries the band-effective extinction of the filter: sigma_a = 0.2 / mm where
  // the band's light is (> 610 nm), ~0 in the < 570 nm band.
  const auto& red = a.capture.pattern_sets[0].material_responses;
  const auto& cyan = a.capture.pattern_sets[1].material_responses;
  REQUIRE(red.size() == 2);
  CHECK(red[1].material == "filter");
  CHECK(red[1].scattering_per_mm == 0.0);
  CHECK(red[1].extinction_per_mm == doctest::Approx(0.2).epsilon(0.02));
  CHECK(cyan[1].extinction_per_mm < 5e-3);  // stray light above 590 nm only
  const double d_mm = 2.0;
  std::size_t checked = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const bool in_red = a.capture.frames[f].set == "red";
    const double sigma = (in_red ? red : cyan)[1].extinction_per_mm;
    const double expected = std::exp(-sigma * d_mm);
    CAPTURE(f);
    float brightest = 0.0f;
    for (float v : b.frames[f].data) brightest = std::max(brightest, v);
    for (int r = 0; r < a.frames[f].height; ++r)
      for (int c = 0; c < a.frames[f].width; ++c) {
        const double lit = b.frames[f].at(r, c);
        if (!(lit > 1e-3 * brightest)) continue;  // stripes off: nothing to compare
        const double ratio = a.frames[f].at(r, c) / lit;
        if (r < 3) CHECK(ratio == doctest::Approx(1.0).epsilon(1e-6));  // before the slab
        if (r >= 5) {                                                   // behind it
          CHECK(ratio == doctest::Approx(expected).epsilon(1e-5));
          ++checked;
        }
      }
  }
  CHECK(checked > 100);
  // Behind the slab the red band is dimmed by exp(-0.4) = 0.670, the cyan band by < 1 %.
  CHECK(std::exp(-red[1].extinction_per_mm * d_mm) ==
        doctest::Approx(std::exp(-0.4)).epsilon(0.02));
}

TEST_CASE("twin: spectral extinction with the ray-march integrator is refused naming the key") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true, "ray-march"));
  const ConfigError e =
      test::config_error_of([&] { (void)scene::load_scene(dir.path / "slab.json"); });
  CHECK(e.key_path() == "volume.materials[1].absorption_per_mm_spectrum");
  CHECK(e.message().find("aligned integrator only") != std::string::npos);
}
