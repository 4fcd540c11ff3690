// Camera geometry: which ray a camera pixel sees, where a world point lands on the sensor, and
// how much light a pixel collects (its etendue).
//
// Camera axes (the pose's local frame): x = image columns increasing, y = image rows increasing
// (down), z = viewing direction. Continuous pixel coordinates (u, v) = (column, row); pixel
// (c, r) covers [c, c+1) x [r, r+1). `binning` b groups b x b pixels into one superpixel.
//
// Pinhole: the normalised image coordinates of a direction d (camera frame, d.z > 0) are
//   x_n = d.x / d.z, y_n = d.y / d.z; distorted x_d = x_n (1 + k1 r^2 + k2 r^4), r^2 = x_n^2 +
//   y_n^2 u = c_x + x_d f / p,  v = c_y + y_d f / p          (f focal length, p pixel pitch)
// Orthographic (telecentric): every pixel sees along +z, from the point
//   ((u - c_x) q, (v - c_y) q, 0) in the camera frame (q = pixel pitch at the object).
//
// Radiometry: a pixel records radiance L (photons / (s mm^2 sr)) times its etendue G (mm^2 sr):
//   pinhole G = p^2 pi / (4 N^2)  (N = f-number; the cos^4 fall-off off axis is not modelled),
//   orthographic G = q^2 Omega     (Omega = solid angle the lens collects from a point).
#pragma once

#include <optional>

#include <glm/glm.hpp>

#include "geometry/pose.hpp"

namespace hcsl::geometry {

enum class CameraProjection { pinhole, orthographic };
const char* to_string(CameraProjection p);
CameraProjection camera_projection_from_string(const std::string& text);  // ValueError

struct CameraGeometry {
  CameraProjection projection = CameraProjection::orthographic;
  int width_px = 0;
  int height_px = 0;
  int binning = 1;
  // Pinhole.
  double focal_length_mm = 25.0;
  double pixel_pitch_um = 5.0;
  double f_number = 4.0;
  std::optional<glm::dvec2> principal_point_px;  // default: the sensor centre
  double radial_k1 = 0.0;
  double radial_k2 = 0.0;
  // Orthographic.
  double pixel_pitch_at_object_um = 100.0;
  double collection_solid_angle_sr = 1e-3;
  RigidTransform pose;  // world <- camera

  int superpixel_columns() const { return width_px / binning; }
  int superpixel_rows() const { return height_px / binning; }
  glm::dvec2 principal_point() const;
  // The world ray through continuous pixel coordinates (u, v); unit direction.
  Ray ray(double u, double v) const;
  // Pixel coordinates of a world point; nothing when it is behind a pinhole camera (z <= 0).
  std::optional<glm::dvec2> project(const Vec3& world) const;
  // The ray from a world point back towards the camera (the reverse of the line of sight that
  // sees it: to the pinhole, or against the viewing direction), and how far the camera is
  // (infinity for orthographic).
  Ray towards_camera(const Vec3& world, double* max_distance_mm) const;
  double etendue_mm2_sr() const;
  // Throws ValueError naming the first field that is out of range (a sentence without a key
  // path: the caller adds its file and key).
  void validate() const;
};

}  // namespace hcsl::geometry
