// Reconstruction of one pattern set of a calibrated (capture format v2) capture: the superpixels
// see the volume through the light-transport operator of its rig (recon/light_transport.hpp),
// solved over the whole volume (recon/volume_solvers.hpp):
//   l1, nnls  FISTA non-negative least squares (noise-free, the non-negative L1 solution of a
//             sparse volume is the unique non-negative solution of A x = y, which NNLS finds;
//             with noise NNLS fits the noise instead of stopping at the eq. 11 ball)
//   ls        CGLS (minimum-norm least squares)
//   tv, tv3d  refused (not available over an operator yet)
// Measurements without a valid pixel are excluded (their rows of A are zeroed). The
// light-transport operator does not model attenuation: the correction is off on this path,
// with a warning when the capture is attenuated or the correction was asked for.
#pragma once

#include <string>

#include "core/capture.hpp"
#include "recon/light_transport.hpp"
#include "recon/reconstruct.hpp"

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

// `solve`: tolerance, iteration cap and progress resolved by the caller (epsilon is set here).
CalibratedSetResult reconstruct_calibrated_set(const Capture& capture,
                                               const ReconstructOptions& options,
                                               const std::string& set_name,
                                               const SolveOptions& solve,
                                               const LightTransportOptions& transport = {});

}  // namespace hcsl::recon
