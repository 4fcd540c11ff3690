// Non-negative L1 per row (recon/nonneg_l1.hpp states the method and its stopping rules).
#include "recon/nonneg_l1.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>

#include "recon/exact_lp.hpp"
#include "recon/nnls.hpp"

namespace hcsl::recon {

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

// Non-negative lasso for one row: min 1/2 ||Phi x - y||^2 + mu w^T x, x >= 0, on the
// Lawson-Hanson kernel with the shifted descent Phi^T (y - Phi x) - mu w. Subproblems on the
// support P solve (Phi_P^T Phi_P) x_P = Phi_P^T y - mu w_P (LDLT; |P| <= M in practice).
Vector lasso_row(const Matrix& gram, const Vector& phit_y, const Vector& w, double mu,
                 std::vector<int>& support) {
  ActiveSetProblem problem;
  problem.size = gram.cols();
  problem.descent = [&](const Vector& x) -> Vector {
    Vector descent = phit_y - mu * w;
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (x[i] != 0.0) descent -= gram.col(i) * x[i];
    return descent;
  };
  problem.solve_support = [&](const std::vector<int>& p) -> Vector {
    const auto size = static_cast<Eigen::Index>(p.size());
    Matrix sub(size, size);
    Vector rhs(size);
    for (Eigen::Index a = 0; a < size; ++a) {
      rhs[a] = phit_y[p[a]] - mu * w[p[a]];
      for (Eigen::Index b = 0; b < size; ++b) sub(a, b) = gram(p[a], p[b]);
    }
    sub.diagonal().array() += 1e-12 * (sub.diagonal().maxCoeff() + 1e-300);
    return Vector(sub.ldlt().solve(rhs));
  };
  const double tol = 1e-10 * (phit_y.cwiseAbs().maxCoeff() + mu * w.maxCoeff() + 1e-300);
  ActiveSetResult result = solve_active_set(problem, tol, &support);
  support = std::move(result.support);
  return result.x;
}

// min w^T x s.t. ||Phi x - y|| <= epsilon, x >= 0 through the lasso path: the residual of
// lasso_row grows monotonically with mu, and the constrained optimum is the lasso solution whose
// residual equals epsilon (strong duality; x = 0 when ||y|| <= epsilon). Root finding on
// log(mu) by the Illinois variant of regula falsi inside a bracket (started around the previous
// row's mu), until the residual lies in [1 - 1e-2, 1] epsilon or 40 steps; the feasible end of
// the bracket is returned.
Vector l1_ball_row(const Matrix& phi, const Matrix& gram, const Vector& y, const Vector& w,
                   double epsilon, std::vector<int>& support, double& mu_guess, int& solves) {
  const Eigen::Index n = phi.cols();
  if (y.norm() <= epsilon) {
    support.clear();
    return Vector::Zero(n);
  }
  const Vector phit_y = phi.transpose() * y;
  const double mu_max = std::max((phit_y.array() / w.array().max(1e-300)).maxCoeff(), 1e-300);
  auto residual_at = [&](double mu, std::vector<int>& s, Vector& x) {
    x = lasso_row(gram, phit_y, w, mu, s);
    ++solves;
    return (phi * x - y).norm() - epsilon;  // <= 0: feasible
  };
  // Feasible end (f <= 0) and infeasible end (f > 0) of the bracket, in log(mu).
  std::vector<int> s_lo = support, s_hi = support;
  Vector x_lo, x_hi;
  double t_lo = std::log(mu_max * 1e-12), t_hi = std::log(mu_max);
  double f_lo = residual_at(std::exp(t_lo), s_lo, x_lo);
  if (f_lo > 0.0) {  // even mu -> 0 cannot fit: the NNLS-like solution
    support = s_lo;
    return x_lo;
  }
  double f_hi = y.norm() - epsilon;  // x = 0 at mu_max
  x_hi = Vector::Zero(n);
  if (mu_guess > 0.0 && mu_guess < mu_max) {  // narrow the bracket around the neighbour's mu
    for (double factor : {0.25, 4.0}) {
      double t = std::log(std::min(mu_max, mu_guess * factor));
      std::vector<int> st = s_lo;
      Vector xt;
      double f = residual_at(std::exp(t), st, xt);
      if (f <= 0.0 && t > t_lo) t_lo = t, f_lo = f, x_lo = xt, s_lo = st;
      if (f > 0.0 && t < t_hi) t_hi = t, f_hi = f, x_hi = xt, s_hi = st;
    }
  }
  int side = 0;
  for (int it = 0; it < 40 && f_lo < -1e-2 * epsilon; ++it) {
    double t = t_lo - f_lo * (t_hi - t_lo) / (f_hi - f_lo);
    if (!(t > t_lo && t < t_hi)) t = 0.5 * (t_lo + t_hi);
    std::vector<int> st = s_lo;
    Vector xt;
    double f = residual_at(std::exp(t), st, xt);
    if (f <= 0.0) {
      t_lo = t, f_lo = f, x_lo = xt, s_lo = st;
      if (side == -1) f_hi *= 0.5;  // Illinois: halve the stale end
      side = -1;
    } else {
      t_hi = t, f_hi = f, x_hi = xt, s_hi = st;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  mu_guess = std::exp(t_lo);
  support = s_lo;
  return x_lo;
}

// The same constrained optimum by the homotopy (LARS-lasso) path of the non-negative lasso
// (Osborne, Presnell & Turlach 2000; Efron et al. 2004), followed from mu_max = max_j c_j / w_j
// (x = 0) down to the mu where ||Phi x - y|| = epsilon. On the active set A the solution is
// x_A(mu) = G_AA^{-1} (Phi_A^T y - mu w_A): linear in mu, with the direction d = G_AA^{-1} w_A.
// Lowering mu by delta lowers the correlations c = Phi^T (y - Phi x) by delta G d, so the next
// breakpoint is the first inactive j whose c_j meets (mu - delta) w_j (it joins) or the first
// active x_i reaching 0 (it leaves), and the squared residual is exactly
//   ||r(delta)||^2 = ||r||^2 - s delta (2 mu - delta),   s = w_A^T d,
// so the radius is met at delta = mu - sqrt(mu^2 - (||r||^2 - epsilon^2) / s) in closed form.
// G_AA is held as a Cholesky factor extended by one row per join (refactored after a leave).
// A column numerically dependent on A (pivot below 1e-10 of its diagonal) is skipped. At the
// end the KKT conditions of the lasso at mu are checked on fresh correlations (c_j <= mu w_j
// off A, c_i = mu w_i and x_i > 0 on A, to 1e-9 of the scale) together with the radius (to
// 1e-9 epsilon): that pair certifies the constrained optimum (strong duality). Returns false
// (the caller then takes the regula falsi path above) when the check fails or the path takes
// more than 4 N + 10 breakpoints. Reaching mu = 0 above the radius gives the NNLS point.
// Scratch of l1_ball_homotopy, reused across the rows of a block (no allocation per row).
struct HomotopyWork {
  Matrix chol;    // lower Cholesky factor of G_AA (top-left k x k)
  Matrix gram_a;  // the active columns of G (N x k), in the order of `active`
  Vector z;       // L^{-1} w_A (forward solve, extended per join)
  Vector d, a, c, x, phit_y, g;
  std::vector<int> active;
  std::vector<char> in_active, skipped;
};

bool l1_ball_homotopy(const Matrix& phi, const Matrix& gram, const Vector& y, const Vector& w,
                      double epsilon, HomotopyWork& ws, Vector& x_out,
                      std::vector<int>& support_out, int& steps) {
  const Eigen::Index n = phi.cols();
  if (!(w.minCoeff() > 0.0)) return false;  // zero weights: the regula falsi path copes
  const Eigen::Index cap = std::min<Eigen::Index>(n, phi.rows()) + 1;
  if (ws.chol.rows() != cap || ws.gram_a.rows() != n) {
    ws.chol = Matrix::Zero(cap, cap);
    ws.gram_a.resize(n, cap);
    ws.z.resize(cap);
  }
  ws.phit_y.noalias() = phi.transpose() * y;
  ws.c = ws.phit_y;
  ws.x.setZero(n);
  ws.a.resize(n);
  ws.active.clear();
  ws.in_active.assign(n, 0);
  ws.skipped.assign(n, 0);
  Matrix& chol = ws.chol;
  Vector &c = ws.c, &x = ws.x, &a = ws.a, &z = ws.z;
  std::vector<int>& active = ws.active;
  Eigen::Index first = 0;
  double mu = -1.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double ratio = c[j] / w[j];
    if (ratio > mu) mu = ratio, first = j;
  }
  steps = 0;
  if (!(mu > 0.0)) {  // no column correlates positively: x = 0 for every mu (and NNLS)
    x_out = x;
    support_out.clear();
    return true;
  }
  auto append = [&](Eigen::Index j) {
    const auto k = static_cast<Eigen::Index>(active.size());
    if (k + 1 > cap) return false;
    Vector& g = ws.g;
    g.resize(k);
    for (Eigen::Index i = 0; i < k; ++i) g[i] = ws.gram_a(j, i);  // G symmetric
    if (k) chol.topLeftCorner(k, k).triangularView<Eigen::Lower>().solveInPlace(g);
    const double pivot = gram(j, j) - g.squaredNorm();
    if (!(pivot > 1e-10 * gram(j, j))) return false;
    chol.row(k).head(k) = g.transpose();
    chol(k, k) = std::sqrt(pivot);
    z[k] = (w[j] - g.dot(z.head(k))) / chol(k, k);
    ws.gram_a.col(k) = gram.col(j);
    active.push_back(static_cast<int>(j));
    ws.in_active[j] = 1;
    return true;
  };
  // Removes active entry `which` from the factor: delete its row, then Givens rotations on
  // neighbouring columns restore the lower triangle (G = L L^T is invariant under L -> L Q).
  auto remove = [&](Eigen::Index which) {
    const auto k = static_cast<Eigen::Index>(active.size());
    for (Eigen::Index row = which; row + 1 < k; ++row) chol.row(row) = chol.row(row + 1);
    chol.row(k - 1).setZero();
    for (Eigen::Index j = which; j + 1 < k; ++j) {
      const double p = chol(j, j), q = chol(j, j + 1);
      const double radius = std::hypot(p, q);
      if (radius == 0.0) continue;
      const double cs = p / radius, sn = q / radius;
      for (Eigen::Index row = j; row + 1 < k; ++row) {
        const double u = chol(row, j), v = chol(row, j + 1);
        chol(row, j) = cs * u + sn * v;
        chol(row, j + 1) = -sn * u + cs * v;
      }
    }
    chol.col(k - 1).setZero();
    for (Eigen::Index col = which; col + 1 < k; ++col) ws.gram_a.col(col) = ws.gram_a.col(col + 1);
    active.erase(active.begin() + which);
    for (Eigen::Index j = 0; j + 1 < k; ++j)
      if (!(chol(j, j) > 0.0)) return false;
    for (Eigen::Index i = 0; i + 1 < k; ++i) z[i] = w[active[static_cast<std::size_t>(i)]];
    chol.topLeftCorner(k - 1, k - 1).triangularView<Eigen::Lower>().solveInPlace(z.head(k - 1));
    return true;
  };
  if (!append(first)) return false;
  const double epsilon2 = epsilon * epsilon;
  const double scale = std::max(ws.phit_y.cwiseAbs().maxCoeff(), mu * w.maxCoeff());
  double r2 = y.squaredNorm();  // ||y - Phi x||^2, by the exact recurrence below
  Eigen::Index left = -1;       // the index that just left (not to rejoin at delta = 0)
  for (; steps < 4 * n + 10; ++steps) {
    const auto k = static_cast<Eigen::Index>(active.size());
    ws.d = z.head(k);
    chol.topLeftCorner(k, k).triangularView<Eigen::Lower>().transpose().solveInPlace(ws.d);
    const Vector& d = ws.d;
    const double s = z.head(k).squaredNorm();  // w_A^T G_AA^{-1} w_A
    a.noalias() = ws.gram_a.leftCols(k) * d;   // G_{:,A} d: the rate at which c falls
    if (!(s > 0.0)) return false;
    double delta = mu;  // mu reaches 0: the NNLS point
    int event = 0;      // 0: mu = 0, 1: radius met, 2: join, 3: leave
    Eigen::Index which = -1;
    if (r2 - s * mu * mu <= epsilon2) {
      const double disc = std::max(0.0, mu * mu - (r2 - epsilon2) / s);
      delta = std::max(0.0, mu - std::sqrt(disc));
      event = 1;
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      if (ws.in_active[j] || ws.skipped[j]) continue;
      const double rate = w[j] - a[j];
      if (!(rate > 0.0)) continue;
      double t = (mu * w[j] - c[j]) / rate;
      if (t < 0.0) t = 0.0;
      if (j == left && t <= 1e-12 * mu) continue;
      if (t < delta) delta = t, event = 2, which = j;
    }
    for (Eigen::Index i = 0; i < k; ++i) {
      if (!(d[i] < 0.0)) continue;
      const double t = -x[active[static_cast<std::size_t>(i)]] / d[i];
      if (t < delta) delta = t, event = 3, which = i;
    }
    for (Eigen::Index i = 0; i < k; ++i) x[active[static_cast<std::size_t>(i)]] += delta * d[i];
    c.noalias() -= delta * a;
    r2 -= s * delta * (2.0 * mu - delta);
    mu -= delta;
    left = -1;
    if (event == 0 || event == 1) break;
    if (event == 2) {
      if (!append(which)) ws.skipped[which] = 1;
      continue;
    }
    const int gone = active[static_cast<std::size_t>(which)];
    x[gone] = 0.0;
    ws.in_active[gone] = 0;
    left = gone;
    if (!remove(which) || active.empty()) return false;
  }
  if (steps >= 4 * n + 10) return false;
  // The certificate: lasso KKT at mu on fresh correlations, and the radius.
  for (Eigen::Index j = 0; j < n; ++j)
    if (x[j] < 0.0) return false;
  const Vector residual = y - phi * x;
  a.noalias() = phi.transpose() * residual;  // fresh correlations
  const double tol = 1e-9 * scale;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (ws.in_active[j] ? std::abs(a[j] - mu * w[j]) > tol : a[j] - mu * w[j] > tol) return false;
  }
  const double rn = residual.norm();
  if (mu > 0.0 && std::abs(rn - epsilon) > 1e-9 * epsilon + 1e-12 * y.norm()) return false;
  support_out.clear();
  for (Eigen::Index j = 0; j < n; ++j)
    if (x[j] > 0.0) support_out.push_back(static_cast<int>(j));
  x_out = x;
  return true;
}

}  // namespace

Matrix solve_nonneg_l1(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                       SolveReport* report, const Matrix* weights, NoisyL1Path path) {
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
      if (!equality) continue;  // noisy rows: the lasso path below
      ActiveSetResult nnls = nnls_row(phi, yr, 1e-3 * tol * phi_norm * ynorm, &previous);
      int steps = nnls.iterations, prev = max_steps.load();
      while (steps > prev && !max_steps.compare_exchange_weak(prev, steps)) {
      }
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
    if (options.progress)
      options.progress(0.5 * static_cast<double>(d) / static_cast<double>(rows));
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
  int noisy_solves = 0;
  if (equality) {
    // Exact LP for the rows without a certificate.
    std::vector<int> columns(rest.begin(), rest.end());
    auto results = solve_l1_lp_exact_rows(phi, y, columns, 0.0);
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (results[c].status == LpStatus::kOptimal) {
        x.col(columns[c]) = results[c].x;
        solved[static_cast<std::size_t>(columns[c])] = 1;
      }
    if (weights && !columns.empty()) {
      // solve_l1_lp_exact_rows minimises the unweighted objective; redo weighted rows one by one.
      tbb::parallel_for(std::size_t{0}, columns.size(), [&](std::size_t c) {
        auto result = solve_l1_lp_exact(phi, y.col(columns[c]), weights->col(columns[c]), 0.0);
        if (result.status == LpStatus::kOptimal) x.col(columns[c]) = result.x;
        solved[static_cast<std::size_t>(columns[c])] = result.status == LpStatus::kOptimal;
      });
    }
  } else {
    // Noisy rows: the homotopy path per row (regula falsi where its certificate fails), in
    // fixed blocks; the regula falsi path warm-starts from the block's previous row.
    std::atomic<int> max_solves{0};
    std::atomic<long> noisy_done{0};
    const Eigen::Index count = static_cast<Eigen::Index>(rest.size());
    const Matrix gram = phi.transpose() * phi;
    tbb::parallel_for(Eigen::Index{0}, (count + kBlock - 1) / kBlock, [&](Eigen::Index block) {
      std::vector<int> support;
      double mu = 0.0;
      HomotopyWork work;
      const Vector ones = Vector::Ones(n);
      for (Eigen::Index c = block * kBlock; c < std::min(count, (block + 1) * kBlock); ++c) {
        const Eigen::Index r = rest[static_cast<std::size_t>(c)];
        const Vector w = weights ? Vector(weights->col(r)) : ones;
        int solves = 0;
        const Vector yr = y.col(r);
        Vector xr;
        if (yr.norm() <= options.epsilon) {
          xr = Vector::Zero(n);
        } else if (path != NoisyL1Path::kHomotopy ||
                   !l1_ball_homotopy(phi, gram, yr, w, options.epsilon, work, xr, support,
                                     solves)) {
          xr = l1_ball_row(phi, gram, yr, w, options.epsilon, support, mu, solves);
        }
        x.col(r) = xr;
        solved[static_cast<std::size_t>(r)] = 1;
        int prev = max_solves.load();
        while (solves > prev && !max_solves.compare_exchange_weak(prev, solves)) {
        }
      }
      long d = noisy_done += std::min(count, (block + 1) * kBlock) - block * kBlock;
      if (options.progress)
        options.progress(0.5 + 0.5 * static_cast<double>(d) / static_cast<double>(count));
    });
    noisy_solves = max_solves;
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
    report->rows_certified_unique = certified;
    report->rows_noisy = equality ? 0 : static_cast<int>(rest.size());
    report->rows_exact_lp = equality ? static_cast<int>(rest.size()) : 0;
    report->iterations = std::max<int>(max_steps, noisy_solves);
    Matrix residual = phi * x - y;
    report->max_residual = rows ? residual.colwise().norm().maxCoeff() : 0.0;
    report->objective = weights ? weights->cwiseProduct(x).sum() : x.sum();
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return x;
}

}  // namespace hcsl::recon
