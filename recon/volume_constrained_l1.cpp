#include "recon/volume_constrained_l1.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {

// The problem's fixed data and the unit-omega steps.
struct Setup {
  const MeasurementOperator& a;
  const Vector& y;
  Vector w;                     // objective weights (voxels)
  Vector eps;                   // ball radius per group
  Vector scale;                 // s_g of the ball measure
  Vector tau0;                  // primal steps at omega = 1 (0: voxel no measurement sees)
  Vector sigma0;                // dual step per group at omega = 1
  double bound = INFINITY;      // c: ||q_g|| <= c (the elastic balls)
  std::vector<char> reachable;  // A_g != 0
  Eigen::Index m = 1, groups = 0;
};

struct Point {
  Vector x, q, ax, atq;  // primal, dual, A x, A^T q
};

struct Kkt {
  double ball = 0.0, dual = 0.0, gap = 0.0;
  int elastic = 0;            // groups whose multiplier is at the bound c
  double elastic_excess = 0;  // their max (||A_g x - y_g|| - eps_g)+ / s_g
  double primal_abs = 0.0, dual_abs = 0.0, gap_abs = 0.0;  // unnormalised, for restarts
  double worst_residual = 0.0;                             // max_g ||A_g x - y_g||
  int violated = 0;
  double objective = 0.0;
  double measure() const { return std::max({ball, dual, gap}); }
  double error(double omega) const {
    return std::sqrt(omega * primal_abs * primal_abs + dual_abs * dual_abs / omega +
                     gap_abs * gap_abs);
  }
};

Kkt evaluate(const Setup& s, const Point& p, double tolerance) {
  Kkt k;
  double primal_sq = 0.0, ball_term = 0.0, penalty = 0.0;
  for (Eigen::Index g = 0; g < s.groups; ++g) {
    const double r = (p.ax.segment(g * s.m, s.m) - s.y.segment(g * s.m, s.m)).norm();
    k.worst_residual = std::max(k.worst_residual, r);
    if (!s.reachable[static_cast<std::size_t>(g)]) continue;
    const double v = std::max(r - s.eps[g], 0.0);
    const double rel = v / s.scale[g];
    const double qn = p.q.segment(g * s.m, s.m).norm();
    ball_term += s.eps[g] * qn;
    if (std::isfinite(s.bound)) penalty += s.bound * v;
    if (qn >= (1.0 - 1e-9) * s.bound) {  // an elastic ball: the data cannot meet it
      ++k.elastic;
      k.elastic_excess = std::max(k.elastic_excess, rel);
      continue;
    }
    primal_sq += v * v;
    k.ball = std::max(k.ball, rel);
    if (rel > tolerance) ++k.violated;
  }
  k.primal_abs = std::sqrt(primal_sq);
  double dual_sq = 0.0;
  for (Eigen::Index v = 0; v < s.w.size(); ++v) {
    if (s.tau0[v] == 0.0) continue;  // unseen voxel: fixed at 0, no reduced cost
    const double rc = s.w[v] + p.atq[v];
    if (rc < 0.0) dual_sq += rc * rc;
  }
  k.dual_abs = std::sqrt(dual_sq);
  k.dual = k.dual_abs / std::max(s.w.norm(), 1e-300);
  k.objective = s.w.dot(p.x);
  const double primal_objective = k.objective + (k.elastic > 0 ? penalty : 0.0);
  const double dual_objective = -p.q.dot(s.y) - ball_term;
  k.gap_abs = std::abs(primal_objective - dual_objective);
  const double denom = std::abs(primal_objective) + std::abs(dual_objective);
  k.gap = denom > 0.0 ? k.gap_abs / denom : 0.0;
  return k;
}

// q_g <- shrink(v_g - sigma_g y_g, sigma_g eps_g) for every reachable group (others stay 0).
void dual_prox(const Setup& s, double omega, Vector& q) {
  for (Eigen::Index g = 0; g < s.groups; ++g) {
    auto qg = q.segment(g * s.m, s.m);
    if (!s.reachable[static_cast<std::size_t>(g)]) {
      qg.setZero();
      continue;
    }
    const double sigma = omega * s.sigma0[g];
    qg -= sigma * s.y.segment(g * s.m, s.m);
    const double n = qg.norm(), t = sigma * s.eps[g];
    if (n <= t)
      qg.setZero();
    else if (n - t > s.bound)
      qg *= s.bound / n;
    else if (t > 0.0)
      qg *= 1.0 - t / n;
  }
}

// sqrt(sum_v dx_v^2 / tau0_v) and sqrt(sum_g ||dq_g||^2 / sigma0_g): the distances the primal
// weight balances.
double primal_distance(const Setup& s, const Vector& dx) {
  double sum = 0.0;
  for (Eigen::Index v = 0; v < dx.size(); ++v)
    if (s.tau0[v] > 0.0) sum += dx[v] * dx[v] / s.tau0[v];
  return std::sqrt(sum);
}

double dual_distance(const Setup& s, const Vector& dq) {
  double sum = 0.0;
  for (Eigen::Index g = 0; g < s.groups; ++g)
    sum += dq.segment(g * s.m, s.m).squaredNorm() / s.sigma0[g];
  return std::sqrt(sum);
}

}  // namespace

Vector noise_ball_radii(const Vector& y, const std::vector<std::uint8_t>& valid,
                        Eigen::Index group_size, double sigma, double slope, double z) {
  const Eigen::Index m = std::max<Eigen::Index>(group_size, 1);
  if (!valid.empty() && static_cast<Eigen::Index>(valid.size()) != y.size())
    throw ValueError("noise_ball_radii: the mask has " + std::to_string(valid.size()) +
                     " entries, y " + std::to_string(y.size()));
  if (!(sigma >= 0.0) || !std::isfinite(sigma) || !std::isfinite(slope) || !(z >= 0.0))
    throw ValueError("noise_ball_radii: sigma and z must be finite and >= 0");
  double sum = 0.0;
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (valid.empty() || valid[static_cast<std::size_t>(i)]) {
      sum += y[i];
      ++count;
    }
  const double mean = count > 0 ? sum / static_cast<double>(count) : 0.0;
  Vector eps = Vector::Zero(y.size() / m);
  for (Eigen::Index g = 0; g < eps.size(); ++g) {
    double s1 = 0.0, s2 = 0.0;
    for (Eigen::Index i = g * m; i < (g + 1) * m; ++i) {
      if (!valid.empty() && !valid[static_cast<std::size_t>(i)]) continue;
      const double v = std::max(sigma * sigma + slope * (y[i] - mean), 0.0);
      s1 += v;
      s2 += v * v;
    }
    eps[g] = std::sqrt(s1 + z * std::sqrt(2.0 * s2));
  }
  return eps;
}

Vector solve_constrained_l1_volume(const MeasurementOperator& a, const Vector& y,
                                   const SolveOptions& options, SolveReport* report,
                                   const ConstrainedL1Options& constrained,
                                   ConstrainedL1Stats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const std::string what = "whole-volume constrained L1: ";
  const Eigen::Index n = a.voxels(), nm = a.measurements();
  if (y.size() != nm)
    throw ValueError(what + "y has " + std::to_string(y.size()) + " entries, the operator " +
                     std::to_string(nm) + " measurements");
  if (!y.allFinite()) throw ValueError(what + "non-finite measurements");
  const Eigen::Index m = std::max<Eigen::Index>(a.group_size(), 1);
  if (nm % m != 0)
    throw ValueError(what + "the operator's " + std::to_string(nm) +
                     " measurements are not whole groups of " + std::to_string(m));
  Setup s{a, y, {}, {}, {}, {}, {}, INFINITY, {}, m, nm / m};
  if (constrained.weights) {
    if (constrained.weights->size() != n)
      throw ValueError(what + "the weights have " + std::to_string(constrained.weights->size()) +
                       " entries, the operator " + std::to_string(n) + " voxels");
    if (!constrained.weights->allFinite() || (constrained.weights->array() < 0.0).any())
      throw ValueError(what + "the weights must be finite and >= 0");
    s.w = *constrained.weights;
  } else {
    s.w = Vector::Ones(n);
  }
  if (constrained.group_epsilon) {
    if (constrained.group_epsilon->size() != s.groups)
      throw ValueError(what + "group_epsilon has " +
                       std::to_string(constrained.group_epsilon->size()) + " entries, expected " +
                       std::to_string(s.groups) + " (one per group)");
    s.eps = *constrained.group_epsilon;
  } else {
    s.eps = Vector::Constant(s.groups, options.epsilon);
  }
  if (!s.eps.allFinite() || (s.eps.array() < 0.0).any())
    throw ValueError(what + "the ball radii (epsilon) must be finite and >= 0");
  if (constrained.x0 && constrained.x0->size() != n)
    throw ValueError(what + "the warm start has " + std::to_string(constrained.x0->size()) +
                     " entries, the operator " + std::to_string(n) + " voxels");
  if (constrained.x0 && !constrained.x0->allFinite())
    throw ValueError(what + "the warm start is not finite");

  // Unit-omega steps and reachability.
  s.tau0.resize(n);
  s.sigma0.resize(s.groups);
  s.reachable.assign(static_cast<std::size_t>(s.groups), 0);
  {
    if (a.nonnegative()) {
      Vector row, col;  // A 1 and A^T 1 (only non-negative operators use them)
      a.apply(Vector::Ones(n), row);
      a.adjoint(Vector::Ones(nm), col);
      for (Eigen::Index v = 0; v < n; ++v) s.tau0[v] = col[v] > 0.0 ? 1.0 / col[v] : 0.0;
      for (Eigen::Index g = 0; g < s.groups; ++g) {
        const double worst = row.segment(g * m, m).maxCoeff();
        s.reachable[static_cast<std::size_t>(g)] = worst > 0.0;
        s.sigma0[g] = worst > 0.0 ? 1.0 / worst : 1.0;
      }
    } else {
      const double step = 0.99 / std::max(a.norm_estimate(), 1e-300);
      const Vector gram = a.gram_diagonal();
      for (Eigen::Index v = 0; v < n; ++v) s.tau0[v] = gram[v] > 0.0 ? step : 0.0;
      // |A| 1 is not available through the interface: a group is reachable when A_g is not 0
      // on a random probe (|A 1| = 0 would miss cancelling rows).
      Vector probe(n), ap;
      for (Eigen::Index v = 0; v < n; ++v)
        probe[v] = 1.0 + 0.5 * std::sin(1.0 + 0.7 * static_cast<double>(v));
      a.apply(probe, ap);
      for (Eigen::Index g = 0; g < s.groups; ++g) {
        s.reachable[static_cast<std::size_t>(g)] = ap.segment(g * m, m).cwiseAbs().maxCoeff() > 0.0;
        s.sigma0[g] = step;
      }
    }
  }
  // The elastic bound c = elastic_bound max_v w_v / ||A e_v|| (the multiplier norm at which a
  // group alone would price the most expensive voxel it sees; infinite: hard balls).
  if (std::isfinite(constrained.elastic_bound)) {
    if (!(constrained.elastic_bound > 0.0))
      throw ValueError(what + "elastic_bound must be > 0 (infinity: hard balls)");
    const Vector gram = a.gram_diagonal();
    double natural = 0.0;
    for (Eigen::Index v = 0; v < n; ++v)
      if (gram[v] > 0.0) natural = std::max(natural, s.w[v] / std::sqrt(gram[v]));
    s.bound = natural > 0.0 ? constrained.elastic_bound * natural : INFINITY;
  }
  const double y_norm = y.norm();
  const double rms_group =
      y_norm / std::sqrt(static_cast<double>(std::max<Eigen::Index>(s.groups, 1)));
  s.scale.resize(s.groups);
  for (Eigen::Index g = 0; g < s.groups; ++g)
    s.scale[g] = s.eps[g] > 0.0 ? s.eps[g] : std::max(rms_group, 1e-300);

  // Start point.
  Point p;
  p.x = Vector::Zero(n);
  p.q = Vector::Zero(nm);
  if (constrained.x0)
    for (Eigen::Index v = 0; v < n; ++v)
      p.x[v] = s.tau0[v] > 0.0 ? std::max((*constrained.x0)[v], 0.0) : 0.0;
  a.apply(p.x, p.ax);
  if (constrained.x0) {
    const Vector r = y - p.ax;
    if (r.norm() > 1e-12 * y_norm) {
      Vector atr;
      a.adjoint(r, atr);
      double lambda0 = 0.0;
      for (Eigen::Index v = 0; v < n; ++v)
        if (s.w[v] > 0.0 && s.tau0[v] > 0.0) lambda0 = std::max(lambda0, atr[v] / s.w[v]);
      if (lambda0 > 0.0) p.q = -r / lambda0;
      for (Eigen::Index g = 0; g < s.groups; ++g)
        if (!s.reachable[static_cast<std::size_t>(g)]) p.q.segment(g * m, m).setZero();
    }
  }
  a.adjoint(p.q, p.atq);

  // Primal weight: ||T^1/2 w|| / ||S^1/2 y|| (1 when either is 0).
  double omega = 1.0;
  {
    double tw = 0.0, sy = 0.0;
    for (Eigen::Index v = 0; v < n; ++v) tw += s.tau0[v] * s.w[v] * s.w[v];
    for (Eigen::Index g = 0; g < s.groups; ++g)
      sy += s.sigma0[g] * s.y.segment(g * m, m).squaredNorm();
    if (tw > 0.0 && sy > 0.0) omega = std::sqrt(tw) / std::sqrt(sy);
  }

  const int max_it = std::max(options.max_iterations, 1);
  const int check_every = std::max(constrained.check_every, 1);
  Point avg = p, restart = p;  // running average since the last restart; the restart point
  int in_average = 0;
  Kkt at_restart = evaluate(s, p, options.tolerance), last_candidate = at_restart;
  Kkt current = at_restart;
  int restarts = 0, last_restart_it = 0;
  int it = 0;
  std::string reason = "iteration cap (" + std::to_string(max_it) + ")";
  bool converged = current.measure() <= options.tolerance && y_norm == 0.0;
  if (converged) reason = "y = 0: x = 0";
  Vector xn, axn, axbar, grad;
  while (!converged && it < max_it) {
    ++it;
    // Primal step.
    grad = p.atq + s.w;
    xn.resize(n);
    for (Eigen::Index v = 0; v < n; ++v)
      xn[v] = std::max(p.x[v] - s.tau0[v] / omega * grad[v], 0.0);
    a.apply(xn, axn);
    axbar = 2.0 * axn - p.ax;
    // Dual step.
    for (Eigen::Index g = 0; g < s.groups; ++g)
      p.q.segment(g * m, m) += omega * s.sigma0[g] * axbar.segment(g * m, m);
    dual_prox(s, omega, p.q);
    a.adjoint(p.q, p.atq);
    p.x.swap(xn);
    p.ax.swap(axn);
    // Running average (A x and A^T q by linearity).
    ++in_average;
    const double f = 1.0 / in_average;
    avg.x += f * (p.x - avg.x);
    avg.q += f * (p.q - avg.q);
    avg.ax += f * (p.ax - avg.ax);
    avg.atq += f * (p.atq - avg.atq);

    if (it % check_every != 0 && it != max_it) continue;
    current = evaluate(s, p, options.tolerance);
    const Kkt averaged = evaluate(s, avg, options.tolerance);
    const bool use_average = averaged.error(omega) < current.error(omega);
    const Kkt& candidate = use_average ? averaged : current;
    if (candidate.measure() <= options.tolerance) {
      if (use_average) p = avg;
      current = candidate;
      converged = true;
      reason = "relative ball violation, dual residual and gap <= tolerance";
      break;
    }
    const double e = candidate.error(omega), e0 = at_restart.error(omega);
    const bool restart_now = e <= 0.2 * e0 || (e <= 0.8 * e0 && e > last_candidate.error(omega)) ||
                             it - last_restart_it >= 0.36 * it;
    last_candidate = candidate;
    if (restart_now) {
      if (use_average) p = avg;
      const double dx = primal_distance(s, p.x - restart.x), dq = dual_distance(s, p.q - restart.q);
      if (dx > 1e-300 && dq > 1e-300 && std::isfinite(dx / dq))
        omega = std::exp(0.5 * std::log(dq / dx) + 0.5 * std::log(omega));
      restart = p;
      avg = p;
      in_average = 0;
      at_restart = evaluate(s, p, options.tolerance);
      last_candidate = at_restart;
      current = at_restart;
      last_restart_it = it;
      ++restarts;
    }
    if (options.progress) options.progress(static_cast<double>(it) / max_it);
  }
  if (!converged) current = evaluate(s, p, options.tolerance);

  int unreachable = 0;
  for (char r : s.reachable) unreachable += r ? 0 : 1;
  if (stats) {
    stats->ball_violation = current.ball;
    stats->dual_residual = current.dual;
    stats->relative_gap = current.gap;
    stats->primal_weight = omega;
    stats->restarts = restarts;
    stats->groups = static_cast<int>(s.groups);
    stats->unreachable_groups = unreachable;
    stats->violated_groups = current.violated;
    stats->elastic_groups = current.elastic;
    stats->elastic_excess = current.elastic_excess;
    stats->dual_bound = s.bound;
  }
  if (report) {
    char text[240];
    std::snprintf(text, sizeof text, "%s: ball violation %.3g, dual residual %.3g, gap %.3g",
                  reason.c_str(), current.ball, current.dual, current.gap);
    std::string stop = text;
    if (current.elastic > 0) {
      std::snprintf(text, sizeof text,
                    "; %d balls the data cannot meet (multiplier at the elastic bound), "
                    "worst excess %.3g epsilon",
                    current.elastic, current.elastic_excess);
      stop += text;
    }
    report->solver = "nonneg-l1-constrained-pdhg";
    report->iterations = it;
    report->rows = static_cast<int>(s.groups);
    report->rows_converged =
        static_cast<int>(s.groups) - unreachable - current.violated - current.elastic;
    report->max_residual = current.worst_residual;
    report->objective = current.objective;
    report->stopping_measure = current.measure();
    report->stop_reason = stop;
    report->lambda = 0.0;
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return p.x;
}

}  // namespace hcsl::recon
