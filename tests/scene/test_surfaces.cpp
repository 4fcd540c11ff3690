// The "surfaces" key of scene files (scene/surfaces.hpp, scene/mesh_file.hpp): analytic boxes
// and planes, OBJ and PLY meshes read with assimp, glass from optics/glass, and the bad input
// of issue 12: a missing or malformed mesh file, NaN vertices, zero-area triangles, a glass
// index below 1, a surface that encloses the camera. Every error names the file and the key.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "optics/glass.hpp"
#include "scene/mesh_file.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

// A small ray-march scene (8^3 voxels of 1 mm, aligned rig) with `surfaces` spliced in.
std::string scene_text(const std::string& surfaces) {
  return R"({
  "version": 1,
  "volume": { "voxels": [8, 8, 8], "voxel_size_mm": 1,
    "materials": [ { "name": "m", "scattering_per_mm": 0.1,
      "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 4,
                                 "thickness_mm": 1, "size_mm": [6, 6] } ] } } ] },
  "projector": { "stripes": 8, "pattern_sets": [ { "name": "w", "patterns": 2 } ] },
  "camera": { "noise": false },
  "simulation": { "integrator": "ray-march" },
  "surfaces": )" +
         surfaces + "\n}\n";
}

double total_area(const geometry::TriangleMesh& m) {
  double a = 0.0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 p(m.vertices[t.x]), q(m.vertices[t.y]), r(m.vertices[t.z]);
    a += 0.5 * glm::length(glm::cross(q - p, r - p));
  }
  return a;
}

const char* kQuadObj = "v 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\nf 1 2 3 4\n";
const char* kQuadPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n2 0 0\n2 3 0\n0 3 0\n4 0 1 2 3\n";

}  // namespace

TEST_CASE("scene surfaces: boxes, planes, OBJ and PLY meshes become world triangles") {
  test::TempDir dir;
  test::write_text(dir.path / "quad.obj", kQuadObj);
  test::write_text(dir.path / "quad.ply", kQuadPly);
  test::write_text(dir.path / "s.json", scene_text(R"([
    { "name": "tank", "shape": "box", "size_mm": [6, 20, 20], "open_faces": ["+z"],
      "pose": { "position_mm": [4, 4, 4] },
      "material": { "type": "thin-glass", "thickness_mm": 2, "glass": "N-BK7" } },
    { "name": "board", "shape": "plane", "size_mm": [50, 40],
      "pose": { "position_mm": [30, 4, 4], "rotation_axis": [0, 1, 0], "rotation_deg": 90 },
      "material": { "type": "lambertian", "albedo": 0.9 } },
    { "name": "obj", "shape": "mesh", "file": "quad.obj", "scale": 10,
      "pose": { "position_mm": [0, 0, 40] }, "material": { "type": "lambertian", "albedo": 0.5 } },
    { "name": "ply", "shape": "mesh", "file": "quad.ply",
      "pose": { "position_mm": [0, 0, 50] }, "material": { "type": "lambertian", "albedo": 0.5 } }
  ])"));
  const scene::Scene s = scene::load_scene(dir.path / "s.json");
  REQUIRE(s.surfaces.list.size() == 4);
  REQUIRE(s.surfaces.scene);
  CHECK(s.surfaces.list[0].mesh.triangles.size() == 10);  // 5 faces, the lid left open
  CHECK(total_area(s.surfaces.list[0].mesh) == doctest::Approx(2 * 400.0 + 3 * 120.0));
  CHECK(s.surfaces.list[0].material.type == scene::SurfaceMaterialType::thin_glass);
  CHECK(s.surfaces.list[0].material.refractive_index ==
        doctest::Approx(optics::glass_by_name("N-BK7").index(587.6)));
  CHECK(s.surfaces.list[0].material.refractive_index == doctest::Approx(1.5168).epsilon(1e-4));
  CHECK(total_area(s.surfaces.list[1].mesh) == doctest::Approx(2000.0));
  // The board's normal (local z) turned 90 deg about y: along world x.
  const auto hit = s.surfaces.scene->intersect({glm::dvec3(0, 4, 4), glm::dvec3(1, 0, 0)}, 0, 1e9);
  REQUIRE(hit.hit());
  CHECK(hit.mesh == 0);  // the tank's -x wall at x = 1
  CHECK(hit.t == doctest::Approx(1.0).epsilon(1e-6));
  const auto board_hit =
      s.surfaces.scene->intersect({glm::dvec3(15, 4, 4), glm::dvec3(1, 0, 0)}, 0, 1e9);
  CHECK(board_hit.mesh == 1);
  CHECK(board_hit.t == doctest::Approx(15.0).epsilon(1e-6));
  CHECK(std::abs(board_hit.normal.x) == doctest::Approx(1.0).epsilon(1e-6));
  CHECK(total_area(s.surfaces.list[2].mesh) == doctest::Approx(600.0));  // 2 x 3 scaled by 10
  CHECK(total_area(s.surfaces.list[3].mesh) == doctest::Approx(6.0));
  CHECK(s.surfaces.list[3].mesh.vertices[0].z == doctest::Approx(50.0));
  CHECK(s.surfaces.list[2].shape == "quad.obj");
  // No surfaces: nothing built.
  test::write_text(dir.path / "none.json", scene_text("[]"));
  CHECK(scene::load_scene(dir.path / "none.json").surfaces.empty());
  CHECK_FALSE(scene::load_scene(dir.path / "none.json").surfaces.scene);
}

TEST_CASE("scene surfaces: bad input names the file and the key") {
  test::TempDir dir;
  const fs::path file = dir.path / "s.json";
  auto error_of = [&](const std::string& surfaces) {
    test::write_text(file, scene_text(surfaces));
    return std::string(test::config_error_of([&] { scene::load_scene(file); }).what());
  };
  const std::string board = R"("material": { "type": "lambertian", "albedo": 0.5 })";
  auto mesh = [&](const std::string& name) {
    return R"([ { "name": "m", "shape": "mesh", "file": ")" + name + R"(", )" + board + " } ]";
  };
  // Missing mesh file.
  std::string e = error_of(mesh("nowhere.obj"));
  CHECK(e.find(file.string()) == 0);
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  CHECK(e.find("nowhere.obj") != std::string::npos);
  CHECK(e.find("no such file") != std::string::npos);
  // Malformed: not a mesh at all, and a face indexing a vertex that does not exist.
  test::write_text(dir.path / "junk.ply", "this is not a ply file\n");
  e = error_of(mesh("junk.ply"));
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  CHECK(e.find("cannot read the mesh") != std::string::npos);
  test::write_text(dir.path / "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  e = error_of(mesh("bad_index.obj"));
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  test::write_text(dir.path / "empty.obj", "# nothing\n");
  e = error_of(mesh("empty.obj"));
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  // NaN vertex (PLY carries it as a float).
  test::write_text(dir.path / "nan.ply",
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                   "end_header\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
  e = error_of(mesh("nan.ply"));
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  CHECK(e.find("not finite") != std::string::npos);
  // Zero-area triangle (collinear vertices).
  test::write_text(dir.path / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
  e = error_of(mesh("flat.obj"));
  CHECK(e.find("surfaces[0].file") != std::string::npos);
  CHECK(e.find("triangle 0 has zero area") != std::string::npos);
  // Glass index below 1, and an unknown glass.
  e = error_of(R"([ { "shape": "plane", "size_mm": [5, 5],
                      "material": { "type": "thin-glass", "thickness_mm": 1, "index": 0.8 } } ])");
  CHECK(e.find("surfaces[0].material.index") != std::string::npos);
  CHECK(e.find(">= 1") != std::string::npos);
  e = error_of(R"([ { "shape": "plane", "size_mm": [5, 5],
                      "material": { "type": "thin-glass", "thickness_mm": 1, "glass": "unobtainium" } } ])");
  CHECK(e.find("surfaces[0].material.glass") != std::string::npos);
  // A box around the camera (the aligned camera sits on the volume's x = 0 side).
  e = error_of(R"([ { "name": "hood", "shape": "box", "size_mm": [400, 400, 400], )" + board +
               " } ]");
  CHECK(e.find("surfaces[0]") != std::string::npos);
  CHECK(e.find("encloses the camera") != std::string::npos);
  // ... but with a face open it does not enclose it.
  test::write_text(file, scene_text(R"([ { "shape": "box", "size_mm": [400, 400, 400],
      "open_faces": ["-x"], )" + board +
                                    " } ]"));
  CHECK_NOTHROW(scene::load_scene(file));
  // Zero size, unknown face, unknown key, the aligned integrator.
  e = error_of(R"([ { "shape": "box", "size_mm": [1, 0, 1], )" + board + " } ]");
  CHECK(e.find("surfaces[0].size_mm") != std::string::npos);
  e = error_of(R"([ { "shape": "box", "size_mm": [1, 1, 1], "open_faces": ["top"], )" + board +
               " } ]");
  CHECK(e.find("surfaces[0].open_faces") != std::string::npos);
  e = error_of(R"([ { "shape": "plane", "size_mm": [1, 1], "colour": 3, )" + board + " } ]");
  CHECK(e.find("colour") != std::string::npos);
  std::string aligned = scene_text(R"([ { "shape": "plane", "size_mm": [1, 1], )" + board + " } ]");
  aligned.replace(aligned.find("\"ray-march\""), 11, "\"aligned\"");
  test::write_text(file, aligned);
  CHECK(std::string(test::config_error_of([&] { scene::load_scene(file); }).what())
            .find("ray-march") != std::string::npos);
}
