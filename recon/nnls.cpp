// Per-row NNLS (recon/nnls.hpp) on the shared Lawson-Hanson kernel.
#include "recon/nnls.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

namespace hcsl::recon {

namespace {

Matrix columns_of(const Matrix& phi, const std::vector<int>& columns) {
  Matrix out(phi.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c)
    out.col(static_cast<Eigen::Index>(c)) = phi.col(columns[c]);
  return out;
}

}  // namespace

ActiveSetResult nnls_row(const Matrix& phi, const Vector& y, double gradient_tolerance,
                         const std::vector<int>* warm) {
  ActiveSetProblem problem;
  problem.size = phi.cols();
  problem.descent = [&](const Vector& x) -> Vector { return phi.transpose() * (y - phi * x); };
  problem.solve_support = [&](const std::vector<int>& support) -> Vector {
    return Eigen::CompleteOrthogonalDecomposition<Matrix>(columns_of(phi, support)).solve(y);
  };
  return solve_active_set(problem, gradient_tolerance, warm);
}

Matrix solve_nnls(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                  SolveReport* report) {
  auto start = std::chrono::steady_clock::now();
  const Eigen::Index rows = y.cols();
  Matrix x = Matrix::Zero(phi.cols(), rows);
  const double phi_norm = std::max(phi.norm(), 1e-300);
  std::atomic<int> converged{0}, max_iterations{0}, done{0};
  tbb::parallel_for(Eigen::Index{0}, rows, [&](Eigen::Index r) {
    Vector yr = y.col(r);
    double scale = yr.cwiseAbs().maxCoeff();
    if (scale > 0.0) {
      // Gradient tolerance relative to the row's own scale: ||Phi|| ||y|| tolerance.
      ActiveSetResult result = nnls_row(phi, yr, options.tolerance * phi_norm * yr.norm());
      x.col(r) = result.x;
      converged += result.converged;
      int it = result.iterations, prev = max_iterations.load();
      while (it > prev && !max_iterations.compare_exchange_weak(prev, it)) {
      }
    } else {
      ++converged;
    }
    int d = ++done;
    if (options.progress && d % 1024 == 0)
      options.progress(static_cast<double>(d) / static_cast<double>(rows));
  });
  if (report) {
    report->solver = "nnls";
    report->rows = static_cast<int>(rows);
    report->rows_converged = converged;
    report->iterations = max_iterations;
    report->max_residual = rows ? (phi * x - y).colwise().norm().maxCoeff() : 0.0;
    report->objective = (phi * x - y).squaredNorm();
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
