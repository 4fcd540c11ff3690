#include "geometry/triangle_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"

namespace hcsl::geometry {

namespace {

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

}  // namespace

struct TriangleScene::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

TriangleScene::TriangleScene(const std::vector<TriangleMesh>& meshes)
    : m_impl(std::make_unique<Impl>()), m_meshes(static_cast<int>(meshes.size())) {
  RTCDevice device = shared_device();
  m_impl->scene = rtcNewScene(device);
  if (!m_impl->scene) check_device("creating a scene");
  if (!m_impl->scene) throw Error("Embree: cannot create a scene");
  rtcSetSceneFlags(m_impl->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(m_impl->scene, RTC_BUILD_QUALITY_MEDIUM);
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = meshes[m];
    if (mesh.triangles.empty()) continue;
    for (const auto& t : mesh.triangles)
      if (t.x >= mesh.vertices.size() || t.y >= mesh.vertices.size() || t.z >= mesh.vertices.size())
        throw ValueError("mesh " + std::to_string(m) + ": a triangle indexes a missing vertex");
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

TriangleScene::~TriangleScene() = default;

TriangleScene::Hit TriangleScene::intersect(const Ray& ray, double t_near, double t_far) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(ray.origin.x);
  rh.ray.org_y = static_cast<float>(ray.origin.y);
  rh.ray.org_z = static_cast<float>(ray.origin.z);
  rh.ray.dir_x = static_cast<float>(ray.direction.x);
  rh.ray.dir_y = static_cast<float>(ray.direction.y);
  rh.ray.dir_z = static_cast<float>(ray.direction.z);
  rh.ray.tnear = static_cast<float>(t_near);
  rh.ray.tfar = std::isfinite(t_far) ? static_cast<float>(t_far) : INFINITY;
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
  hit.triangle = rh.hit.primID;
  const Vec3 n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const double length = glm::length(n);
  hit.normal = length > 0.0 ? n / length : Vec3(0.0);
  return hit;
}

int TriangleScene::count_crossings(const Ray& ray, double t_near, double t_far, int mesh,
                                   int limit) const {
  int count = 0;
  double t = t_near;
  while (count < limit) {
    const Hit h = intersect(ray, t, t_far);
    if (!h.hit()) break;
    if (h.mesh == mesh) ++count;
    // Step past the hit by a few float ulps of its distance.
    t = h.t + 1e-5 * std::max(1.0, std::abs(h.t));
  }
  return count;
}

}  // namespace hcsl::geometry
