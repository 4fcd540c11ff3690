// Embree ray casting against analytic geometry: silhouette areas of boxes (axis-aligned, rotated,
// seen obliquely), hit distances, and the projection of the camera.
#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numeric>

#include "vehicles/ir_camera.hpp"
#include "vehicles/vehicle_mesh.hpp"

using namespace hcsl;
using namespace hcsl::vehicles;

namespace {

constexpr double kPi = 3.14159265358979323846;

double covered_area_m2(const Rendering& r, double pixel_m) {
  const auto& c = r.coverage.at(0).data;
  return std::accumulate(c.begin(), c.end(), 0.0) * pixel_m * pixel_m;
}

Rendering render_mesh(const OrthoCamera& cam, const TriangleMesh& mesh, int s) {
  const RayScene scene({mesh});
  std::array<float, kPartCount> rad{};
  rad.fill(1.0f);
  return render(
      cam, &scene, {rad}, [](double, double) { return 0.0; }, s);
}

// Orthographic projected area of a box L x W x H with its length axis at heading phi, seen
// along d: sum over the three face pairs of |d . n| * face area.
double box_projected_area(double l, double w, double h, double phi, const glm::dvec3& d) {
  const glm::dvec3 nx{std::cos(phi), std::sin(phi), 0.0}, ny{-std::sin(phi), std::cos(phi), 0.0};
  return std::abs(glm::dot(d, nx)) * w * h + std::abs(glm::dot(d, ny)) * l * h +
         std::abs(d.z) * l * w;
}

}  // namespace

TEST_CASE("vehicles: an axis-aligned box seen from straight above covers its analytic area") {
  const double l = 4.0, w = 2.0, h = 1.5, px = 0.05;
  OrthoCamera cam;
  cam.width_px = cam.height_px = 128;
  cam.pixel_size_m = px;
  cam.elevation_deg = 90.0;
  cam.target_m = {0.013, 0.027, 0.0};  // edges fall inside pixels, not on their borders
  TriangleMesh box;
  box.add_box({-l / 2, -w / 2, 0.0f}, {l / 2, w / 2, h}, Part::Body);
  const int s = 8;
  const Rendering r = render_mesh(cam, box, s);
  const double area = covered_area_m2(r, px);
  // Regular s x s sampling misjudges an edge pixel by at most 1/(2s) of a pixel.
  const double perimeter_px = 2.0 * (l + w) / px;
  const double bound = perimeter_px / (2.0 * s) * px * px;
  MESSAGE("box area " << area << " m^2, analytic " << l * w << ", bound " << bound);
  CHECK(std::abs(area - l * w) <= bound);
  // Interior pixels are fully covered, pixels far outside not at all.
  CHECK(r.coverage[0].at(64, 64) == 1.0f);
  CHECK(r.coverage[0].at(2, 2) == 0.0f);
}

TEST_CASE("vehicles: a rotated box gives the analytic projected area from above and obliquely") {
  const double l = 4.0, w = 2.0, h = 1.5, px = 0.05;
  const int s = 8;
  TriangleMesh box;
  box.add_box({-l / 2, -w / 2, 0.0f}, {l / 2, w / 2, h}, Part::Body);
  for (double elevation : {90.0, 60.0, 35.0}) {
    for (double heading_deg : {0.0, 17.0, 45.0, 90.0, 133.0, 250.0}) {
      OrthoCamera cam;
      cam.width_px = cam.height_px = 160;
      cam.pixel_size_m = px;
      cam.elevation_deg = elevation;
      cam.target_m = {0.0, 0.0, h / 2};
      const double phi = heading_deg * kPi / 180.0;
      const Rendering r = render_mesh(cam, box.transformed(phi, {0, 0, 0}), s);
      const double area = covered_area_m2(r, px);
      const double expected = box_projected_area(l, w, h, phi, cam.forward());
      // Edge error: at most 1/(2s) pixel per boundary pixel; the outline is shorter than the
      // perimeter of the projected bounding square.
      const double bound = 4.0 * std::sqrt(l * l + w * w + h * h) / px / (2.0 * s) * px * px;
      CAPTURE(elevation);
      CAPTURE(heading_deg);
      CHECK(std::abs(area - expected) <= bound);
      CHECK(std::abs(area - expected) / expected < 0.01);
    }
  }
}

TEST_CASE("vehicles: hit distances equal the analytic plane distances") {
  TriangleMesh box;
  const float top = 1.25f;
  box.add_box({-1, -1, 0}, {1, 1, top}, Part::Hood);
  const RayScene scene({box});
  for (double elevation : {90.0, 70.0, 45.0}) {
    OrthoCamera cam;
    cam.elevation_deg = elevation;
    cam.pixel_size_m = 0.01;
    cam.target_m = {0.0, 0.0, top};  // the ray crosses the top face near its centre
    glm::dvec3 o, d;
    cam.ray(32.3, 31.7, o, d);
    const RayScene::Hit hit = scene.intersect(o, d, 1e4f);
    REQUIRE(hit.mesh == 0);
    CHECK(hit.part == Part::Hood);
    const double analytic = (o.z - top) / -d.z;  // distance to the plane z = top
    CHECK(hit.t == doctest::Approx(analytic).epsilon(1e-6));
  }
  // A ray that stops before the box does not hit it; one that passes beside it neither.
  OrthoCamera cam;
  glm::dvec3 o, d;
  cam.ray(32, 32, o, d);
  CHECK(scene.intersect(o, d, static_cast<float>(o.z - top - 0.01)).mesh == -1);
  cam.target_m = {5.0, 0.0, 0.0};
  cam.ray(32, 32, o, d);
  CHECK(scene.intersect(o, d, 1e4f).mesh == -1);
}

TEST_CASE("vehicles: the camera projects a point back to the pixel whose ray passes through it") {
  OrthoCamera cam;
  cam.width_px = 256;
  cam.height_px = 64;
  cam.pixel_size_m = 0.15;
  cam.elevation_deg = 55.0;
  cam.target_m = {1.0, -2.0, 0.5};
  glm::dvec3 o, d;
  cam.ray(200.25, 10.75, o, d);
  const glm::dvec2 p = cam.project(o + d * 87.0);
  CHECK(p.x == doctest::Approx(200.25).epsilon(1e-9));
  CHECK(p.y == doctest::Approx(10.75).epsilon(1e-9));
  // Image up points away from the camera and upwards; right is +x for a camera looking at +y.
  CHECK(cam.up().y > 0.0);
  CHECK(cam.up().z > 0.0);
  CHECK(cam.right().x == doctest::Approx(1.0));
}

TEST_CASE("vehicles: the three vehicle classes have distinct footprints of their nominal size") {
  double areas[kVehicleClassCount];
  for (int c = 0; c < kVehicleClassCount; ++c) {
    const VehicleDims dims = nominal_dims(vehicle_class(c));
    const TriangleMesh mesh = build_vehicle_mesh(dims);
    OrthoCamera cam;
    cam.width_px = cam.height_px = 160;
    cam.pixel_size_m = 0.05;
    cam.elevation_deg = 90.0;
    const Rendering r = render_mesh(cam, mesh, 4);
    areas[c] = covered_area_m2(r, cam.pixel_size_m);
    // Extent along x (rows/columns with coverage) equals the length, plus the exhaust tip.
    int first = -1, last = -1;
    for (int col = 0; col < cam.width_px; ++col) {
      bool any = false;
      for (int row = 0; row < cam.height_px; ++row) any |= r.coverage[0].at(row, col) > 0.0f;
      if (any && first < 0) first = col;
      if (any) last = col;
    }
    const double length = (last - first + 1) * cam.pixel_size_m;
    CAPTURE(c);
    CHECK(length == doctest::Approx(dims.length_m + 0.06).epsilon(0.02));
    // The footprint is the body rectangle plus the mirrors.
    CHECK(areas[c] ==
          doctest::Approx(dims.length_m * dims.width_m + 2 * 0.22 * 0.18).epsilon(0.01));
    const auto lo = mesh.bounds_min(), hi = mesh.bounds_max();
    CHECK(hi.z == doctest::Approx(dims.height_m));
    CHECK(lo.z >= 0.0f);
  }
  CHECK(areas[0] > areas[2]);
  CHECK(areas[2] > areas[1]);
}
