// The measurement operator A_j and the measurements y_j of each chosen pattern set of a capture,
// on the common layout of recon/operator.hpp (x[i + nx r], y[m + M r]; scattering depth):
// AlignedOperator(Phi_j) for aligned captures (v1, and v2 on the aligned layout), the rig's
// LightTransportOperator (recon/light_transport.hpp, built once, shared by the sets) otherwise.
// Used by the joint problems over several sets (recon/unmixing.hpp,
// recon/response_calibration.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "recon/operator.hpp"
#include "recon/problem.hpp"

namespace hcsl::recon {

struct SetOperator {
  std::shared_ptr<const MeasurementOperator> a;
  AlignedProblem problem;  // y (M x R aligned, M x P calibrated), noise, validity, warnings
};

// Throws ValueError naming capture.json when the light-transport operator cannot be built, and
// whatever load_aligned_problem / load_calibrated_measurements throw.
std::vector<SetOperator> load_set_operators(const Capture& capture,
                                            const std::vector<std::string>& sets,
                                            const PreprocessOptions& preprocess = {});

}  // namespace hcsl::recon
