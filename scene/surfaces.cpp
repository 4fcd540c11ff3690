#include "scene/surfaces.hpp"

#include <cmath>
#include <cstdio>

#include "core/errors.hpp"
#include "optics/glass.hpp"
#include "scene/mesh_file.hpp"
#include "scene/rig_file.hpp"

namespace hcsl::scene {

namespace fs = std::filesystem;
using geometry::Vec3;

const char* to_string(SurfaceMaterialType t) {
  return t == SurfaceMaterialType::thin_glass ? "thin-glass" : "lambertian";
}

SurfaceMaterialType surface_material_type_from_string(const std::string& text) {
  if (text == "lambertian") return SurfaceMaterialType::lambertian;
  if (text == "thin-glass") return SurfaceMaterialType::thin_glass;
  throw ValueError("surface material '" + text + "': expected 'lambertian' or 'thin-glass'");
}

geometry::TriangleMesh box_mesh(const Vec3& size_mm, const std::vector<std::string>& open_faces) {
  geometry::TriangleMesh mesh;
  const Vec3 h = 0.5 * size_mm;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back((i & 1) ? h.x : -h.x, (i & 2) ? h.y : -h.y, (i & 4) ? h.z : -h.z);
  // Faces as 4 corners counter-clockwise seen from outside (outward normals).
  struct Face {
    const char* name;
    unsigned a, b, c, d;
  };
  const Face faces[6] = {{"-x", 0, 4, 6, 2}, {"+x", 1, 3, 7, 5}, {"-y", 0, 1, 5, 4},
                         {"+y", 2, 6, 7, 3}, {"-z", 0, 2, 3, 1}, {"+z", 4, 5, 7, 6}};
  for (const Face& f : faces) {
    bool open = false;
    for (const auto& o : open_faces) open = open || o == f.name;
    if (open) continue;
    mesh.triangles.emplace_back(f.a, f.b, f.c);
    mesh.triangles.emplace_back(f.a, f.c, f.d);
  }
  return mesh;
}

geometry::TriangleMesh rectangle_mesh(double width_mm, double height_mm) {
  geometry::TriangleMesh mesh;
  const float w = static_cast<float>(0.5 * width_mm), h = static_cast<float>(0.5 * height_mm);
  mesh.vertices = {{-w, -h, 0.0f}, {w, -h, 0.0f}, {w, h, 0.0f}, {-w, h, 0.0f}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

geometry::TriangleMesh transformed(const geometry::TriangleMesh& mesh,
                                   const geometry::RigidTransform& pose, double scale) {
  geometry::TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = glm::vec3(pose.point(scale * Vec3(v)));
  return out;
}

bool has_per_set_optics(const Surfaces& surfaces) {
  for (const auto& s : surfaces.list)
    if (!s.material.albedo_per_set.empty() || !s.material.refractive_index_per_set.empty())
      return true;
  return false;
}

bool has_per_set_glass(const Surfaces& surfaces) {
  for (const auto& s : surfaces.list)
    if (!s.material.refractive_index_per_set.empty()) return true;
  return false;
}

Surfaces surfaces_for_set(const Surfaces& surfaces, std::size_t set) {
  Surfaces out = surfaces;
  for (auto& s : out.list) {
    SurfaceMaterial& m = s.material;
    if (set < m.albedo_per_set.size()) m.albedo = m.albedo_per_set[set];
    if (set < m.refractive_index_per_set.size())
      m.refractive_index = m.refractive_index_per_set[set];
  }
  return out;
}

Surfaces make_surfaces(std::vector<Surface> list) {
  Surfaces s;
  s.list = std::move(list);
  if (s.list.empty()) return s;
  std::vector<geometry::TriangleMesh> meshes;
  meshes.reserve(s.list.size());
  for (const auto& surface : s.list) meshes.push_back(surface.mesh);
  s.scene = std::make_shared<const geometry::TriangleScene>(meshes);
  return s;
}

namespace {

std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

SurfaceMaterial parse_material(const ConfigNode& node) {
  if (!node.is_object()) node.fail("expected a material object with a \"type\"");
  SurfaceMaterial m;
  m.type = surface_material_type_from_string(node.choice("type", {"lambertian", "thin-glass"}));
  if (m.type == SurfaceMaterialType::lambertian) {
    if (node.has("albedo") == node.has("albedo_spectrum"))
      node.fail(
          "give the albedo as exactly one of \"albedo\" (a number in [0, 1]) or "
          "\"albedo_spectrum\" ([[wavelength_nm, albedo], ...], wavelengths increasing)");
    if (node.has("albedo")) {
      m.albedo = node.number_in("albedo", 0.0, 1.0);
      return m;
    }
    const ConfigNode table = node.child("albedo_spectrum");
    if (!table.is_array() || table.elements().empty())
      node.fail_key("albedo_spectrum",
                    "expected a non-empty array of [wavelength_nm, albedo] pairs");
    std::vector<double> nm, value;
    for (const auto& e : table.elements()) {
      const auto v = e.as_numbers(2);
      if (!(std::isfinite(v[0]) && v[0] > 0.0 && std::isfinite(v[1]) && v[1] >= 0.0 && v[1] <= 1.0))
        e.fail(
            "expected [wavelength_nm, albedo] with a positive wavelength and an albedo in "
            "[0, 1], got [" +
            format_number(v[0]) + ", " + format_number(v[1]) + "]");
      nm.push_back(v[0]);
      value.push_back(v[1]);
    }
    try {
      m.albedo_spectrum = optics::make_spectrum(nm, value, "albedo_spectrum");
    } catch (const ValueError& e) {
      node.fail_key("albedo_spectrum", e.what());
    }
    m.albedo = m.albedo_spectrum.at(587.6);
    return m;
  }
  m.thickness_mm = node.number_in("thickness_mm", 0.0, 1e6);
  if (node.has("index") == node.has("glass"))
    node.fail(
        "give the glass's refractive index as exactly one of \"index\" (a number >= 1) or "
        "\"glass\" (a name from optics/glass: N-BK7, SF5, fused-silica)");
  if (node.has("index")) {
    const double n = node.number("index");
    if (!(n >= 1.0) || !std::isfinite(n))
      node.fail_key("index", "a glass's refractive index must be a finite number >= 1, got " +
                                 format_number(n));
    m.refractive_index = n;
    return m;
  }
  try {
    const optics::Glass& glass = optics::glass_by_name(node.string("glass"));
    // The d line (587.6 nm) unless stated; without "wavelength_nm" a projector design gives
    // each set the index at its band's effective wavelength (scene_file.cpp).
    if (!node.has("wavelength_nm")) m.glass = glass.name;
    m.refractive_index = glass.index(node.number_in("wavelength_nm", 200.0, 3000.0, 587.6));
  } catch (const ValueError& e) {
    node.fail_key("glass", e.what());
  }
  return m;
}

std::vector<std::string> string_list(const ConfigNode& node) {
  std::vector<std::string> out;
  for (const auto& e : node.elements()) out.push_back(e.as_string());
  return out;
}

}  // namespace

Surfaces parse_surfaces(const ConfigNode& array, const fs::path& base) {
  if (!array.is_array()) array.fail("expected an array of surface objects");
  std::vector<Surface> list;
  for (const auto& node : array.elements()) {
    if (!node.is_object()) node.fail("expected a surface object");
    Surface s;
    s.name = node.string("name", "surface " + std::to_string(list.size()));
    for (const auto& other : list)
      if (other.name == s.name) node.fail_key("name", "duplicate surface name '" + s.name + "'");
    s.shape = node.choice("shape", {"box", "plane", "mesh"});
    s.material = parse_material(node.child("material"));
    const geometry::RigidTransform pose =
        node.has("pose") ? parse_pose(node.child("pose"), Vec3(0.0)) : geometry::RigidTransform{};
    geometry::TriangleMesh local;
    double scale = 1.0;
    if (s.shape == "box" || s.shape == "plane") {
      const std::size_t n = s.shape == "box" ? 3 : 2;
      const auto size = node.child("size_mm").as_numbers(n);
      for (double v : size)
        if (!(v > 0.0) || !std::isfinite(v))
          node.fail_key("size_mm", "expected " + std::to_string(n) + " positive finite lengths");
      if (s.shape == "box") {
        std::vector<std::string> open;
        if (node.has("open_faces")) {
          open = string_list(node.child("open_faces"));
          for (const auto& o : open)
            if (o != "+x" && o != "-x" && o != "+y" && o != "-y" && o != "+z" && o != "-z")
              node.fail_key("open_faces", "unknown face '" + o +
                                              "': expected \"+x\", \"-x\", \"+y\", \"-y\", "
                                              "\"+z\" or \"-z\"");
          if (open.size() >= 6) node.fail_key("open_faces", "a box needs at least one face");
        }
        local = box_mesh(Vec3(size[0], size[1], size[2]), open);
      } else {
        local = rectangle_mesh(size[0], size[1]);
      }
    } else {
      const std::string file = node.string("file");
      s.shape = file;
      scale = node.number_in("scale", 1e-9, 1e9, 1.0);
      try {
        local = read_mesh_file(base / file);
      } catch (const IoError& e) {
        node.fail_key("file", e.what());
      } catch (const ValueError& e) {
        node.fail_key("file", e.what());
      }
    }
    s.mesh = transformed(local, pose, scale);
    try {
      validate_mesh(s.mesh);  // a huge scale or pose can still collapse float triangles
    } catch (const ValueError& e) {
      node.fail(e.what());
    }
    list.push_back(std::move(s));
  }
  return make_surfaces(std::move(list));
}

int enclosing_surface(const Surfaces& surfaces, const Vec3& point) {
  if (!surfaces.scene) return -1;
  // Three directions in general position (no mesh edge or face of an axis-aligned box is hit
  // edge-on by them).
  const Vec3 directions[3] = {glm::normalize(Vec3(0.5773, 0.6123, 0.5402)),
                              glm::normalize(Vec3(-0.7071, 0.3173, -0.6321)),
                              glm::normalize(Vec3(0.2113, -0.9112, 0.3537))};
  for (int m = 0; m < static_cast<int>(surfaces.list.size()); ++m) {
    bool inside = true;
    for (const Vec3& d : directions) {
      const int n = surfaces.scene->count_crossings(geometry::Ray{point, d}, 0.0, INFINITY, m);
      inside = inside && (n % 2 == 1);
    }
    if (inside) return m;
  }
  return -1;
}

}  // namespace hcsl::scene
