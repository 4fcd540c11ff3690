#include "recon/solver.hpp"

#include <string>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {
constexpr Solver kSolvers[] = {Solver::kNonnegL1, Solver::kLeastSquares, Solver::kNnls,
                               Solver::kTvRows,   Solver::kTv3d,         Solver::kConstrainedL1};
}

std::string_view to_string(Solver solver) {
  switch (solver) {
    case Solver::kNonnegL1:
      return "l1";
    case Solver::kLeastSquares:
      return "ls";
    case Solver::kNnls:
      return "nnls";
    case Solver::kTvRows:
      return "tv";
    case Solver::kTv3d:
      return "tv3d";
    case Solver::kConstrainedL1:
      return "l1-constrained";
  }
  return "l1";
}

Solver solver_from_string(std::string_view text) {
  for (Solver s : kSolvers)
    if (to_string(s) == text) return s;
  throw ValueError("unknown solver '" + std::string(text) +
                   "' (expected l1, ls, nnls, tv, tv3d or l1-constrained)");
}

double default_tolerance(Solver solver) {
  return solver == Solver::kTvRows || solver == Solver::kTv3d || solver == Solver::kConstrainedL1
             ? 1e-4
             : 1e-6;
}

}  // namespace hcsl::recon
