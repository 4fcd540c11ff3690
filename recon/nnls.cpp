#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "recon/active_set.hpp"
#include "recon/solvers.hpp"

namespace hcsl::recon {

namespace {

Matrix columns_of(const Matrix& phi, const std::vector<int>& columns) {
  Matrix out(phi.rows(), static_cast<Eigen::Index>(columns.size()));
  for (std::size_t c = 0; c < columns.size(); ++c) out.col(static_cast<Eigen::Index>(c)) = phi.col(columns[c]);
  return out;
}

}  // namespace

ActiveSetResult nnls_row(const Matrix& phi, const Vector& y, double gradient_tolerance,
                         const std::vector<int>* warm) {
  const Eigen::Index n = phi.cols();
  ActiveSetResult out;
  if (warm && !warm->empty()) {
    Matrix sub = columns_of(phi, *warm);
    Vector s = Eigen::CompleteOrthogonalDecomposition<Matrix>(sub).solve(y);
    if (s.minCoeff() > 0.0) {
      Vector x = Vector::Zero(n);
      for (std::size_t c = 0; c < warm->size(); ++c) x[(*warm)[c]] = s[static_cast<Eigen::Index>(c)];
      Vector gradient = phi.transpose() * (y - phi * x);
      std::vector<char> in(n, 0);
      for (int i : *warm) in[i] = 1;
      bool kkt = true;
      for (Eigen::Index i = 0; i < n && kkt; ++i) kkt = in[i] || gradient[i] <= gradient_tolerance;
      if (kkt) {
        out.x = x;
        out.support = *warm;
        out.residual = (phi * x - y).norm();
        out.iterations = 1;
        out.converged = true;
        return out;
      }
    }
  }
  out.x = Vector::Zero(n);
  std::vector<char> passive(n, 0);
  std::vector<char> excluded(n, 0);  // columns dependent on the support (no progress)
  Vector x = Vector::Zero(n);
  Vector gradient = phi.transpose() * y;
  const int max_outer = 3 * static_cast<int>(n) + 10;
  for (int outer = 0; outer < max_outer; ++outer) {
    Eigen::Index best = -1;
    double best_value = gradient_tolerance;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!passive[i] && !excluded[i] && gradient[i] > best_value) best_value = gradient[i], best = i;
    if (best < 0) {
      out.converged = true;
      break;
    }
    passive[best] = 1;
    ++out.iterations;
    for (int inner = 0; inner < max_outer; ++inner) {
      std::vector<int> support;
      for (Eigen::Index i = 0; i < n; ++i)
        if (passive[i]) support.push_back(static_cast<int>(i));
      Matrix sub = columns_of(phi, support);
      Eigen::CompleteOrthogonalDecomposition<Matrix> cod(sub);
      Vector s = cod.solve(y);
      bool positive = true;
      for (Eigen::Index c = 0; c < s.size(); ++c) positive &= s[c] > 0.0;
      if (positive) {
        x.setZero();
        for (std::size_t c = 0; c < support.size(); ++c) x[support[c]] = s[static_cast<Eigen::Index>(c)];
        break;
      }
      // Step from x towards s until the first support variable hits zero.
      double alpha = 1.0;
      for (std::size_t c = 0; c < support.size(); ++c) {
        double sc = s[static_cast<Eigen::Index>(c)], xc = x[support[c]];
        if (sc <= 0.0) alpha = std::min(alpha, xc / std::max(xc - sc, 1e-300));
      }
      for (std::size_t c = 0; c < support.size(); ++c) {
        int i = support[c];
        x[i] += alpha * (s[static_cast<Eigen::Index>(c)] - x[i]);
        if (x[i] <= 1e-15 * std::max(1.0, std::abs(s[static_cast<Eigen::Index>(c)]))) {
          x[i] = 0.0;
          passive[i] = 0;
        }
      }
      if (!passive[best]) {
        // The new column could not enter: it is (numerically) dependent on the support.
        excluded[best] = 1;
        break;
      }
    }
    gradient = phi.transpose() * (y - phi * x);
  }
  out.x = x;
  for (Eigen::Index i = 0; i < n; ++i)
    if (x[i] > 0.0) out.support.push_back(static_cast<int>(i));
  out.residual = (phi * x - y).norm();
  return out;
}

double l1_certificate(const Matrix& phi, const std::vector<int>& support, const Vector& w,
                      Vector& lambda) {
  const Eigen::Index n = phi.cols();
  if (support.empty()) {
    lambda = Vector::Zero(phi.rows());
    return w.minCoeff();
  }
  Matrix sub = columns_of(phi, support);
  Vector ws(static_cast<Eigen::Index>(support.size()));
  for (std::size_t c = 0; c < support.size(); ++c) ws[static_cast<Eigen::Index>(c)] = w[support[c]];
  Eigen::CompleteOrthogonalDecomposition<Matrix> cod(sub.transpose());
  lambda = cod.solve(ws);
  Vector reduced = w - phi.transpose() * lambda;
  std::vector<char> in_support(n, 0);
  for (int i : support) in_support[i] = 1;
  double worst = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < n; ++i)
    if (!in_support[i]) worst = std::min(worst, reduced[i]);
  // Equality on the support itself (the system may be overdetermined).
  for (int i : support) worst = std::min(worst, -std::abs(reduced[i]));
  return std::isfinite(worst) ? worst : 0.0;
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
      while (it > prev && !max_iterations.compare_exchange_weak(prev, it)) {}
    } else {
      ++converged;
    }
    int d = ++done;
    if (options.progress && d % 1024 == 0) options.progress(static_cast<double>(d) / static_cast<double>(rows));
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
