// Minimum-norm least squares X = pinv(Phi) Y for every row at once (complete orthogonal
// decomposition: also for rank-deficient Phi, i.e. M < N, duplicate or all-zero patterns).
// Units: Y in scattering depth, X the per-voxel scattering depth (recon/problem.hpp).
#pragma once

#include "recon/problem.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

Matrix solve_least_squares(const Matrix& phi, const Matrix& y, SolveReport* report = nullptr);

}  // namespace hcsl::recon
