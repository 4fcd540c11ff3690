// Whole-volume non-negative L1 (thesis eq. 11) over any measurement operator A
// (recon/operator.hpp), for geometries where a pixel's ray crosses many voxel rows. Penalised
// form, with lambda chosen by a stated rule:
//   min_x  P(x) = 1/2 ||A x - y||_2^2 + lambda w^T x     s.t. x >= 0               (P_lambda)
// (w = 1 unless weighted). By strong duality the P_lambda solution whose residual is rho also
// solves min w^T x s.t. ||A x - y||_2 <= rho, x >= 0 (eq. 11 with one ball for the whole
// capture), and lambda -> 0 ends at the eq. 11 optimum of noise-free data.
//
// Algorithm:
//  * Jacobi scaling x = D z, D = unit_column_scaling(A) (voxels no measurement sees stay 0).
//  * FISTA (Beck & Teboulle 2009) on z with the prox z = max(v - (g + lambda c) / L, 0), c = D w;
//    L from 10 power iterations, then backtracking (L doubles whenever the quadratic upper bound
//    fails), momentum restarted when P rises (O'Donoghue & Candes 2015). A z is carried along by
//    linearity, so an iteration costs one apply and one adjoint.
//  * Continuation: lambda_k = lambda_max / 4^(k+1), lambda_max = max_v (A^T y)_v / w_v (the
//    smallest lambda at which x = 0 is optimal), each stage warm-started from the last and run
//    until its relative duality gap (P - D) / P <= kStageGap, with the dual point
//    u = s (y - A x), s = min(1, lambda / max_v ((A^T (y - A x))_v / w_v)),
//    D(u) = u^T y - 1/2 ||u||^2 (every 10 iterations, one extra adjoint).
//  * Final lambda (the rule, recorded in the report):
//      epsilon > 0 (noisy): the discrepancy principle, residual rho = epsilon sqrt(groups) (the
//        per-group radius of eq. 11 summed over the groups' balls): the first stage whose
//        residual is <= rho, then 4 bisections on log lambda to put it in [0.9 rho, rho].
//      epsilon = 0 (noise-free): lambda = kNoiseFreeLambdaRatio lambda_max (4 stages), then
//        debiasing. (On the perspective 32^3 capture at the twin's own sampling this reaches
//        1.7e-4; 1/64 and 1/256 identify supports that debias alike: docs/performance.md.)
//  * Debiasing (noise-free only): least squares restricted to the support {z > 0} of the last
//    stage by CGLS; voxels that turn negative leave the support (at most 4 rounds). When the
//    eq. 11 optimum is unique and supported there, this is that optimum.
//  * Working sets (VolumeL1Options::working_set, the default): every stage above runs on
//    W = supp(z) and the voxels with (B^T r)_v > screen lambda c_v, through A restricted to W
//    (MeasurementOperator::restricted: the light-transport operator keeps only those voxels'
//    runs, so a product costs what they touch); one full adjoint then checks the KKT condition
//    (B^T r)_v <= lambda c_v outside W, violators join W and the stage resumes. The debiasing
//    runs on the support's restriction. The result is the full problem's (the stage's gap is
//    the full gap); iterations count the restricted ones.
//  * Noise-free stage gaps: the stages before the last stop at VolumeL1Options::stage_gap, the
//    last at final_stage_gap (only the support it finds matters to the debiasing). Noisy
//    stages whose residual stays above kNoisyRefine rho stop at noisy_stage_gap (warm starts);
//    the stage that may end inside the ball and the bisection run to kStageGap.
//    VolumeL1Options::legacy() is the solver before these (full volume, 1e-3 everywhere).
//  * The restricted operators' L: power iterations on the first working set only, each later
//    one starting from the last restricted L (backtracking corrects a low one).
//  * FISTA ends a stage early when two plain proximal steps in a row raise P (the point is
//    optimal to rounding).
// Stopping: report->stopping_measure is the final relative duality gap of P_lambda (noisy) or
// the relative CGLS residual ||P_S A^T r|| / ||P_S A^T y|| of the debiasing (noise-free),
// report->stop_reason says which rule ended the solve, report->lambda the final lambda (in the
// units of x), report->iterations counts FISTA and CGLS iterations (two products each).
// options.max_iterations caps them all.
#pragma once

#include "recon/operator.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

inline constexpr double kStageGap = 1e-3;
inline constexpr double kNoiseFreeLambdaRatio = 1.0 / 256.0;
inline constexpr double kNoisyRefine = 1.5;

// How the continuation is solved (the defaults are measured in docs/performance.md; the
// `legacy()` settings are the solver before working sets, kept as the bench's baseline).
struct VolumeL1Options {
  // Working sets: each stage runs FISTA on W = supp(z) and the voxels whose gradient score
  // (A^T r)_v / w_v exceeds working_set_screen * lambda (0 < screen <= 1), then one full adjoint
  // checks every voxel outside W for its KKT condition (A^T r)_v <= lambda w_v; violators join W
  // and the stage resumes. Products with A_W cost what its voxels' runs cost (recon/
  // light_transport.hpp restricts its storage). The solution is that of the full problem.
  bool working_set = true;
  double working_set_screen = 1.0;
  // Noise-free continuation: relative duality gap that ends each stage before the last
  // (stage_gap) and the last, lambda_max / 256 (final_stage_gap): only its support matters, the
  // debiasing then solves the least squares on it. Noisy (discrepancy) stages use kStageGap.
  double stage_gap = 3e-2;
  double final_stage_gap = 1e-2;
  // Noisy continuation: a stage whose residual stays above kNoisyRefine rho is a warm start
  // only and stops at noisy_stage_gap; the others (and the bisection) run to kStageGap.
  double noisy_stage_gap = 3e-2;
  // Noise-free: the last stage's lambda / lambda_max (stages of / 4 down to it).
  double noise_free_lambda_ratio = kNoiseFreeLambdaRatio;
  // Working sets: 10 power iterations for the Lipschitz constant of every restricted operator
  // (true: 20 products per working set, the solver before 2026-12-21 evening) or only of the
  // first, later ones starting from the last restricted L (false, the default).
  bool power_every_working_set = false;
  static VolumeL1Options legacy() {
    return {false, 1.0, kStageGap, kStageGap, kStageGap, kNoiseFreeLambdaRatio, true};
  }
};

// Throws ValueError for mismatched sizes or non-finite data. x0: warm start (nx R), weights: w
// (nx R, >= 0; empty = 1). Finite for every finite input (y = 0 gives x = 0).
Vector solve_nonneg_l1_volume(const MeasurementOperator& a, const Vector& y,
                              const SolveOptions& options, SolveReport* report = nullptr,
                              const Vector* weights = nullptr, const Vector* x0 = nullptr,
                              const VolumeL1Options& l1 = {});

}  // namespace hcsl::recon
