#include "recon/volume_tv.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "recon/tv.hpp"

namespace hcsl::recon {

namespace {

struct Grid {
  Eigen::Index nx, ny, nz, voxels;
  Eigen::Index stride(int axis) const { return axis == 0 ? 1 : axis == 1 ? nx : nx * ny; }
  Eigen::Index extent(int axis) const { return axis == 0 ? nx : axis == 1 ? ny : nz; }
  Eigen::Index coordinate(Eigen::Index v, int axis) const {
    return axis == 0 ? v % nx : axis == 1 ? (v / nx) % ny : v / (nx * ny);
  }
};

// p = D x: three blocks of `voxels` forward differences (0 across the last slice).
void gradient(const Grid& g, const Vector& x, Vector& p) {
  p.resize(3 * g.voxels);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Index s = g.stride(axis), n = g.extent(axis);
    double* out = p.data() + axis * g.voxels;
    for (Eigen::Index v = 0; v < g.voxels; ++v)
      out[v] = g.coordinate(v, axis) + 1 < n ? x[v + s] - x[v] : 0.0;
  }
}

// x = D^T p.
void divergence_adjoint(const Grid& g, const Vector& p, Vector& x) {
  x.setZero(g.voxels);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Index s = g.stride(axis), n = g.extent(axis);
    const double* in = p.data() + axis * g.voxels;
    for (Eigen::Index v = 0; v < g.voxels; ++v)
      if (g.coordinate(v, axis) + 1 < n) {
        x[v] -= in[v];
        x[v + s] += in[v];
      }
  }
}

// Projection of q on the lambda ball of the dual norm (per voxel 2-norm, or per entry).
void project(const Grid& g, TvNorm norm, double lambda, Vector& q) {
  if (norm == TvNorm::kAnisotropic) {
    q = q.cwiseMax(-lambda).cwiseMin(lambda);
    return;
  }
  for (Eigen::Index v = 0; v < g.voxels; ++v) {
    double& a = q[v];
    double& b = q[v + g.voxels];
    double& c = q[v + 2 * g.voxels];
    const double n = std::sqrt(a * a + b * b + c * c);
    if (n > lambda) {
      const double f = lambda / n;
      a *= f;
      b *= f;
      c *= f;
    }
  }
}

double tv_of_gradient(const Grid& g, const Vector& p, TvNorm norm) {
  if (norm == TvNorm::kAnisotropic) return p.lpNorm<1>();
  double sum = 0.0;
  for (Eigen::Index v = 0; v < g.voxels; ++v) {
    const double a = p[v], b = p[v + g.voxels], c = p[v + 2 * g.voxels];
    sum += std::sqrt(a * a + b * b + c * c);
  }
  return sum;
}

Grid make_grid(std::array<int, 3> grid) {
  for (int n : grid)
    if (n < 1) throw ValueError("whole-volume TV: the grid needs at least 1 voxel per axis");
  return {grid[0], grid[1], grid[2], static_cast<Eigen::Index>(grid[0]) * grid[1] * grid[2]};
}

}  // namespace

double total_variation(const Vector& x, std::array<int, 3> grid, TvNorm norm) {
  const Grid g = make_grid(grid);
  if (x.size() != g.voxels) throw ValueError("total_variation: x does not match the grid");
  Vector p;
  gradient(g, x, p);
  return tv_of_gradient(g, p, norm);
}

Vector solve_tv_volume(const MeasurementOperator& a, const Vector& y, std::array<int, 3> grid,
                       TvNorm norm, const SolveOptions& options, SolveReport* report,
                       const Vector* x0) {
  const auto start = std::chrono::steady_clock::now();
  const Grid g = make_grid(grid);
  if (a.voxels() != g.voxels)
    throw ValueError("whole-volume TV: the operator has " + std::to_string(a.voxels()) +
                     " voxels, the grid " + std::to_string(g.voxels));
  if (y.size() != a.measurements())
    throw ValueError("whole-volume TV: y has " + std::to_string(y.size()) +
                     " entries, the operator " + std::to_string(a.measurements()) +
                     " measurements");
  if (!y.allFinite()) throw ValueError("whole-volume TV: non-finite measurements");
  if (x0 && x0->size() != a.voxels())
    throw ValueError("whole-volume TV: the warm start has the wrong size");
  if (options.tv_weight < 0 || !std::isfinite(options.tv_weight))
    throw ValueError("whole-volume TV: tv_weight must be a finite number >= 0");

  Vector aty;
  a.adjoint(y, aty);
  const Eigen::Index M = std::max<Eigen::Index>(a.group_size(), 1);
  double lambda = options.tv_weight;
  if (!(lambda > 0.0))
    lambda = options.epsilon > 0.0
                 ? default_tv_weight(options.epsilon / std::sqrt(static_cast<double>(M)),
                                     static_cast<int>(M))
                 : 1e-6 * aty.cwiseAbs().maxCoeff();

  // Step sizes.
  Vector tau, sigma_a;
  double sigma_d = 0.5;
  if (a.nonnegative()) {
    Vector row, col;
    a.apply(Vector::Ones(a.voxels()), row);
    a.adjoint(Vector::Ones(a.measurements()), col);
    Vector d_col = Vector::Zero(g.voxels);  // column sums of |D|
    for (int axis = 0; axis < 3; ++axis)
      for (Eigen::Index v = 0; v < g.voxels; ++v) {
        const Eigen::Index c = g.coordinate(v, axis), n = g.extent(axis);
        if (c + 1 < n) d_col[v] += 1.0;
        if (c > 0) d_col[v] += 1.0;
      }
    tau = (col + d_col).cwiseMax(1e-300).cwiseInverse();
    sigma_a = row.unaryExpr([](double r) { return r > 0.0 ? 1.0 / r : 1.0; });
  } else {
    const double nk = a.norm_estimate();
    const double step = 0.99 / std::sqrt(nk * nk + 12.0);
    tau = Vector::Constant(g.voxels, step);
    sigma_a = Vector::Constant(a.measurements(), step);
    sigma_d = step;
  }

  Vector x = x0 ? Vector(x0->cwiseMax(0.0)) : Vector::Zero(g.voxels);
  Vector ax, xbar = x, axbar, dxbar, qa = Vector::Zero(a.measurements()),
             qd = Vector::Zero(3 * g.voxels), ktq = Vector::Zero(g.voxels), atq, dtq, xn, axn;
  a.apply(x, ax);
  axbar = ax;
  const double scale_x = std::max(aty.norm(), 1e-300), scale_y = std::max(y.norm(), 1e-300);
  const int max_it = std::max(options.max_iterations, 1);
  int it = 0;
  double measure = INFINITY;
  std::string reason = "iteration cap";
  while (it < max_it) {
    ++it;
    const bool check = it % 10 == 0 || it == max_it;
    Vector qa_old, qd_old;
    if (check) {
      qa_old = qa;
      qd_old = qd;
    }
    gradient(g, xbar, dxbar);
    qa = (qa + sigma_a.cwiseProduct(axbar - y)).cwiseQuotient((sigma_a.array() + 1.0).matrix());
    qd += sigma_d * dxbar;
    project(g, norm, lambda, qd);
    a.adjoint(qa, atq);
    divergence_adjoint(g, qd, dtq);
    Vector ktq_new = atq + dtq;
    xn = (x - tau.cwiseProduct(ktq_new)).cwiseMax(0.0);
    xbar = 2.0 * xn - x;
    a.apply(xbar, axbar);
    axn = 0.5 * (axbar + ax);
    if (check) {
      const Vector dx = x - xn;
      const double primal =
          (dx.cwiseQuotient(tau) - (ktq - ktq_new)).norm() / std::max(ktq_new.norm(), scale_x);
      Vector ddx;
      gradient(g, dx, ddx);
      const Vector ra = (qa_old - qa).cwiseQuotient(sigma_a) - (ax - axn);
      const Vector rd = (qd_old - qd) / sigma_d - ddx;
      Vector dxn;
      gradient(g, xn, dxn);
      const double kx = std::sqrt(axn.squaredNorm() + dxn.squaredNorm());
      const double dual = std::sqrt(ra.squaredNorm() + rd.squaredNorm()) / std::max(kx, scale_y);
      measure = std::max(primal, dual);
    }
    x.swap(xn);
    ax.swap(axn);
    ktq.swap(ktq_new);
    if (check && measure <= options.tolerance) {
      reason = "relative primal-dual residual <= tolerance";
      break;
    }
    if (options.progress && it % 10 == 0) options.progress(static_cast<double>(it) / max_it);
  }
  if (report) {
    Vector fit;
    a.apply(x, fit);
    fit -= y;
    double worst = 0.0;
    const Eigen::Index groups = a.measurements() / M;
    for (Eigen::Index r = 0; r < groups; ++r) worst = std::max(worst, fit.segment(r * M, M).norm());
    report->solver = norm == TvNorm::kIsotropic ? "tv3d-iso-pdhg" : "tv3d-aniso-pdhg";
    report->iterations = it;
    report->rows = static_cast<int>(groups);
    report->rows_converged = measure <= options.tolerance ? report->rows : 0;
    report->max_residual = worst;
    report->objective = 0.5 * fit.squaredNorm() + lambda * total_variation(x, grid, norm);
    report->stopping_measure = measure;
    report->stop_reason = reason;
    report->lambda = lambda;
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
