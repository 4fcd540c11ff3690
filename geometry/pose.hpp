// Rigid transforms, rays and boxes: the vector kit every geometric model in hcsl is written in
// (GLM, double precision). Lengths are in mm, angles in degrees at the interfaces.
//
// A pose maps an object's local coordinates to world coordinates,
//   p_world = R p_local + t,   R orthonormal with det R = +1,
// so the columns of R are the local axes expressed in the world. Files store R by its rows
// (row-major), as a 3 x 3 array: "rotation": [[R00, R01, R02], [R10, R11, R12], [R20, R21, R22]].
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>

#include <glm/glm.hpp>

namespace hcsl::geometry {

using Vec3 = glm::dvec3;
using Mat3 = glm::dmat3;  // column-major (GLM): m[c][r]
using RowMatrix3 = std::array<std::array<double, 3>, 3>;

struct RigidTransform {
  Mat3 rotation{1.0};
  Vec3 translation{0.0};

  Vec3 point(const Vec3& p) const { return rotation * p + translation; }
  Vec3 vector(const Vec3& v) const { return rotation * v; }
  RigidTransform inverse() const;
  // (a * b).point(p) = a.point(b.point(p)).
  RigidTransform operator*(const RigidTransform& b) const;
};

// The pose at `position_mm` whose local z axis points at `target_mm` and whose local -y axis
// is as close to `up` as possible (camera convention: x = image columns, y = image rows
// (down), z = viewing direction; x = z x up). Throws ValueError when target == position or up
// is parallel to the viewing direction.
RigidTransform look_at(const Vec3& position_mm, const Vec3& target_mm, const Vec3& up);

// Rotation about a unit axis by an angle in degrees (right-handed).
Mat3 axis_angle_rotation(const Vec3& axis, double angle_deg);

// Row-major storage <-> GLM.
Mat3 from_rows(const RowMatrix3& rows);
RowMatrix3 to_rows(const Mat3& m);

// Max |R R^T - I| entry and det R: a rotation has 0 and +1. Empty string when `m` is a proper
// rotation to `tolerance`, else a sentence saying what is wrong.
std::string rotation_defect(const Mat3& m, double tolerance = 1e-6);

struct Ray {
  Vec3 origin{0.0};
  Vec3 direction{0.0, 0.0, 1.0};  // unit length: t is a distance in mm
  Vec3 at(double t) const { return origin + t * direction; }
};

// An axis-aligned box [lo, hi].
struct Box {
  Vec3 lo{0.0}, hi{0.0};
  // The parameter interval [t0, t1] (t0 >= t_min) where the ray is inside the box, or nothing.
  // Robust for direction components equal to 0 (slab test with the origin inside the slab).
  std::optional<std::pair<double, double>> intersect(const Ray& ray, double t_min = 0.0) const;
  bool contains(const Vec3& p) const;
};

}  // namespace hcsl::geometry
