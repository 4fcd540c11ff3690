#include "recon/volume_l1.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {

// The penalised problem in the scaled unknowns z (x = D z): B = A D, c = D w.
struct Problem {
  const MeasurementOperator& b;
  const Vector& y;
  const Vector& c;
  double lipschitz = 0.0;  // current L (grows by backtracking)
  int iterations = 0;      // FISTA + CGLS iterations so far
  int budget = 0;          // options.max_iterations
  std::function<void(double)> progress;
};

double objective(const Problem& p, const Vector& z, const Vector& bz, double lambda) {
  return 0.5 * (bz - p.y).squaredNorm() + lambda * p.c.dot(z);
}

// The relative duality gap of P_lambda at z (bz = B z): one adjoint.
double relative_gap(const Problem& p, const Vector& z, const Vector& bz, double lambda) {
  const Vector r = p.y - bz;
  Vector g;
  p.b.adjoint(r, g);
  double worst = 0.0;
  for (Eigen::Index v = 0; v < g.size(); ++v)
    if (p.c[v] > 0.0) worst = std::max(worst, g[v] / p.c[v]);
  const double s = worst > lambda ? lambda / worst : 1.0;
  const double dual = s * r.dot(p.y) - 0.5 * s * s * r.squaredNorm();
  const double primal = objective(p, z, bz, lambda);
  return primal > 0.0 ? std::max(0.0, primal - dual) / primal : 0.0;
}

// FISTA on P_lambda from z (bz = B z) until the relative gap is <= gap_tol or the budget ends.
// Returns the gap reached.
double fista_stage(Problem& p, double lambda, Vector& z, Vector& bz, double gap_tol) {
  // Every buffer lives across the iterations: a measurement-sized vector at 128^3 is 33 MB,
  // which glibc maps afresh (and the kernel zeroes) on every allocation.
  Vector x = z, bx = bz, v = z, bv = bz, g, xn, bxn, rv(bz.size()), d(z.size());
  double t = 1.0, obj = objective(p, x, bx, lambda), gap = INFINITY;
  int since_check = 0;
  bool restarted = false;  // the last step was a restart from x
  while (p.iterations < p.budget) {
    rv.noalias() = bv - p.y;
    p.b.adjoint(rv, g);
    const double fv = 0.5 * rv.squaredNorm();
    double fn = 0.0;
    for (;;) {  // backtracking on L (g: the smooth part's gradient)
      xn.noalias() = (v - (g + lambda * p.c) / p.lipschitz).cwiseMax(0.0);
      p.b.apply(xn, bxn);
      rv.noalias() = bxn - p.y;
      fn = 0.5 * rv.squaredNorm();
      d.noalias() = xn - v;
      const double bound = fv + g.dot(d) + 0.5 * p.lipschitz * d.squaredNorm();
      if (fn <= bound + 1e-12 * std::max(fv, 1e-300)) break;
      p.lipschitz *= 2.0;
    }
    ++p.iterations;
    if (p.progress && p.iterations % 10 == 0)
      p.progress(static_cast<double>(p.iterations) / p.budget);
    const double objn = fn + lambda * p.c.dot(xn);
    if (objn > obj) {
      // A plain proximal step from x cannot raise P beyond rounding: x is optimal to rounding.
      if (restarted) {
        gap = relative_gap(p, x, bx, lambda);
        break;
      }
      restarted = true;  // restart: drop the momentum, step again from x
      t = 1.0;
      v = x;
      bv = bx;
      continue;
    }
    restarted = false;
    const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    const double beta = (t - 1.0) / tn;
    v = xn + beta * (xn - x);
    bv = bxn + beta * (bxn - bx);
    x.swap(xn);
    bx.swap(bxn);
    t = tn;
    obj = objn;
    if (++since_check >= 10) {
      since_check = 0;
      gap = relative_gap(p, x, bx, lambda);
      if (gap <= gap_tol) break;
    }
  }
  if (!std::isfinite(gap)) gap = relative_gap(p, x, bx, lambda);
  z.swap(x);
  p.b.apply(z, bz);  // fresh: the carried B z has drifted by rounding
  return gap;
}

// CGLS on the support of z (z > 0), warm-started; negatives leave the support. Returns the
// relative residual ||P_S B^T r|| / ||P_S B^T y|| reached.
double debias(Problem& p, Vector& z, Vector& bz, double tol) {
  double measure = 0.0;
  for (int round = 0; round < 4 && p.iterations < p.budget; ++round) {
    const Vector mask = (z.array() > 0.0).cast<double>().matrix();
    Vector aty;
    p.b.adjoint(p.y, aty);
    const double scale = std::max(aty.cwiseProduct(mask).norm(), 1e-300);
    Vector r = p.y - bz, s, q;
    p.b.adjoint(r, s);
    s = s.cwiseProduct(mask);
    Vector d = s;
    double gamma = s.squaredNorm();
    measure = std::sqrt(gamma) / scale;
    while (measure > tol && p.iterations < p.budget) {
      p.b.apply(d, q);
      const double qq = q.squaredNorm();
      if (qq == 0.0) break;
      const double alpha = gamma / qq;
      z += alpha * d;
      r -= alpha * q;
      p.b.adjoint(r, s);
      s = s.cwiseProduct(mask);
      const double next = s.squaredNorm();
      d = s + (next / gamma) * d;
      gamma = next;
      ++p.iterations;
      measure = std::sqrt(gamma) / scale;
    }
    const bool negative = (z.array() < 0.0).any();
    z = z.cwiseMax(0.0);
    p.b.apply(z, bz);
    if (!negative) break;
  }
  return measure;
}

// Lipschitz constant ||B||^2 from 10 power iterations (a lower estimate: backtracking raises it).
double power_lipschitz(const MeasurementOperator& b) {
  Vector u = Vector::Ones(b.voxels()), w;
  double l = 0.0;
  for (int it = 0; it < 10 && u.norm() > 0.0; ++it) {
    u /= u.norm();
    b.apply(u, w);
    b.adjoint(w, u);
    l = u.norm();
  }
  return std::max(l, 1e-300);
}

// The restriction of the scaled problem to the voxels `columns`: B_W = A_W D_W, c_W.
struct Restricted {
  std::unique_ptr<MeasurementOperator> a;
  Vector d, c;
  std::unique_ptr<ColumnScaledOperator> b;
  Restricted(const MeasurementOperator& full, const Vector& d_full, const Vector& c_full,
             const std::vector<std::uint32_t>& columns)
      : a(full.restricted(columns)),
        d(static_cast<Eigen::Index>(columns.size())),
        c(static_cast<Eigen::Index>(columns.size())) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      d[static_cast<Eigen::Index>(k)] = d_full[columns[k]];
      c[static_cast<Eigen::Index>(k)] = c_full[columns[k]];
    }
    b = std::make_unique<ColumnScaledOperator>(*a, d);
  }
};

// Working-set (active-set) state of the scaled problem: the unscaled A, D and the full
// problem p; products with B are counted in full_products.
struct WorkingSet {
  const MeasurementOperator& a;
  const Vector& d;
  double screen = 1.0;
  bool power_every_round = false;  // VolumeL1Options::power_every_working_set
  double lipschitz = 0.0;          // the last restricted FISTA's L (0: none yet)
  int full_products = 0, checks = 0;
  std::size_t largest = 0;
};

// The relative duality gap of P_lambda from the full gradient g = B^T (y - B z).
double gap_from_gradient(const Problem& p, const Vector& z, const Vector& bz, const Vector& g,
                         double lambda) {
  double worst = 0.0;
  for (Eigen::Index v = 0; v < g.size(); ++v)
    if (p.c[v] > 0.0) worst = std::max(worst, g[v] / p.c[v]);
  const Vector r = p.y - bz;
  const double s = worst > lambda ? lambda / worst : 1.0;
  const double dual = s * r.dot(p.y) - 0.5 * s * s * r.squaredNorm();
  const double primal = objective(p, z, bz, lambda);
  return primal > 0.0 ? std::max(0.0, primal - dual) / primal : 0.0;
}

// One continuation stage of P_lambda solved on working sets: W = supp(z) and the voxels whose
// gradient score g_v / c_v exceeds screen * lambda; FISTA on B_W to gap_tol; then one full
// adjoint checks the optimality (KKT) of the voxels outside W, g_v <= lambda c_v; violators
// (and every voxel above the screen) join W and the stage resumes. Returns the full gap.
double working_set_stage(Problem& p, WorkingSet& ws, double lambda, Vector& z, Vector& bz,
                         double gap_tol) {
  Vector g;
  p.b.adjoint(Vector(p.y - bz), g);
  ++ws.full_products;
  std::vector<std::uint8_t> in(static_cast<std::size_t>(z.size()), 0);
  for (Eigen::Index v = 0; v < z.size(); ++v)
    if (z[v] > 0.0) in[static_cast<std::size_t>(v)] = 1;
  double gap = INFINITY;
  for (int round = 0; round < 50; ++round) {
    if (round > 0) {  // stop when every voxel outside W satisfies its KKT condition
      bool violated = false;
      for (Eigen::Index v = 0; v < z.size() && !violated; ++v)
        violated = !in[static_cast<std::size_t>(v)] && p.c[v] > 0.0 && g[v] > lambda * p.c[v];
      if (!violated) break;
    }
    for (Eigen::Index v = 0; v < z.size(); ++v)
      if (!in[static_cast<std::size_t>(v)] && p.c[v] > 0.0 &&
          g[v] > std::min(ws.screen, 1.0) * lambda * p.c[v])
        in[static_cast<std::size_t>(v)] = 1;
    std::vector<std::uint32_t> columns;
    for (Eigen::Index v = 0; v < z.size(); ++v)
      if (in[static_cast<std::size_t>(v)]) columns.push_back(static_cast<std::uint32_t>(v));
    ws.largest = std::max(ws.largest, columns.size());
    if (columns.empty()) {  // z = 0 and every voxel satisfies its KKT condition
      gap = gap_from_gradient(p, z, bz, g, lambda);
      break;
    }
    const Restricted r(ws.a, ws.d, p.c, columns);
    // L of B_W: 10 power iterations on the first working set; later ones start from the last
    // restricted L (backtracking doubles it where W grew; an overestimate only shortens steps).
    const double l_w = ws.lipschitz > 0.0 && !ws.power_every_round
                           ? ws.lipschitz
                           : std::min(p.lipschitz, power_lipschitz(*r.b));
    Problem q{*r.b, p.y, r.c, l_w, p.iterations, p.budget, p.progress};
    Vector zw(static_cast<Eigen::Index>(columns.size()));
    for (std::size_t k = 0; k < columns.size(); ++k)
      zw[static_cast<Eigen::Index>(k)] = z[columns[k]];
    fista_stage(q, lambda, zw, bz, gap_tol);
    p.iterations = q.iterations;
    ws.lipschitz = q.lipschitz;
    z.setZero();
    for (std::size_t k = 0; k < columns.size(); ++k)
      z[columns[k]] = zw[static_cast<Eigen::Index>(k)];
    p.b.adjoint(Vector(p.y - bz), g);
    ++ws.full_products;
    ++ws.checks;
    gap = gap_from_gradient(p, z, bz, g, lambda);
    if (p.iterations >= p.budget) break;
  }
  return gap;
}

// CGLS debiasing on the support of z through the restricted operator.
double working_set_debias(Problem& p, WorkingSet& ws, Vector& z, Vector& bz, double tol) {
  std::vector<std::uint32_t> columns;
  for (Eigen::Index v = 0; v < z.size(); ++v)
    if (z[v] > 0.0) columns.push_back(static_cast<std::uint32_t>(v));
  if (columns.empty()) return 0.0;
  const Restricted r(ws.a, ws.d, p.c, columns);
  Problem q{*r.b, p.y, r.c, p.lipschitz, p.iterations, p.budget, p.progress};
  Vector zw(static_cast<Eigen::Index>(columns.size()));
  for (std::size_t k = 0; k < columns.size(); ++k) zw[static_cast<Eigen::Index>(k)] = z[columns[k]];
  const double measure = debias(q, zw, bz, tol);
  p.iterations = q.iterations;
  z.setZero();
  for (std::size_t k = 0; k < columns.size(); ++k) z[columns[k]] = zw[static_cast<Eigen::Index>(k)];
  return measure;
}

}  // namespace

Vector solve_nonneg_l1_volume(const MeasurementOperator& a, const Vector& y,
                              const SolveOptions& options, SolveReport* report,
                              const Vector* weights, const Vector* x0, const VolumeL1Options& l1) {
  const auto start = std::chrono::steady_clock::now();
  if (y.size() != a.measurements())
    throw ValueError("whole-volume nonneg L1: y has " + std::to_string(y.size()) +
                     " entries, the operator " + std::to_string(a.measurements()) +
                     " measurements");
  if (!y.allFinite()) throw ValueError("whole-volume nonneg L1: non-finite measurements");
  if (x0 && x0->size() != a.voxels())
    throw ValueError("whole-volume nonneg L1: the warm start has the wrong size");
  if (weights &&
      (weights->size() != a.voxels() || !weights->allFinite() || (weights->array() < 0.0).any()))
    throw ValueError("whole-volume nonneg L1: weights must be nx R finite values >= 0");

  const Vector d = unit_column_scaling(a);
  const ColumnScaledOperator b(a, d);
  const Vector c = weights ? Vector(weights->cwiseProduct(d)) : d;
  Problem p{b, y, c, 0.0, 0, 0, {}};
  p.budget = std::max(options.max_iterations, 1);
  p.progress = options.progress;

  Vector z = Vector::Zero(a.voxels()), bz;
  if (x0)
    for (Eigen::Index v = 0; v < z.size(); ++v)
      z[v] = d[v] > 0.0 ? std::max(0.0, (*x0)[v]) / d[v] : 0.0;
  b.apply(z, bz);

  // ||B||^2 from 10 power iterations (a lower estimate: backtracking raises it when needed).
  {
    Vector u = Vector::Ones(a.voxels()).cwiseProduct((d.array() > 0.0).cast<double>().matrix()), w;
    double l = 0.0;
    for (int it = 0; it < 10 && u.norm() > 0.0; ++it) {
      u /= u.norm();
      b.apply(u, w);
      b.adjoint(w, u);
      l = u.norm();
    }
    p.lipschitz = std::max(l, 1e-300);
  }

  Vector bty;
  b.adjoint(y, bty);
  double lambda_max = 0.0;
  for (Eigen::Index v = 0; v < bty.size(); ++v)
    if (c[v] > 0.0) lambda_max = std::max(lambda_max, bty[v] / c[v]);

  const Eigen::Index groups = a.measurements() / std::max<Eigen::Index>(a.group_size(), 1);
  const double rho = options.epsilon * std::sqrt(static_cast<double>(groups));
  if (!(l1.working_set_screen > 0.0 && l1.working_set_screen <= 1.0) || !(l1.stage_gap > 0.0) ||
      !(l1.final_stage_gap > 0.0) || !(l1.noisy_stage_gap > 0.0) ||
      !(l1.noise_free_lambda_ratio > 0.0 && l1.noise_free_lambda_ratio < 1.0))
    throw ValueError(
        "whole-volume nonneg L1: working_set_screen must be in (0, 1], the stage gaps > 0, "
        "noise_free_lambda_ratio in (0, 1)");
  std::optional<WorkingSet> ws;
  if (l1.working_set)
    ws.emplace(WorkingSet{a, d, l1.working_set_screen, l1.power_every_working_set});
  auto stage = [&](double lam, Vector& zs, Vector& bzs, double tol) {
    return ws ? working_set_stage(p, *ws, lam, zs, bzs, tol) : fista_stage(p, lam, zs, bzs, tol);
  };
  std::string reason;
  double measure = 0.0, lambda = lambda_max;
  if (!(lambda_max > 0.0)) {  // x = 0 is optimal for every lambda
    z.setZero();
    b.apply(z, bz);
    reason = "x = 0 is optimal (A^T y <= 0)";
  } else if (rho > 0.0 && std::sqrt(y.squaredNorm()) <= rho) {
    z.setZero();
    b.apply(z, bz);
    reason = "x = 0 fits within the noise radius";
  } else if (rho > 0.0) {
    // Continuation down to the first stage inside the ball, then bisection on log lambda.
    double upper = lambda_max, lower = 0.0;  // residual(lower) <= rho < residual(upper)
    for (;;) {
      lambda /= 4.0;
      // A stage far outside the ball is only a warm start: it stops at the loose noisy gap,
      // and is finished to kStageGap once its residual comes within kNoisyRefine rho.
      measure = stage(lambda, z, bz, std::max(l1.noisy_stage_gap, kStageGap));
      double res = (bz - y).norm();
      if (l1.noisy_stage_gap > kStageGap && res <= kNoisyRefine * rho) {
        measure = stage(lambda, z, bz, kStageGap);
        res = (bz - y).norm();
      }
      if (res <= rho) {
        lower = lambda;
        break;
      }
      upper = lambda;
      if (p.iterations >= p.budget) break;
      if (lambda < 1e-12 * lambda_max) break;
    }
    if (lower > 0.0) {
      // residual(lower) <= rho < residual(upper): bisect, keeping the point inside the ball.
      Vector z_in = z, bz_in = bz;
      double lambda_in = lower, measure_in = measure;
      for (int step = 0; step < 4 && p.iterations < p.budget; ++step) {
        if ((bz_in - y).norm() >= 0.9 * rho) break;
        const double mid = std::sqrt(lambda_in * upper);
        Vector zm = z_in, bzm = bz_in;
        const double gm = stage(mid, zm, bzm, kStageGap);
        if ((bzm - y).norm() <= rho) {
          z_in.swap(zm);
          bz_in.swap(bzm);
          lambda_in = mid;
          measure_in = gm;
        } else {
          upper = mid;
        }
      }
      z.swap(z_in);
      bz.swap(bz_in);
      lambda = lambda_in;
      measure = measure_in;
      reason = "discrepancy principle: residual within the noise radius rho = epsilon sqrt(groups)";
    } else {
      reason = p.iterations >= p.budget ? "iteration cap before the residual reached rho"
                                        : "lambda floor before the residual reached rho";
    }
  } else {
    // Noise-free: continuation to kNoiseFreeLambdaRatio lambda_max, then debiasing.
    const double target = l1.noise_free_lambda_ratio * lambda_max;
    while (lambda > target && p.iterations < p.budget) {
      lambda = std::max(target, lambda / 4.0);
      measure = stage(lambda, z, bz, lambda > target ? l1.stage_gap : l1.final_stage_gap);
    }
    if (p.iterations < p.budget) {
      measure = ws ? working_set_debias(p, *ws, z, bz, options.tolerance)
                   : debias(p, z, bz, options.tolerance);
      const std::string which =
          "noise-free: lambda = lambda_max / " +
          std::to_string(static_cast<long>(std::lround(1.0 / l1.noise_free_lambda_ratio)));
      reason = which + (measure <= options.tolerance ? ", debiased on the support to tolerance"
                                                     : ", debiasing hit the iteration cap");
      char text[96];
      std::snprintf(text, sizeof text, " (residual ||A x - y|| / ||y|| = %.3g, support %ld)",
                    (bz - y).norm() / std::max(y.norm(), 1e-300),
                    static_cast<long>((z.array() > 0.0).count()));
      reason += text;
    } else {
      reason = "iteration cap during continuation";
    }
  }

  if (ws)
    reason += "; working sets: " + std::to_string(ws->checks) + " full KKT checks, largest " +
              std::to_string(ws->largest) + " of " + std::to_string(a.voxels()) + " voxels";
  Vector x = z.cwiseProduct(d);
  if (report) {
    Vector ax;
    a.apply(x, ax);
    const Eigen::Index g = std::max<Eigen::Index>(a.group_size(), 1);
    double worst = 0.0;
    for (Eigen::Index r = 0; r < groups; ++r)
      worst = std::max(worst, (ax - y).segment(r * g, g).norm());
    report->solver = "nonneg-l1-fista";
    report->iterations = p.iterations;
    report->rows = static_cast<int>(groups);
    report->rows_converged = p.iterations < p.budget ? report->rows : 0;
    report->max_residual = worst;
    report->objective = weights ? weights->dot(x) : x.sum();
    report->stopping_measure = measure;
    report->stop_reason = reason;
    report->lambda = lambda;
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
