#include "spc/image_least_squares.hpp"

#include <chrono>
#include <cmath>

#include "core/errors.hpp"

namespace hcsl::spc {

Eigen::VectorXd solve_least_squares_cgls(const recon::MeasurementOperator& a,
                                         const Eigen::VectorXd& y, double tolerance,
                                         int max_iterations, CglsReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (y.size() != a.measurements()) throw ValueError("CGLS: readings and operator sizes differ");
  if (!y.allFinite()) throw ValueError("CGLS: non-finite readings");
  CglsReport rep;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(a.voxels()), r = y, s, p, q;
  a.adjoint(r, s);
  const double s0 = s.norm();
  p = s;
  double gamma = s.squaredNorm();
  int it = 0;
  while (s0 > 0.0 && std::sqrt(gamma) > tolerance * s0 && it < max_iterations) {
    a.apply(p, q);
    const double qq = q.squaredNorm();
    if (!(qq > 0.0)) break;
    const double alpha = gamma / qq;
    x += alpha * p;
    r -= alpha * q;
    a.adjoint(r, s);
    const double gamma_new = s.squaredNorm();
    p = s + (gamma_new / gamma) * p;
    gamma = gamma_new;
    ++it;
  }
  rep.iterations = it;
  rep.relative_normal_residual = s0 > 0.0 ? std::sqrt(gamma) / s0 : 0.0;
  rep.converged = rep.relative_normal_residual <= tolerance;
  Eigen::VectorXd ax;
  a.apply(x, ax);
  rep.data_residual = (ax - y).norm();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (report) *report = rep;
  return x;
}

}  // namespace hcsl::spc
