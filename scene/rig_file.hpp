// The instrument geometry keys of a scene file (docs/scene-format.md, "Geometry"): the
// volume's pose, the camera's model, intrinsics and pose, the projector's stripe model and
// pose. Every part that a scene does not state is the aligned layout's (geometry/rig.hpp), so a
// scene without these keys is the aligned rig. Only parses: the models live in geometry/.
//
// A pose is an object:
//   {"position_mm": [x, y, z], "look_at_mm": [x, y, z], "up": [x, y, z]}     (camera convention)
//   {"position_mm": [...], "rotation": [[r00, r01, r02], [...], [...]]}      (rows, world <- local)
//   {"position_mm": [...], "rotation_axis": [x, y, z], "rotation_deg": a}
// For the volume, "centre_mm" may replace "position_mm" (the world position of the grid's
// centre instead of the corner of voxel (0, 0, 0)); its rotation is then about that centre.
#pragma once

#include <optional>

#include "core/config.hpp"
#include "geometry/rig.hpp"
#include "optics/camera.hpp"

namespace hcsl::scene {

struct RigInput {
  std::array<int, 3> voxels{0, 0, 0};
  double voxel_size_mm = 1.0;
  int stripes = 0;
  const optics::CameraModel* camera = nullptr;  // binning and collection solid angle
  bool design_sets_dove_angle = false;          // a projector design's Dove prism sets it (later)
};

// Reads volume.pose, the camera's geometry keys and projector.geometry from `root`; validates
// the result (errors name the key).
geometry::Rig parse_rig(const ConfigNode& root, const RigInput& input);

// A pose object (see above); `centre_offset_mm` is the local point "centre_mm" refers to.
geometry::RigidTransform parse_pose(const ConfigNode& node, const geometry::Vec3& centre_offset_mm);

}  // namespace hcsl::scene
