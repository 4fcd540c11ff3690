#include "vehicles/vehicle_mesh.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.hpp"

namespace hcsl::vehicles {

const char* class_name(VehicleClass c) {
  switch (c) {
    case VehicleClass::FullSizePickup:
      return "full_size_pickup";
    case VehicleClass::CompactSedan:
      return "compact_sedan";
    case VehicleClass::MidSizePickup:
      return "mid_size_pickup";
  }
  return "unknown";
}

VehicleClass vehicle_class(int index) {
  if (index < 0 || index >= kVehicleClassCount)
    throw ValueError("vehicle class index " + std::to_string(index) + " is not 0, 1 or 2");
  return static_cast<VehicleClass>(index);
}

const char* part_name(Part p) {
  switch (p) {
    case Part::Body:
      return "body";
    case Part::Hood:
      return "hood";
    case Part::Windows:
      return "windows";
    case Part::Tires:
      return "tires";
    case Part::Exhaust:
      return "exhaust";
    case Part::Bed:
      return "bed";
    case Part::Occluder:
      return "occluder";
  }
  return "unknown";
}

namespace {
glm::vec3 v3(double x, double y, double z) {
  return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}
}  // namespace

void TriangleMesh::add_hexahedron(const std::array<glm::vec3, 8>& c,
                                  const std::array<Part, 6>& face_parts) {
  const auto base = static_cast<unsigned>(vertices.size());
  vertices.insert(vertices.end(), c.begin(), c.end());
  // Faces as quads (corner indices), in the order of face_parts.
  static constexpr unsigned kQuads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {1, 2, 6, 5},
                                            {0, 4, 7, 3}, {3, 7, 6, 2}, {0, 1, 5, 4}};
  for (int f = 0; f < 6; ++f) {
    const unsigned* q = kQuads[f];
    triangles.push_back({base + q[0], base + q[1], base + q[2]});
    triangles.push_back({base + q[0], base + q[2], base + q[3]});
    parts.push_back(face_parts[f]);
    parts.push_back(face_parts[f]);
  }
}

void TriangleMesh::add_box(const glm::vec3& lo, const glm::vec3& hi, Part part) {
  add_hexahedron({glm::vec3{lo.x, lo.y, lo.z},
                  {hi.x, lo.y, lo.z},
                  {hi.x, hi.y, lo.z},
                  {lo.x, hi.y, lo.z},
                  {lo.x, lo.y, hi.z},
                  {hi.x, lo.y, hi.z},
                  {hi.x, hi.y, hi.z},
                  {lo.x, hi.y, hi.z}},
                 {part, part, part, part, part, part});
}

void TriangleMesh::add_prism_y(double cx, double cz, double r, double y0, double y1, int sides,
                               Part part) {
  const auto base = static_cast<unsigned>(vertices.size());
  for (int i = 0; i < sides; ++i) {
    const double a = 2.0 * M_PI * (i + 0.5) / sides;
    vertices.push_back(v3(cx + r * std::cos(a), y0, cz + r * std::sin(a)));
    vertices.push_back(v3(cx + r * std::cos(a), y1, cz + r * std::sin(a)));
  }
  const auto n = static_cast<unsigned>(sides);
  for (unsigned i = 0; i < n; ++i) {
    const unsigned j = (i + 1) % n;
    triangles.push_back({base + 2 * i, base + 2 * j, base + 2 * j + 1});
    triangles.push_back({base + 2 * i, base + 2 * j + 1, base + 2 * i + 1});
    parts.push_back(part);
    parts.push_back(part);
  }
  for (unsigned i = 1; i + 1 < n; ++i) {  // the two caps as fans
    triangles.push_back({base, base + 2 * i, base + 2 * (i + 1)});
    triangles.push_back({base + 1, base + 2 * (i + 1) + 1, base + 2 * i + 1});
    parts.push_back(part);
    parts.push_back(part);
  }
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<unsigned>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + glm::uvec3(base));
  parts.insert(parts.end(), other.parts.begin(), other.parts.end());
}

TriangleMesh TriangleMesh::transformed(double heading_rad, const glm::vec3& offset) const {
  TriangleMesh out = *this;
  const double c = std::cos(heading_rad), s = std::sin(heading_rad);
  for (auto& v : out.vertices) {
    const double x = v.x, y = v.y;
    v = v3(c * x - s * y + offset.x, s * x + c * y + offset.y, v.z + offset.z);
  }
  return out;
}

glm::vec3 TriangleMesh::bounds_min() const {
  glm::vec3 lo(std::numeric_limits<float>::max());
  for (const auto& v : vertices) lo = glm::min(lo, v);
  return lo;
}

glm::vec3 TriangleMesh::bounds_max() const {
  glm::vec3 hi(std::numeric_limits<float>::lowest());
  for (const auto& v : vertices) hi = glm::max(hi, v);
  return hi;
}

VehicleDims nominal_dims(VehicleClass c) {
  VehicleDims d;
  switch (c) {
    case VehicleClass::FullSizePickup:  // regular/quad cab, long bed, tall hood
      d.length_m = 5.8, d.width_m = 2.0, d.height_m = 1.9;
      d.clearance_m = 0.45, d.beltline_m = 1.25;
      d.hood_length_m = 1.85, d.nose_drop_m = 0.10;
      d.windshield_run_m = 0.55, d.rear_window_run_m = 0.10, d.roof_inset_m = 0.12;
      d.bed_length_m = 2.35, d.bed_floor_m = 0.85, d.trunk_length_m = 0;
      d.front_overhang_m = 0.95, d.wheelbase_m = 3.57;
      d.tire_radius_m = 0.40, d.tire_width_m = 0.28;
      break;
    case VehicleClass::CompactSedan:  // low, sloped windshield and rear window, trunk
      d.length_m = 4.4, d.width_m = 1.75, d.height_m = 1.45;
      d.clearance_m = 0.15, d.beltline_m = 0.95;
      d.hood_length_m = 1.05, d.nose_drop_m = 0.22;
      d.windshield_run_m = 0.75, d.rear_window_run_m = 0.55, d.roof_inset_m = 0.18;
      d.bed_length_m = 0, d.bed_floor_m = 0, d.trunk_length_m = 0.85;
      d.front_overhang_m = 0.85, d.wheelbase_m = 2.60;
      d.tire_radius_m = 0.31, d.tire_width_m = 0.20;
      break;
    case VehicleClass::MidSizePickup:  // crew cab, short bed
      d.length_m = 5.2, d.width_m = 1.85, d.height_m = 1.8;
      d.clearance_m = 0.35, d.beltline_m = 1.10;
      d.hood_length_m = 1.45, d.nose_drop_m = 0.12;
      d.windshield_run_m = 0.60, d.rear_window_run_m = 0.10, d.roof_inset_m = 0.12;
      d.bed_length_m = 1.50, d.bed_floor_m = 0.75, d.trunk_length_m = 0;
      d.front_overhang_m = 0.90, d.wheelbase_m = 3.20;
      d.tire_radius_m = 0.38, d.tire_width_m = 0.26;
      break;
  }
  return d;
}

VehicleDims jitter_dims(const VehicleDims& n, double fraction, Rng& rng) {
  const double sl = 1.0 + rng.uniform(-fraction, fraction);
  const double sw = 1.0 + rng.uniform(-fraction, fraction);
  const double sh = 1.0 + rng.uniform(-fraction, fraction);
  const double shood = 1.0 + rng.uniform(-0.5 * fraction, 0.5 * fraction);
  const double sbed = 1.0 + rng.uniform(-0.5 * fraction, 0.5 * fraction);
  VehicleDims d = n;
  d.length_m *= sl;
  d.hood_length_m *= sl * shood;
  d.bed_length_m *= sl * sbed;
  d.trunk_length_m *= sl * sbed;
  d.windshield_run_m *= sl;
  d.rear_window_run_m *= sl;
  d.front_overhang_m *= sl;
  d.wheelbase_m *= sl;
  d.width_m *= sw;
  d.roof_inset_m *= sw;
  d.tire_width_m *= sw;
  d.height_m *= sh;
  d.clearance_m *= sh;
  d.beltline_m *= sh;
  d.nose_drop_m *= sh;
  d.bed_floor_m *= sh;
  d.tire_radius_m *= sh;
  return d;
}

void check_dims(const VehicleDims& d) {
  auto fail = [](const std::string& what) {
    throw ValueError("vehicle dimensions are inconsistent: " + what);
  };
  if (!(d.length_m > 0 && d.width_m > 0 && d.height_m > 0))
    fail("length, width and height must be positive");
  if (d.cab_length_m() <= d.windshield_run_m + d.rear_window_run_m + 0.2)
    fail("the cab is too short for its windshield and rear window");
  if (!(d.clearance_m < d.beltline_m && d.beltline_m < d.height_m))
    fail("need clearance < beltline < height");
  if (d.bed_length_m > 0 && !(d.bed_floor_m > d.clearance_m && d.bed_floor_m < d.beltline_m))
    fail("the bed floor must lie between the clearance and the beltline");
  if (d.wheelbase_m + d.front_overhang_m > d.length_m)
    fail("the wheelbase does not fit the length");
  if (2.0 * d.roof_inset_m >= d.width_m) fail("the roof inset exceeds the width");
}

TriangleMesh build_vehicle_mesh(const VehicleDims& d) {
  check_dims(d);
  TriangleMesh m;
  const double hl = 0.5 * d.length_m, hw = 0.5 * d.width_m;
  const double x_hood = hl - d.hood_length_m;      // rear edge of the hood
  const double x_cab = x_hood - d.cab_length_m();  // rear edge of the cab
  const double z0 = d.clearance_m, zb = d.beltline_m, zt = d.height_m;
  const Part B = Part::Body, W = Part::Windows, H = Part::Hood;

  // Hood / engine block: top (and grille) hot; its top slopes down towards the nose.
  const double z_hood_rear = zb - 0.04, z_nose = zb - 0.04 - d.nose_drop_m;
  m.add_hexahedron({v3(x_hood, -hw, z0), v3(hl, -hw, z0), v3(hl, hw, z0), v3(x_hood, hw, z0),
                    v3(x_hood, -hw, z_hood_rear), v3(hl, -hw, z_nose), v3(hl, hw, z_nose),
                    v3(x_hood, hw, z_hood_rear)},
                   {B, H, H, B, B, B});
  // Lower cab.
  m.add_box(v3(x_cab, -hw, z0), v3(x_hood, hw, zb), B);
  // Greenhouse: roof is body, the four sloped/vertical sides are glass.
  const double wi = 0.04, ri = d.roof_inset_m;
  const double xr0 = x_cab + 0.03 + d.rear_window_run_m, xr1 = x_hood - d.windshield_run_m;
  m.add_hexahedron({v3(x_cab + 0.03, -hw + wi, zb), v3(x_hood, -hw + wi, zb),
                    v3(x_hood, hw - wi, zb), v3(x_cab + 0.03, hw - wi, zb), v3(xr0, -hw + ri, zt),
                    v3(xr1, -hw + ri, zt), v3(xr1, hw - ri, zt), v3(xr0, hw - ri, zt)},
                   {B, B, W, W, W, W});
  // Mirrors on both sides at the front of the cab.
  const double xm = x_hood - d.windshield_run_m * 0.6;
  m.add_box(v3(xm - 0.22, hw, zb), v3(xm, hw + 0.18, zb + 0.22), B);
  m.add_box(v3(xm - 0.22, -hw - 0.18, zb), v3(xm, -hw, zb + 0.22), B);

  if (d.bed_length_m > 0) {
    // Bed: floor (its own part, the bed liner) and four walls up to the beltline.
    const double xb0 = -hl, xb1 = -hl + d.bed_length_m, t = 0.07;
    m.add_box(v3(xb0, -hw, z0), v3(xb1, hw, d.bed_floor_m), Part::Bed);
    m.add_box(v3(xb0, -hw, d.bed_floor_m), v3(xb1, -hw + t, zb), B);
    m.add_box(v3(xb0, hw - t, d.bed_floor_m), v3(xb1, hw, zb), B);
    m.add_box(v3(xb0, -hw + t, d.bed_floor_m), v3(xb0 + t, hw - t, zb), B);  // tailgate
    m.add_box(v3(xb1 - t, -hw + t, d.bed_floor_m), v3(xb1, hw - t, zb), B);  // front wall
  }
  if (d.trunk_length_m > 0) {
    const double xt0 = -hl, xt1 = -hl + d.trunk_length_m, z_tail = zb - 0.06;
    m.add_hexahedron({v3(xt0, -hw, z0), v3(xt1, -hw, z0), v3(xt1, hw, z0), v3(xt0, hw, z0),
                      v3(xt0, -hw, z_tail), v3(xt1, -hw, zb), v3(xt1, hw, zb), v3(xt0, hw, z_tail)},
                     {B, B, B, B, B, B});
  }
  // Tyres: outer faces just inside the body sides, so they show below the sills when oblique.
  const double x_front_axle = hl - d.front_overhang_m, x_rear_axle = x_front_axle - d.wheelbase_m;
  const double y_out = hw - 0.01, y_in = hw - 0.01 - d.tire_width_m;
  for (double xa : {x_front_axle, x_rear_axle}) {
    m.add_prism_y(xa, d.tire_radius_m, d.tire_radius_m, y_in, y_out, 12, Part::Tires);
    m.add_prism_y(xa, d.tire_radius_m, d.tire_radius_m, -y_out, -y_in, 12, Part::Tires);
  }
  // Exhaust pipe under the rear on the right, sticking out 6 cm behind the bumper.
  m.add_box(v3(-hl - 0.06, -hw + 0.25, z0 - 0.13), v3(-hl + 0.8, -hw + 0.36, z0 - 0.02),
            Part::Exhaust);
  return m;
}

}  // namespace hcsl::vehicles
