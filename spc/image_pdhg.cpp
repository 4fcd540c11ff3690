#include "spc/image_pdhg.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/errors.hpp"

namespace hcsl::spc {

namespace {

constexpr double kRelaxation = 1.9;  // over-relaxation rho in (0, 2) (Condat 2013)
constexpr double kBoxMargin = 1.25;  // U = kBoxMargin x max(x) after every check

double regulariser_value(const Eigen::VectorXd& c, const ImageTransform& l,
                         const Eigen::VectorXd& w) {
  double r = 0.0;
  if (l.isotropic_pairs()) {
    const Eigen::Index g = c.size() / 2;
    for (Eigen::Index i = 0; i < g; ++i) r += w[i] * std::sqrt(c[i] * c[i] + c[g + i] * c[g + i]);
  } else {
    for (Eigen::Index i = 0; i < c.size(); ++i) r += w[i] * std::abs(c[i]);
  }
  return r;
}

void project_dual(Eigen::VectorXd& q, const ImageTransform& l, const Eigen::VectorXd& radius) {
  if (l.isotropic_pairs()) {
    const Eigen::Index g = q.size() / 2;
    for (Eigen::Index i = 0; i < g; ++i) {
      const double n = std::sqrt(q[i] * q[i] + q[g + i] * q[g + i]);
      if (n > radius[i]) {
        const double f = radius[i] > 0.0 ? radius[i] / n : 0.0;
        q[i] *= f;
        q[g + i] *= f;
      }
    }
  } else {
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = std::clamp(q[i], -radius[i], radius[i]);
  }
}

}  // namespace

Eigen::VectorXd solve_pdhg(const recon::MeasurementOperator& a, const Eigen::VectorXd& y,
                           const ImageTransform& l, const PdhgOptions& o,
                           const Eigen::VectorXd& x_start, PdhgReport* report) {
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index n = a.voxels();
  if (y.size() != a.measurements() || l.pixels() != n || x_start.size() != n)
    throw ValueError("solve_pdhg: sizes of the operator, readings, transform and start differ");
  if (!(o.lambda > 0.0) || !std::isfinite(o.lambda))
    throw ValueError("solve_pdhg: lambda must be finite and > 0");
  if (!(o.tolerance > 0.0)) throw ValueError("solve_pdhg: tolerance must be > 0");
  if (!y.allFinite() || !x_start.allFinite()) throw ValueError("solve_pdhg: non-finite input");
  PdhgReport rep;
  double s = a.norm_estimate();
  if (!(s > 0.0)) s = 1.0;  // an all-zero A: any scale works
  const Eigen::VectorXd yh = y / s;
  const double lam = o.lambda / (s * s);
  const Eigen::VectorXd w = l.group_weights();
  const Eigen::VectorXd radius = lam * w;
  const double lb = l.norm_bound();
  const double step = 0.99 / std::sqrt(1.0 + lb * lb);
  double tau = step, sigma = step;  // tau sigma = step^2 always (balanced below)
  double alpha = 0.5;               // adaptive balancing (Goldstein, Li, Yuan 2015)

  Eigen::VectorXd x = x_start.cwiseMax(0.0);
  double upper = o.box_upper > 0.0 ? o.box_upper : 4.0 * std::max(x.maxCoeff(), 1e-300);
  if (!(upper > 0.0) || !std::isfinite(upper)) upper = 1.0;
  x = x.cwiseMin(upper);
  // K x of the current iterate is kept (ax = A x / s, lx = L x) and K x_bar formed by linearity,
  // K x_bar = 2 K x_new - K x: one A, A^T, L, L^T per iteration, and the gap check and the
  // residual balancing need no extra operator applications.
  Eigen::VectorXd p = Eigen::VectorXd::Zero(y.size()), q = Eigen::VectorXd::Zero(l.coefficients());
  Eigen::VectorXd ax, lx, atp, ltq, g = Eigen::VectorXd::Zero(n);
  a.apply(x, ax);
  ax /= s;
  l.apply(x, lx);
  auto dual_value = [&] {
    return -0.5 * p.squaredNorm() - p.dot(yh) - upper * (-g).cwiseMax(0.0).sum();
  };
  // A second dual point from the primal iterate: p_r = A x - y (the dual solution's value at the
  // primal solution: the gradient of the data term) and, for an orthonormal L, q_r = clip(-L A^T
  // p_r) (then L^T q_r cancels all of A^T p_r the ball allows), else the PDHG q; both scaled by
  // the t in [0, 1] that maximises D (concave in t). Any (p, q) with q in the ball bounds the
  // box problem from below, so the gap stays rigorous.
  Eigen::VectorXd pr, atpr, qr, ltqr, gr;
  auto residual_dual_value = [&](const Eigen::VectorXd& axv, const Eigen::VectorXd& ltq_pdhg) {
    pr = axv - yh;
    a.adjoint(pr, atpr);
    atpr /= s;
    if (l.orthonormal()) {
      l.apply(atpr, qr);
      qr = -qr;
      project_dual(qr, l, radius);
      l.adjoint(qr, ltqr);
      gr = atpr + ltqr;
    } else {
      gr = atpr + ltq_pdhg;
    }
    const double pp = pr.squaredNorm();
    const double lin = -pr.dot(yh) - upper * (-gr).cwiseMax(0.0).sum();  // D(t) = -t^2 pp/2 + t lin
    if (!(pp > 0.0)) return 0.0;
    const double t = std::clamp(lin / pp, 0.0, 1.0);
    return -0.5 * t * t * pp + t * lin;
  };
  // the smallest box bound ever used: a thousandth of the mean pixel that the readings imply
  const double upper_floor = std::max(
      1e-3 * yh.norm() / std::sqrt(static_cast<double>(std::max<Eigen::Index>(n, 1))), 1e-300);
  upper = std::max(upper, upper_floor);
  Eigen::VectorXd xt, axt, lxt, pt, qt, gt;
  int it = 0;
  for (;;) {
    const bool check = (it + 1) % 10 == 0 || it + 1 >= o.max_iterations;
    // primal step, then the dual step at the extrapolated 2 x~ - x (K x~ by linearity)
    xt = (x - tau * g).cwiseMax(0.0).cwiseMin(upper);
    a.apply(xt, axt);
    axt /= s;
    l.apply(xt, lxt);
    pt = (p + sigma * (2.0 * axt - ax - yh)) / (1.0 + sigma);
    qt = q + sigma * (2.0 * lxt - lx);
    project_dual(qt, l, radius);
    a.adjoint(pt, atp);
    atp /= s;
    l.adjoint(qt, ltq);
    gt = atp + ltq;
    ++it;
    bool stop = false;
    if (check) {
      const double primal = 0.5 * (axt - yh).squaredNorm() + lam * regulariser_value(lxt, l, w);
      const double dual_pdhg =
          -0.5 * pt.squaredNorm() - pt.dot(yh) - upper * (-gt).cwiseMax(0.0).sum();
      rep.relative_gap = (primal - std::max(dual_pdhg, residual_dual_value(axt, ltq))) /
                         std::max(std::abs(primal), 1e-300);
      const double xmax = xt.maxCoeff();
      if (xmax > 0.98 * upper && rep.box_enlargements < 60) {
        upper *= 2.0;  // the gap refers to the old box: never stop on it
        ++rep.box_enlargements;
      } else if (rep.relative_gap <= o.tolerance || it >= o.max_iterations) {
        rep.converged = rep.relative_gap <= o.tolerance;
        stop = true;
      } else {
        // the box follows the image: kBoxMargin x its maximum (shrinking at most 2x per check),
        // so that the box term of the gap stays small
        upper = std::max({kBoxMargin * xmax, 0.5 * upper, upper_floor});
      }
      if (!stop && it < o.max_iterations / 2) {
        // primal residual (x - x~) / tau - K^T (z - z~), dual residual (z - z~) / sigma - K (x -
        // x~)
        const double r_primal = ((x - xt) / tau - (g - gt)).norm();
        const double r_dual = std::sqrt(((p - pt) / sigma - (ax - axt)).squaredNorm() +
                                        ((q - qt) / sigma - (lx - lxt)).squaredNorm());
        if (r_primal > 1.5 * r_dual) {
          tau /= 1.0 - alpha;
          sigma *= 1.0 - alpha;
          alpha *= 0.95;
        } else if (r_dual > 1.5 * r_primal) {
          tau *= 1.0 - alpha;
          sigma /= 1.0 - alpha;
          alpha *= 0.95;
        }
      }
    }
    if (stop) {
      x.swap(xt);
      ax.swap(axt);
      lx.swap(lxt);
      p.swap(pt);
      q.swap(qt);
      g.swap(gt);
      break;
    }
    // relaxation: z <- z + rho (z~ - z) for z = x, p, q and their images under K, K^T
    x += kRelaxation * (xt - x);
    ax += kRelaxation * (axt - ax);
    lx += kRelaxation * (lxt - lx);
    p += kRelaxation * (pt - p);
    q += kRelaxation * (qt - q);
    g += kRelaxation * (gt - g);
  }
  rep.iterations = it;
  const double res2 = (ax - yh).squaredNorm();  // ax = A x / s of the final x
  rep.regulariser = regulariser_value(lx, l, w);
  rep.data_residual = std::sqrt(res2) * s;
  const double primal = 0.5 * res2 + lam * rep.regulariser;
  rep.primal = primal * s * s;
  rep.dual = std::max(dual_value(), residual_dual_value(ax, ltq)) * s * s;
  rep.box_upper = upper;
  rep.box_active = x.maxCoeff() > 0.98 * upper;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
  return x;
}

}  // namespace hcsl::spc
