// The response matrix of a spectral capture: R (J x K), R_jk = the band-effective scattering
// coefficient per unit density (1/mm) of material k in pattern set j, read from the capture's
// own pattern_sets[].material_responses (core/capture.hpp; no ground truth needed), with the
// matching extinction matrix. Set j measures, per voxel, sum_k R_jk density_k h (scattering
// depth): unmixing (recon/unmixing.hpp) inverts that sum.
//
// Separability: the bands separate the materials when R has full column rank K. The figure of
// merit is the 2-norm condition number of R with unit-norm columns, kappa = s_max / s_min (SVD):
// it does not depend on each material's density unit, is 1 for bands that each see one material
// alone and infinite when two materials' responses are parallel (the bands see them in the same
// proportion). Noise in the measurements is amplified up to kappa-fold in the densities.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "recon/problem.hpp"

namespace hcsl::recon {

// Above this kappa the bands are reported as unable to separate the materials (a warning; the
// unmixing still runs). Measured (bench/unmixing_band_study overlap|subsets, docs/results.md):
// on the red/cyan scene with one band moved into the other's spectral proportion, every band at
// the same SNR, the worst material's error reaches 10x its well-conditioned value at
// kappa = 4.55, at 30 dB and at 20 dB alike (the error grows about as kappa^2 there). Elsewhere
// the 10x point lies higher (the same pair with one camera sigma for all bands: 4.75-7.1; four
// dyes through 4 of 8 bands: 12-25), so 4.5 is a safe bound, not an exact one: no configuration
// measured (143, two noise models, 30 and 20 dB) exceeds 10x at kappa <= 4.5, while some above
// it stay within 10x. Neither the noise-whitened kappa nor the noise amplification below gives
// one threshold across these set-ups, so the warning uses the plain kappa.
inline constexpr double kMaxSeparableCondition = 4.5;

struct ResponseMatrix {
  std::vector<std::string> sets;       // J, capture order (rows)
  std::vector<std::string> materials;  // K, the capture's order (columns)
  Matrix scattering_per_mm;            // J x K
  Matrix extinction_per_mm;            // J x K
};

// The responses of `sets` (empty: every set), or nullopt when the capture carries none.
// Throws ValueError naming a set that is not in the capture.
std::optional<ResponseMatrix> read_response_matrix(const Capture& capture,
                                                   const std::vector<std::string>& sets = {});

struct Separability {
  // kappa of the column-normalised R; +infinity when a column is zero or R is rank deficient
  // (s_min <= 1e-12 s_max), and for J < K.
  double condition_number = std::numeric_limits<double>::infinity();
  // The largest per-material noise amplification of least-squares unmixing against bands that
  // saw each material alone with the same light: max_k sqrt([(C^T C)^-1]_kk), C the (whitened)
  // unit-column R (the variance inflation factor's root; 1 <= it <= condition_number).
  double noise_amplification = std::numeric_limits<double>::infinity();
  bool separable = false;  // condition_number <= max_condition
  // Why not, naming the materials: J < K, a material no band sees, or the two materials whose
  // normalised responses are closest to parallel (their cosine). Empty when separable.
  std::string reason;
};

// noise_sigma_per_set (J values, one measurement's noise in scattering depth, recon/problem.hpp
// noise_sigma) and patterns_per_set (M_j): when given and all positive, kappa is that of the
// noise-whitened R, rows weighted by sqrt(M_j) / sigma_j before the columns are normalised
// (equal sigma and M: the plain kappa). Otherwise (noise-free, or a sigma of 0) the plain kappa.
Separability analyse_separability(const ResponseMatrix& r,
                                  double max_condition = kMaxSeparableCondition,
                                  const std::vector<double>& noise_sigma_per_set = {},
                                  const std::vector<double>& patterns_per_set = {});

}  // namespace hcsl::recon
