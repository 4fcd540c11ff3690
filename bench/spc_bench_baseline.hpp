// The SPC reconstruction path as it was before the performance work (docs/performance.md,
// spc_bench), kept verbatim so that spc_bench measures old against new in the same run:
//   BaselineHadamardOperator: a fresh N-long vector per apply / adjoint, single-threaded
//                             nn::fwht (spc/hadamard_pattern_operator.cpp before)
//   baseline_solve_pdhg:      PDHG applying K to x_bar every iteration and again (K x_prev,
//                             K x) at every gap check (spc/image_pdhg.cpp before)
// Bench-only: never used by the library.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/errors.hpp"
#include "nn/fwht.hpp"
#include "recon/operator.hpp"
#include "spc/image_pdhg.hpp"

namespace hcsl::spc::baseline {

class BaselineHadamardOperator final : public recon::MeasurementOperator {
 public:
  BaselineHadamardOperator(std::vector<std::int64_t> map, std::vector<std::int64_t> rows)
      : m_map(std::move(map)), m_rows(std::move(rows)) {}
  Eigen::Index measurements() const override { return static_cast<Eigen::Index>(m_rows.size()); }
  Eigen::Index voxels() const override { return static_cast<Eigen::Index>(m_map.size()); }
  Eigen::Index group_size() const override { return measurements(); }
  void apply(const recon::Vector& x, recon::Vector& y) const override {
    const std::size_t n = m_map.size();
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) w[i] = x[m_map[i]];
    nn::fwht(w.data(), n);
    y.resize(measurements());
    for (std::size_t k = 0; k < m_rows.size(); ++k)
      y[static_cast<Eigen::Index>(k)] = w[static_cast<std::size_t>(m_rows[k])];
  }
  void adjoint(const recon::Vector& y, recon::Vector& x) const override {
    const std::size_t n = m_map.size();
    std::vector<double> z(n, 0.0);
    for (std::size_t k = 0; k < m_rows.size(); ++k)
      z[static_cast<std::size_t>(m_rows[k])] = y[static_cast<Eigen::Index>(k)];
    nn::fwht(z.data(), n);
    x.resize(voxels());
    for (std::size_t i = 0; i < n; ++i) x[m_map[i]] = z[i];
  }
  double norm_estimate() const override { return std::sqrt(static_cast<double>(m_map.size())); }
  recon::Vector gram_diagonal() const override {
    return recon::Vector::Constant(voxels(), static_cast<double>(m_rows.size()));
  }
  std::size_t memory_bytes() const override { return 0; }

 private:
  std::vector<std::int64_t> m_map, m_rows;
};

namespace detail {

inline double regulariser_value(const Eigen::VectorXd& c, const ImageTransform& l,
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

inline void project_dual(Eigen::VectorXd& q, const ImageTransform& l,
                         const Eigen::VectorXd& radius) {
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

}  // namespace detail

using detail::project_dual;
using detail::regulariser_value;

inline Eigen::VectorXd baseline_solve_pdhg(const recon::MeasurementOperator& a,
                                           const Eigen::VectorXd& y, const ImageTransform& l,
                                           const PdhgOptions& o, const Eigen::VectorXd& x_start,
                                           PdhgReport* report) {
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
  Eigen::VectorXd xbar = x, p = Eigen::VectorXd::Zero(y.size()),
                  q = Eigen::VectorXd::Zero(l.coefficients());
  Eigen::VectorXd ax, lx, atp, ltq, g, xn, x_prev, p_prev, q_prev, g_prev, ax_prev, lx_prev;
  auto primal_at = [&](const Eigen::VectorXd& v, double* residual, double* reg) {
    a.apply(v, ax);
    ax /= s;
    l.apply(v, lx);
    const double res2 = (ax - yh).squaredNorm();
    const double r = regulariser_value(lx, l, w);
    if (residual) *residual = std::sqrt(res2) * s;
    if (reg) *reg = r;
    return 0.5 * res2 + lam * r;
  };
  int it = 0;
  for (;;) {
    // one iteration before every check, keep z_k and K^T z_k for the residuals
    const bool before_check = (it + 1) % 10 == 0;
    if (before_check) {
      x_prev = x;
      p_prev = p;
      q_prev = q;
      g_prev = g;
    }
    a.apply(xbar, ax);
    ax /= s;
    l.apply(xbar, lx);
    p = (p + sigma * (ax - yh)) / (1.0 + sigma);
    q += sigma * lx;
    project_dual(q, l, radius);
    a.adjoint(p, atp);
    atp /= s;
    l.adjoint(q, ltq);
    g = atp + ltq;
    xn = (x - tau * g).cwiseMax(0.0).cwiseMin(upper);
    xbar = 2.0 * xn - x;
    x.swap(xn);
    ++it;
    if (it % 10 == 0 || it >= o.max_iterations) {
      // K x_prev, for the dual residual
      a.apply(x_prev.size() == n ? x_prev : x, ax_prev);
      ax_prev /= s;
      l.apply(x_prev.size() == n ? x_prev : x, lx_prev);
      const double primal = primal_at(x, nullptr, nullptr);  // leaves K x in ax, lx
      const double dual = -0.5 * p.squaredNorm() - p.dot(yh) - upper * (-g).cwiseMax(0.0).sum();
      rep.relative_gap = (primal - dual) / std::max(std::abs(primal), 1e-300);
      if (x_prev.size() == n && g_prev.size() == n && it < o.max_iterations / 2) {
        // primal residual (x_k - x_k+1) / tau - K^T (z_k - z_k+1), dual residual
        // (z_k - z_k+1) / sigma - K (x_k - x_k+1)
        const double r_primal = ((x_prev - x) / tau - (g_prev - g)).norm();
        const double r_dual = std::sqrt(((p_prev - p) / sigma - (ax_prev - ax)).squaredNorm() +
                                        ((q_prev - q) / sigma - (lx_prev - lx)).squaredNorm());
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
      if (x.maxCoeff() > 0.98 * upper && rep.box_enlargements < 60) {
        upper *= 2.0;
        ++rep.box_enlargements;
        continue;  // the gap refers to the old box: never stop on it
      }
      if (rep.relative_gap <= o.tolerance) {
        rep.converged = true;
        break;
      }
      if (it >= o.max_iterations) break;
    }
  }
  rep.iterations = it;
  const double primal = primal_at(x, &rep.data_residual, &rep.regulariser);
  rep.primal = primal * s * s;
  rep.dual = (-0.5 * p.squaredNorm() - p.dot(yh) - upper * (-g).cwiseMax(0.0).sum()) * s * s;
  rep.box_upper = upper;
  rep.box_active = x.maxCoeff() > 0.98 * upper;
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
  return x;
}

}  // namespace hcsl::spc::baseline
