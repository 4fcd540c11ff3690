// Non-negative L1 reconstruction, thesis eq. 11:
//   min_x w^T x   s.t.  ||Phi x - y||_2 <= epsilon,  x >= 0        (w = 1 unless weighted)
//
// Noise-free data (epsilon = 0): the LP  min w^T x s.t. Phi x = y, x >= 0, solved row by row as
//  1. Lawson-Hanson NNLS, then pruning of entries below 1e-6 max(x) (float32 frames carry
//     ~6e-8 relative rounding, which NNLS would fit with tiny spurious entries) and a least-squares
//     re-solve on the pruned support S; accepted when x_S > 0 and ||Phi x - y|| <= tol ||y||.
//  2. A uniqueness certificate for S: a vector h orthogonal to range(Phi_S) with phi_j^T h > 0
//     for every column j outside S (Gordan's theorem: then no direction d != 0 with Phi d = 0 and
//     d >= 0 off S exists, so x is the only feasible point and hence the LP optimum for ANY
//     weights w >= 0). h depends on S only, so it is searched once per distinct support
//     (a perceptron on the projected columns) and shared by all rows with that support.
//  3. Rows without a certificate (or whose NNLS fit fails the residual test) are solved by the
//     exact LP (GLPK simplex, recon/exact_lp.cpp); the report counts them.
//
// Noisy data (epsilon > 0): per row, the non-negative lasso min 1/2 ||Phi x - y||^2 + mu w^T x
// at the mu where ||Phi x - y|| = epsilon: by strong duality that lasso solution is the
// constrained optimum. Two ways to find it (NoisyL1Path):
//  - homotopy (default): the lasso's piecewise-linear path followed from x = 0 (mu_max) through
//    its breakpoints (one column joins or leaves per breakpoint; Cholesky factor of the active
//    Gram block extended per join), ending in closed form where the residual meets epsilon.
//    Cost per row ~ (support size) x N x |support|. Exact to rounding; every row is then
//    checked against the lasso KKT conditions and the radius (to 1e-9), and a row that fails
//    the check (or whose path degenerates) is re-solved by the regula falsi path.
//  - regula falsi: an active-set lasso solve (warm-started from the neighbouring row's support
//    and mu) per trial mu, with mu found by regula falsi on log(mu) until the residual lies in
//    [1 - 1e-2, 1] epsilon or 40 steps (the method before the homotopy; kept as the fallback
//    and as the second method tests compare against).
// (A batched ADMM with one cached factorisation was measured first and dropped: it needed
// > 5000 iterations on 32^3 noisy rows; docs/results.md.)
// Units: Y in scattering depth, X the per-voxel scattering depth (recon/problem.hpp).
#pragma once

#include "recon/problem.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

// min sum_i w_ri x_ri s.t. ||Phi x_r - y_r||_2 <= epsilon, x_r >= 0 for every row r (w = 1
// unless `weights` (nx x R) is given: the attenuation correction uses it).
enum class NoisyL1Path { kHomotopy, kRegulaFalsi };

Matrix solve_nonneg_l1(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                       SolveReport* report = nullptr, const Matrix* weights = nullptr,
                       NoisyL1Path path = NoisyL1Path::kHomotopy);

}  // namespace hcsl::recon
