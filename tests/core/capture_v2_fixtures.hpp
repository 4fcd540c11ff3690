// Shared by the capture-v2 tests (test_core and test_recon): rotations from axis and angle, and
// a small calibrated capture that uses every version-2 field.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "core/capture.hpp"

namespace capture_v2_fixtures {

// Rodrigues: the rotation by `deg` about the unit vector `axis`, rows of the matrix.
inline hcsl::Rotation3d rotation_about(std::array<double, 3> axis, double deg) {
  const double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double& a : axis) a /= n;
  const double t = deg * std::numbers::pi / 180.0, c = std::cos(t), s = std::sin(t);
  const auto [x, y, z] = axis;
  return {{{c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s},
           {y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s},
           {z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)}}};
}

// Volume 4 x 3 x 5 voxels of 0.25 mm, tilted; a pinhole camera of 8 x 6 px with binning 2;
// a divergent projector of 4 stripes (the set's N) with a Dove angle; per-stripe spectra for
// both ground-truth grids. Frames and images as in capture_fixtures::make_capture.
inline hcsl::Capture make_v2_capture(const std::string& ext = ".exr") {
  hcsl::Capture c;
  auto& g = c.geometry;
  g.model = "calibrated";
  g.volume_voxels = {4, 3, 5};
  g.voxel_size_mm = 0.25;
  g.binning = 2;
  g.frame_width_px = 8;
  g.frame_height_px = 6;
  hcsl::CalibratedGeometry cal;
  cal.volume.origin_mm = {-0.5, -0.375, -0.625};
  cal.volume.rotation = rotation_about({0.3, -1.0, 0.2}, 10.0);
  auto& cam = cal.camera;
  cam.model = hcsl::CalibratedCameraModel::pinhole;
  cam.focal_length_mm = 25.0;
  cam.pixel_pitch_um = 3.45;
  cam.f_number = 5.6;
  cam.principal_point_px = std::array<double, 2>{4.25, 2.875};
  cam.radial_k1 = -0.0125;
  cam.radial_k2 = 0.001953125;
  cam.position_mm = {0.1, -300.0, 0.2};
  cam.rotation = rotation_about({1.0, 0.0, 0.0}, -90.0);
  auto& proj = cal.projector;
  proj.model = hcsl::CalibratedProjectorModel::divergent;
  proj.stripes = 4;
  proj.stripe_pitch_mm = 0.3125;
  proj.throw_distance_mm = 250.0;
  proj.stripe_length_mm = 20.0;
  proj.dove_angle_deg = 22.5;
  proj.position_mm = {-176.7766952966369, 0.0, 176.7766952966369};
  proj.rotation = rotation_about({0.0, 1.0, 0.0}, 135.0);
  g.calibrated = cal;

  c.camera.noise = true;
  c.camera.bits = 12;
  c.camera.gain_dn_per_electron = 0.5;
  c.camera.dark_offset_dn = 100.0;
  hcsl::PatternSet set;
  set.name = "white";
  set.stripes = 4;
  set.codes = {{1, 0, 1, 1}, {0, 1, 1, 0}, {1, 1, 0, 0}};
  set.exposure_s = 0.02;
  set.dn_per_unit_scattering_depth = 1234.5;
  set.scattering_factors = {0.5, 0.25};
  set.stripe_irradiance_relative = {1.0, 0.75, 0.5, 0.125};
  set.stripe_scattering_factors = {{1.0, 0.5, 0.25, 0.0}, {0.1, 0.2, 0.3, 0.4}};
  c.pattern_sets = {set};
  c.frames = {{"frame_002" + ext, "white", 2},
              {"frame_000" + ext, "white", 0},
              {"frame_001" + ext, "white", 1}};
  c.dark_frames = {"dark_000" + ext};
  c.ground_truth = hcsl::CaptureGroundTruth{"truth.vdb", {"ink", "milk"}, {0.5, 0.25}, {0.1, 0.0}};
  return c;
}

}  // namespace capture_v2_fixtures
