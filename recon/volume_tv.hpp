// Whole-volume 3-D total variation over any measurement operator A (recon/operator.hpp):
//   min_x  1/2 ||A x - y||_2^2 + lambda TV(x)    s.t. x >= 0
// on the nx x ny x nz grid of x (x[i + nx (j + ny k)], recon/problem.hpp), with forward
// differences D = (Dx, Dy, Dz) (Neumann: 0 across the last slice of each axis) and
//   isotropic    TV(x) = sum_v sqrt((Dx x)_v^2 + (Dy x)_v^2 + (Dz x)_v^2)
//   anisotropic  TV(x) = sum_v |Dx x|_v + |Dy x|_v + |Dz x|_v   (recon/tv.hpp's solve_tv3d)
//
// Algorithm: Chambolle-Pock primal-dual (PDHG, theta = 1) on K = [A; D] with the duals
// q_A (data term: prox of F*(q) = 1/2 ||q||^2 + q^T y) and q_D (projection on the lambda ball,
// per voxel for isotropic, per entry for anisotropic) and the primal prox max(., 0). Steps:
// when A has non-negative entries (A.nonnegative()) the diagonal preconditioning of Pock &
// Chambolle (ICCV 2011, alpha = 1): tau_v = 1 / ((A^T 1)_v + 6), sigma_A = 1 / (A 1),
// sigma_D = 1 / 2 (no norm estimate needed); otherwise scalar steps
// tau = sigma = 0.99 / sqrt(||A||^2 + 12). One apply and one adjoint per iteration (A x and
// A^T q are carried to form the residuals).
// Stopping rule, every 10 iterations (and at max_iterations), the primal-dual residuals of
// Goldstein, Esser & Baraniuk (2013) relative to their scales:
//   measure = max(||(x_k-1 - x_k) / tau - K^T (q_k-1 - q_k)|| / max(||K^T q_k||, ||A^T y||),
//                 ||(q_k-1 - q_k) / sigma - K (x_k-1 - x_k)|| / max(||K x_k||, ||y||))
//   <= options.tolerance; report->stopping_measure is the measure reached, report->stop_reason
// the rule, report->objective the penalised objective, report->lambda lambda.
// lambda: options.tv_weight when > 0; else default_tv_weight(epsilon / sqrt(M), M)
// (recon/tv.hpp) for noisy data, and 1e-6 max |A^T y| for noise-free data, as the aligned TV
// solvers choose it.
#pragma once

#include <array>

#include "recon/operator.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

enum class TvNorm { kIsotropic, kAnisotropic };

// Throws ValueError for mismatched sizes (voxels != nx ny nz) or non-finite data.
Vector solve_tv_volume(const MeasurementOperator& a, const Vector& y, std::array<int, 3> grid,
                       TvNorm norm, const SolveOptions& options, SolveReport* report = nullptr,
                       const Vector* x0 = nullptr);

// TV(x) of the definition above (the regulariser's value, for reports and tests).
double total_variation(const Vector& x, std::array<int, 3> grid, TvNorm norm);

}  // namespace hcsl::recon
