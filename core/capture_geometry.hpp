// Capture format version 2: the calibrated instrument geometry, as plain data (no geometry/ or
// GLM types in core; geometry/ converts it). docs/capture-format.md, "Version 2", documents
// every key. Units are in the names (mm, um, px, deg, sr).
//
// Conventions (the same in the JSON and here):
// - Every rotation R is world <- local: a local vector v has world coordinates R v, so the
//   columns of R are the local axes in world coordinates. R[r] is row r, as in the JSON
//   ("rotation": [[R00, R01, R02], [R10, R11, R12], [R20, R21, R22]]). R must be orthonormal
//   with det +1: max |R R^T - I| <= 1e-6 and |det R - 1| <= 1e-6 (kRotationTolerance).
// - Volume: voxel index coordinates p (voxel (i, j, k) covers [i, i+1) x [j, j+1) x [k, k+1))
//   map to world mm as  world = origin_mm + R_volume (h p),  h = voxel_size_mm; origin_mm is the
//   world position of the corner of voxel (0, 0, 0).
// - Camera: local axes x = image columns increasing, y = image rows increasing (down), z = the
//   viewing direction; local origin = position_mm (the pinhole, or any point on the
//   orthographic camera's central ray). A point with camera coordinates (X, Y, Z) lands at
//     pinhole (Z > 0):  u = X/Z, v = Y/Z, d = 1 + k1 (u^2 + v^2) + k2 (u^2 + v^2)^2,
//                       col = cx + (f / p) u d,  row = cy + (f / p) v d,
//                       f = focal_length_mm, p = pixel_pitch_um / 1000 (mm);
//     orthographic:     col = cx + X / q,  row = cy + Y / q,  q = pixel_pitch_at_object_um / 1000.
//   Sensor pixel (col c, row r) covers [c, c+1) x [r, r+1); (cx, cy) = principal_point_px,
//   default (width_px / 2, height_px / 2), in sensor (unbinned) pixels. b x b pixels form one
//   superpixel (binning b divides width and height).
// - Projector: local axes x = stripe index increasing before the Dove rotation, y = along the
//   stripes, z = the light's direction; local origin = position_mm (the exit pupil of a
//   divergent projector; any point on the central ray of a collimated one). A point with
//   projector coordinates (X, Y, Z) has pattern-plane coordinates
//     collimated:  (a, b) = (X, Y);       divergent (Z > 0 only):  (a, b) = (X, Y) T / Z,
//   T = throw_distance_mm. The Dove prism turns the pattern by 2 theta (theta = dove_angle_deg)
//   about +z (x towards y), so the stripe coordinate is
//     s_f = ( a cos 2theta + b sin 2theta) / P + N / 2,   along = -a sin 2theta + b cos 2theta,
//   P = stripe_pitch_mm, N = stripes. Stripe s lights s_f in [s, s+1) for s = 0..N-1 (the
//   central ray passes between stripes N/2 - 1 and N/2 for even N), and |along| <=
//   stripe_length_mm / 2 when a length is given.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace hcsl {

class ConfigNode;
struct CaptureGeometry;

using Vec3d = std::array<double, 3>;
using Rotation3d = std::array<std::array<double, 3>, 3>;  // rows

inline constexpr Rotation3d kIdentityRotation{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
inline constexpr double kRotationTolerance = 1e-6;

enum class CalibratedCameraModel { pinhole, orthographic };
enum class CalibratedProjectorModel { collimated, divergent };

std::string to_string(CalibratedCameraModel model);
std::string to_string(CalibratedProjectorModel model);
// ValueError naming the value and the choices.
CalibratedCameraModel calibrated_camera_model_from_string(const std::string& text);
CalibratedProjectorModel calibrated_projector_model_from_string(const std::string& text);

// Pose of the voxel grid. Its size (voxels) and voxel_size_mm are CaptureGeometry's
// volume_voxels and voxel_size_mm, as in version 1.
struct CalibratedVolume {
  Vec3d origin_mm{0.0, 0.0, 0.0};           // world position of the corner of voxel (0, 0, 0)
  Rotation3d rotation = kIdentityRotation;  // world <- volume index axes
};

// Camera intrinsics and pose. width_px x height_px and binning are CaptureGeometry's
// frame_width_px, frame_height_px and binning (the frame size is the sensor size).
// The keys of the other model must stay 0 / absent.
struct CalibratedCamera {
  CalibratedCameraModel model = CalibratedCameraModel::pinhole;
  // pinhole
  double focal_length_mm = 0.0;
  double pixel_pitch_um = 0.0;
  double f_number = 0.0;
  std::optional<std::array<double, 2>> principal_point_px;  // absent: (width/2, height/2)
  double radial_k1 = 0.0;
  double radial_k2 = 0.0;
  // orthographic (telecentric)
  double pixel_pitch_at_object_um = 0.0;
  double collection_solid_angle_sr = 0.0;
  // pose
  Vec3d position_mm{0.0, 0.0, 0.0};
  Rotation3d rotation = kIdentityRotation;  // world <- camera
};

struct CalibratedProjector {
  CalibratedProjectorModel model = CalibratedProjectorModel::collimated;
  int stripes = 0;                 // N; equals every pattern set's stripes
  double stripe_pitch_mm = 0.0;    // collimated: at the object; divergent: on the stripe plane
  double throw_distance_mm = 0.0;  // divergent only (distance of the stripe plane); else 0
  std::optional<double> stripe_length_mm;  // absent: unbounded
  double dove_angle_deg = 0.0;             // stripes turned by 2x this about the projector's +z
  Vec3d position_mm{0.0, 0.0, 0.0};
  Rotation3d rotation = kIdentityRotation;  // world <- projector
};

struct CalibratedGeometry {
  CalibratedVolume volume;
  CalibratedCamera camera;
  CalibratedProjector projector;
};

// max |R R^T - I| over the 9 entries, and det R.
double rotation_orthonormality_error(const Rotation3d& rotation);
double rotation_determinant(const Rotation3d& rotation);

// The principal point in sensor pixels: the stated one, else (width_px / 2, height_px / 2).
std::array<double, 2> principal_point_px(const CaptureGeometry& geometry);

// The aligned-orthographic layout of version 1 as a calibrated geometry (orthographic camera,
// collimated projector, volume at the origin unrotated), for a capture that needs version 2
// (per-stripe spectra) but was laid out as in version 1. Stripe and superpixel of every voxel are
// unchanged. Version 1 does not record the camera's collection solid angle, so the caller gives it.
// Throws ValueError when the layout is inconsistent, or is a mirror image (no rotation with
// det +1 takes the camera's axes to the frame axes; the twin's layout is not).
CalibratedGeometry calibrated_from_aligned(const CaptureGeometry& aligned, int stripes,
                                           double collection_solid_angle_sr);

// -- used by core/capture.cpp ------------------------------------------------------------------
// Checks every v2 geometry value (finite, positive where required, rotations, binning divides
// the sensor, the other model's keys unset). Throws ConfigError(source, 0, "geometry.KEY", ...).
void validate_calibrated_geometry(const CaptureGeometry& geometry, const std::string& source);
// The version-2 "geometry" object.
nlohmann::json calibrated_geometry_json(const CaptureGeometry& geometry);
// Reads a version-2 "geometry" object (refusing version-1 keys) into `geometry`.
void read_calibrated_geometry(const ConfigNode& node, CaptureGeometry& geometry);

}  // namespace hcsl
