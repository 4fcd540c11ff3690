#include "geometry/rig.hpp"

#include <algorithm>
#include <cmath>

namespace hcsl::geometry {

Rig aligned_rig(const std::array<int, 3>& voxels, double voxel_size_mm, int stripes, int binning,
                double collection_solid_angle_sr) {
  const double h = voxel_size_mm;
  const Vec3 size = Vec3(voxels[0], voxels[1], voxels[2]) * h;
  Rig rig;
  rig.volume.voxels = voxels;
  rig.volume.voxel_size_mm = h;
  auto& cam = rig.camera;
  cam.projection = CameraProjection::orthographic;
  cam.binning = binning;
  cam.width_px = voxels[1] * binning;
  cam.height_px = voxels[2] * binning;
  cam.pixel_pitch_at_object_um = 1e3 * h / binning;
  cam.collection_solid_angle_sr = collection_solid_angle_sr;
  // Columns (right) +y, rows (down) +z, view +x; the sensor centre sees the volume's centre
  // line, one voxel in front of the x = 0 face.
  cam.pose.rotation = Mat3(Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 0, 0));
  cam.pose.translation = Vec3(-h, 0.5 * size.y, 0.5 * size.z);
  auto& pro = rig.projector;
  pro.model = StripeModel::collimated;
  pro.stripes = stripes;
  pro.stripe_pitch_mm = size.x / stripes;
  // Stripe index along +x, stripes along +y, light along +z from below the z = 0 face.
  pro.pose.rotation = Mat3(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));
  pro.pose.translation = Vec3(0.5 * size.x, 0.5 * size.y, -h);
  return rig;
}

namespace {

bool close(double a, double b, double tol) {
  return std::abs(a - b) <= tol * std::max({1.0, std::abs(a), std::abs(b)});
}

bool same_rotation(const Mat3& a, const Mat3& b, double tol) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!close(a[c][r], b[c][r], tol)) return false;
  return true;
}

}  // namespace

bool is_aligned_layout(const Rig& rig, double tol) {
  const Rig ref = aligned_rig(rig.volume.voxels, rig.volume.voxel_size_mm, rig.projector.stripes,
                              rig.camera.binning, rig.camera.collection_solid_angle_sr);
  const auto& c = rig.camera;
  const auto& p = rig.projector;
  if (!same_rotation(rig.volume.pose.rotation, Mat3(1.0), tol)) return false;
  for (int a = 0; a < 3; ++a)
    if (!close(rig.volume.pose.translation[a], 0.0, tol)) return false;
  if (c.projection != CameraProjection::orthographic || c.width_px != ref.camera.width_px ||
      c.height_px != ref.camera.height_px ||
      !close(c.pixel_pitch_at_object_um, ref.camera.pixel_pitch_at_object_um, tol) ||
      !same_rotation(c.pose.rotation, ref.camera.pose.rotation, tol))
    return false;
  // The sensor centre must see the volume's centre line (the camera may sit anywhere along x
  // in front of the volume).
  const glm::dvec2 pp = c.principal_point();
  if (!close(pp.x, 0.5 * c.width_px, tol) || !close(pp.y, 0.5 * c.height_px, tol)) return false;
  if (!close(c.pose.translation.y, ref.camera.pose.translation.y, tol) ||
      !close(c.pose.translation.z, ref.camera.pose.translation.z, tol) ||
      !(c.pose.translation.x <= 0.0))
    return false;
  if (p.model != StripeModel::collimated ||
      !close(p.stripe_pitch_mm, ref.projector.stripe_pitch_mm, tol) ||
      !same_rotation(p.pose.rotation, ref.projector.pose.rotation, tol) || p.stripe_length_mm)
    return false;
  // The Dove angle must leave the stripes in place: cos 2 theta = 1.
  if (!close(std::cos(2.0 * p.dove_angle_deg * M_PI / 180.0), 1.0, tol)) return false;
  return close(p.pose.translation.x, ref.projector.pose.translation.x, tol) &&
         p.pose.translation.z <= 0.0;
}

}  // namespace hcsl::geometry
