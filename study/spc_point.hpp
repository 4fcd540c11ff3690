// A study's single-pixel-camera set-up: a known image measured by double-permuted
// Walsh-Hadamard mirror patterns (0/1 form) onto one photodiode, with an EMVA-style detector,
// and reconstructed by spc/ (least squares, wavelet/DCT L1 or TV). Per point:
//   electrons_k = Phi t (A x)_k,    x = the image in [0, 1] (PNG value / (2^bits - 1)),
//   reading_k   = K (electrons_k + sqrt(electrons_k) n1 + sigma_d n2)   [DN], rounded to
//                 `bits` when bits > 0 (n1, n2 standard normal, seeded by the study seed),
// with Phi the electrons per second of a fully lit pixel of value 1 (flux x QE), t the
// exposure per pattern, K the gain (DN/e-), sigma_d the read noise (e-). The capture states
// this detector (spc/spc_capture.hpp SpcDetector), so the solver's noise radius comes from it;
// noise off: exact readings, solved with the noise-free rule. Figures: relative_l2 and psnr_db
// of the reconstructed image x' against x (both scaled to readings: x' Phi t K),
// acquisition_s = M t.
//   "spc": {
//     "image": "shapes-64.png",                  // relative to the study file; N a power of 2
//     "patterns": { "fraction": 0.25, "seed": 1 },   // or "measurements": M
//     "detector": { "noise": true, "electrons_per_pixel_per_s": 2e6, "exposure_s": 1e-3,
//                   "read_noise_electrons": 10, "gain_dn_per_electron": 1, "bits": 0 },
//     "solver":   { "name": "tv", "basis": "haar", "tolerance": 1e-4, "lambda": 0.1 } }
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_reconstruct.hpp"

namespace hcsl::study {

struct SpcSetup {
  Eigen::VectorXd image;  // row-major, in [0, 1]
  int width = 0, height = 0;
  std::int64_t measurements = 0;  // M
  std::uint64_t pattern_seed = 1;
  bool noise = true;
  double electrons_per_pixel_per_s = 2e6;
  double exposure_s = 1e-3;
  double read_noise_electrons = 10.0;
  double gain_dn_per_electron = 1.0;
  int bits = 0;
  spc::SpcReconstructOptions solver;
  std::uint64_t noise_seed = 1;  // the study seed
};

// Parses the "spc" document (after the point's changes); `base` is the study file's folder
// (for the image path). The study file's own node gives its lines; a changed document is
// parsed under `label` and its unknown keys refused. Throws ConfigError / IoError.
SpcSetup parse_spc_setup(const ConfigNode& node, const std::filesystem::path& base,
                         std::uint64_t seed);
SpcSetup parse_spc_setup(const nlohmann::json& document, const std::string& label,
                         const std::filesystem::path& base, std::uint64_t seed);

struct SpcFigures {
  double relative_l2 = 0.0;
  double psnr_db = 0.0;
  double acquisition_s = 0.0;
  std::string algorithm;
};

// Simulates the readings and reconstructs in memory. Deterministic for a set-up.
SpcFigures run_spc(const SpcSetup& setup);

// The capture a set-up's readings make (walsh-hadamard 0/1 patterns, the stated detector),
// e.g. to write it with spc::write_spc_capture_json and reconstruct it with `hcsl reconstruct`.
spc::SpcCapture simulate_spc_capture(const SpcSetup& setup);

}  // namespace hcsl::study
