#include "scene/shapes.hpp"

#include <tbb/parallel_for.h>

#include <cmath>
#include <functional>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"

namespace hcsl::scene {
namespace {

using Vec3 = std::array<double, 3>;

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 unit(int axis) {
  Vec3 v{0, 0, 0};
  v[axis] = 1.0;
  return v;
}

// Rodrigues rotation of v about a coordinate axis by angle (radians).
Vec3 rotate_about_axis(const Vec3& v, int axis, double angle) {
  int a = (axis + 1) % 3, b = (axis + 2) % 3;
  Vec3 out = v;
  double c = std::cos(angle), s = std::sin(angle);
  out[a] = c * v[a] - s * v[b];
  out[b] = s * v[a] + c * v[b];
  return out;
}

int axis_from(const ConfigNode& node, const std::string& key, int fallback) {
  static const std::vector<std::string> axes = {"x", "y", "z"};
  std::string name = node.choice(key, axes, axes[fallback]);
  return name[0] - 'x';
}

struct PlaneFrame {
  Vec3 center, normal, u, v;
};

PlaneFrame plane_frame(const Plane& p, const Vec3& volume_size) {
  PlaneFrame f;
  f.center = {volume_size[0] / 2, volume_size[1] / 2, volume_size[2] / 2};
  f.center[p.normal_axis] = p.position_mm;
  static const int u_axis[3] = {1, 0, 0};
  static const int v_axis[3] = {2, 2, 1};
  double angle = p.tilt_deg * M_PI / 180.0;
  f.normal = rotate_about_axis(unit(p.normal_axis), p.tilt_axis, angle);
  f.u = rotate_about_axis(unit(u_axis[p.normal_axis]), p.tilt_axis, angle);
  f.v = rotate_about_axis(unit(v_axis[p.normal_axis]), p.tilt_axis, angle);
  return f;
}

bool glyphs_cover(const std::vector<Glyphs>& glyphs, double u, double v) {
  for (const auto& g : glyphs) {
    double du = u - g.center_mm[0], dv = v - g.center_mm[1];
    // Undo the glyph's rotation (counter-clockwise on screen, where v points down).
    double a = g.rotation_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
    double lu = c * du - s * dv;
    double lv = s * du + c * dv;
    if (g.flip) lu = -lu;
    double dot_mm = g.height_mm / kGlyphRows;
    double width_dots = 6.0 * static_cast<double>(g.text.size()) - 1.0;
    if (text_covers(g.text, lu / dot_mm + width_dots / 2.0, lv / dot_mm + kGlyphRows / 2.0))
      return true;
  }
  return false;
}

template <typename Inside>
void voxelise(DenseGrid& grid, double h, int s, double density, const Inside& inside,
              const std::function<bool(const Vec3&)>& may_touch) {
  const double inv = 1.0 / (static_cast<double>(s) * s * s);
  tbb::parallel_for(0, grid.size[2], [&](int k) {
    for (int j = 0; j < grid.size[1]; ++j)
      for (int i = 0; i < grid.size[0]; ++i) {
        Vec3 centre{(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h};
        if (!may_touch(centre)) continue;
        int count = 0;
        for (int a = 0; a < s; ++a)
          for (int b = 0; b < s; ++b)
            for (int c = 0; c < s; ++c) {
              Vec3 p{(i + (a + 0.5) / s) * h, (j + (b + 0.5) / s) * h, (k + (c + 0.5) / s) * h};
              count += inside(p);
            }
        if (count) grid.at(i, j, k) += static_cast<float>(density * count * inv);
      }
  });
}

}  // namespace

Plane parse_plane(const ConfigNode& node, const std::array<double, 3>& volume_size_mm) {
  Plane p;
  p.normal_axis = axis_from(node, "normal_axis", 0);
  p.position_mm = node.number("position_mm", volume_size_mm[p.normal_axis] / 2);
  p.thickness_mm = node.number_in("thickness_mm", 0.0, 1e9);
  p.density = node.number_in("density", 0.0, 1e12, 1.0);
  p.tilt_deg = node.number_in("tilt_deg", -360.0, 360.0, 0.0);
  p.tilt_axis = axis_from(node, "tilt_axis", p.normal_axis == 1 ? 0 : 1);
  if (auto size = node.optional_child("size_mm")) {
    auto v = size->as_numbers(2);
    if (v[0] < 0 || v[1] < 0) size->fail("expected two non-negative sizes [u, v]");
    p.size_mm = {v[0], v[1]};
  }
  p.glyph_mode = node.choice("glyph_mode", {"cut", "fill"}, "cut");
  if (auto glyphs = node.optional_child("glyphs")) {
    for (const auto& g : glyphs->elements()) {
      Glyphs glyph;
      glyph.text = g.string("text");
      for (char c : glyph.text)
        if (!font_has_glyph(c))
          g.fail_key("text", std::string("the built-in font has no glyph for '") + c +
                                 "' (it has A-Z, 0-9, space and - . , : / + = ( ) ! ?)");
      if (auto center = g.optional_child("center_mm")) {
        auto v = center->as_numbers(2);
        glyph.center_mm = {v[0], v[1]};
      }
      glyph.height_mm = g.number_in("height_mm", 1e-9, 1e9);
      glyph.rotation_deg = g.number("rotation_deg", 0.0);
      glyph.flip = g.boolean("flip", false);
      p.glyphs.push_back(glyph);
    }
  }
  if (p.glyph_mode == "fill" && p.glyphs.empty())
    node.fail_key("glyph_mode", "\"fill\" needs glyphs (the slab holds material only in them)");
  return p;
}

Box parse_box(const ConfigNode& node) {
  Box b;
  auto lo = node.child("min_mm").as_numbers(3);
  auto hi = node.child("max_mm").as_numbers(3);
  for (int a = 0; a < 3; ++a) {
    b.min_mm[a] = lo[a];
    b.max_mm[a] = hi[a];
    if (hi[a] < lo[a]) node.fail_key("max_mm", "every entry must be >= the one in min_mm");
  }
  b.density = node.number_in("density", 0.0, 1e12, 1.0);
  return b;
}

void add_plane(DenseGrid& grid, double h, const Plane& plane, int s) {
  Vec3 size{grid.size[0] * h, grid.size[1] * h, grid.size[2] * h};
  PlaneFrame f = plane_frame(plane, size);
  const double half = plane.thickness_mm / 2.0;
  const double reach = half + h * std::sqrt(3.0) / 2.0;
  auto inside = [&](const Vec3& p) {
    Vec3 d{p[0] - f.center[0], p[1] - f.center[1], p[2] - f.center[2]};
    if (std::fabs(dot(d, f.normal)) > half) return false;
    double u = dot(d, f.u), v = dot(d, f.v);
    if (plane.size_mm[0] > 0 && std::fabs(u) > plane.size_mm[0] / 2) return false;
    if (plane.size_mm[1] > 0 && std::fabs(v) > plane.size_mm[1] / 2) return false;
    if (plane.glyphs.empty()) return true;
    bool covered = glyphs_cover(plane.glyphs, u, v);
    return plane.glyph_mode == "cut" ? !covered : covered;
  };
  auto may_touch = [&](const Vec3& c) {
    Vec3 d{c[0] - f.center[0], c[1] - f.center[1], c[2] - f.center[2]};
    return std::fabs(dot(d, f.normal)) <= reach;
  };
  voxelise(grid, h, s, plane.density, inside, may_touch);
}

void add_box(DenseGrid& grid, double h, const Box& box, int s) {
  auto inside = [&](const Vec3& p) {
    for (int a = 0; a < 3; ++a)
      if (p[a] < box.min_mm[a] || p[a] >= box.max_mm[a]) return false;
    return true;
  };
  auto may_touch = [&](const Vec3& c) {
    for (int a = 0; a < 3; ++a)
      if (c[a] + h < box.min_mm[a] || c[a] - h > box.max_mm[a]) return false;
    return true;
  };
  voxelise(grid, h, s, box.density, inside, may_touch);
}

}  // namespace hcsl::scene
