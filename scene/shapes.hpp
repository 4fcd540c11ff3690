// Procedural density shapes, voxelised with supersampling (each voxel gets the fraction of its
// s^3 sub-samples inside the shape, times the shape's density; contributions of shapes add).
//  - Plane: a translucent slab of given thickness, facing along a volume axis, optionally tilted,
//    optionally bounded to a rectangle, with text glyphs cut out of it ("cut") or made of its
//    material on an otherwise empty slab ("fill": powder letters on clear glass, Gu et al.).
//  - Box: an axis-aligned box of uniform density.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "scene/volume.hpp"

namespace hcsl::scene {

struct Glyphs {
  std::string text;
  std::array<double, 2> center_mm{0.0, 0.0};  // in-plane (u, v) from the plane's centre
  double height_mm = 10.0;                    // height of the 7-dot text box
  double rotation_deg = 0.0;                  // counter-clockwise as seen in the camera frame
  bool flip = false;                          // mirror left-right before rotating
};

struct Plane {
  int normal_axis = 0;       // 0 = x, 1 = y, 2 = z (before tilt)
  double position_mm = 0.0;  // centre coordinate along the normal axis
  double thickness_mm = 1.0;
  double density = 1.0;
  double tilt_deg = 0.0;  // rotation of the normal about tilt_axis
  int tilt_axis = 1;
  std::array<double, 2> size_mm{0.0, 0.0};  // in-plane extent (u, v); 0 = unbounded
  std::string glyph_mode = "cut";           // "cut" or "fill"
  std::vector<Glyphs> glyphs;
};

struct Box {
  std::array<double, 3> min_mm{0, 0, 0};
  std::array<double, 3> max_mm{0, 0, 0};
  double density = 1.0;
};

// In-plane axes for a plane facing `normal_axis`: u and v as seen in the camera frame.
// x-facing: u = +y (frame columns), v = +z (frame rows, downwards); y-facing: u = +x, v = +z;
// z-facing: u = +x, v = +y.

Plane parse_plane(const ConfigNode& node, const std::array<double, 3>& volume_size_mm);
Box parse_box(const ConfigNode& node);

// Adds the shape's density into `grid` (voxel size h, origin at 0).
void add_plane(DenseGrid& grid, double voxel_size_mm, const Plane& plane, int supersampling);
void add_box(DenseGrid& grid, double voxel_size_mm, const Box& box, int supersampling);

}  // namespace hcsl::scene
