// Penalised image reconstruction from SPC readings by the primal-dual hybrid gradient method
// (Chambolle & Pock 2011, algorithm 1, primal step first, over-relaxed as in Condat 2013):
//   min_x  1/2 ||A x - y||_2^2 + lambda sum_g w_g ||(L x)_g||_2    subject to 0 <= x <= U
// A: the SPC operator (recon/operator.hpp), L: an ImageTransform (isotropic TV, Haar, CDF 9/7,
// DCT), x >= 0 the image (radiance cannot be negative) and U a box bound that follows the
// image: after every check U = 1.25 max(x) (shrinking at most 2x per check), doubled whenever
// the iterate comes within 2 % of it, so that at the end no pixel is held by it
// (report.box_active says so): the result then solves the problem with x >= 0 alone. (A fixed
// U = 4 max(x_LS) made the box term of the gap, U sum max(0, -g), dominate it for thousands of
// iterations after x had converged; docs/spc.md.)
// Internally A and y are scaled by 1 / s, s = ||A||_2 (norm_estimate), lambda by 1 / s^2, so
// that ||K||^2 <= 1 + ||L||^2 for K = [A / s; L]; steps start at tau = sigma = 0.99 / ||K|| and
// are rebalanced at every check (adaptive PDHG, Goldstein, Li & Yuan 2015): when the primal
// residual exceeds 1.5 x the dual one, tau /= 1 - a and sigma *= 1 - a (and the reverse), a
// starting at 0.5 and shrinking by 0.95 per change, tau sigma constant; no changes in the second
// half of max_iterations, so the fixed-step convergence guarantee applies.
// Iteration (z = [p; q], g = K^T z; K x and K^T z are carried along by linearity, so one A, A^T,
// L, L^T per iteration and none extra for the checks):
//   x~ <- clip(x - tau g, 0, U)
//   p~ <- (p + sigma (A (2 x~ - x) - y)) / (1 + sigma)       prox of F1*(p) = 1/2 ||p||^2 + <p, y>
//   q~ <- projection of q + sigma L (2 x~ - x) on {||q_g|| <= lambda w_g}
//   (x, p, q) <- (x, p, q) + rho ((x~, p~, q~) - (x, p, q)),  rho = 1.9
// Duality gap (checked every 10 iterations at (x~, p~, q~), rigorous for the box problem):
//   P(x) = 1/2 ||A x - y||^2 + lambda R(L x)
//   D(p, q) = -1/2 ||p||^2 - <p, y> - U sum_i max(0, -(A^T p + L^T q)_i)
//   at the larger of D(p~, q~) and D(t p_r, t q_r): p_r = A x~ - y, q_r = clip(-L A^T p_r) for
//   an orthonormal L (else q~), t in [0, 1] maximising D;
//   relative gap = (P - D) / P; stop when it is <= tolerance (or at max_iterations); x~ returned.
// Deterministic and single-threaded apart from what A itself does.
#pragma once

#include <Eigen/Core>
#include <string>

#include "recon/operator.hpp"
#include "spc/image_transform.hpp"

namespace hcsl::spc {

struct PdhgOptions {
  double lambda = 0.0;      // > 0, reading^2 per unit of R
  double tolerance = 1e-4;  // relative duality gap
  int max_iterations = 20000;
  double box_upper = 0.0;  // initial U (0: 4 x max of the start image); it follows the image
};

struct PdhgReport {
  int iterations = 0;
  double seconds = 0.0;
  double primal = 0.0;  // P(x) in the original units
  double dual = 0.0;
  double relative_gap = 0.0;
  bool converged = false;
  double data_residual = 0.0;  // ||A x - y||_2
  double regulariser = 0.0;    // R(L x)
  double box_upper = 0.0;      // U at the end
  int box_enlargements = 0;    // doublings (the iterate came within 2 % of U)
  bool box_active = false;     // a pixel within 2 % of U at the end
};

// x_start: the starting image (e.g. least squares), pixels(); negative values are clipped.
Eigen::VectorXd solve_pdhg(const recon::MeasurementOperator& a, const Eigen::VectorXd& y,
                           const ImageTransform& l, const PdhgOptions& options,
                           const Eigen::VectorXd& x_start, PdhgReport* report = nullptr);

}  // namespace hcsl::spc
