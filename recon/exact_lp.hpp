// The exact reference for the non-negative L1 problem of thesis eq. 11 (one row r at a time):
//   min w^T x  s.t.  |Phi x - y|_inf <= epsilon_inf (elementwise),  x >= 0,
// solved as a linear programme by GLPK's simplex (and optionally its rational solver). Slow, but
// it is the yardstick every fast solver in recon/ is measured against.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "recon/problem.hpp"

namespace hcsl::recon {

enum class LpStatus { kOptimal, kInfeasible, kUnbounded, kError };

std::string_view to_string(LpStatus status);  // "optimal", "infeasible", "unbounded", "error"
LpStatus lp_status_from_string(std::string_view text);  // throws ValueError naming the choices

struct ExactLpResult {
  Vector x;              // optimal x (size N); zeros if not optimal
  double objective = 0;  // w^T x
  LpStatus status = LpStatus::kError;
  std::string error;  // what went wrong when status is kError
  double seconds = 0;
};

// min w^T x s.t. |Phi x - y|_inf <= epsilon_inf (elementwise; 0 = equality), x >= 0.
// weights empty = all ones. Uses GLPK's simplex (glp_simplex, presolve on, messages off), then
// optionally the exact rational solver glp_exact when `exact_arithmetic` is true. glp_exact takes
// the doubles as exact rationals: when y = Phi x0 was rounded, y can lie just outside the cone
// {Phi x : x >= 0} and the (correct) rational answer is "infeasible"; use it on exact data.
// Never throws for bad numbers or sizes and never lets GLPK abort: those give kError and a message.
ExactLpResult solve_l1_lp_exact(const Matrix& phi, const Vector& y, const Vector& weights = {},
                                double epsilon_inf = 0.0, bool exact_arithmetic = false);

// Runs solve_l1_lp_exact on the given columns of Y (rows of the problem) in parallel with TBB;
// result k belongs to columns[k] (an out-of-range column gives a kError result).
// Thread safety: Debian's GLPK 5.0 is built with TLS (glp_config("TLS") == "_Thread_local"), so
// each thread has its own GLPK environment and problem objects are per call: no mutex is needed.
std::vector<ExactLpResult> solve_l1_lp_exact_rows(const Matrix& phi, const Matrix& y,
                                                  const std::vector<int>& columns,
                                                  double epsilon_inf = 0.0);

}  // namespace hcsl::recon
