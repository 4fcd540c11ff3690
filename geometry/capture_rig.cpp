#include "geometry/capture_rig.hpp"

#include "core/capture_geometry.hpp"
#include "core/errors.hpp"

namespace hcsl::geometry {

namespace {

Vec3 vec(const Vec3d& v) {
  return Vec3(v[0], v[1], v[2]);
}
Vec3d arr(const Vec3& v) {
  return {v.x, v.y, v.z};
}

}  // namespace

Rig rig_from_capture(const CaptureGeometry& g, int stripes, double collection_solid_angle_sr) {
  const CalibratedGeometry c =
      g.calibrated ? *g.calibrated : calibrated_from_aligned(g, stripes, collection_solid_angle_sr);
  Rig rig;
  rig.volume.voxels = g.volume_voxels;
  rig.volume.voxel_size_mm = g.voxel_size_mm;
  rig.volume.pose = RigidTransform{from_rows(c.volume.rotation), vec(c.volume.origin_mm)};
  auto& cam = rig.camera;
  cam.projection = c.camera.model == CalibratedCameraModel::pinhole
                       ? CameraProjection::pinhole
                       : CameraProjection::orthographic;
  cam.width_px = g.frame_width_px;
  cam.height_px = g.frame_height_px;
  cam.binning = g.binning;
  cam.focal_length_mm = c.camera.focal_length_mm;
  cam.pixel_pitch_um = c.camera.pixel_pitch_um;
  cam.f_number = c.camera.f_number;
  if (c.camera.principal_point_px)
    cam.principal_point_px =
        glm::dvec2((*c.camera.principal_point_px)[0], (*c.camera.principal_point_px)[1]);
  cam.radial_k1 = c.camera.radial_k1;
  cam.radial_k2 = c.camera.radial_k2;
  cam.pixel_pitch_at_object_um = c.camera.pixel_pitch_at_object_um;
  cam.collection_solid_angle_sr = c.camera.collection_solid_angle_sr;
  cam.pose = RigidTransform{from_rows(c.camera.rotation), vec(c.camera.position_mm)};
  auto& p = rig.projector;
  p.model = c.projector.model == CalibratedProjectorModel::divergent ? StripeModel::divergent
                                                                     : StripeModel::collimated;
  p.stripes = c.projector.stripes;
  p.stripe_pitch_mm = c.projector.stripe_pitch_mm;
  p.throw_distance_mm = c.projector.throw_distance_mm;
  p.stripe_length_mm = c.projector.stripe_length_mm;
  p.dove_angle_deg = c.projector.dove_angle_deg;
  p.pose = RigidTransform{from_rows(c.projector.rotation), vec(c.projector.position_mm)};
  return rig;
}

CaptureGeometry capture_geometry_from_rig(const Rig& rig) {
  CaptureGeometry g;
  g.model = "calibrated";
  g.volume_voxels = rig.volume.voxels;
  g.voxel_size_mm = rig.volume.voxel_size_mm;
  g.binning = rig.camera.binning;
  g.frame_width_px = rig.camera.width_px;
  g.frame_height_px = rig.camera.height_px;
  CalibratedGeometry c;
  c.volume.origin_mm = arr(rig.volume.pose.translation);
  c.volume.rotation = to_rows(rig.volume.pose.rotation);
  const auto& cam = rig.camera;
  if (cam.projection == CameraProjection::pinhole) {
    c.camera.model = CalibratedCameraModel::pinhole;
    c.camera.focal_length_mm = cam.focal_length_mm;
    c.camera.pixel_pitch_um = cam.pixel_pitch_um;
    c.camera.f_number = cam.f_number;
    c.camera.radial_k1 = cam.radial_k1;
    c.camera.radial_k2 = cam.radial_k2;
  } else {
    c.camera.model = CalibratedCameraModel::orthographic;
    c.camera.pixel_pitch_at_object_um = cam.pixel_pitch_at_object_um;
    c.camera.collection_solid_angle_sr = cam.collection_solid_angle_sr;
  }
  if (cam.principal_point_px)
    c.camera.principal_point_px =
        std::array<double, 2>{cam.principal_point_px->x, cam.principal_point_px->y};
  c.camera.position_mm = arr(cam.pose.translation);
  c.camera.rotation = to_rows(cam.pose.rotation);
  const auto& p = rig.projector;
  c.projector.model = p.model == StripeModel::divergent ? CalibratedProjectorModel::divergent
                                                        : CalibratedProjectorModel::collimated;
  c.projector.stripes = p.stripes;
  c.projector.stripe_pitch_mm = p.stripe_pitch_mm;
  c.projector.throw_distance_mm = p.model == StripeModel::divergent ? p.throw_distance_mm : 0.0;
  c.projector.stripe_length_mm = p.stripe_length_mm;
  c.projector.dove_angle_deg = p.dove_angle_deg;
  c.projector.position_mm = arr(p.pose.translation);
  c.projector.rotation = to_rows(p.pose.rotation);
  g.calibrated = c;
  return g;
}

}  // namespace hcsl::geometry
