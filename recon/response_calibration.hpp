// Calibrating the spectral response matrix from a capture of known samples (`hcsl
// calibrate-response CAPTURE --reference VOLUMES`), so that a real instrument can supply
// pattern_sets[].material_responses (core/capture.hpp).
//
// With reference densities x_k of the K materials known, set j measures
//   y_j = sum_k R_jk b_jk + noise,   b_jk = A_j (h x_k)
// (A_j the set's operator, recon/set_operators.hpp; R_jk the band-effective scattering
// coefficient, 1/mm at unit density). Each row of R is the linear least-squares fit
// r_j = argmin ||B_j r - y_j||_2, B_j = [b_j1 .. b_jK] (column-pivoted QR), with the standard
// errors sqrt(diag(s_j^2 (B_j^T B_j)^-1)), s_j the camera-model noise sigma of the set when the
// capture states one (> 0), else the residual estimate ||B_j r_j - y_j|| / sqrt(n_j - K).
// Noise-free the fit is exact up to the model: it recovers the twin's responses to 1e-3
// (tests/recon/test_unmixing.cpp). Only scattering is calibrated (the dilute model: the
// extinction needs an attenuated fit, not implemented).
// Refused (ValueError naming what): a reference without a material, a material whose reference
// images are linearly dependent on the others' in some set (the samples cannot separate them),
// and a reference grid of another size than the capture's volume.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "recon/problem.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

struct ReferenceDensity {
  std::string material;
  scene::DenseGrid density;  // the capture's volume size
};

struct ResponseCalibration {
  std::vector<std::string> sets;          // J
  std::vector<std::string> materials;     // K
  Matrix scattering_per_mm;               // J x K, the estimate
  Matrix standard_error_per_mm;           // J x K, one standard deviation
  std::vector<double> relative_residual;  // per set, ||B r - y|| / ||y||
  std::vector<double> noise_sigma;        // per set: s_j above (scattering depth)
};

ResponseCalibration calibrate_response(const Capture& capture,
                                       const std::vector<ReferenceDensity>& reference,
                                       const std::vector<std::string>& sets = {},
                                       const PreprocessOptions& preprocess = {});

// Reads the reference grids named `materials` from a .vdb (empty: every grid of the file),
// checking their size against the capture. IoError/ValueError naming the file and grid.
std::vector<ReferenceDensity> read_reference_volumes(const std::filesystem::path& vdb,
                                                     const Capture& capture,
                                                     const std::vector<std::string>& materials);

}  // namespace hcsl::recon
