// The elevated LWIR camera: an orthographic camera looking down at the ground at an elevation
// angle, Embree 3 ray casting of the vehicle (and occluder) meshes, an analytic ground plane at
// z = 0, and box-filtered supersampling (s x s regular sub-pixel samples) for anti-aliasing.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <functional>
#include <memory>
#include <vector>

#include "core/image.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::vehicles {

struct OrthoCamera {
  int width_px = 64, height_px = 64;
  double pixel_size_m = 0.11;   // side of a pixel in the image plane
  double elevation_deg = 90.0;  // view direction below the horizon; 90 = straight down
  double azimuth_deg = 90.0;    // compass direction the camera looks along (90 = towards +y)
  glm::dvec3 target_m{0.0};     // the world point imaged at the centre of the image

  glm::dvec3 forward() const;  // unit view direction
  glm::dvec3 right() const;    // image +column direction
  glm::dvec3 up() const;       // image -row direction
  // The ray through continuous pixel coordinates (col, row): (0, 0) is the top-left corner of
  // the image, (col + 0.5, row + 0.5) the centre of pixel (row, col). The origin lies well above
  // every object.
  void ray(double col, double row, glm::dvec3& origin, glm::dvec3& direction) const;
  // World point -> continuous pixel coordinates (col, row).
  glm::dvec2 project(const glm::dvec3& point_m) const;
};

// An Embree scene of triangle meshes (geometry/triangle_scene.hpp: one Embree geometry each,
// geometry id = mesh index) that remembers each triangle's Part.
class RayScene {
 public:
  explicit RayScene(const std::vector<TriangleMesh>& meshes);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  struct Hit {
    float t = 0.0f;  // distance along the (unit) direction
    int mesh = -1;   // -1: no hit within t_far
    Part part = Part::Body;
  };
  Hit intersect(const glm::dvec3& origin, const glm::dvec3& direction, float t_far) const;
  int mesh_count() const { return static_cast<int>(m_parts.size()); }

 private:
  void build(const std::vector<TriangleMesh>& meshes);
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  std::vector<std::vector<Part>> m_parts;
};

struct Rendering {
  Image radiance;               // W / (m^2 sr), box-filtered over the pixel
  std::vector<Image> coverage;  // per mesh: the fraction of a pixel's samples that see it
  Image ground;                 // the ground alone, as if no mesh were there (when asked for)
};

// Ground radiance at a ground point (x, y), metres.
using GroundRadiance = std::function<double(double x_m, double y_m)>;

// Renders `scene` (may be null: ground only) over the ground. part_radiance[m][p]: the radiance
// of part p of mesh m. supersampling s >= 1: s x s samples per pixel. Sets FTZ/DAZ for the
// duration of the call, as Embree advises. with_ground: also fill Rendering::ground (the same
// samples without the meshes: a perfect background estimate) at the cost of evaluating the
// ground for every sample.
Rendering render(const OrthoCamera& camera, const RayScene* scene,
                 const std::vector<std::array<float, kPartCount>>& part_radiance,
                 const GroundRadiance& ground, int supersampling, bool with_ground = false);

}  // namespace hcsl::vehicles
