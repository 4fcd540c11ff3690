// The noise of SPC readings when the detector does not state it (real data such as the Rice
// Mug32): fit the readings by least squares with the k lowest-frequency 2-D DCT basis images
// (k = min(M / 4, 256), frequencies (u, v) ordered by u^2 + v^2, then v, then u) and take
//   sigma_hat^2 = ||y - A C_k c||^2 / (M - k).
// A smooth scene is well described by its low frequencies, so the residual is mostly noise;
// what the model misses counts as noise too, so sigma_hat errs high (a conservative lambda).
#pragma once

#include <Eigen/Core>

#include "recon/operator.hpp"

namespace hcsl::spc {

struct NoiseEstimate {
  double sigma = 0.0;  // per reading, in reading units
  int basis_size = 0;  // k
};

NoiseEstimate estimate_reading_noise(const recon::MeasurementOperator& a, const Eigen::VectorXd& y,
                                     int width, int height);

}  // namespace hcsl::spc
