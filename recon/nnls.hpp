// Non-negative least squares, min ||Phi x - y||_2 s.t. x >= 0, per row r of Y = Phi X, by the
// Lawson-Hanson active set of recon/active_set.hpp with subproblems solved by a complete
// orthogonal decomposition of Phi restricted to the support (so dependent columns, e.g.
// duplicate stripes, do not break it). Stopping rule: the KKT test, largest gradient component
// Phi^T (y - Phi x) over the zero set <= tolerance ||Phi||_F ||y_r||.
#pragma once

#include <vector>

#include "recon/active_set.hpp"
#include "recon/problem.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

// One row: the NNLS solution (gradient_tolerance absolute); `warm`: a support to start from.
ActiveSetResult nnls_row(const Matrix& phi, const Vector& y, double gradient_tolerance,
                         const std::vector<int>* warm = nullptr);

// Every row in parallel (results independent of the thread count).
Matrix solve_nnls(const Matrix& phi, const Matrix& y, const SolveOptions& options = {},
                  SolveReport* report = nullptr);

}  // namespace hcsl::recon
