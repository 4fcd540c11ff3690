// Non-negative L1 reconstruction, thesis eq. 11:
//   min_x w^T x   s.t.  ||Phi x - y||_2 <= epsilon,  x >= 0        (w = 1 unless weighted)
//
// Noise-free data (epsilon = 0): the LP  min w^T x s.t. Phi x = y, x >= 0, solved row by row as
//  1. Lawson-Hanson NNLS, then pruning of entries below 1e-6 max(x) (float32 frames carry
//     ~6e-8 relative rounding, which NNLS would fit with tiny spurious entries) and a least-squares
//     re-solve on the pruned support S; accepted when x_S > 0 and ||Phi x - y|| <= tol ||y||.
//  2. A uniqueness certificate for S: a vector h orthogonal to range(Phi_S) with phi_j^T h > 0
//     for every column j outside S (Gordan's theorem: then no direction d != 0 with Phi d = 0 and
//     d >= 0 off S exists, so x is the only feasible point and hence the LP optimum for ANY
//     weights w >= 0). h depends on S only, so it is searched once per distinct support
//     (a perceptron on the projected columns) and shared by all rows with that support.
//  3. Rows without a certificate (or whose NNLS fit fails the residual test) are solved by the
//     exact LP (GLPK simplex, recon/exact_lp.cpp); the report counts them.
//
// Noisy data (epsilon > 0): batched ADMM over all rows, splitting x = v (v >= 0) and Phi x = z
// (||z - y|| <= epsilon), one cached Cholesky factorisation of I + Phi^T Phi shared by all rows,
// over-relaxation 1.6, rows scaled to max|y| = 1 so one penalty rho fits all, warm-started from
// NNLS. Stopping rule: per row, primal residual sqrt(||x - v||^2 + ||Phi x - z||^2) and dual
// residual rho sqrt(||v - v'||^2 + ||Phi^T (z - z')||^2) both <= tolerance * (1 + ||v||), checked
// every 10 iterations, or max_iterations.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

#include "recon/active_set.hpp"
#include "recon/exact_lp.hpp"
#include "recon/solvers.hpp"

namespace hcsl::recon {

namespace {

// Batched ADMM on the columns `cols` of y; writes the solution into x (columns cols).
int admm(const Matrix& phi, const Matrix& y, const Matrix* weights, double epsilon,
         const std::vector<Eigen::Index>& cols, const SolveOptions& options, Matrix& x,
         std::vector<char>& converged_out) {
  const Eigen::Index n = phi.cols(), m = phi.rows(), k = static_cast<Eigen::Index>(cols.size());
  if (k == 0) return 0;
  const double rho = 1.0, alpha = 1.6;
  Matrix yk(m, k), w(n, k), xk(n, k);
  Vector scale(k), radius(k);
  for (Eigen::Index c = 0; c < k; ++c) {
    scale[c] = std::max(y.col(cols[c]).cwiseAbs().maxCoeff(), 1e-300);
    yk.col(c) = y.col(cols[c]) / scale[c];
    radius[c] = epsilon / scale[c];
    xk.col(c) = x.col(cols[c]) / scale[c];
    w.col(c) = weights ? Vector(weights->col(cols[c])) : Vector::Ones(n);
  }
  Matrix a = Matrix::Identity(n, n) + phi.transpose() * phi;
  Eigen::LLT<Matrix> factor(a);
  Matrix v = xk.cwiseMax(0.0), z = phi * xk, u = Matrix::Zero(n, k), s = Matrix::Zero(m, k);
  std::vector<char> done(k, 0);
  int iterations = 0;
  for (int it = 1; it <= options.max_iterations; ++it) {
    iterations = it;
    xk = factor.solve((v - u) + phi.transpose() * (z - s) - w / rho);
    Matrix px = phi * xk;
    Matrix xh = alpha * xk + (1.0 - alpha) * v;
    Matrix zh = alpha * px + (1.0 - alpha) * z;
    Matrix v_old = v, z_old = z;
    v = (xh + u).cwiseMax(0.0);
    z = zh + s;
    for (Eigen::Index c = 0; c < k; ++c) {
      Vector d = z.col(c) - yk.col(c);
      double norm = d.norm();
      if (norm > radius[c]) z.col(c) = yk.col(c) + d * (radius[c] / norm);
    }
    u += xh - v;
    s += zh - z;
    if (it % 10 == 0 || it == options.max_iterations) {
      bool all = true;
      for (Eigen::Index c = 0; c < k; ++c) {
        double primal = std::sqrt((xk.col(c) - v.col(c)).squaredNorm() +
                                  (px.col(c) - z.col(c)).squaredNorm());
        double dual = rho * std::sqrt((v.col(c) - v_old.col(c)).squaredNorm() +
                                      (phi.transpose() * (z.col(c) - z_old.col(c))).squaredNorm());
        double bound = options.tolerance * (1.0 + v.col(c).norm());
        done[c] = primal <= bound && dual <= bound;
        all &= done[c] != 0;
      }
      if (options.progress) options.progress(static_cast<double>(it) / options.max_iterations);
      if (all) break;
    }
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    x.col(cols[c]) = v.col(c) * scale[c];
    converged_out[static_cast<std::size_t>(cols[c])] = done[c];
  }
  return iterations;
}

}  // namespace

namespace {

// Searches h with h orthogonal to range(Phi_S) and phi_j^T h > 0 for all j outside S.
bool unique_nonnegative_solution(const Matrix& phi, const std::vector<int>& support) {
  const Eigen::Index m = phi.rows(), n = phi.cols();
  std::vector<char> in_support(n, 0);
  for (int i : support) in_support[i] = 1;
  Matrix z;  // orthonormal basis of range(Phi_S)^perp (M x d)
  if (support.empty()) {
    z = Matrix::Identity(m, m);
  } else {
    Matrix sub(m, static_cast<Eigen::Index>(support.size()));
    for (std::size_t c = 0; c < support.size(); ++c)
      sub.col(static_cast<Eigen::Index>(c)) = phi.col(support[c]);
    Eigen::JacobiSVD<Matrix> svd(sub, Eigen::ComputeFullU);
    const Eigen::Index rank = svd.rank();
    if (rank < static_cast<Eigen::Index>(support.size())) return false;  // Phi_S rank deficient
    z = svd.matrixU().rightCols(m - rank);
  }
  std::vector<Eigen::Index> outside;
  for (Eigen::Index j = 0; j < n; ++j)
    if (!in_support[j]) outside.push_back(j);
  if (outside.empty()) return true;
  if (z.cols() == 0) return false;
  Matrix c(static_cast<Eigen::Index>(outside.size()), z.cols());  // rows: projected columns
  for (std::size_t r = 0; r < outside.size(); ++r) {
    Vector row = z.transpose() * phi.col(outside[r]);
    double norm = row.norm();
    if (norm == 0.0) return false;  // column j lies in range(Phi_S): not unique
    c.row(static_cast<Eigen::Index>(r)) = row.transpose() / norm;
  }
  // Perceptron (normalised rows): converges when a strictly separating h exists.
  Vector mu = c.colwise().sum().transpose();
  for (int it = 0; it < 4000; ++it) {
    Vector g = c * mu;
    Eigen::Index worst;
    double value = g.minCoeff(&worst);
    if (value > 1e-9 * mu.norm()) return true;
    mu += c.row(worst).transpose();
  }
  return false;
}

}  // namespace

Matrix solve_nonneg_l1(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                       SolveReport* report, const Matrix* weights) {
  auto start = std::chrono::steady_clock::now();
  const Eigen::Index rows = y.cols(), n = phi.cols();
  Matrix x = Matrix::Zero(n, rows);
  const double phi_norm = std::max(phi.norm(), 1e-300);
  const double tol = options.tolerance;
  const bool equality = options.epsilon == 0.0;
  // 0 = needs a solve, 1 = certified (unique), 2 = all-zero row
  std::vector<char> state(rows, 0);
  std::vector<std::vector<int>> supports(rows);
  std::atomic<int> max_steps{0};
  std::atomic<long> done{0};
  // Rows in fixed blocks (deterministic for any thread count); inside a block each row tries
  // the previous row's support first (neighbouring rows of a volume share their structure).
  constexpr Eigen::Index kBlock = 64;
  const Eigen::Index blocks = (rows + kBlock - 1) / kBlock;
  tbb::parallel_for(Eigen::Index{0}, blocks, [&](Eigen::Index block) {
    std::vector<int> previous;
    const Eigen::Index end = std::min(rows, (block + 1) * kBlock);
    for (Eigen::Index r = block * kBlock; r < end; ++r) {
      Vector yr = y.col(r);
      const double ynorm = yr.norm();
      if (ynorm == 0.0) {
        state[r] = 2;  // x = 0 is optimal for any w >= 0
        continue;
      }
      ActiveSetResult nnls = nnls_row(phi, yr, 1e-3 * tol * phi_norm * ynorm, &previous);
      int steps = nnls.iterations, prev = max_steps.load();
      while (steps > prev && !max_steps.compare_exchange_weak(prev, steps)) {}
      x.col(r) = nnls.x;
      previous = nnls.support;
      if (!equality) continue;
      // Prune float-rounding-level entries and re-solve on the support.
      const double largest = nnls.x.maxCoeff();
      std::vector<int> support;
      for (int i : nnls.support)
        if (nnls.x[i] > 1e-6 * largest) support.push_back(i);
      if (support.size() != nnls.support.size()) {
        Matrix sub(phi.rows(), static_cast<Eigen::Index>(support.size()));
        for (std::size_t c = 0; c < support.size(); ++c)
          sub.col(static_cast<Eigen::Index>(c)) = phi.col(support[c]);
        Vector xs = Eigen::CompleteOrthogonalDecomposition<Matrix>(sub).solve(yr);
        if (xs.size() == 0 || xs.minCoeff() <= 0.0) continue;
        Vector polished = Vector::Zero(n);
        for (std::size_t c = 0; c < support.size(); ++c)
          polished[support[c]] = xs[static_cast<Eigen::Index>(c)];
        x.col(r) = polished;
      }
      if ((phi * x.col(r) - yr).norm() > tol * ynorm) continue;
      supports[r] = std::move(support);
      previous = supports[r];
    }
    long d = done += end - block * kBlock;
    if (options.progress) options.progress(0.5 * static_cast<double>(d) / static_cast<double>(rows));
  });

  // Uniqueness certificates, once per distinct support.
  std::map<std::vector<int>, bool> certificates;
  if (equality)
    for (Eigen::Index r = 0; r < rows; ++r)
      if (state[r] == 0 && !supports[r].empty()) certificates.emplace(supports[r], false);
  std::vector<std::pair<const std::vector<int>*, bool*>> todo;
  for (auto& [support, ok] : certificates) todo.emplace_back(&support, &ok);
  tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t t) {
    *todo[t].second = unique_nonnegative_solution(phi, *todo[t].first);
  });
  std::vector<Eigen::Index> rest;
  for (Eigen::Index r = 0; r < rows; ++r) {
    if (state[r] == 0 && equality && !supports[r].empty() && certificates[supports[r]])
      state[r] = 1;
    if (state[r] == 0) rest.push_back(r);
  }

  std::vector<char> solved(rows, 0);
  int admm_iterations = 0;
  if (equality) {
    // Exact LP for the rows without a certificate.
    std::vector<int> columns(rest.begin(), rest.end());
    auto results = solve_l1_lp_exact_rows(phi, y, columns, 0.0);
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (results[c].status == "optimal") {
        x.col(columns[c]) = results[c].x;
        solved[static_cast<std::size_t>(columns[c])] = 1;
      }
    if (weights && !columns.empty()) {
      // solve_l1_lp_exact_rows minimises the unweighted objective; redo weighted rows one by one.
      tbb::parallel_for(std::size_t{0}, columns.size(), [&](std::size_t c) {
        auto result = solve_l1_lp_exact(phi, y.col(columns[c]), weights->col(columns[c]), 0.0);
        if (result.status == "optimal") x.col(columns[c]) = result.x;
        solved[static_cast<std::size_t>(columns[c])] = result.status == "optimal";
      });
    }
  } else {
    admm_iterations = admm(phi, y, weights, options.epsilon, rest, options, x, solved);
  }

  if (report) {
    report->solver = "nonneg-l1";
    report->rows = static_cast<int>(rows);
    int ok = 0, certified = 0;
    for (Eigen::Index r = 0; r < rows; ++r) {
      ok += state[r] != 0 || solved[r];
      certified += state[r] != 0;
    }
    report->rows_converged = ok;
    report->rows_certified_active_set = certified;
    report->rows_admm = equality ? 0 : static_cast<int>(rest.size());
    report->rows_exact_lp = equality ? static_cast<int>(rest.size()) : 0;
    report->iterations = std::max<int>(max_steps, admm_iterations);
    Matrix residual = phi * x - y;
    report->max_residual = rows ? residual.colwise().norm().maxCoeff() : 0.0;
    report->objective = weights ? weights->cwiseProduct(x).sum() : x.sum();
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
