#include "vehicles/ir_camera.hpp"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace hcsl::vehicles {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRayStartM = 100.0;  // ray origins this far before the target plane

// One Embree device for the process (thread-safe; created on first use).
RTCDevice shared_device() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d)
      throw Error("Embree: cannot create a device (" + std::to_string(rtcGetDeviceError(nullptr)) +
                  ")");
    return d;
  }();
  return device;
}

void check_device(const char* what) {
  const RTCError e = rtcGetDeviceError(shared_device());
  if (e != RTC_ERROR_NONE)
    throw Error(std::string("Embree: ") + what + " failed (error " +
                std::to_string(static_cast<int>(e)) + ")");
}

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
  RTCScene scene = nullptr;
};

RayScene::RayScene(const std::vector<TriangleMesh>& meshes) : m_impl(std::make_unique<Impl>()) {
  RTCDevice device = shared_device();
  m_impl->scene = rtcNewScene(device);
  if (!m_impl->scene) check_device("creating a scene");
  if (!m_impl->scene) throw Error("Embree: cannot create a scene");
  rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_MEDIUM);
  try {
    build(meshes);
  } catch (...) {
    rtcReleaseScene(m_impl->scene);
    m_impl->scene = nullptr;
    throw;
  }
}

void RayScene::build(const std::vector<TriangleMesh>& meshes) {
  RTCDevice device = shared_device();
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = meshes[m];
    if (mesh.parts.size() != mesh.triangles.size())
      throw ValueError("RayScene: mesh " + std::to_string(m) + " needs one part per triangle");
    m_parts.push_back(mesh.parts);
    if (mesh.triangles.empty()) continue;
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh.triangles.size()));
    if (!v || !t) {
      rtcReleaseGeometry(geom);
      check_device("allocating geometry buffers");
      throw Error("Embree: cannot allocate geometry buffers");
    }
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      v[3 * i] = mesh.vertices[i].x;
      v[3 * i + 1] = mesh.vertices[i].y;
      v[3 * i + 2] = mesh.vertices[i].z;
    }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      t[3 * i] = mesh.triangles[i].x;
      t[3 * i + 1] = mesh.triangles[i].y;
      t[3 * i + 2] = mesh.triangles[i].z;
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(m_impl->scene, geom, static_cast<unsigned>(m));
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(m_impl->scene);
  check_device("building the scene");
}

RayScene::~RayScene() {
  if (m_impl && m_impl->scene) rtcReleaseScene(m_impl->scene);
}

RayScene::Hit RayScene::intersect(const glm::dvec3& origin, const glm::dvec3& direction,
                                  float t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x);
  rh.ray.org_y = static_cast<float>(origin.y);
  rh.ray.org_z = static_cast<float>(origin.z);
  rh.ray.dir_x = static_cast<float>(direction.x);
  rh.ray.dir_y = static_cast<float>(direction.y);
  rh.ray.dir_z = static_cast<float>(direction.z);
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = t_far;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_impl->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
  hit.t = rh.ray.tfar;
  hit.mesh = static_cast<int>(rh.hit.geomID);
  hit.part = m_parts[rh.hit.geomID][rh.hit.primID];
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
