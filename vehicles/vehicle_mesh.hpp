// The three parametric vehicle classes of the synthetic infrared data set (thesis ch. 5: a
// full-size pickup, a compact sedan and a mid-size pickup) as triangle meshes with named parts.
// Vehicle frame: x forward (the front bumper at +length/2), y to the left, z up, the ground at
// z = 0 and the footprint centred on the origin. All lengths in metres.
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.hpp"

namespace hcsl::vehicles {

// Class index order of every data set (dataset.json "classes").
enum class VehicleClass : int { FullSizePickup = 0, CompactSedan = 1, MidSizePickup = 2 };
inline constexpr int kVehicleClassCount = 3;
// "full_size_pickup", "compact_sedan", "mid_size_pickup".
const char* class_name(VehicleClass c);
VehicleClass vehicle_class(int index);  // throws ValueError outside 0..2

// Surface parts; each has its own temperature and emissivity (thermal.hpp).
enum class Part : std::uint8_t { Body, Hood, Windows, Tires, Exhaust, Bed, Occluder };
inline constexpr int kPartCount = 7;
const char* part_name(Part p);

struct TriangleMesh {
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;
  std::vector<Part> parts;  // one per triangle

  // A hexahedron from 8 corners: 0-3 the bottom face counter-clockwise seen from above starting
  // at (-x, -y), 4-7 the top face in the same order. face_parts: bottom, top, front (+x),
  // rear (-x), left (+y), right (-y).
  void add_hexahedron(const std::array<glm::vec3, 8>& corners,
                      const std::array<Part, 6>& face_parts);
  void add_box(const glm::vec3& lo, const glm::vec3& hi, Part part);
  // A regular n-gon prism with its axis along y (a tyre): centre (x, z), radius, y range.
  void add_prism_y(double center_x, double center_z, double radius_m, double y0, double y1,
                   int sides, Part part);
  void append(const TriangleMesh& other);
  // Rotation about z by heading_rad, then translation by offset.
  TriangleMesh transformed(double heading_rad, const glm::vec3& offset) const;
  glm::vec3 bounds_min() const;
  glm::vec3 bounds_max() const;
};

// Shape parameters of one vehicle. The cab length is what remains of the overall length after
// the hood and the bed (pickups) or trunk (sedan).
struct VehicleDims {
  double length_m = 0, width_m = 0, height_m = 0;
  double clearance_m = 0;        // underside of the body above the ground
  double beltline_m = 0;         // top of the lower body: bed rails, trunk lid, cab sills
  double hood_length_m = 0;      // front block over the engine
  double nose_drop_m = 0;        // the hood is this much lower at the very front
  double windshield_run_m = 0;   // horizontal run of the windshield slope
  double rear_window_run_m = 0;  // horizontal run of the rear window slope
  double roof_inset_m = 0;       // the roof is narrower than the cab by this on each side
  double bed_length_m = 0;       // pickups (0: none)
  double bed_floor_m = 0;        // height of the bed floor
  double trunk_length_m = 0;     // sedan (0: none)
  double front_overhang_m = 0;   // front bumper to front axle
  double wheelbase_m = 0;
  double tire_radius_m = 0, tire_width_m = 0;

  double cab_length_m() const { return length_m - hood_length_m - bed_length_m - trunk_length_m; }
};

// The nominal shape of each class (full-size pickup 5.8 x 2.0 x 1.9 m with a long bed and a short
// cab, compact sedan 4.4 x 1.75 x 1.45 m, mid-size pickup 5.2 x 1.85 x 1.8 m with a crew cab and
// a short bed).
VehicleDims nominal_dims(VehicleClass c);
// Per-instance variation: length, width and height each scaled by an independent factor
// uniform in [1 - fraction, 1 + fraction] (all lengths along x follow the length factor), and
// the hood/bed proportions by a further +-fraction/2.
VehicleDims jitter_dims(const VehicleDims& nominal, double fraction, Rng& rng);
// Throws ValueError when the parts do not fit (e.g. a negative cab length).
void check_dims(const VehicleDims& d);

// The mesh of one vehicle: lower body, hood (engine block), greenhouse (roof = Body, glass =
// Windows), bed floor and walls (pickups) or trunk (sedan), mirrors, four tyres, an exhaust pipe.
TriangleMesh build_vehicle_mesh(const VehicleDims& d);

}  // namespace hcsl::vehicles
