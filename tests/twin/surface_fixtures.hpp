// Small helpers the surface tests of the twin share (ray-marcher and path tracer): a named
// surface from a local mesh and a pose, the two surface materials, and two poses.
#pragma once

#include <cmath>
#include <string>

#include "geometry/pose.hpp"
#include "geometry/triangle_scene.hpp"
#include "scene/surfaces.hpp"

namespace hcsl::test {

inline scene::Surface surface(const std::string& name, geometry::TriangleMesh local,
                              const geometry::RigidTransform& pose,
                              scene::SurfaceMaterial material) {
  scene::Surface s;
  s.name = name;
  s.shape = "test";
  s.material = material;
  s.mesh = scene::transformed(local, pose);
  return s;
}

inline scene::SurfaceMaterial lambertian(double albedo) {
  scene::SurfaceMaterial m;
  m.type = scene::SurfaceMaterialType::lambertian;
  m.albedo = albedo;
  return m;
}

inline scene::SurfaceMaterial glass(double thickness_mm, double index) {
  scene::SurfaceMaterial m;
  m.type = scene::SurfaceMaterialType::thin_glass;
  m.thickness_mm = thickness_mm;
  m.refractive_index = index;
  return m;
}

// A pose whose local z is `normal`, at `position` (mm).
inline geometry::RigidTransform at(const geometry::Vec3& position, const geometry::Vec3& normal) {
  const geometry::Vec3 helper =
      std::abs(normal.z) < 0.9 ? geometry::Vec3(0, 0, 1) : geometry::Vec3(1, 0, 0);
  return geometry::look_at(position, position + normal, helper);
}

inline geometry::RigidTransform translation(const geometry::Vec3& position) {
  geometry::RigidTransform pose;
  pose.translation = position;
  return pose;
}

}  // namespace hcsl::test
