// Whole-volume solvers over any measurement operator (recon/operator.hpp): they see only A, the
// measurements y (layout y[m + M r]) and options, so they serve geometries where a pixel's ray
// crosses many voxel rows. On an aligned capture they agree with the per-row solvers.
//
//   solve_cgls            least squares min ||A x - y||_2 by CGLS (conjugate gradients on the
//                         normal equations, Hestenes-Stiefel form); from x0 = 0 it converges to
//                         the minimum-norm solution. Stops when ||A^T r|| <= tol ||A^T y||.
//   solve_nnls_fista      min 1/2 ||A x - y||^2 s.t. x >= 0 by FISTA (Beck & Teboulle 2009) with
//                         the projection on x >= 0, step 1/L, L = norm_estimate()^2, and adaptive
//                         restart when the objective rises (O'Donoghue & Candes 2015). Stops when
//                         the projected-gradient (KKT) residual ||x - max(0, x - g/L)|| L
//                         <= tol ||A^T y||.
// Both take an optional warm start x0 (nx R) and fill report->stopping_measure with the measure
// reached, report->iterations with the iterations used.
#pragma once

#include "recon/operator.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

Vector solve_cgls(const MeasurementOperator& a, const Vector& y, const SolveOptions& options,
                  SolveReport* report = nullptr, const Vector* x0 = nullptr);

Vector solve_nnls_fista(const MeasurementOperator& a, const Vector& y, const SolveOptions& options,
                        SolveReport* report = nullptr, const Vector* x0 = nullptr);

}  // namespace hcsl::recon
