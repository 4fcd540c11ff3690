// The instrument geometry keys of a scene file: the shipped bench scenes read as their comments
// say, every pose form gives the same rig, and bad geometry gives one error naming the key.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

namespace {

const std::string kScenes = std::string(HCSL_SOURCE_DIR) + "/scenes/";

// The 32^3 thesis scene with `insert` placed after the projector's "stripes" line (projector
// keys) or in place of the camera's first key line (camera keys).
std::string thesis_with(const std::string& projector_keys, const std::string& camera_keys = "",
                        const std::string& integrator = "ray-march") {
  std::string text = read_text_file(kScenes + "thesis/bw-two-planes-32.json");
  auto put = [&](const std::string& anchor, const std::string& insert) {
    const auto at = text.find(anchor);
    REQUIRE(at != std::string::npos);
    text.insert(at + anchor.size(), insert);
  };
  put("\"stripes\": 32,", projector_keys);
  put("\"camera\": {", camera_keys);
  const std::string from = "\"integrator\": \"aligned\"";
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), "\"integrator\": \"" + integrator + "\"");
  return text;
}

ConfigError error_of_scene(const std::string& text) {
  test::TempDir dir;
  test::write_text(dir.path / "scene.json", text);
  return test::config_error_of([&] { (void)scene::load_scene(dir.path / "scene.json"); });
}

}  // namespace

TEST_CASE("rig file: the perspective bench scene is the rig its comments describe") {
  scene::Scene s = scene::load_scene(kScenes + "bench/perspective-two-planes-128.json");
  CHECK(!s.aligned_layout);
  CHECK(s.simulation.integrator == scene::Integrator::ray_march);
  const auto& rig = s.rig;
  // The volume's centre sits at the origin, turned 10 deg about world y.
  const Vec3 centre = rig.volume.to_world(Vec3(64, 64, 64) * 0.25);
  CHECK(glm::length(centre) < 1e-9);
  CHECK(std::acos(rig.volume.pose.rotation[0][0]) * 180.0 / M_PI == doctest::Approx(10.0));
  // 300 mm from the camera, looking along +x.
  CHECK(rig.camera.projection == g::CameraProjection::pinhole);
  CHECK(glm::length(rig.camera.pose.translation - centre) == doctest::Approx(300.0));
  CHECK(glm::length(rig.camera.ray(128.0, 128.0).direction - Vec3(1, 0, 0)) < 1e-12);
  // The projector's light reaches the centre at 45 deg elevation.
  const Vec3 light = rig.projector.light_direction(centre);
  CHECK(std::asin(light.z) * 180.0 / M_PI == doctest::Approx(45.0));
  CHECK(rig.projector.model == g::StripeModel::divergent);
  CHECK(rig.projector.relative_irradiance(centre) == doctest::Approx(1.0));
}

TEST_CASE("rig file: the Dove 45 bench scene turns the stripe index onto +y") {
  scene::Scene s = scene::load_scene(kScenes + "bench/dove-45-32.json");
  CHECK(!s.aligned_layout);
  const auto& p = s.rig.projector;
  CHECK(p.dove_angle_deg == 45.0);
  CHECK(*p.stripe_coordinate(Vec3(3.5, 20.5, 7.0)) == doctest::Approx(20.5));
  CHECK(glm::length(s.rig.camera.ray(64.0, 64.0).direction - Vec3(0, 1, 0)) < 1e-12);
}

TEST_CASE("rig file: the three pose forms give the same pose") {
  const std::string look =
      R"("geometry": { "pose": { "position_mm": [16, 16, -50], "look_at_mm": [16, 16, 0], "up": [0, -1, 0] } },)";
  const std::string rows =
      R"("geometry": { "pose": { "position_mm": [16, 16, -50], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]] } },)";
  const std::string axis =
      R"("geometry": { "pose": { "position_mm": [16, 16, -50], "rotation_axis": [0, 0, 1], "rotation_deg": 0 } },)";
  test::TempDir dir;
  std::vector<g::RigidTransform> poses;
  for (const auto& keys : {look, rows, axis}) {
    test::write_text(dir.path / "scene.json", thesis_with(keys, "", "aligned"));
    scene::Scene s = scene::load_scene(dir.path / "scene.json");
    // The aligned projector moved back along its own axis: still the aligned layout.
    CHECK(s.aligned_layout);
    poses.push_back(s.rig.projector.pose);
  }
  for (const auto& p : poses) {
    CHECK(glm::length(p.translation - poses[0].translation) < 1e-12);
    for (int c = 0; c < 3; ++c) CHECK(glm::length(p.rotation[c] - poses[0].rotation[c]) < 1e-12);
  }
}

TEST_CASE("rig file: bad geometry gives one error naming the key") {
  auto e = error_of_scene(thesis_with(
      R"("geometry": { "pose": { "rotation": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]] } },)"));
  CHECK(e.key_path() == "projector.geometry.pose.rotation");
  CHECK(std::string(e.message()).find("not orthonormal") != std::string::npos);
  e = error_of_scene(thesis_with(
      R"("geometry": { "pose": { "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]] } },)"));
  CHECK(std::string(e.message()).find("reflection") != std::string::npos);
  e = error_of_scene(thesis_with(R"("geometry": { "stripe_pitch_mm": 0 },)"));
  CHECK(e.key_path() == "projector.geometry.stripe_pitch_mm");
  e = error_of_scene(thesis_with(R"("geometry": { "model": "divergent" },)"));
  CHECK(std::string(e.message()).find("throw_distance_mm") != std::string::npos);
  e = error_of_scene(thesis_with(
      "",
      R"("model": "pinhole", "width_px": 64, "height_px": 64, "focal_length_mm": 25, "pixel_pitch_um": 10, "pose": { "position_mm": [-1e999, 0, 0], "look_at_mm": [0, 0, 0] },)"));
  // JSON has no NaN or infinity: an overflowing number is refused where it is parsed.
  CHECK(std::string(e.what()).find("number overflow") != std::string::npos);
  e = error_of_scene(thesis_with(
      "",
      R"("model": "pinhole", "width_px": 64, "height_px": 64, "focal_length_mm": 25, "pixel_pitch_um": 10, "pose": { "position_mm": [0, 0, 0], "look_at_mm": [0, 0, 0] },)"));
  CHECK(e.key_path() == "camera.pose.look_at_mm");
  e = error_of_scene(thesis_with(
      "",
      R"("model": "pinhole", "width_px": 64, "height_px": 62, "focal_length_mm": 25, "pixel_pitch_um": 10,)"));
  CHECK(std::string(e.message()).find("binning") != std::string::npos);
  // A rig off the aligned layout with the aligned integrator.
  e = error_of_scene(thesis_with(R"("geometry": { "dove_angle_deg": 30 },)", "", "aligned"));
  CHECK(e.key_path() == "simulation.integrator");
  CHECK(std::string(e.message()).find("ray-march") != std::string::npos);
  // A typo in a geometry key.
  e = error_of_scene(thesis_with(R"("geometry": { "stripe_pich_mm": 1 },)"));
  CHECK(std::string(e.message()).find("stripe_pitch_mm") != std::string::npos);
}
