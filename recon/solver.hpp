// The reconstruction solver a user chooses (`hcsl reconstruct --solver`), its name on the command
// line and in reconstruction.json, and its default stopping tolerance.
//   l1    non-negative L1, thesis eq. 11 (recon/nonneg_l1.hpp)
//   l1-constrained  eq. 11 in its constrained form with one ball per superpixel over the
//         whole volume (recon/volume_constrained_l1.hpp, PDHG) on calibrated captures; on
//         aligned captures the per-row eq. 11 solver, which solves the same problem exactly
//   ls    minimum-norm least squares (recon/least_squares.hpp)
//   nnls  non-negative least squares (recon/nnls.hpp)
//   tv    per-row total variation (recon/tv.hpp)
//   tv3d  3-D total variation across rows (recon/tv.hpp)
#pragma once

#include <string_view>

namespace hcsl::recon {

enum class Solver { kNonnegL1, kLeastSquares, kNnls, kTvRows, kTv3d, kConstrainedL1 };

// "l1", "ls", "nnls", "tv", "tv3d", "l1-constrained"
std::string_view to_string(Solver solver);
// Throws ValueError naming the text and the choices.
Solver solver_from_string(std::string_view text);

// The tolerance used when none is given: 1e-6 for the active-set solvers (LP accuracy), 1e-4 for
// TV, whose ADMM reaches the same error there in a fifth of the iterations (docs/results.md),
// and 1e-4 for l1-constrained (PDHG's relative ball violation, dual residual and gap).
double default_tolerance(Solver solver);

}  // namespace hcsl::recon
