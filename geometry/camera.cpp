#include "geometry/camera.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace hcsl::geometry {

const char* to_string(CameraProjection p) {
  return p == CameraProjection::pinhole ? "pinhole" : "orthographic";
}

CameraProjection camera_projection_from_string(const std::string& text) {
  if (text == "pinhole") return CameraProjection::pinhole;
  if (text == "orthographic") return CameraProjection::orthographic;
  throw ValueError("camera model '" + text + "': expected 'pinhole' or 'orthographic'");
}

glm::dvec2 CameraGeometry::principal_point() const {
  return principal_point_px ? *principal_point_px : glm::dvec2(0.5 * width_px, 0.5 * height_px);
}

namespace {

double radial_factor(double r2, double k1, double k2) {
  return 1.0 + r2 * (k1 + k2 * r2);
}

// Normalised undistorted coordinates from distorted ones: fixed-point iteration of
// x_n = x_d / (1 + k1 r_n^2 + k2 r_n^2), which converges for the mild distortion of
// measurement lenses (|k1 r^2| << 1); 30 iterations reach 1e-12 there.
glm::dvec2 undistort(glm::dvec2 d, double k1, double k2) {
  if (k1 == 0.0 && k2 == 0.0) return d;
  glm::dvec2 n = d;
  for (int it = 0; it < 30; ++it) n = d / radial_factor(glm::dot(n, n), k1, k2);
  return n;
}

}  // namespace

Ray CameraGeometry::ray(double u, double v) const {
  const glm::dvec2 c = principal_point();
  Ray r;
  if (projection == CameraProjection::orthographic) {
    const double q = pixel_pitch_at_object_um * 1e-3;
    r.origin = pose.point(Vec3((u - c.x) * q, (v - c.y) * q, 0.0));
    r.direction = glm::normalize(pose.vector(Vec3(0.0, 0.0, 1.0)));
    return r;
  }
  const double scale = pixel_pitch_um * 1e-3 / focal_length_mm;
  const glm::dvec2 n =
      undistort(glm::dvec2((u - c.x) * scale, (v - c.y) * scale), radial_k1, radial_k2);
  r.origin = pose.translation;
  r.direction = glm::normalize(pose.vector(Vec3(n.x, n.y, 1.0)));
  return r;
}

Ray CameraGeometry::towards_camera(const Vec3& world, double* max_distance_mm) const {
  Ray r;
  r.origin = world;
  if (projection == CameraProjection::orthographic) {
    r.direction = -glm::normalize(pose.vector(Vec3(0.0, 0.0, 1.0)));
    if (max_distance_mm) *max_distance_mm = std::numeric_limits<double>::infinity();
    return r;
  }
  const Vec3 d = pose.translation - world;
  const double distance = glm::length(d);
  r.direction = distance > 0.0 ? d / distance : Vec3(0.0, 0.0, -1.0);
  if (max_distance_mm) *max_distance_mm = distance;
  return r;
}

std::optional<glm::dvec2> CameraGeometry::project(const Vec3& world) const {
  const Vec3 p = pose.inverse().point(world);
  const glm::dvec2 c = principal_point();
  if (projection == CameraProjection::orthographic) {
    const double q = pixel_pitch_at_object_um * 1e-3;
    return glm::dvec2(c.x + p.x / q, c.y + p.y / q);
  }
  if (!(p.z > 0.0)) return std::nullopt;
  glm::dvec2 n(p.x / p.z, p.y / p.z);
  n *= radial_factor(glm::dot(n, n), radial_k1, radial_k2);
  const double to_px = focal_length_mm / (pixel_pitch_um * 1e-3);
  return glm::dvec2(c.x + n.x * to_px, c.y + n.y * to_px);
}

double CameraGeometry::etendue_mm2_sr() const {
  if (projection == CameraProjection::orthographic) {
    const double q = pixel_pitch_at_object_um * 1e-3;
    return q * q * collection_solid_angle_sr;
  }
  const double p = pixel_pitch_um * 1e-3;
  return p * p * M_PI / (4.0 * f_number * f_number);
}

void CameraGeometry::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw ValueError(std::string(name) + " must be a finite number > 0, got " +
                       std::to_string(v));
  };
  if (width_px < 1 || height_px < 1) throw ValueError("width_px and height_px must be >= 1");
  if (binning < 1 || width_px % binning != 0 || height_px % binning != 0)
    throw ValueError("binning " + std::to_string(binning) + " must divide width_px " +
                     std::to_string(width_px) + " and height_px " + std::to_string(height_px));
  if (projection == CameraProjection::pinhole) {
    positive(focal_length_mm, "focal_length_mm");
    positive(pixel_pitch_um, "pixel_pitch_um");
    positive(f_number, "f_number");
    if (!std::isfinite(radial_k1) || !std::isfinite(radial_k2))
      throw ValueError("radial_k1 and radial_k2 must be finite");
  } else {
    positive(pixel_pitch_at_object_um, "pixel_pitch_at_object_um");
    positive(collection_solid_angle_sr, "collection_solid_angle_sr");
  }
  if (principal_point_px &&
      (!std::isfinite(principal_point_px->x) || !std::isfinite(principal_point_px->y)))
    throw ValueError("principal_point_px must be finite");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(pose.translation[a])) throw ValueError("position_mm must be finite");
  const std::string defect = rotation_defect(pose.rotation);
  if (!defect.empty()) throw ValueError("rotation " + defect);
}

}  // namespace hcsl::geometry
