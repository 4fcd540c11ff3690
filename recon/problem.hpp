// The reconstruction problem of a capture in the aligned geometry (Gu et al. 2008; thesis 3.2):
// every superpixel row r sees the voxel row x_r (nx voxels along the line of sight) through the
// same M x nx matrix Phi, so the whole capture is the matrix equation Y = Phi X with
//   Y: M x R measurements, X: nx x R unknowns, R = ny * nz rows (r = k * ny + j, frame row k,
//   column j: docs/capture-format.md).
// Units: Y is in scattering depth (frames minus dark, divided by the set's
// dn_per_unit_scattering_depth), so X is the per-voxel scattering depth sigma_s * h and needs no
// other calibration. recon/ reads only the capture directory (never twin/).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "core/capture.hpp"

namespace hcsl::recon {

using Matrix = Eigen::MatrixXd;  // column-major: one column per row r
using Vector = Eigen::VectorXd;

struct PreprocessOptions {
  bool subtract_dark = true;  // dark frames (the set's own, else the capture's), else the offset
  bool flat_field = false;  // divide by the normalised mean flat frame (the capture must have one)
  bool mask_non_finite = false;  // exclude NaN/Inf pixels instead of refusing the capture
  bool censor_saturated = true;  // exclude pixels at the ADC ceiling or the full well
};

struct AlignedProblem {
  std::string set_name;
  int nx = 0, ny = 0, nz = 0;
  double voxel_size_mm = 1.0;
  Matrix phi;  // M x nx: stripe codes times the stripe coverage of each voxel (0/1 for N = nx)
  Matrix y;    // M x R, scattering-depth units
  // Standard deviation of one measurement in scattering-depth units, from the camera model
  // (shot + read + quantisation noise at the mean signal of the valid measurements); 0 for an
  // ideal camera.
  double noise_sigma = 0.0;
  // The shot noise's share: the variance of a measurement of value y is about
  // noise_sigma^2 + noise_variance_slope (y - mean(y)) (scattering-depth units; 0 for an ideal
  // camera). The per-superpixel balls of l1-constrained use it (recon/volume_constrained_l1.hpp).
  double noise_variance_slope = 0.0;
  // valid[m + M r] = 0: measurement (m, r) has no valid pixel (recon/pixel_mask.hpp) and is
  // excluded from the fit (y is 0 there). Empty when every measurement is valid.
  std::vector<std::uint8_t> valid;
  long saturated_pixels = 0, non_finite_pixels = 0, missing_measurements = 0;
  long dead_pixels = 0;               // pixels of the capture's dead-pixel mask (per frame)
  std::vector<std::string> warnings;  // e.g. duplicate or all-zero patterns, all-zero frames

  int patterns() const { return static_cast<int>(phi.rows()); }
  int rows() const { return ny * nz; }
};

// Builds Phi and Y for one pattern set. Loads and bins every frame of the set (over its valid
// pixels, recon/pixel_mask.hpp: the capture's dead-pixel mask, when it has one, applies to every
// frame, dark and flat frame), subtracts the dark level, optionally flat-fields, and divides by
// dn_per_unit_scattering_depth. Non-finite pixels are refused naming the file and the pixel
// unless options.mask_non_finite; flat_field without flat frames is refused. Throws
// ConfigError/IoError naming the file for a capture that cannot be read; adds warnings (and
// logs them) for degenerate but valid inputs.
AlignedProblem load_aligned_problem(const Capture& capture, const std::string& set_name,
                                    const PreprocessOptions& options = {});

// True for a v1 capture and for a calibrated (v2) capture whose rig is the aligned layout
// (geometry::is_aligned_layout): both are reconstructed with the aligned operator.
bool is_aligned_capture(const Capture& capture);

// The same preprocessing for a calibrated (version 2) capture, whose superpixels do not map to
// voxel rows: y is M x P over the camera's superpixels p = row * columns + col, valid[m + M p];
// phi is M x 0 (there is no aligned Phi: recon/light_transport.hpp builds the operator) and
// rows() does not apply (use y.cols()). ConfigError naming geometry.model for a v1 capture.
AlignedProblem load_calibrated_measurements(const Capture& capture, const std::string& set_name,
                                            const PreprocessOptions& options = {});

// Phi from codes: Phi(m, i) = sum_s code_m[s] g_s f(s, i), f = fraction of voxel i covered by
// stripe s, g_s = the stripe's relative irradiance (empty: 1 for every stripe).
Matrix measurement_matrix(const std::vector<std::vector<std::uint8_t>>& codes, int nx,
                          const std::vector<double>& stripe_weight = {});

}  // namespace hcsl::recon
