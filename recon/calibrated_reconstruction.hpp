// Reconstruction of one pattern set of a calibrated (capture format v2) capture: the superpixels
// see the volume through the light-transport operator of its rig (recon/light_transport.hpp, at
// ReconstructOptions::light_transport_samples rays per superpixel), solved over the whole volume;
// the report's solve.solver names what ran:
//   l1        whole-volume non-negative L1, eq. 11 (recon/volume_l1.hpp: FISTA with continuation,
//             the discrepancy principle with epsilon, debiasing when noise-free) "nonneg-l1-fista"
//   nnls      FISTA non-negative least squares, Jacobi-scaled (recon/volume_solvers.hpp)
//             "nnls-fista"
//   ls        CGLS (minimum-norm least squares), Jacobi-scaled "cgls"
//   tv, tv3d  isotropic 3-D TV by Chambolle-Pock (recon/volume_tv.hpp) "tv3d-iso-pdhg": the
//             geometry couples the rows, so per-row TV does not apply
//   l1-constrained  eq. 11 with one ball per superpixel by PDHG (recon/volume_constrained_l1.hpp)
//             "nonneg-l1-constrained-pdhg", started from the penalised l1 solution; radii from
//             the noise model per superpixel (noise_ball_radii) unless --epsilon is given
// Measurements without a valid pixel are excluded (their rows of A are zeroed). Attenuation:
// the light-transport operator is dilute; the correction (decide_attenuation: requested, else
// the provenance, else the estimated optical depth) runs the generic fixed point of
// recon/attenuation.hpp over A diag(t(x)), t the rig's per-voxel light and view transmittances
// (sigma_t h = extinction_ratio x), re-solving once over the column-scaled operator for L1 (its
// objective weighs x' = t x by 1/t), then iterating x = x' / t(x). The report records the
// decision and the fixed point (iterations, changes, residuals, converged or why abandoned), and
// the operator's bytes, estimate and build time.
#pragma once

#include <string>

#include "core/capture.hpp"
#include "recon/code_whitening.hpp"
#include "recon/light_transport.hpp"
#include "recon/reconstruct.hpp"
#include "recon/volume_constrained_l1.hpp"
#include "recon/volume_l1.hpp"

namespace hcsl::recon {

struct CalibratedSetResult {
  ReconstructedSet set;
  SetReport report;
  LightTransportStats transport;
};

// Bytes the reconstruction of one set of a calibrated capture needs at its peak: the
// light-transport build (estimate_light_transport_bytes) plus the solver's vectors (about 8 of
// the measurements' size and 12 of the volume's, in doubles). reconstruct_capture refuses up
// front a set whose estimate exceeds the memory available.
double estimate_calibrated_memory_bytes(const Capture& capture, const std::string& set_name,
                                        const LightTransportOptions& transport = {});

// How the whole-volume L1 runs on the light-transport operator (defaults measured in
// docs/performance.md; the bench's baseline is {VolumeL1Options::legacy(), none, none}).
struct CalibratedL1Options {
  VolumeL1Options l1;
  // Left preconditioner of the codes (recon/code_whitening.hpp), applied when every measurement
  // is valid: noise-free (epsilon = 0) data keep eq. 11's feasible set under any W; noisy data
  // change their weighting (full whitening amplifies the noise in the codes' weak directions).
  CodeWhiteningMode noise_free_whitening = CodeWhiteningMode::full;
  CodeWhiteningMode noisy_whitening = CodeWhiteningMode::none;
  // l1-constrained (recon/volume_constrained_l1.hpp): its balls' noise quantile z (radii from
  // noise_ball_radii unless --epsilon is given) and whether it starts from the penalised L1's
  // solution (the attenuation re-solves start from the last x either way).
  double ball_quantile_sigmas = kBallQuantileSigmas;
  bool constrained_warm_start = true;
};

// `solve`: tolerance, iteration cap and progress resolved by the caller (epsilon is set here).
CalibratedSetResult reconstruct_calibrated_set(const Capture& capture,
                                               const ReconstructOptions& options,
                                               const std::string& set_name,
                                               const SolveOptions& solve,
                                               const LightTransportOptions& transport = {},
                                               const CalibratedL1Options& l1 = {});

}  // namespace hcsl::recon
