// The small perspective rig of the light-transport and footprint tests: a 12 x 10 x 8 volume of
// 1 mm voxels, turned 10 deg about y and centred at the origin; a pinhole camera 100 mm away
// along -x (24 x 20 px); a divergent projector of 16 stripes 45 deg above, Dove angle 20 deg.
#pragma once

#include "geometry/pose.hpp"
#include "geometry/rig.hpp"

namespace hcsl::test {

inline geometry::Rig small_perspective_rig() {
  geometry::Rig rig;
  rig.volume.voxels = {12, 10, 8};
  rig.volume.voxel_size_mm = 1.0;
  rig.volume.pose.rotation = geometry::axis_angle_rotation({0, 1, 0}, 10.0);
  rig.volume.pose.translation = -(rig.volume.pose.rotation * geometry::Vec3(6.0, 5.0, 4.0));
  rig.camera.projection = geometry::CameraProjection::pinhole;
  rig.camera.width_px = 24;
  rig.camera.height_px = 20;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 170.0;
  rig.camera.pose = geometry::look_at({-100, 0, 0}, {0, 0, 0}, {0, 0, -1});
  rig.projector.model = geometry::StripeModel::divergent;
  rig.projector.stripes = 16;
  rig.projector.throw_distance_mm = 100.0;
  rig.projector.stripe_pitch_mm = 1.2;
  rig.projector.dove_angle_deg = 20.0;
  rig.projector.pose = geometry::look_at({-70.71, 0, -70.71}, {0, 0, 0}, {0, 1, 0});
  return rig;
}

}  // namespace hcsl::test
