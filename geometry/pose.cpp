#include "geometry/pose.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/errors.hpp"

namespace hcsl::geometry {

RigidTransform RigidTransform::inverse() const {
  RigidTransform inv;
  inv.rotation = glm::transpose(rotation);
  inv.translation = -(inv.rotation * translation);
  return inv;
}

RigidTransform RigidTransform::operator*(const RigidTransform& b) const {
  RigidTransform c;
  c.rotation = rotation * b.rotation;
  c.translation = rotation * b.translation + translation;
  return c;
}

RigidTransform look_at(const Vec3& position_mm, const Vec3& target_mm, const Vec3& up) {
  const Vec3 forward = target_mm - position_mm;
  if (!(glm::length(forward) > 0.0)) throw ValueError("look_at: the target equals the position");
  const Vec3 z = glm::normalize(forward);
  const Vec3 x_raw = glm::cross(z, up);
  if (!(glm::length(x_raw) > 1e-9 * glm::length(up)))
    throw ValueError("look_at: 'up' is parallel to the viewing direction (or zero)");
  const Vec3 x = glm::normalize(x_raw);
  const Vec3 y = glm::cross(z, x);
  RigidTransform pose;
  pose.rotation = Mat3(x, y, z);  // columns
  pose.translation = position_mm;
  return pose;
}

Mat3 axis_angle_rotation(const Vec3& axis, double angle_deg) {
  const Vec3 a = glm::normalize(axis);
  const double t = angle_deg * M_PI / 180.0, c = std::cos(t), s = std::sin(t), C = 1.0 - c;
  // Rodrigues' formula, written by columns.
  return Mat3(Vec3(c + a.x * a.x * C, a.y * a.x * C + a.z * s, a.z * a.x * C - a.y * s),
              Vec3(a.x * a.y * C - a.z * s, c + a.y * a.y * C, a.z * a.y * C + a.x * s),
              Vec3(a.x * a.z * C + a.y * s, a.y * a.z * C - a.x * s, c + a.z * a.z * C));
}

Mat3 from_rows(const RowMatrix3& rows) {
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[c][r] = rows[r][c];
  return m;
}

RowMatrix3 to_rows(const Mat3& m) {
  RowMatrix3 rows{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) rows[r][c] = m[c][r];
  return rows;
}

std::string rotation_defect(const Mat3& m, double tolerance) {
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (!std::isfinite(m[c][r])) return "has a non-finite entry";
  const Mat3 e = m * glm::transpose(m);
  double worst = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) worst = std::max(worst, std::abs(e[c][r] - (r == c ? 1.0 : 0.0)));
  const double det = glm::determinant(m);
  char text[160];
  if (worst > tolerance) {
    std::snprintf(text, sizeof text, "is not orthonormal (max |R R^T - I| = %.3g, tolerance %.3g)",
                  worst, tolerance);
    return text;
  }
  if (det < 0.0) return "is a reflection (det = -1), not a rotation";
  return "";
}

std::optional<std::pair<double, double>> Box::intersect(const Ray& ray, double t_min) const {
  double t0 = t_min, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a], d = ray.direction[a];
    if (d == 0.0) {
      if (o < lo[a] || o > hi[a]) return std::nullopt;
      continue;
    }
    double ta = (lo[a] - o) / d, tb = (hi[a] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::nullopt;
  }
  if (!(t1 > t0)) return std::nullopt;  // grazing a corner or an edge: nothing inside
  return std::make_pair(t0, t1);
}

bool Box::contains(const Vec3& p) const {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= lo[a] && p[a] <= hi[a])) return false;
  return true;
}

}  // namespace hcsl::geometry
