// What every solver of recon/ takes and reports: the data-fit radius, the tolerance of its
// stopping rule, an iteration cap and a progress callback in; iterations, residuals, objective
// and timing out. Solvers see only the measurements and the measurement operator (Phi, or a
// recon/operator.hpp operator), never twin/.
#pragma once

#include <functional>
#include <string>

namespace hcsl::recon {

struct SolveOptions {
  // L1 / TV: radius of the data-fit ball per row, ||Phi x_r - y_r||_2 <= epsilon (scattering
  // depth units). 0 = equality (noise-free data).
  double epsilon = 0.0;
  // Relative tolerance: residuals at which iterations stop, and the feasibility test
  // ||Phi x - y|| <= tolerance ||y|| of noise-free L1 (float32 frames carry ~6e-8 rounding).
  double tolerance = 1e-6;
  int max_iterations = 5000;
  double tv_weight = 0.0;  // TV solvers: lambda (0 = choose from the noise level, recon/tv.hpp)
  std::function<void(double fraction_done)> progress;  // may be empty
};

struct SolveReport {
  std::string solver;  // the algorithm, e.g. "nonneg-l1", "tv3d"
  int iterations = 0;  // maximum over rows (or the global count for coupled solvers)
  double seconds = 0.0;
  double max_residual = 0.0;  // max_r ||Phi x_r - y_r||_2
  double objective = 0.0;     // sum over rows of the solver's objective
  int rows_converged = 0;
  int rows = 0;
  int rows_certified_unique = 0;  // nonneg-l1: rows whose NNLS solution is the unique LP point
  int rows_noisy = 0;             // nonneg-l1: rows solved on the lasso path (epsilon > 0)
  int rows_exact_lp = 0;          // nonneg-l1: rows without a certificate, solved by the LP
  // Whole-volume solvers (recon/volume_solvers.hpp): the stopping measure reached, e.g. the
  // relative duality gap of L1 or the relative residual of CGLS (0 for the per-row solvers).
  double stopping_measure = 0.0;
  std::string stop_reason;  // whole-volume solvers: which rule ended the solve
  double lambda = 0.0;      // whole-volume L1 / TV: the final penalty weight
};

}  // namespace hcsl::recon
