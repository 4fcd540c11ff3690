// Surfaces seen per band (scene/surfaces.hpp, issue 12): a Lambertian board's albedo spectrum
// gives each pattern set its photon-weighted band-effective albedo (a flat table gives its
// value, a step gives each side's), the board's light in each set's frames scales by it
// (linearity of L = rho / pi E cos(theta)); a named glass's index follows each set's band and a
// wall at normal incidence passes (1 - R)^2, R = ((n - 1) / (n + 1))^2, of each set's light; a
// grey albedo keeps the one basis it always had (bit for bit); spectral extinction behind a
// glass wall gives T(n_j) exp(-sigma_j d) per set in both light modes; the per-set passes are
// bit-identical for 1 and 2 threads; bad tables are refused naming file and key.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "optics/glass.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

namespace {

const std::string kDesign = std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json";

// A target plane in a 32 mm cube at the world origin, a pinhole camera 300 mm away along -x,
// a divergent projector 45 deg above on the camera's side (as scenes/bench/
// perspective-two-planes-32.json), a backdrop 30 mm behind the cube's centre made of
// `board_material` (none: no backdrop), red (> 610 nm) and cyan (< 570 nm) sets.
std::string board_scene(const std::string& board_material) {
  const std::string surfaces =
      board_material.empty()
          ? ""
          : R"(, "surfaces": [ { "name": "backdrop", "shape": "plane", "size_mm": [300, 300],
              "pose": { "position_mm": [30, 0, 0], "rotation_axis": [0, 1, 0], "rotation_deg": 90 },
              "material": )" +
                board_material + " } ]";
  return R"({ "version": 1, "name": "board",
    "volume": { "voxels": [16, 16, 16], "voxel_size_mm": 2.0, "supersampling": 2,
      "pose": { "centre_mm": [0, 0, 0] },
      "materials": [ { "name": "target", "scattering_per_mm": 0.05, "absorption_per_mm": 0.01,
        "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 15.0,
                                   "thickness_mm": 2.0, "size_mm": [12, 12] } ] } } ] })" +
         surfaces + R"(,
    "projector": { "stripes": 32, "design": ")" +
         kDesign + R"(",
      "geometry": { "model": "divergent", "throw_distance_mm": 300, "stripe_pitch_mm": 1.6,
        "pose": { "position_mm": [-212.132, 0, -212.132], "look_at_mm": [0, 0, 0], "up": [0, 1, 0] } },
      "pattern_sets": [
        { "name": "red", "patterns": 3, "probability": 0.5, "seed": 3, "exposure_s": 0.05, "band": { "min_nm": 610 } },
        { "name": "cyan", "patterns": 3, "probability": 0.5, "seed": 4, "exposure_s": 0.15, "band": { "max_nm": 570 } } ] },
    "camera": { "model": "pinhole", "width_px": 32, "height_px": 32, "focal_length_mm": 25,
      "pixel_pitch_um": 96, "f_number": 2,
      "pose": { "position_mm": [-300, 0, 0], "look_at_mm": [0, 0, 0], "up": [0, 0, -1] },
      "binning": 1, "noise": false },
    "simulation": { "integrator": "ray-march", "attenuation": true, "seed": 1 } })";
}

scene::Scene load(const test::TempDir& dir, const std::string& name, const std::string& text) {
  test::write_text(dir.path / name, text);
  return scene::load_scene(dir.path / name);
}

// The aligned layout (orthographic camera along +x from x = -1 mm, collimated light along +z),
// ray-marched, behind a thin glass wall at x = -0.5 mm facing the camera (none: no wall); with
// `filter`, a slab z in [3, 5] mm between the light and the lower part of the target that
// absorbs above 600 nm only (spectral extinction).
std::string wall_scene(const std::string& glass, bool filter = false) {
  const std::string slab = filter ? R"(,
      { "name": "filter", "scattering_per_mm": 0.0,
        "absorption_per_mm_spectrum": [[340, 0.0], [590, 0.0], [600, 0.2], [800, 0.2]],
        "density": { "shapes": [ { "type": "plane", "normal_axis": "z", "position_mm": 4.0,
                                   "thickness_mm": 2.0 } ] } })"
                                  : "";
  const std::string surfaces =
      glass.empty() ? ""
                    : R"(, "surfaces": [ { "name": "wall", "shape": "plane", "size_mm": [40, 40],
              "pose": { "position_mm": [-0.5, 16, 16], "rotation_axis": [0, 1, 0], "rotation_deg": 90 },
              "material": { "type": "thin-glass", "thickness_mm": 0.2, )" +
                          glass + " } } ]";
  return R"({ "version": 1, "name": "wall",
    "volume": { "voxels": [32, 32, 32], "voxel_size_mm": 1.0, "supersampling": 2, "materials": [
      { "name": "target", "scattering_per_mm": 0.05,
        "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 16.5,
                                   "thickness_mm": 1.0 } ] } })" +
         slab + " ] }" + surfaces + R"(,
    "projector": { "stripes": 32, "design": ")" +
         kDesign + R"(",
      "pattern_sets": [
        { "name": "red", "patterns": 3, "probability": 0.5, "seed": 3, "exposure_s": 0.05, "band": { "min_nm": 610 } },
        { "name": "cyan", "patterns": 3, "probability": 0.5, "seed": 4, "exposure_s": 0.15, "band": { "max_nm": 570 } } ] },
    "camera": { "binning": 1, "noise": false },
    "simulation": { "integrator": "ray-march", "attenuation": true, "seed": 1 } })";
}

}  // namespace

TEST_CASE("surfaces: an albedo spectrum gives each set its band-effective albedo") {
  test::TempDir dir;
  const scene::Scene flat = load(
      dir, "flat.json",
      board_scene(R"({ "type": "lambertian", "albedo_spectrum": [[200, 0.6], [3000, 0.6]] })"));
  const auto& flat_albedo = flat.surfaces.list[0].material.albedo_per_set;
  REQUIRE(flat_albedo.size() == 2);
  for (double a : flat_albedo) CHECK(a == doctest::Approx(0.6).epsilon(1e-12));
  // A step at 590-600 nm: the red set (> 610 nm) sees 0.8, the cyan set (< 570 nm) 0.2 plus
  // its stray light above 590 nm.
  const scene::Scene step = load(dir, "step.json", board_scene(R"({ "type": "lambertian",
             "albedo_spectrum": [[200, 0.2], [590, 0.2], [600, 0.8], [3000, 0.8]] })"));
  const auto& albedo = step.surfaces.list[0].material.albedo_per_set;
  REQUIRE(albedo.size() == 2);
  CHECK(albedo[0] == doctest::Approx(0.8).epsilon(0.01));
  CHECK(albedo[1] >= 0.2);
  CHECK(albedo[1] < 0.21);
  // The board's light in each set's frames is that set's albedo times a white board's.
  const scene::Scene white =
      load(dir, "white.json", board_scene(R"({ "type": "lambertian", "albedo": 1.0 })"));
  const scene::Scene none = load(dir, "none.json", board_scene(""));
  const twin::SimulatedFrames s = twin::simulate_frames(step);
  const twin::SimulatedFrames w = twin::simulate_frames(white);
  const twin::SimulatedFrames n = twin::simulate_frames(none);
  REQUIRE(s.frames.size() == 6);
  std::size_t checked = 0;
  for (std::size_t f = 0; f < s.frames.size(); ++f) {
    const double rho = albedo[s.capture.frames[f].set == "red" ? 0 : 1];
    float brightest = 0.0f;
    for (std::size_t p = 0; p < w.frames[f].data.size(); ++p)
      brightest = std::max(brightest, w.frames[f].data[p] - n.frames[f].data[p]);
    REQUIRE(brightest > 0.0f);
    for (std::size_t p = 0; p < w.frames[f].data.size(); ++p) {
      const double board = static_cast<double>(w.frames[f].data[p]) - n.frames[f].data[p];
      if (!(board > 1e-2 * brightest)) continue;
      CAPTURE(f);
      CAPTURE(p);
      CHECK((s.frames[f].data[p] - n.frames[f].data[p]) / board ==
            doctest::Approx(rho).epsilon(1e-4));
      ++checked;
    }
  }
  CHECK(checked > 500);
}

TEST_CASE("surfaces: a grey albedo keeps the one basis it always had") {
  test::TempDir dir;
  const scene::Scene grey =
      load(dir, "grey.json", board_scene(R"({ "type": "lambertian", "albedo": 0.7 })"));
  CHECK(grey.surfaces.list[0].material.albedo_per_set.empty());
  const std::vector<twin::StripeBasis> bases = twin::stripe_bases(grey);
  REQUIRE(bases.size() == 1);
  twin::RayMarchOptions o;
  o.subpixel_samples = grey.simulation.subpixel_samples;
  o.light = grey.simulation.light_transmittance;
  o.surfaces = &grey.surfaces;
  const twin::StripeBasis direct = twin::build_ray_march_basis(grey.volume, grey.rig, o);
  CHECK(bases[0].row_start == direct.row_start);
  CHECK(bases[0].stripe == direct.stripe);
  CHECK(bases[0].weight == direct.weight);
  // An albedo spectrum splits off the board's own basis, built per set.
  const scene::Scene spectral = load(
      dir, "spectral.json",
      board_scene(R"({ "type": "lambertian", "albedo_spectrum": [[200, 0.7], [3000, 0.7]] })"));
  CHECK(twin::stripe_bases(spectral).size() == 3);  // the medium once, the board per set
}

TEST_CASE("surfaces: a named glass's index follows each set's band, Fresnel per band") {
  test::TempDir dir;
  const scene::Scene walled = load(dir, "walled.json", wall_scene(R"("glass": "N-BK7")"));
  const scene::Scene open = load(dir, "open.json", wall_scene(""));
  const optics::Glass& bk7 = optics::glass_by_name("N-BK7");
  const auto& index = walled.surfaces.list[0].material.refractive_index_per_set;
  REQUIRE(index.size() == 2);
  // Normal dispersion: red below the d line's index, cyan above; each inside its band's range.
  CHECK(index[0] < bk7.index(587.6));
  CHECK(index[1] > bk7.index(587.6));
  CHECK(index[0] <= bk7.index(610.0));
  CHECK(index[0] >= bk7.index(750.0));
  CHECK(index[1] >= bk7.index(570.0));
  CHECK(index[1] <= bk7.index(400.0));
  const twin::SimulatedFrames a = twin::simulate_frames(walled);
  const twin::SimulatedFrames b = twin::simulate_frames(open);
  std::size_t checked = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const double n = index[a.capture.frames[f].set == "red" ? 0 : 1];
    const double r = (n - 1.0) * (n - 1.0) / ((n + 1.0) * (n + 1.0));
    float brightest = 0.0f;
    for (float v : b.frames[f].data) brightest = std::max(brightest, v);
    for (std::size_t p = 0; p < b.frames[f].data.size(); ++p) {
      if (!(b.frames[f].data[p] > 1e-3 * brightest)) continue;
      CHECK(a.frames[f].data[p] / b.frames[f].data[p] ==
            doctest::Approx((1.0 - r) * (1.0 - r)).epsilon(1e-5));
      ++checked;
    }
  }
  CHECK(checked > 500);
  // A stated wavelength fixes the index for every set.
  const scene::Scene fixed =
      load(dir, "fixed.json", wall_scene(R"("glass": "N-BK7", "wavelength_nm": 500)"));
  CHECK(fixed.surfaces.list[0].material.refractive_index_per_set.empty());
  CHECK(fixed.surfaces.list[0].material.refractive_index == doctest::Approx(bk7.index(500.0)));
}

TEST_CASE("surfaces: bad albedo spectra are refused naming the file and key") {
  test::TempDir dir;
  struct Case {
    const char* material;
    const char* key_path;
    const char* says;
  };
  const Case cases[] = {
      {R"({ "type": "lambertian", "albedo_spectrum": [[600, 0.2], [500, 0.3]] })",
       "surfaces[0].material.albedo_spectrum", "increase strictly"},
      {R"({ "type": "lambertian", "albedo_spectrum": [[500, 0.2], [600, 1.3]] })",
       "surfaces[0].material.albedo_spectrum[1]", "[0, 1]"},
      {R"({ "type": "lambertian", "albedo_spectrum": [[500, -0.1], [600, 0.3]] })",
       "surfaces[0].material.albedo_spectrum[0]", "[0, 1]"},
      {R"({ "type": "lambertian", "albedo_spectrum": [] })", "surfaces[0].material.albedo_spectrum",
       "non-empty"},
      {R"({ "type": "lambertian", "albedo": 0.5, "albedo_spectrum": [[500, 0.2]] })",
       "surfaces[0].material", "exactly one"},
  };
  for (const Case& c : cases) {
    CAPTURE(std::string(c.material));
    test::write_text(dir.path / "bad.json", board_scene(c.material));
    const ConfigError e =
        test::config_error_of([&] { (void)scene::load_scene(dir.path / "bad.json"); });
    CAPTURE(e.message());
    CHECK(e.key_path() == c.key_path);
    CHECK(e.message().find(c.says) != std::string::npos);
    CHECK(std::string(e.what()).find("bad.json") != std::string::npos);
  }
  // Without a projector design no band says which albedo a set sees.
  std::string no_design =
      board_scene(R"({ "type": "lambertian", "albedo_spectrum": [[500, 0.2], [600, 0.3]] })");
  const std::string design_key = std::string("\"design\": \"") + kDesign + "\",";
  no_design.erase(no_design.find(design_key), design_key.size());
  for (const char* band : {R"(, "band": { "min_nm": 610 })", R"(, "band": { "max_nm": 570 })"})
    no_design.erase(no_design.find(band), std::string(band).size());
  test::write_text(dir.path / "nodesign.json", no_design);
  const ConfigError e =
      test::config_error_of([&] { (void)scene::load_scene(dir.path / "nodesign.json"); });
  CHECK(e.key_path() == "surfaces[0].material.albedo_spectrum");
  CHECK(e.message().find("projector.design") != std::string::npos);
}

TEST_CASE("surfaces: spectral extinction behind a glass wall, light and wall per band") {
  test::TempDir dir;
  scene::Scene reference = load(dir, "open.json", wall_scene(""));
  scene::Scene s = load(dir, "both.json", wall_scene(R"("glass": "N-BK7")", true));
  REQUIRE(twin::has_spectral_extinction(s));
  const auto& index = s.surfaces.list[0].material.refractive_index_per_set;
  REQUIRE(index.size() == 2);
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    CAPTURE(std::string(scene::to_string(light)));
    s.simulation.light_transmittance = light;
    reference.simulation.light_transmittance = light;
    const twin::SimulatedFrames a = twin::simulate_frames(s);
    const twin::SimulatedFrames b = twin::simulate_frames(reference);
    std::size_t behind = 0;
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
      const std::size_t j = a.capture.frames[f].set == "red" ? 0 : 1;
      const double sigma = a.capture.pattern_sets[j].material_responses[1].extinction_per_mm;
      const double n = index[j], r = (n - 1.0) * (n - 1.0) / ((n + 1.0) * (n + 1.0));
      const double wall = (1.0 - r) * (1.0 - r);
      float brightest = 0.0f;
      for (float v : b.frames[f].data) brightest = std::max(brightest, v);
      for (int row = 0; row < a.frames[f].height; ++row)
        for (int c = 0; c < a.frames[f].width; ++c) {
          const double lit = b.frames[f].at(row, c);
          if (!(lit > 1e-3 * brightest)) continue;
          const double ratio = a.frames[f].at(row, c) / lit;
          if (row < 3) CHECK(ratio == doctest::Approx(wall).epsilon(1e-5));  // before the slab
          if (row >= 5) {  // behind it: the wall's T and the band's Beer-Lambert
            CHECK(ratio == doctest::Approx(wall * std::exp(-sigma * 2.0)).epsilon(1e-5));
            ++behind;
          }
        }
    }
    CHECK(behind > 50);
  }
}

TEST_CASE("surfaces: per-set surface bases are bit-identical for 1 and 2 threads") {
  test::TempDir dir;
  const scene::Scene s = load(dir, "step.json", board_scene(R"({ "type": "lambertian",
             "albedo_spectrum": [[200, 0.2], [590, 0.2], [600, 0.8], [3000, 0.8]] })"));
  twin::SimulatedFrames one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = twin::simulate_frames(s);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = twin::simulate_frames(s);
  }
  REQUIRE(one.frames.size() == two.frames.size());
  for (std::size_t f = 0; f < one.frames.size(); ++f)
    CHECK(one.frames[f].data == two.frames[f].data);
}
