// The instrument's geometry as a whole: where the volume, the camera and the projector are.
//
// The aligned-orthographic layout of capture format v1 (Gu et al. 2008) is one rig: volume at
// the identity pose, an orthographic camera looking along +x from the x = 0 side (image
// columns along +y, rows along +z, one superpixel per voxel row), a collimated projector
// whose light travels along +z with N stripes of pitch nx h / N across x. aligned_rig() builds
// it; aligned_layout() recognises it in any rig (so a rig that is the aligned one, however it
// was written, can use the aligned fast paths).
#pragma once

#include <array>
#include <optional>

#include "geometry/camera.hpp"
#include "geometry/projector.hpp"
#include "geometry/voxel_grid.hpp"

namespace hcsl::geometry {

struct Rig {
  VolumePlacement volume;
  CameraGeometry camera;
  ProjectorGeometry projector;
};

// `collection_solid_angle_sr`: the orthographic camera's lens (sets the radiometry).
Rig aligned_rig(const std::array<int, 3>& voxels, double voxel_size_mm, int stripes, int binning,
                double collection_solid_angle_sr);

// True when the rig is the aligned layout for its volume, stripe count and binning (up to
// where the camera and projector sit along their own axes, which changes nothing): poses,
// pixel pitch, principal point, stripe pitch and placement within `tolerance` (relative).
bool is_aligned_layout(const Rig& rig, double tolerance = 1e-9);

}  // namespace hcsl::geometry
