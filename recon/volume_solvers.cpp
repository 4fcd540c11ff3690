#include "recon/volume_solvers.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void check_sizes(const MeasurementOperator& a, const Vector& y, const Vector* x0,
                 const char* name) {
  if (y.size() != a.measurements())
    throw ValueError(std::string(name) + ": y has " + std::to_string(y.size()) +
                     " entries, the operator " + std::to_string(a.measurements()) +
                     " measurements");
  if (x0 && x0->size() != a.voxels())
    throw ValueError(std::string(name) + ": the warm start has the wrong size");
  if (!y.allFinite()) throw ValueError(std::string(name) + ": non-finite measurements");
}

void finish(SolveReport* report, const char* solver, const MeasurementOperator& a, const Vector& x,
            const Vector& y, int iterations, double measure, bool converged, double objective,
            std::chrono::steady_clock::time_point start) {
  if (!report) return;
  Vector ax;
  a.apply(x, ax);
  const Eigen::Index g = a.group_size(), groups = a.measurements() / g;
  double worst = 0.0;
  for (Eigen::Index r = 0; r < groups; ++r)
    worst = std::max(worst, (ax - y).segment(r * g, g).norm());
  report->solver = solver;
  report->iterations = iterations;
  report->rows = static_cast<int>(groups);
  report->rows_converged = converged ? report->rows : 0;
  report->max_residual = worst;
  report->objective = objective;
  report->stopping_measure = measure;
  report->seconds = seconds_since(start);
}

}  // namespace

Vector solve_cgls(const MeasurementOperator& a, const Vector& y, const SolveOptions& options,
                  SolveReport* report, const Vector* x0) {
  const auto start = std::chrono::steady_clock::now();
  check_sizes(a, y, x0, "CGLS");
  Vector x = x0 ? *x0 : Vector::Zero(a.voxels());
  Vector r = y, ax, s, q;
  if (x0) {
    a.apply(x, ax);
    r = y - ax;
  }
  a.adjoint(r, s);
  Vector aty;
  a.adjoint(y, aty);
  const double scale = std::max(aty.norm(), 1e-300);
  Vector p = s;
  double gamma = s.squaredNorm();
  int it = 0;
  double measure = std::sqrt(gamma) / scale;
  const int max_it = std::max(options.max_iterations, 1);
  while (it < max_it && measure > options.tolerance) {
    a.apply(p, q);
    const double qq = q.squaredNorm();
    if (qq == 0.0) break;
    const double alpha = gamma / qq;
    x += alpha * p;
    r -= alpha * q;
    a.adjoint(r, s);
    const double next = s.squaredNorm();
    p = s + (next / gamma) * p;
    gamma = next;
    ++it;
    measure = std::sqrt(gamma) / scale;
    if (options.progress && it % 10 == 0) options.progress(static_cast<double>(it) / max_it);
  }
  finish(report, "cgls", a, x, y, it, measure, measure <= options.tolerance, x.squaredNorm(),
         start);
  return x;
}

Vector solve_nnls_fista(const MeasurementOperator& a, const Vector& y, const SolveOptions& options,
                        SolveReport* report, const Vector* x0) {
  const auto start = std::chrono::steady_clock::now();
  check_sizes(a, y, x0, "FISTA NNLS");
  const double norm = a.norm_estimate();
  Vector x = x0 ? Vector(x0->cwiseMax(0.0)) : Vector::Zero(a.voxels());
  Vector aty;
  a.adjoint(y, aty);
  const double scale = std::max(aty.norm(), 1e-300);
  if (norm == 0.0) {
    finish(report, "nnls-fista", a, x, y, 0, 0.0, true, 0.5 * y.squaredNorm(), start);
    return x;
  }
  const double lipschitz = norm * norm;
  Vector z = x, ax, g, next;
  double t = 1.0, objective = 0.0, previous = INFINITY;
  int it = 0;
  double measure = INFINITY;
  const int max_it = std::max(options.max_iterations, 1);
  while (it < max_it) {
    a.apply(z, ax);
    a.adjoint(ax - y, g);
    next = (z - g / lipschitz).cwiseMax(0.0);
    // KKT residual at z: the projected gradient step length times L.
    measure = (z - next).norm() * lipschitz / scale;
    ++it;
    a.apply(next, ax);
    objective = 0.5 * (ax - y).squaredNorm();
    if (objective > previous) {  // adaptive restart: drop the momentum
      t = 1.0;
      z = x;
      previous = INFINITY;
      continue;
    }
    const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    z = next + ((t - 1.0) / t_next) * (next - x);
    x = std::move(next);
    t = t_next;
    previous = objective;
    if (measure <= options.tolerance) break;
    if (options.progress && it % 10 == 0) options.progress(static_cast<double>(it) / max_it);
  }
  finish(report, "nnls-fista", a, x, y, it, measure, measure <= options.tolerance, objective,
         start);
  return x;
}

}  // namespace hcsl::recon
