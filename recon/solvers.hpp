// Solvers for Y = Phi X, all batched over the R rows that share Phi (matrix-matrix products),
// each with a documented stopping rule. They see only Phi, the measurements, options and a
// progress callback (recon never depends on twin/).
#pragma once

#include <functional>
#include <string>

#include "recon/problem.hpp"

namespace hcsl::recon {

struct SolveOptions {
  // L1 / TV: radius of the data-fit ball per row, ||Phi x_r - y_r||_2 <= epsilon (scattering
  // depth units). 0 = equality (noise-free data).
  double epsilon = 0.0;
  // Relative tolerance: residuals at which iterations stop, and the feasibility test
  // ||Phi x - y|| <= tolerance ||y|| of noise-free L1 (float32 frames carry ~6e-8 rounding).
  double tolerance = 1e-6;
  int max_iterations = 5000;
  double tv_weight = 0.0;      // TV solvers: lambda (0 = choose from the noise level)
  std::function<void(double fraction_done)> progress;  // may be empty
};

struct SolveReport {
  std::string solver;
  int iterations = 0;           // maximum over rows (or the global count for coupled solvers)
  double seconds = 0.0;
  double max_residual = 0.0;    // max_r ||Phi x_r - y_r||_2
  double objective = 0.0;       // sum over rows of the solver's objective
  int rows_converged = 0;
  int rows = 0;
  int rows_certified_active_set = 0;  // nonneg-l1: rows whose NNLS solution passed the KKT test
  int rows_noisy = 0;                 // nonneg-l1: rows solved on the lasso path (epsilon > 0)
  int rows_exact_lp = 0;              // nonneg-l1: rows without a certificate, solved by the LP
};

// Minimum-norm least squares X = pinv(Phi) Y (complete orthogonal decomposition).
Matrix solve_least_squares(const Matrix& phi, const Matrix& y, SolveReport* report = nullptr);

// Non-negative least squares per row, min ||Phi x - y||_2 s.t. x >= 0 (Lawson-Hanson active set).
Matrix solve_nnls(const Matrix& phi, const Matrix& y, const SolveOptions& options = {},
                  SolveReport* report = nullptr);

// Non-negative L1, thesis eq. 11: min sum_i w_ri x_ri s.t. ||Phi x_r - y_r||_2 <= epsilon,
// x_r >= 0 (w = 1 unless `weights` (nx x R) is given: the attenuation correction uses it).
// Noise-free: NNLS + a uniqueness certificate per support, exact LP for uncertified rows;
// noisy: the lasso path per row. See recon/nonneg_l1.cpp for the stopping rules.
Matrix solve_nonneg_l1(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                       SolveReport* report = nullptr, const Matrix* weights = nullptr);

}  // namespace hcsl::recon
