// Ray casting against triangle meshes with Embree 3: the one wrapper hcsl uses for surfaces (the
// ray-march twin's boards, holders and glass walls; the infrared vehicle renderer's meshes).
//
// A TriangleScene holds meshes in world coordinates (mm for the twin, m for vehicles: the
// wrapper has no unit), one Embree geometry per mesh (geometry id = mesh index). Embree works in
// single precision: hit distances carry a relative error of ~1e-7 of the scene's extent, so a
// ray that starts on a surface must start a little off it (t_near > 0). Queries are
// thread-safe; the scene is built once (RTC_BUILD_QUALITY_MEDIUM, RTC_SCENE_FLAG_ROBUST) and is
// immutable after construction.
//
// The normal of a hit is the triangle's geometric normal (v1 - v0) x (v2 - v0), normalised: its
// side follows the triangle's winding, so callers that need "the side facing the ray" take the
// sign of dot(normal, direction).
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "geometry/pose.hpp"

namespace hcsl::geometry {

struct TriangleMesh {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;  // vertex indices, counter-clockwise = normal side
};

class TriangleScene {
 public:
  // Throws ValueError for a triangle index beyond its mesh's vertices, Error when Embree fails.
  explicit TriangleScene(const std::vector<TriangleMesh>& meshes);
  ~TriangleScene();
  TriangleScene(const TriangleScene&) = delete;
  TriangleScene& operator=(const TriangleScene&) = delete;

  struct Hit {
    double t = 0.0;         // distance along the (unit) direction, as Embree found it (float)
    int mesh = -1;          // -1: nothing in (t_near, t_far)
    unsigned triangle = 0;  // primitive index within the mesh
    Vec3 normal{0.0};       // unit geometric normal (winding side)
    bool hit() const { return mesh >= 0; }
  };
  // The nearest hit with t in [t_near, t_far].
  Hit intersect(const Ray& ray, double t_near, double t_far) const;
  // Every crossing of the ray with the meshes for t in [t_near, t_far] (each hit advances
  // t_near just past it): used for inside/outside tests by parity. At most `limit` counted.
  int count_crossings(const Ray& ray, double t_near, double t_far, int mesh,
                      int limit = 1024) const;
  int mesh_count() const { return m_meshes; }

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  int m_meshes = 0;
};

}  // namespace hcsl::geometry
