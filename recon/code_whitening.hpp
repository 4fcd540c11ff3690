// Whitening of the pattern codes: the per-superpixel left preconditioner of the whole-volume
// solvers on a light-transport operator A = (I_P (x) K) B (recon/light_transport.hpp).
//
// Binary codes C (M x N, 0/1 with probability q) have a dominant mean: K K^T ~ N q (1 - q) I +
// N q^2 1 1^T, whose largest eigenvalue (the all-on image) is ~M q / (1 - q) + 1 times the rest.
// That one direction per superpixel sets ||A||^2, hence the step of every first-order method,
// and slows all the others. With
//   W = (K K^T)^(+1/2)   (M x M, symmetric; eigenvalues below 1e-12 of the largest dropped: the
//                         pseudo-inverse square root),
// the whitened problem W A x = W y has (W K)^T (W K) = K^T (K K^T)^+ K, the orthogonal
// projector onto K's row space: every direction the codes see has unit gain. For noise-free
// data the feasible set {A x = y} is unchanged (y_p lies in K's range), so eq. 11's optimum is
// too. Noisy data: white noise of standard deviation sigma per measurement becomes correlated,
// E ||W n_p||^2 = sigma^2 tr((K K^T)^+), so a data-fit radius epsilon = sigma sqrt(M) becomes
//   epsilon_W = epsilon sqrt(tr((K K^T)^+) / M)   (whitened_noise_radius).
// Units: W has the inverse units of K (1 / relative irradiance); W y keeps scattering depth.
#pragma once

#include <string>

#include "recon/problem.hpp"

namespace hcsl::recon {

struct CodeWhitening {
  Matrix w;               // M x M, (K K^T)^(+1/2)
  int rank = 0;           // eigenvalues kept
  double condition = 0;   // largest / smallest kept eigenvalue of K K^T (before whitening)
  double noise_gain = 0;  // sqrt(tr((K K^T)^+) / M): epsilon_W / epsilon
};

// none: W = I; full: W = (K K^T)^(+1/2); mean: only the largest eigenvalue (the codes' mean)
// deflated to the second, W = I - (1 - sqrt(e2 / e1)) u1 u1^T (no direction amplified; noise gain
// sqrt((M - 1 + e2 / e1) / M)).
enum class CodeWhiteningMode { none, full, mean };
const char* to_string(CodeWhiteningMode mode);
// "none", "full" or "mean"; ValueError naming the text otherwise.
CodeWhiteningMode code_whitening_mode_from_string(const std::string& text);

// ValueError for an empty or non-finite K.
CodeWhitening code_whitening(const Matrix& code_matrix,
                             CodeWhiteningMode mode = CodeWhiteningMode::full);

}  // namespace hcsl::recon
