// Whole-volume non-negative L1 in the constrained form of thesis eq. 11, one data-fit ball per
// measurement group (superpixel) over any measurement operator A (recon/operator.hpp):
//   min_x  w^T x   s.t.  ||A_g x - y_g||_2 <= epsilon_g  for every group g,  x >= 0      (C)
// A_g, y_g: the group_size() = M consecutive measurements y[m + M g] of superpixel g (w = 1
// unless weighted). On an aligned capture (C) is the per-row problem of recon/nonneg_l1.hpp
// (one ball per voxel row); recon/volume_l1.hpp solves the penalised form instead, whose
// discrepancy principle puts ONE ball of radius epsilon sqrt(groups) around the whole capture.
// Units: y and epsilon in scattering depth, x the per-voxel scattering depth, w dimensionless.
//
// Algorithm: Chambolle-Pock primal-dual hybrid gradient (theta = 1) on the saddle problem
//   min_{x >= 0} max_q  w^T x + q^T A x - F*(q),   F*(q) = sum_g (q_g^T y_g + epsilon_g ||q_g||)
// (F = the indicator of the product of balls). One iteration (one apply, one adjoint):
//   x+   = max(x - tau (A^T q + w), 0)
//   q+_g = shrink(q_g + sigma_g A_g (2 x+ - x) - sigma_g y_g,  sigma_g epsilon_g)
// with shrink(v, t) = max(0, 1 - t / ||v||) v: the prox of sigma F* (Moreau: v minus sigma times
// the projection of v / sigma on the ball B(y_g, epsilon_g)).
// Steps: for A with non-negative entries the diagonal preconditioning of Pock & Chambolle (ICCV
// 2011, alpha = 1): tau_v = 1 / (omega (A^T 1)_v), sigma_g = omega / max_{i in g} (A 1)_i (one
// sigma per group keeps the dual prox a Euclidean ball projection); otherwise
// tau = 0.99 / (omega ||A||), sigma = 0.99 omega / ||A||. Voxels no measurement sees stay 0;
// groups no voxel reaches (A_g = 0) have no enforceable ball and are counted, not constrained.
// Elastic balls (ConstrainedL1Options::elastic_bound): the multipliers are bounded,
// ||q_g|| <= c (the prox above, then scaled back to norm c), which replaces group g's ball
// indicator by c dist(A_g x, B(y_g, epsilon_g)): an exact penalty, the solution of (C) whenever
// c exceeds its multipliers, and a finite answer where a ball cannot be met (noise beyond the
// radius that no x >= 0 can follow: (C) would be infeasible and the dual grow without bound).
// Groups whose multiplier ends at c are counted (ConstrainedL1Stats::elastic_groups) and named
// in the stop reason.
// The primal weight omega starts at ||T^1/2 w|| / ||S^1/2 y|| (T, S the unit-omega steps) and
// is updated at every restart to the geometric mean of itself and ||dq||_S / ||dx||_T (the moves
// since the last restart); restarts (Applegate et al., PDLP, 2021, on the KKT error):
// every 64 iterations the KKT error E of the iterate and of the running average since the last
// restart are compared and the smaller is the candidate; restart to it when E has fallen to
// 0.2 of its value at the last restart, or to 0.8 and risen since the last check, or after
// 0.36 of all iterations without one.
// Stopping rule, every 64 iterations (and at max_iterations), three relative measures:
//   ball     max_g (||A_g x - y_g|| - epsilon_g)+ / s_g,  s_g = epsilon_g (or, where
//            epsilon_g = 0, the rms group norm ||y|| / sqrt(groups)), over the groups that
//            are not elastic
//   dual     ||min(w + A^T q, 0)|| / ||w||   (the reduced costs of x >= 0)
//   gap      |P - D| / (|P| + |D|),  P = w^T x (plus c sum_g dist(A_g x, B_g) when a group
//            is elastic),  D = -q^T y - sum_g epsilon_g ||q_g||
// stop when max(ball, dual, gap) <= options.tolerance. report->stopping_measure is that max,
// report->stop_reason the rule with the three values, report->objective w^T x, report->max_residual
// max_g ||A_g x - y_g||, report->rows the groups, report->rows_converged those whose ball holds
// to the tolerance; ConstrainedL1Stats the details. A run that hits the iteration cap returns its
// last iterate and says so.
// Warm start (ConstrainedL1Options::x0, e.g. the penalised solution): x = max(x0, 0) and
// q = (A x0 - y) / lambda0, lambda0 = max_v (A^T (y - A x0))_v / w_v (dual feasible: the KKT
// multiplier of P_lambda0 at x0); q = 0 when x0 fits y to 1e-12.
// Parallelism: only the operator's products (deterministic); results do not depend on the
// thread count.
#pragma once

#include "recon/operator.hpp"
#include "recon/solve_options.hpp"

namespace hcsl::recon {

struct ConstrainedL1Options {
  const Vector* weights = nullptr;        // w (nx R, >= 0); null = 1
  const Vector* x0 = nullptr;             // warm start (nx R); null = 0
  const Vector* group_epsilon = nullptr;  // epsilon_g (groups, >= 0); null = options.epsilon
  int check_every = 64;                   // iterations between stopping / restart checks
  // Elastic balls: ||q_g|| <= c with c = elastic_bound max_v w_v / ||A e_v||, i.e. the ball
  // indicator replaced by c dist(A_g x, B_g) (an exact penalty: the solution of (C) whenever
  // c exceeds its multipliers; a ball the data cannot meet costs c per unit of excess instead
  // of making (C) infeasible). INFINITY: hard balls.
  double elastic_bound = 1e3;  // 1e4: the same answers in 1.1-1.8x the iterations (tests)
};

struct ConstrainedL1Stats {
  double ball_violation = 0.0;  // max_g (||A_g x - y_g|| - epsilon_g)+ / s_g
  double dual_residual = 0.0;   // ||min(w + A^T q, 0)|| / ||w||
  double relative_gap = 0.0;    // |P - D| / (|P| + |D|)
  double primal_weight = 0.0;   // omega at the end
  int restarts = 0;
  int groups = 0;
  int unreachable_groups = 0;   // A_g = 0: not constrained
  int violated_groups = 0;      // ball violation above the tolerance (not elastic)
  int elastic_groups = 0;       // multiplier at the elastic bound: balls the data cannot meet
  double elastic_excess = 0.0;  // their max (||A_g x - y_g|| - epsilon_g)+ / s_g
  double dual_bound = 0.0;      // c (INFINITY: hard balls)
};

// The ball radii of the noise model: measurement i of group g has variance
// v_i = max(sigma^2 + slope (y_i - mean(y)), 0) (shot noise grows with the signal:
// AlignedProblem::noise_variance_slope), so ||n_g||^2 has mean S_g = sum_i v_i and variance
// 2 sum_i v_i^2 over the valid measurements; epsilon_g^2 = S_g + z sqrt(2 sum_i v_i^2) puts the
// truth inside its ball with the probability of z standard deviations (z = kBallQuantileSigmas
// by default: about 0.1-0.2 % of the balls miss it at M = 24; at z = 0 half of them would, and
// on an overdetermined operator those balls cannot all be met). valid: as MaskedOperator (empty:
// every measurement).
inline constexpr double kBallQuantileSigmas = 3.0;
Vector noise_ball_radii(const Vector& y, const std::vector<std::uint8_t>& valid,
                        Eigen::Index group_size, double sigma, double slope,
                        double z = kBallQuantileSigmas);

// Throws ValueError for mismatched sizes, negative or non-finite radii or weights, non-finite
// data. Finite for every finite input (y = 0 gives x = 0).
Vector solve_constrained_l1_volume(const MeasurementOperator& a, const Vector& y,
                                   const SolveOptions& options, SolveReport* report = nullptr,
                                   const ConstrainedL1Options& constrained = {},
                                   ConstrainedL1Stats* stats = nullptr);

}  // namespace hcsl::recon
