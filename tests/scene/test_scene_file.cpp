// Scene files: the shipped thesis scenes have the structure the thesis describes; overrides and
// grids loaded from .vdb behave as documented; errors name file, line and key.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "scene/vdb_io.hpp"

namespace scene = hcsl::scene;
namespace fs = std::filesystem;

namespace {
const fs::path kScenes = fs::path(HCSL_SOURCE_DIR) / "scenes";

double scattering_volume(const scene::Scene& s) {
  double sum = 0.0;
  double h3 = std::pow(s.volume.voxel_size_mm, 3);
  for (const auto& m : s.volume.materials)
    for (float v : m.density.values) sum += v * h3;
  return sum;
}
}  // namespace

TEST_CASE("scene file: the thesis 32^3 target has two sparse planes with a C cut in each") {
  auto s = scene::load_scene(kScenes / "thesis/bw-two-planes-32.json");
  CHECK(s.volume.voxels == std::array<int, 3>{32, 32, 32});
  REQUIRE(s.volume.materials.size() == 1);
  CHECK(s.volume.materials[0].material.name == "paper");
  CHECK(s.projector.stripes == 32);
  REQUIRE(s.projector.pattern_sets.size() == 1);
  CHECK(s.projector.pattern_sets[0].codes.size() == 24);
  const auto& d = s.volume.materials[0].density;
  // Every line of sight crosses at most the two planes: x = 10 and x = 21 only.
  int rows_with_both = 0;
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j) {
      int nonzero = 0;
      for (int i = 0; i < 32; ++i)
        if (d.at(i, j, k) > 0.0f) {
          CHECK((i == 10 || i == 21));
          ++nonzero;
        }
      rows_with_both += nonzero == 2;
    }
  CHECK(rows_with_both > 400);
  // Two 28 x 28 x 1 mm planes minus two C's of 14 dots of (20/7 mm)^2.
  double expected = 2.0 * (28.0 * 28.0 - 14.0 * (20.0 / 7.0) * (20.0 / 7.0)) * 1.0;
  CHECK(scattering_volume(s) == doctest::Approx(expected).epsilon(0.01));
}

TEST_CASE("scene file: the 128^3 target is the same object at 4x the resolution") {
  auto coarse = scene::load_scene(kScenes / "thesis/bw-two-planes-32.json");
  auto fine = scene::load_scene(kScenes / "thesis/bw-two-planes-128.json");
  CHECK(fine.volume.voxels == std::array<int, 3>{128, 128, 128});
  CHECK(fine.projector.stripes == 128);
  CHECK(fine.projector.pattern_sets[0].codes.size() == 64);
  CHECK(scattering_volume(fine) == doctest::Approx(scattering_volume(coarse)).epsilon(0.01));
}

TEST_CASE("scene file: Gu et al.'s slabs hold material only in the letters") {
  auto s = scene::load_scene(kScenes / "gu2008/ec-cv-slabs.json");
  // Letters C, V (front) and E, C (back): their dots of (14/7 mm)^2, 1 mm thick.
  double dots = 0;
  for (char c : std::string("CVEC"))
    for (int r = 0; r < hcsl::kGlyphRows; ++r)
      for (int col = 0; col < hcsl::kGlyphColumns; ++col) dots += hcsl::glyph_dot(c, col, r);
  CHECK(scattering_volume(s) == doctest::Approx(dots * 2.0 * 2.0 * 1.0).epsilon(0.01));
}

TEST_CASE("scene file: overrides for noise, attenuation and seed") {
  auto path = kScenes / "thesis/bw-two-planes-32.json";
  auto base = scene::load_scene(path);
  CHECK(base.camera.noise);
  CHECK(base.simulation.attenuation);
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  o.seed = 1234;
  auto changed = scene::load_scene(path, o);
  CHECK_FALSE(changed.camera.noise);
  CHECK_FALSE(changed.simulation.attenuation);
  CHECK(changed.simulation.seed == 1234);
  // Pattern sets without their own seed draw their codes from the simulation seed.
  CHECK(changed.projector.pattern_sets[0].codes != base.projector.pattern_sets[0].codes);
  CHECK(scene::load_scene(path).projector.pattern_sets[0].codes ==
        base.projector.pattern_sets[0].codes);
}

TEST_CASE("scene file: a density loaded from .vdb equals the grid written") {
  auto dir = fs::temp_directory_path() / "hcsl-test-scene-vdb";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto original = scene::load_scene(kScenes / "thesis/bw-two-planes-32.json");
  scene::write_vdb(dir / "planes.vdb", {{"paper", &original.volume.materials[0].density}}, 1.0);
  std::ofstream(dir / "scene.json") << R"({
    "version": 1,
    "volume": { "voxels": [32, 32, 32], "voxel_size_mm": 1.0,
      "materials": [ { "name": "paper", "scattering_per_mm": 0.06,
                       "density": { "vdb": "planes.vdb" } } ] },
    "projector": { "stripes": 32, "pattern_sets": [ { "patterns": 3 } ] }
  })";
  auto loaded = scene::load_scene(dir / "scene.json");
  CHECK(loaded.volume.materials[0].density.values == original.volume.materials[0].density.values);
  CHECK(loaded.name == "scene");
  fs::remove_all(dir);
}

TEST_CASE("scene file: errors name the file, the line and the key path") {
  auto dir = fs::temp_directory_path() / "hcsl-test-scene-errors";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "bad.json")
      << "{\n  \"version\": 1,\n  \"volume\": {\n    \"voxels\": [8, 8],\n"
         "    \"voxel_size_mm\": 1 }\n}\n";
  CHECK_THROWS_WITH_AS(scene::load_scene(dir / "bad.json"),
                       (dir / "bad.json")
                           .string()
                           .append(":4: volume.voxels: expected an array of 3 "
                                   "integers, got 2 elements")
                           .c_str(),
                       hcsl::ConfigError);
  CHECK_THROWS_AS(scene::load_scene(dir / "missing.json"), hcsl::IoError);
  fs::remove_all(dir);
}
