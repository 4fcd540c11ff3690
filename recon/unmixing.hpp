// Joint spectral unmixing of a capture: with K materials whose responses the capture carries
// (pattern_sets[].material_responses, recon/response_matrix.hpp) and J >= K pattern sets,
// reconstruct the K material densities directly from all sets at once,
//   min  sum_k sum_v x_k,v   s.t.  ||U x - y||_2 <= epsilon,  x >= 0       (eq. 11, jointly)
// with U the block operator y_j = A_j (sum_k R_jk h x_k) (recon/unmixing_operator.hpp), instead of
// one "what its band sees" volume per set. Units: x is density (dimensionless, the material's own
// scale: sigma_s(band) = density x scattering_per_mm), y scattering depth.
//
// Solvers:
//   aligned captures (v1, and v2 on the aligned layout): U is the aligned operator of the joint
//     per-row matrix Phi_joint (sum_j M_j x K nx); each voxel row is solved by the non-negative
//     L1 solver of recon/nonneg_l1.hpp (noise-free: NNLS with a uniqueness certificate, else the
//     exact LP; noisy: the per-row lasso on the eq. 11 ball).
//   any other geometry, and aligned captures with missing measurements: FISTA non-negative least
//     squares over U (recon/volume_solvers.hpp solve_nnls_fista) with unit-norm column scaling,
//     missing measurements masked out.
// epsilon defaults to sqrt(sum_j M_j sigma_j^2) per voxel row (sigma_j: set j's noise).
// Attenuation (recon/attenuation.hpp): per set j the extinction per voxel is
// sigma_t,j = sum_k ext_jk x_k (the capture's material_responses extinction_per_mm), the forward
// model y_j = A_j diag(t_j(x)) sum_k R_jk x_k with t_j the aligned closed form (aligned captures)
// or the rig's per-voxel light and view transmittances (calibrated ones). Decided as per-set
// reconstruction decides (decide_attenuation: requested, else the provenance, else the estimated
// optical depth); the fixed point re-solves the joint problem with t_j held fixed each iteration
// (aligned rows: every row its own joint matrix [R_jk Phi_j diag(t_j,r)], solved by the same
// per-row solver; otherwise FISTA over the column-scaled blocks), with the divergence tests of
// the aligned loop: a diverged run keeps the dilute unmixing, warns and reports converged false.
// Not modelled: TV per material.
// Refused (ValueError naming capture.json): a capture without responses, J < K (with the
// reason), a set that is not in the capture. Warned (report.warnings, logged): the condition
// number of R above kMaxSeparableCondition, with the reason.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "recon/attenuation.hpp"
#include "recon/problem.hpp"
#include "recon/response_matrix.hpp"
#include "recon/solve_options.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

struct UnmixingOptions {
  std::vector<std::string> sets;  // empty: every pattern set
  std::optional<double> epsilon;  // per voxel row (aligned) or in total (FISTA); nullopt: above
  double tolerance = 1e-6;        // solver tolerance (recon/solve_options.hpp), FISTA path
  // Aligned noise-free rows: an NNLS fit whose residual is below this fraction of ||y_r|| is
  // taken as the exact fit (then certified unique); rows above it go to GLPK's exact LP. The
  // band-mean response model leaves ~4e-5 on the twin's three-dye data, so at 1e-6 a third of
  // the rows went to the LP for the same result, 33x slower (docs/performance.md). Used when
  // the bands are separable (condition number <= max_condition); otherwise `tolerance`, since an
  // ill-conditioned R amplifies the model's fit error (kappa 1422: error 1 at 1e-4, 1e-7 at 1e-6).
  double row_fit_tolerance = 1e-4;
  int max_iterations = 5000;  // FISTA path
  double max_condition = kMaxSeparableCondition;
  PreprocessOptions preprocess;
  std::optional<bool> attenuation_correction;  // nullopt: auto (decide_attenuation)
  AttenuationOptions attenuation;              // its extinction ratio is unused (responses)
};

struct UnmixingReport {
  std::vector<std::string> sets;
  std::vector<std::string> materials;
  Matrix scattering_per_mm;       // R, J x K
  double condition_number = 0.0;  // of the column-normalised R (+inf: rank deficient)
  bool separable = true;
  std::string solver;  // "joint-rows-nonneg-l1" or "joint-fista-nnls"
  double epsilon = 0.0;
  double relative_residual = 0.0;  // ||U x - y|| / ||y||
  SolveReport solve;               // the first (dilute) joint solve
  AttenuationDecision attenuation_decision;
  AttenuationReport attenuation;  // empty (iterations 0) when not corrected
  std::vector<std::string> warnings;
  double seconds = 0.0;
};

struct UnmixedMaterial {
  std::string name;          // the material's name (its grid in volume.vdb)
  scene::DenseGrid density;  // dimensionless
};

struct UnmixingResult {
  std::vector<UnmixedMaterial> materials;
  UnmixingReport report;
};

// True when the capture carries responses for K materials and (of `sets`, empty = all) J >= K.
bool can_unmix(const Capture& capture, const std::vector<std::string>& sets = {});

UnmixingResult unmix_capture(const Capture& capture, const UnmixingOptions& options = {});

// reconstruction.json's "unmixing" object (keys: docs/reconstruction.md).
nlohmann::json to_json(const UnmixingReport& report);

}  // namespace hcsl::recon
