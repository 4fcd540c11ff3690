// From an SPC capture to the linear problem y = A x that the solvers see: the operator A on the
// row-major image (pixel order mapped), the effective readings and, when the detector states
// it, the noise of each effective reading.
//   offset:  the mean of the dark readings, else detector.offset_dn; subtracted only where the
//            patterns are 0/1 mirror frames (non-negative). Patterns with negative entries
//            (+-1, the Rice data) are differences of a pattern and its complement: their
//            readings carry no offset.
//   pairs:   complementary pairs (matrix rows 2k, 2k+1, or the walsh-hadamard complementary
//            form) become one effective reading r_2k - r_2k+1 with pattern P_2k - P_2k+1
//            (the +-1 Walsh-Hadamard row).
//   noise:   with detector.noise_stated, var(r_k) = K^2 sigma_d^2 + K max(r_k - offset, 0)
//            + q^2 / 12 (q = 1 DN if bits > 0), and a pair's variances add.
#pragma once

#include <memory>
#include <string>

#include <Eigen/Core>

#include "recon/operator.hpp"
#include "spc/spc_capture.hpp"

namespace hcsl::spc {

struct SpcProblem {
  std::unique_ptr<recon::MeasurementOperator> op;
  Eigen::VectorXd y;      // effective readings (DN)
  Eigen::VectorXd sigma;  // noise std of each effective reading (DN); empty when not stated
  int width = 0;
  int height = 0;
  double offset_dn = 0.0;     // subtracted from every reading (0 when none)
  std::string operator_name;  // "dense", "walsh-hadamard"
};

// Row-major pixel index of pattern entry j of a capture in `order`.
std::int64_t row_major_index(std::int64_t j, PixelOrder order, int width, int height);

SpcProblem build_spc_problem(const SpcCapture& capture);

}  // namespace hcsl::spc
