// Total-variation reconstruction (thesis eq. 4: TV is the edge-preserving prior; translucent
// planes are piecewise constant along every axis). Both solvers minimise the penalised form
//   1/2 ||Phi X - Y||_F^2 + lambda TV(X)   subject to X >= 0
// on the layout of recon/problem.hpp (X: nx x R, column r = k * ny + j is the voxel row (., j, k)).
//
// Algorithm (recon/tv.cpp): over-relaxed ADMM on the splitting Z = D X (the forward differences
// of each TV direction, penalty rho_z), W = X (the non-negative copy, penalty rho_w). The X step
// is solved exactly, with no inner iterations:
//   per-row TV:  (Phi^T Phi + rho_w I + rho_z Lx) X = B: one cached nx x nx inverse, one GEMM;
//   3-D TV:      (Phi^T Phi + rho_w I + rho_z Lx) X + rho_z X Lyz = B, a Sylvester equation
//                diagonalised by the eigenvectors of the nx x nx matrix (one symmetric
//                eigendecomposition) and by the cosine (DCT-II) eigenvectors of the path
//                Laplacians along y and z: six GEMMs per iteration.
// Lx, Ly, Lz are the Neumann path Laplacians D^T D of each direction (eigenvalues
// 2 - 2 cos(pi q / n) < 4, i.e. ||D||^2 <= 4 per direction). Both penalties start at
// ||Phi||_2^2 / 16 (||Phi||_2 from the exact eigenvalues of Phi^T Phi) and are rebalanced
// between primal and dual residuals (at most 40 times, only in the first half of
// max_iterations, then frozen so the standard ADMM convergence guarantee applies); the Z step
// is a soft threshold at lambda / rho_z, the W step a projection on x >= 0, and the returned X
// is W (exactly non-negative).
//
// Stopping rule (checked every 10 iterations, and always at max_iterations), with
// tol = options.tolerance, U, V the scaled duals, P = rho_z U and Q = rho_w V the multipliers:
//   primal residual ||[D X - Z; X - W]|| <= tol * max(||[D X; X]||, ||[Z; W]||),
//   dual residual   ||rho_z D^T (Z - Z_prev) + rho_w (W - W_prev)||
//                                     <= tol * max(||D^T P + Q||, ||Phi^T Y||),
//   relative change ||W - W_prev|| <= tol * ||W||      (_prev: the previous iteration),
// (each bound also accepts 1e-13 times its scale, the rounding floor). This is the usual
// (OSQP-style) relative rule; ||Phi^T Y|| is the scale of the data-term gradient.
// solve_tv_rows applies it to every row separately (rows_converged counts the rows that meet it;
// it stops when all do); solve_tv3d to the Frobenius norms of the whole volume (rows_converged is
// R or 0). report->iterations is the global iteration count.
// Iterations to tolerance and times: docs/results.md ("TV solvers: iterations").
//
// Work is split into fixed blocks of columns (and, for the z transform, of rows) whose size
// depends on the problem only, run with TBB; reductions add per-block partial sums in block
// order: results are bit-identical for any thread count.
//
// lambda: options.tv_weight when > 0. When options.tv_weight == 0 it is
// default_tv_weight(options.epsilon / sqrt(M), M) (options.epsilon = sigma sqrt(M), the usual
// data-fit radius, gives back the noise level sigma), and when options.epsilon is 0 too
// (noise-free data) lambda = 1e-6 * max |Phi^T Y|, a weight small enough that the result is the
// TV-smallest of the data-consistent non-negative solutions to within ~1e-6 relative.
// options.epsilon is used only for this choice (the TV solvers are penalised, not constrained).
// Throws ValueError for mismatched sizes, non-finite inputs, or negative tv_weight / tolerance.
// Finite for every finite input (M = 1, M > nx, Phi with zero rows or all zero, Y = 0).
#pragma once

#include "recon/problem.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

// Per-row TV (thesis eq. 4): min_x 1/2 ||Phi x - y||^2 + lambda sum_i |x_{i+1} - x_i|, x >= 0,
// each row independently, batched. report->objective is the sum over rows.
Matrix solve_tv_rows(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                     SolveReport* report = nullptr);

// 3-D TV across rows: min_X 1/2 ||Phi X - Y||_F^2 + lambda TV3(X), X >= 0, with TV3 the
// anisotropic total variation of the nx x ny x nz volume: sum of |differences| along x within a
// column, along y between columns r and r + 1 in the same k (j < ny - 1), and along z between
// columns r and r + ny (k < nz - 1). y must have ny * nz columns.
Matrix solve_tv3d(const Matrix& phi, const Matrix& y, int ny, int nz, const SolveOptions& options,
                  SolveReport* report = nullptr);

// The lambda used when options.tv_weight == 0, from the noise level sigma of one measurement
// (scattering-depth units) and the number of patterns M:
//   lambda = kTvWeightPerSigmaPattern * sigma * M        (0 when sigma <= 0 or M <= 0).
// The constant was measured on seeded two-plane volumes (docs/results.md, "The default TV
// weight"): lambda / (sigma M) of least 3-D TV error lies in 0.021 - 0.035 over 14 cases.
double default_tv_weight(double noise_sigma, int patterns);

inline constexpr double kTvWeightPerSigmaPattern = 0.026;

}  // namespace hcsl::recon
