#include "vehicles/ir_camera.hpp"

#include <pmmintrin.h>
#include <xmmintrin.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "geometry/triangle_scene.hpp"

namespace hcsl::vehicles {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRayStartM = 100.0;  // ray origins this far before the target plane

// Sets flush-to-zero and denormals-are-zero for the current thread, restoring them on exit.
class FlushDenormals {
 public:
  FlushDenormals() : m_csr(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(m_csr); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned int m_csr;
};

}  // namespace

glm::dvec3 OrthoCamera::forward() const {
  const double e = elevation_deg * kDegToRad, a = azimuth_deg * kDegToRad;
  return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), -std::sin(e)};
}

glm::dvec3 OrthoCamera::right() const {
  const double a = azimuth_deg * kDegToRad;
  return {std::sin(a), -std::cos(a), 0.0};
}

glm::dvec3 OrthoCamera::up() const {
  return glm::cross(right(), forward());
}

void OrthoCamera::ray(double col, double row, glm::dvec3& origin, glm::dvec3& direction) const {
  direction = forward();
  const glm::dvec3 p = target_m + right() * ((col - 0.5 * width_px) * pixel_size_m) +
                       up() * ((0.5 * height_px - row) * pixel_size_m);
  origin = p - direction * kRayStartM;
}

glm::dvec2 OrthoCamera::project(const glm::dvec3& point_m) const {
  const glm::dvec3 d = point_m - target_m;
  return {0.5 * width_px + glm::dot(d, right()) / pixel_size_m,
          0.5 * height_px - glm::dot(d, up()) / pixel_size_m};
}

struct RayScene::Impl {
  std::unique_ptr<geometry::TriangleScene> scene;
};

RayScene::RayScene(const std::vector<TriangleMesh>& meshes) : m_impl(std::make_unique<Impl>()) {
  build(meshes);
}

void RayScene::build(const std::vector<TriangleMesh>& meshes) {
  std::vector<geometry::TriangleMesh> plain;
  plain.reserve(meshes.size());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = meshes[m];
    if (mesh.parts.size() != mesh.triangles.size())
      throw ValueError("RayScene: mesh " + std::to_string(m) + " needs one part per triangle");
    m_parts.push_back(mesh.parts);
    plain.push_back({mesh.vertices, mesh.triangles});
  }
  m_impl->scene = std::make_unique<geometry::TriangleScene>(plain);
}

RayScene::~RayScene() = default;

RayScene::Hit RayScene::intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                  float t_far) const {
  const auto h = m_impl->scene->intersect(geometry::Ray{origin, direction}, 0.0, t_far);
  Hit hit;
  if (!h.hit()) return hit;
  hit.t = static_cast<float>(h.t);
  hit.mesh = h.mesh;
  hit.part = m_parts[static_cast<std::size_t>(h.mesh)][h.triangle];
  return hit;
}

Rendering render(const OrthoCamera& camera, const RayScene* scene,
                 const std::vector<std::array<float, kPartCount>>& part_radiance,
                 const GroundRadiance& ground, int supersampling, bool with_ground) {
  if (supersampling < 1) throw ValueError("supersampling must be at least 1");
  if (!(camera.elevation_deg > 0.0 && camera.elevation_deg <= 90.0))
    throw ValueError("the camera elevation must be in (0, 90] degrees");
  if (camera.width_px <= 0 || camera.height_px <= 0 || !(camera.pixel_size_m > 0.0))
    throw ValueError("the camera needs a positive size and pixel size");
  const int meshes = scene ? scene->mesh_count() : 0;
  if (static_cast<int>(part_radiance.size()) < meshes)
    throw ValueError("render: one part radiance table per mesh is needed");
  FlushDenormals ftz;

  Rendering out;
  out.radiance = Image(camera.width_px, camera.height_px, 0.0f);
  out.coverage.assign(static_cast<std::size_t>(meshes),
                      Image(camera.width_px, camera.height_px, 0.0f));
  if (with_ground) out.ground = Image(camera.width_px, camera.height_px, 0.0f);
  const int s = supersampling;
  const double inv = 1.0 / (s * s);
  // The camera basis once (camera.ray() recomputes it per call).
  const glm::dvec3 fwd = camera.forward(), rgt = camera.right(), upv = glm::cross(rgt, fwd);
  const glm::dvec3 corner = camera.target_m - fwd * kRayStartM -
                            rgt * (0.5 * camera.width_px * camera.pixel_size_m) +
                            upv * (0.5 * camera.height_px * camera.pixel_size_m);
  const glm::dvec3 step_r = rgt * camera.pixel_size_m, step_u = -upv * camera.pixel_size_m;
  std::vector<int> counts(static_cast<std::size_t>(meshes));
  for (int row = 0; row < camera.height_px; ++row) {
    for (int col = 0; col < camera.width_px; ++col) {
      double sum = 0.0, ground_sum = 0.0;
      std::fill(counts.begin(), counts.end(), 0);
      for (int sy = 0; sy < s; ++sy) {
        for (int sx = 0; sx < s; ++sx) {
          const glm::dvec3 o =
              corner + step_r * (col + (sx + 0.5) / s) + step_u * (row + (sy + 0.5) / s);
          const glm::dvec3& d = fwd;
          const double t_ground = -o.z / d.z;
          double g_radiance = 0.0;
          if (with_ground) {
            const glm::dvec3 g = o + d * t_ground;
            g_radiance = ground(g.x, g.y);
            ground_sum += g_radiance;
          }
          if (scene) {
            const RayScene::Hit hit = scene->intersect(o, d, static_cast<float>(t_ground));
            if (hit.mesh >= 0) {
              sum += part_radiance[static_cast<std::size_t>(hit.mesh)]
                                  [static_cast<std::size_t>(hit.part)];
              ++counts[static_cast<std::size_t>(hit.mesh)];
              continue;
            }
          }
          if (with_ground) {
            sum += g_radiance;
          } else {
            const glm::dvec3 g = o + d * t_ground;
            sum += ground(g.x, g.y);
          }
        }
      }
      out.radiance.at(row, col) = static_cast<float>(sum * inv);
      if (with_ground) out.ground.at(row, col) = static_cast<float>(ground_sum * inv);
      for (int m = 0; m < meshes; ++m)
        out.coverage[static_cast<std::size_t>(m)].at(row, col) =
            static_cast<float>(counts[static_cast<std::size_t>(m)] * inv);
    }
  }
  return out;
}

}  // namespace hcsl::vehicles
