// Total-variation solvers: over-relaxed ADMM with an exact X step (see recon/tv.hpp for the
// problem, the splitting, the stopping rule and the choice of lambda).
//
// Variables (all nx x R, column-major like X; entries of a difference direction that have no
// neighbour - i = nx - 1 for x, j = ny - 1 for y, k = nz - 1 for z - stay exactly 0):
//   X        the unconstrained iterate,           W  = max(0, .) copy,  V  its scaled dual,
//   Z_d, U_d the differences of direction d and their scaled duals (d = x, y, z).
// One iteration (alpha = 1.6 over-relaxation, kappa = lambda / rho_z):
//   B   = Phi^T Y + rho_z sum_d D_d^T (Z_d - U_d) + rho_w (W - V)
//   X   = solve (Phi^T Phi + rho_w I + rho_z Lx) X + rho_z X Lyz = B      (Lyz = 0 per row)
//   H_d = alpha D_d X + (1 - alpha) Z_d,  Z_d = soft(H_d + U_d, kappa),  U_d += H_d - Z_d
//   H_w = alpha X + (1 - alpha) W,        W = max(0, H_w + V),          V += H_w - W
//
// The measurement behind the default lambda: docs/results.md ("The default TV weight").
#include "recon/tv.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "core/errors.hpp"

namespace hcsl::recon {

namespace {

using Index = Eigen::Index;

constexpr int kCheckEvery = 10;            // iterations between convergence checks
constexpr double kRelaxation = 1.6;        // ADMM over-relaxation
constexpr double kToleranceFloor = 1e-13;  // rounding floor of the relative criteria
constexpr int kMaxRhoUpdates = 40;
constexpr double kRhoUpdateRatio = 5.0;  // rebalance when the residual ratio leaves [1/5, 5]

// Runs f(b) for every block index b in [0, blocks): one task per block, so what a block computes
// does not depend on how TBB schedules them.
template <typename F>
void for_blocks(Index blocks, const F& f) {
  if (blocks <= 0) return;
  if (blocks == 1) {
    f(Index{0});
    return;
  }
  tbb::parallel_for(
      tbb::blocked_range<Index>(0, blocks, 1),
      [&](const tbb::blocked_range<Index>& range) {
        for (Index b = range.begin(); b != range.end(); ++b) f(b);
      },
      tbb::simple_partitioner());
}

// Fixed partition of [0, n) into blocks of `size` (the last one shorter).
struct Blocks {
  Index n = 0, size = 1;
  Index count() const { return n == 0 ? 0 : (n + size - 1) / size; }
  Index begin(Index b) const { return b * size; }
  Index length(Index b) const { return std::min(size, n - b * size); }
};

// Orthonormal DCT-II basis: the eigenvectors of the n-point Neumann path Laplacian D^T D
// (tridiagonal 1 2 ... 2 1 on the diagonal, -1 off it), eigenvalues 2 - 2 cos(pi q / n).
void path_laplacian_eigen(Index n, Matrix& vectors, Vector& values) {
  vectors.resize(n, n);
  values.resize(n);
  const double nn = static_cast<double>(n);
  for (Index q = 0; q < n; ++q) {
    const double scale = q == 0 ? std::sqrt(1.0 / nn) : std::sqrt(2.0 / nn);
    const double dq = static_cast<double>(q);
    for (Index j = 0; j < n; ++j)
      vectors(j, q) = scale * std::cos(std::numbers::pi * dq *
                                       (2.0 * static_cast<double>(j) + 1.0) / (2.0 * nn));
    values(q) = 2.0 - 2.0 * std::cos(std::numbers::pi * dq / nn);
  }
}

inline double soft(double v, double kappa) {
  if (v > kappa) return v - kappa;
  if (v < -kappa) return v + kappa;
  return 0.0;
}

// Per-column sums of squares of one convergence check, for the two splits Z = D X (z) and
// W = X (w); rho_z, rho_w are their penalties, U, V their scaled duals.
struct ColumnSums {
  double primal_z = 0, lhs_z = 0, rhs_z = 0;  // ||D X - Z||^2, ||D X||^2, ||Z||^2
  double primal_w = 0, lhs_w = 0, rhs_w = 0;  // ||X - W||^2, ||X||^2, ||W||^2
  double dual = 0;        // ||rho_z D^T dZ + rho_w dW||^2 (dZ = Z - Z_prev, dW = W - W_prev)
  double dual_scale = 0;  // ||rho_z D^T U + rho_w V||^2
  double gradient = 0;    // ||Phi^T y||^2
  double dual_z = 0, dual_w = 0;  // rho_z^2 ||D^T dZ||^2, rho_w^2 ||dW||^2
  double change = 0, w = 0;       // ||W - W_prev||^2, ||W||^2
  double primal() const { return primal_z + primal_w; }
  double primal_reference() const { return std::max(lhs_z + lhs_w, rhs_z + rhs_w); }
  double dual_reference() const { return std::max(dual_scale, gradient); }
  ColumnSums& operator+=(const ColumnSums& o) {
    primal_z += o.primal_z, lhs_z += o.lhs_z, rhs_z += o.rhs_z;
    primal_w += o.primal_w, lhs_w += o.lhs_w, rhs_w += o.rhs_w;
    dual += o.dual, dual_scale += o.dual_scale, gradient += o.gradient;
    dual_z += o.dual_z, dual_w += o.dual_w;
    change += o.change, w += o.w;
    return *this;
  }
};

bool meets(const ColumnSums& s, double tol) {
  const double t = std::max(tol, kToleranceFloor);
  return std::sqrt(s.primal()) <= t * std::sqrt(s.primal_reference()) &&
         std::sqrt(s.dual) <= t * std::sqrt(s.dual_reference()) &&
         std::sqrt(s.change) <= t * std::sqrt(s.w);
}

// How far from convergence (>= 1 until converged), for the progress estimate.
double distance(const ColumnSums& s, double tol) {
  const double t = std::max(tol, kToleranceFloor);
  auto ratio = [t](double num, double den) {
    if (num <= 0.0) return 0.0;
    if (den <= 0.0) return 1e30;
    return std::sqrt(num / den) / t;
  };
  return std::max({ratio(s.primal(), s.primal_reference()), ratio(s.dual, s.dual_reference()),
                   ratio(s.change, s.w)});
}

class TvAdmm {
 public:
  TvAdmm(const Matrix& phi, const Matrix& y, Index ny, Index nz, bool coupled, double lambda)
      : m_phi(phi),
        m_y(y),
        m_nx(phi.cols()),
        m_ny(ny),
        m_nz(nz),
        m_rows(y.cols()),
        m_coupled(coupled),
        m_has_y(coupled && ny > 1),
        m_has_z(coupled && nz > 1),
        m_lambda(lambda) {
    m_cols.n = m_rows;
    m_cols.size = std::clamp<Index>(4096 / std::max<Index>(m_nx, 1), 8, 256);
  }

  Matrix run(const SolveOptions& options, SolveReport* report) {
    const auto start = std::chrono::steady_clock::now();
    const Index nx = m_nx, rows = m_rows;
    m_hessian = m_phi.transpose() * m_phi;
    double phi_norm2 = 0.0;
    if (nx > 0) {
      Eigen::SelfAdjointEigenSolver<Matrix> eig(m_hessian, Eigen::EigenvaluesOnly);
      phi_norm2 = std::max(eig.eigenvalues().maxCoeff(), 0.0);
    }
    if (!(phi_norm2 > 0.0)) phi_norm2 = 1.0;  // Phi = 0 (or M = 0): any scale will do
    m_rho_min = phi_norm2 * 1e-8;
    m_rho_max = phi_norm2 * 1e8;
    m_rho_z = m_rho_w = phi_norm2 / 16.0;

    m_phity.resize(nx, rows);
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), n = m_cols.length(b);
      m_phity.middleCols(c0, n).noalias() = m_phi.transpose() * m_y.middleCols(c0, n);
    });
    if (m_coupled) {
      if (m_has_y) path_laplacian_eigen(m_ny, m_cy, m_by), m_cy_t = m_cy.transpose();
      if (m_has_z) path_laplacian_eigen(m_nz, m_cz, m_bz), m_cz_t = m_cz.transpose();
    }
    factorize();

    m_x.setZero(nx, rows);
    m_w.setZero(nx, rows);
    m_v.setZero(nx, rows);
    m_b.resize(nx, rows);
    m_t.resize(nx, rows);
    m_w_old.resize(nx, rows);
    auto allocate = [&](bool on, Matrix& z, Matrix& u, Matrix& z_old) {
      if (!on) return;
      z.setZero(nx, rows);
      u.setZero(nx, rows);
      z_old.setZero(nx, rows);  // entries without a neighbour are never written: stay 0
    };
    allocate(nx > 1, m_zx, m_ux, m_zx_old);
    allocate(m_has_y, m_zy, m_uy, m_zy_old);
    allocate(m_has_z, m_zz, m_uz, m_zz_old);
    m_sums.assign(static_cast<std::size_t>(rows), ColumnSums{});

    const int max_iterations = std::max(options.max_iterations, 1);
    const double tol = options.tolerance;
    int iteration = 0, rho_updates = 0;
    bool converged = false;
    Index rows_converged = 0;
    double first_distance = -1.0, progress = 0.0;
    while (iteration < max_iterations) {
      ++iteration;
      const bool check = iteration % kCheckEvery == 0 || iteration == max_iterations;
      build_rhs();
      solve_x();
      update(check);
      if (!check) continue;
      dual_residuals();

      ColumnSums total;
      rows_converged = 0;
      for (const ColumnSums& s : m_sums) {
        total += s;
        if (!m_coupled && meets(s, tol)) ++rows_converged;
      }
      if (m_coupled) {
        converged = meets(total, tol);
        rows_converged = converged ? rows : 0;
      } else {
        converged = rows_converged == rows;
      }
      if (options.progress) {
        const double d = m_coupled ? distance(total, tol) : worst_distance(tol);
        if (first_distance < 0.0) first_distance = d;
        double f = static_cast<double>(iteration) / max_iterations;
        if (first_distance > 1.0 && d > 0.0 && d < first_distance)
          f = std::max(f, std::log(first_distance / d) / std::log(first_distance));
        progress = std::clamp(std::max(progress, f), 0.0, 0.99);
        options.progress(progress);
      }
      if (converged) break;
      if (rho_updates < kMaxRhoUpdates && iteration < max_iterations / 2 && rebalance_rho(total))
        ++rho_updates;
    }
    if (options.progress) options.progress(1.0);

    if (report) {
      report->solver = m_coupled ? "tv3d" : "tv_rows";
      report->iterations = iteration;
      report->rows = static_cast<int>(rows);
      report->rows_converged = static_cast<int>(rows_converged);
      evaluate(report);
      report->seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return std::move(m_w);
  }

 private:
  Index column_j(Index r) const { return m_coupled ? r % m_ny : 0; }
  Index column_k(Index r) const { return m_coupled ? r / m_ny : 0; }

  // The X-step operator for the current rho.
  void factorize() {
    const Index nx = m_nx;
    Matrix a = m_hessian;
    for (Index i = 0; i < nx; ++i) {
      a(i, i) += m_rho_w + m_rho_z * ((i > 0 ? 1.0 : 0.0) + (i + 1 < nx ? 1.0 : 0.0));
      if (i + 1 < nx) a(i, i + 1) -= m_rho_z, a(i + 1, i) -= m_rho_z;
    }
    Eigen::SelfAdjointEigenSolver<Matrix> eig(a);
    // Eigenvalues of a are >= rho_w > 0; the guard keeps rounding from ever dividing by ~0.
    m_eigenvalues = eig.eigenvalues().cwiseMax(m_rho_w);
    if (m_coupled) {
      m_vectors = eig.eigenvectors();
      m_vectors_t = m_vectors.transpose();
    } else {
      m_inverse = eig.eigenvectors() * m_eigenvalues.cwiseInverse().asDiagonal() *
                  eig.eigenvectors().transpose();
    }
  }

  // B = Phi^T Y + rho_z sum_d D_d^T (Z_d - U_d) + rho_w (W - V).
  void build_rhs() {
    const Index nx = m_nx, ny = m_ny;
    const double ratio = m_rho_w / m_rho_z;
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), c1 = c0 + m_cols.length(b);
      for (Index r = c0; r < c1; ++r) {
        const Index j = column_j(r), k = column_k(r);
        double* out = m_b.col(r).data();
        const double* w = m_w.col(r).data();
        const double* v = m_v.col(r).data();
        for (Index i = 0; i < nx; ++i) out[i] = ratio * (w[i] - v[i]);
        if (nx > 1) {  // D_x^T q: q_{i-1} - q_i (q_{nx-1} = 0)
          const double* z = m_zx.col(r).data();
          const double* u = m_ux.col(r).data();
          double prev = 0.0;
          for (Index i = 0; i < nx; ++i) {
            const double q = z[i] - u[i];
            out[i] += prev - q;
            prev = q;
          }
        }
        if (m_has_y) {  // D_y^T q: q(r - 1) [j > 0] - q(r)
          const double* z = m_zy.col(r).data();
          const double* u = m_uy.col(r).data();
          for (Index i = 0; i < nx; ++i) out[i] -= z[i] - u[i];
          if (j > 0) {
            const double* zp = m_zy.col(r - 1).data();
            const double* up = m_uy.col(r - 1).data();
            for (Index i = 0; i < nx; ++i) out[i] += zp[i] - up[i];
          }
        }
        if (m_has_z) {  // D_z^T q: q(r - ny) [k > 0] - q(r)
          const double* z = m_zz.col(r).data();
          const double* u = m_uz.col(r).data();
          for (Index i = 0; i < nx; ++i) out[i] -= z[i] - u[i];
          if (k > 0) {
            const double* zp = m_zz.col(r - ny).data();
            const double* up = m_uz.col(r - ny).data();
            for (Index i = 0; i < nx; ++i) out[i] += zp[i] - up[i];
          }
        }
        const double* py = m_phity.col(r).data();
        const double rho = m_rho_z;
        for (Index i = 0; i < nx; ++i) out[i] = py[i] + rho * out[i];
      }
    });
  }

  // X from B (B is overwritten in the coupled case).
  void solve_x() {
    const Index nx = m_nx, ny = m_ny;
    if (!m_coupled) {
      for_blocks(m_cols.count(), [&](Index b) {
        const Index c0 = m_cols.begin(b), n = m_cols.length(b);
        m_x.middleCols(c0, n).noalias() = m_inverse * m_b.middleCols(c0, n);
      });
      return;
    }
    // T = V^T B
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), n = m_cols.length(b);
      m_t.middleCols(c0, n).noalias() = m_vectors_t * m_b.middleCols(c0, n);
    });
    Matrix* cur = &m_t;
    Matrix* other = &m_b;
    if (m_has_y) transform_y(*cur, *other, m_cy), std::swap(cur, other);
    if (m_has_z) transform_z(*cur, *other, m_cz), std::swap(cur, other);
    // Divide by the eigenvalues a_i + rho_z (by_j + bz_k) of the Sylvester operator.
    const double rho = m_rho_z;
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), c1 = c0 + m_cols.length(b);
      for (Index r = c0; r < c1; ++r) {
        double coupling = 0.0;
        if (m_has_y) coupling += m_by(r % ny);
        if (m_has_z) coupling += m_bz(r / ny);
        double* t = cur->col(r).data();
        for (Index i = 0; i < nx; ++i) t[i] /= m_eigenvalues(i) + rho * coupling;
      }
    });
    if (m_has_z) transform_z(*cur, *other, m_cz_t), std::swap(cur, other);
    if (m_has_y) transform_y(*cur, *other, m_cy_t), std::swap(cur, other);
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), n = m_cols.length(b);
      m_x.middleCols(c0, n).noalias() = m_vectors * cur->middleCols(c0, n);
    });
  }

  // dst(:, k block) = src(:, k block) * c for every k (rows split in fixed blocks of 256).
  void transform_y(const Matrix& src, Matrix& dst, const Matrix& c) {
    const Index nx = m_nx, ny = m_ny;
    const Blocks row_blocks{nx, 256};
    const Index per_k = row_blocks.count();
    for_blocks(m_nz * per_k, [&](Index task) {
      const Index k = task / per_k, rb = task % per_k;
      const Index i0 = row_blocks.begin(rb), ni = row_blocks.length(rb);
      dst.block(i0, k * ny, ni, ny).noalias() = src.block(i0, k * ny, ni, ny) * c;
    });
  }

  // On the (nx ny) x nz view: dst = src * c, in fixed blocks of rows.
  void transform_z(const Matrix& src, Matrix& dst, const Matrix& c) {
    const Index n = m_nx * m_ny, nz = m_nz;
    Eigen::Map<const Matrix> s(src.data(), n, nz);
    Eigen::Map<Matrix> d(dst.data(), n, nz);
    const Blocks row_blocks{n, std::clamp<Index>(16384 / nz, 64, 4096)};
    for_blocks(row_blocks.count(), [&](Index b) {
      const Index i0 = row_blocks.begin(b), ni = row_blocks.length(b);
      d.middleRows(i0, ni).noalias() = s.middleRows(i0, ni) * c;
    });
  }

  // Z, U, W, V steps; on check iterations keeps the previous Z and W and fills the primal parts
  // of m_sums.
  void update(bool check) {
    const Index nx = m_nx, ny = m_ny;
    const double kappa = m_lambda / m_rho_z, alpha = kRelaxation;
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), c1 = c0 + m_cols.length(b);
      for (Index r = c0; r < c1; ++r) {
        const Index j = column_j(r), k = column_k(r);
        const double* x = m_x.col(r).data();
        ColumnSums s;
        auto step = [&](double* z, double* u, double* z_old, Index i, double dx) {
          const double h = alpha * dx + (1.0 - alpha) * z[i];
          const double zn = soft(h + u[i], kappa);
          u[i] += h - zn;
          if (check) {
            z_old[i] = z[i];
            s.primal_z += (dx - zn) * (dx - zn), s.lhs_z += dx * dx, s.rhs_z += zn * zn;
          }
          z[i] = zn;
        };
        if (nx > 1) {
          double* z = m_zx.col(r).data();
          double* u = m_ux.col(r).data();
          double* z_old = check ? m_zx_old.col(r).data() : nullptr;
          for (Index i = 0; i + 1 < nx; ++i) step(z, u, z_old, i, x[i + 1] - x[i]);
        }
        if (m_has_y && j + 1 < ny) {
          const double* xn = m_x.col(r + 1).data();
          double* z = m_zy.col(r).data();
          double* u = m_uy.col(r).data();
          double* z_old = check ? m_zy_old.col(r).data() : nullptr;
          for (Index i = 0; i < nx; ++i) step(z, u, z_old, i, xn[i] - x[i]);
        }
        if (m_has_z && k + 1 < m_nz) {
          const double* xn = m_x.col(r + ny).data();
          double* z = m_zz.col(r).data();
          double* u = m_uz.col(r).data();
          double* z_old = check ? m_zz_old.col(r).data() : nullptr;
          for (Index i = 0; i < nx; ++i) step(z, u, z_old, i, xn[i] - x[i]);
        }
        double* w = m_w.col(r).data();
        double* v = m_v.col(r).data();
        double* w_old = m_w_old.col(r).data();
        for (Index i = 0; i < nx; ++i) {
          const double h = alpha * x[i] + (1.0 - alpha) * w[i];
          const double wn = std::max(0.0, h + v[i]);
          v[i] += h - wn;
          if (check) {
            w_old[i] = w[i];
            s.primal_w += (x[i] - wn) * (x[i] - wn), s.lhs_w += x[i] * x[i], s.rhs_w += wn * wn;
            s.change += (wn - w[i]) * (wn - w[i]), s.w += wn * wn;
          }
          w[i] = wn;
        }
        if (check) m_sums[static_cast<std::size_t>(r)] = s;
      }
    });
  }

  // The dual parts of m_sums (W_old, Z_old: the previous iterate, not the previous check's).
  void dual_residuals() {
    const Index nx = m_nx, ny = m_ny;
    const double rz = m_rho_z, rw = m_rho_w;
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), c1 = c0 + m_cols.length(b);
      // D^T dZ and D^T U of one column
      std::vector<double> dz(static_cast<std::size_t>(nx)), du(static_cast<std::size_t>(nx));
      for (Index r = c0; r < c1; ++r) {
        const Index j = column_j(r), k = column_k(r);
        std::fill(dz.begin(), dz.end(), 0.0);
        std::fill(du.begin(), du.end(), 0.0);
        auto add = [&](const Matrix& z, const Matrix& z_old, const Matrix& u, Index rr,
                       double sign) {
          for (Index i = 0; i < nx; ++i) {
            dz[static_cast<std::size_t>(i)] += sign * (z(i, rr) - z_old(i, rr));
            du[static_cast<std::size_t>(i)] += sign * u(i, rr);
          }
        };
        if (nx > 1) {
          double prev_dz = 0.0, prev_u = 0.0;
          for (Index i = 0; i < nx; ++i) {
            const double qz = m_zx(i, r) - m_zx_old(i, r), qu = m_ux(i, r);
            dz[static_cast<std::size_t>(i)] += prev_dz - qz;
            du[static_cast<std::size_t>(i)] += prev_u - qu;
            prev_dz = qz, prev_u = qu;
          }
        }
        if (m_has_y) {
          add(m_zy, m_zy_old, m_uy, r, -1.0);
          if (j > 0) add(m_zy, m_zy_old, m_uy, r - 1, 1.0);
        }
        if (m_has_z) {
          add(m_zz, m_zz_old, m_uz, r, -1.0);
          if (k > 0) add(m_zz, m_zz_old, m_uz, r - ny, 1.0);
        }
        ColumnSums& s = m_sums[static_cast<std::size_t>(r)];
        s.dual = s.dual_scale = s.dual_z = s.dual_w = 0.0;
        for (Index i = 0; i < nx; ++i) {
          const double a = rz * dz[static_cast<std::size_t>(i)];
          const double c = rz * du[static_cast<std::size_t>(i)];
          const double dw = rw * (m_w(i, r) - m_w_old(i, r)), v = rw * m_v(i, r);
          s.dual += (a + dw) * (a + dw), s.dual_scale += (c + v) * (c + v);
          s.dual_z += a * a, s.dual_w += dw * dw;
        }
        s.gradient = m_phity.col(r).squaredNorm();
      }
    });
  }

  double worst_distance(double tol) const {
    double worst = 0.0;
    for (const ColumnSums& s : m_sums) worst = std::max(worst, distance(s, tol));
    return worst;
  }

  // Residual balancing, each split on its own: rho *= sqrt(relative primal / relative dual
  // residual) when that ratio leaves [1/5, 5]; the primal residual relative to the split's own
  // variables, its dual residual relative to all the multipliers, ||rho_z D^T U + rho_w V||
  // (not to ||Phi^T Y||, which with a small lambda would keep rho far too high; nor to the
  // split's own multipliers, which vanish where a split is inactive). Measured on noisy and
  // noise-free volumes and rows against the alternatives (one common rho; other references):
  // the fewest iterations overall. Returns whether a rho changed.
  bool rebalance_rho(const ColumnSums& total) {
    auto factor = [](double primal, double primal_ref, double dual, double dual_ref) {
      if (!(primal > 0.0) || !(primal_ref > 0.0) || !(dual > 0.0) || !(dual_ref > 0.0)) return 1.0;
      const double ratio = std::sqrt(std::sqrt(primal / primal_ref) / std::sqrt(dual / dual_ref));
      if (!std::isfinite(ratio) || (ratio < kRhoUpdateRatio && ratio > 1.0 / kRhoUpdateRatio))
        return 1.0;
      return ratio;
    };
    const bool has_tv = m_nx > 1 || m_has_y || m_has_z;
    const double fz = has_tv ? factor(total.primal_z, std::max(total.lhs_z, total.rhs_z),
                                      total.dual_z, total.dual_scale)
                             : 1.0;
    const double fw =
        factor(total.primal_w, std::max(total.lhs_w, total.rhs_w), total.dual_w, total.dual_scale);
    const double rho_z = std::clamp(m_rho_z * fz, m_rho_min, m_rho_max);
    const double rho_w = std::clamp(m_rho_w * fw, m_rho_min, m_rho_max);
    if (rho_z == m_rho_z && rho_w == m_rho_w) return false;
    const double scale_z = m_rho_z / rho_z, scale_w = m_rho_w / rho_w;  // U = P / rho
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), n = m_cols.length(b);
      m_v.middleCols(c0, n) *= scale_w;
      if (m_nx > 1) m_ux.middleCols(c0, n) *= scale_z;
      if (m_has_y) m_uy.middleCols(c0, n) *= scale_z;
      if (m_has_z) m_uz.middleCols(c0, n) *= scale_z;
    });
    m_rho_z = rho_z, m_rho_w = rho_w;
    factorize();
    return true;
  }

  // Objective and residuals of the returned W.
  void evaluate(SolveReport* report) const {
    const Index nx = m_nx, ny = m_ny, rows = m_rows;
    std::vector<double> data(static_cast<std::size_t>(rows)), tv(static_cast<std::size_t>(rows));
    for_blocks(m_cols.count(), [&](Index b) {
      const Index c0 = m_cols.begin(b), n = m_cols.length(b);
      const Matrix residual = m_phi * m_w.middleCols(c0, n) - m_y.middleCols(c0, n);
      for (Index c = 0; c < n; ++c) {
        const Index r = c0 + c;
        data[static_cast<std::size_t>(r)] = residual.col(c).squaredNorm();
        double t = 0.0;
        for (Index i = 0; i + 1 < nx; ++i) t += std::fabs(m_w(i + 1, r) - m_w(i, r));
        if (m_coupled && r % ny + 1 < ny)
          for (Index i = 0; i < nx; ++i) t += std::fabs(m_w(i, r + 1) - m_w(i, r));
        if (m_coupled && r / ny + 1 < m_nz)
          for (Index i = 0; i < nx; ++i) t += std::fabs(m_w(i, r + ny) - m_w(i, r));
        tv[static_cast<std::size_t>(r)] = t;
      }
    });
    double max_sq = 0.0, objective = 0.0;
    for (std::size_t r = 0; r < data.size(); ++r) {
      max_sq = std::max(max_sq, data[r]);
      objective += 0.5 * data[r] + m_lambda * tv[r];
    }
    report->max_residual = std::sqrt(max_sq);
    report->objective = objective;
  }

  const Matrix& m_phi;
  const Matrix& m_y;
  Index m_nx, m_ny, m_nz, m_rows;
  bool m_coupled, m_has_y, m_has_z;
  double m_lambda;
  double m_rho_z = 1.0, m_rho_w = 1.0, m_rho_min = 0.0, m_rho_max = 0.0;
  Blocks m_cols;

  Matrix m_hessian, m_phity;
  Vector m_eigenvalues;
  Matrix m_inverse;               // per row: (Phi^T Phi + rho (I + Lx))^-1
  Matrix m_vectors, m_vectors_t;  // coupled: its eigenvectors
  Matrix m_cy, m_cz;              // DCT-II bases along y and z
  Matrix m_cy_t, m_cz_t;
  Vector m_by, m_bz;

  Matrix m_x, m_w, m_v, m_b, m_t, m_w_old;
  Matrix m_zx, m_ux, m_zx_old, m_zy, m_uy, m_zy_old, m_zz, m_uz, m_zz_old;
  std::vector<ColumnSums> m_sums;
};

void check_inputs(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                  const char* solver) {
  const std::string name(solver);
  if (y.rows() != phi.rows())
    throw ValueError(name + ": Y has " + std::to_string(y.rows()) + " measurements per row, Phi " +
                     std::to_string(phi.rows()) + " patterns");
  if (!phi.allFinite()) throw ValueError(name + ": Phi has a non-finite entry");
  if (!y.allFinite()) throw ValueError(name + ": Y has a non-finite entry");
  if (!(options.tv_weight >= 0.0) || !std::isfinite(options.tv_weight))
    throw ValueError(name + ": tv_weight must be finite and >= 0, got " +
                     std::to_string(options.tv_weight));
  if (!(options.tolerance >= 0.0))
    throw ValueError(name + ": tolerance must be >= 0, got " + std::to_string(options.tolerance));
  if (!(options.epsilon >= 0.0) || !std::isfinite(options.epsilon))
    throw ValueError(name + ": epsilon must be finite and >= 0, got " +
                     std::to_string(options.epsilon));
}

double choose_lambda(const Matrix& phi, const Matrix& y, const SolveOptions& options) {
  if (options.tv_weight > 0.0) return options.tv_weight;
  const Index m = phi.rows();
  if (m == 0) return 0.0;
  if (options.epsilon > 0.0) {
    const int patterns = static_cast<int>(m);
    return default_tv_weight(options.epsilon / std::sqrt(static_cast<double>(m)), patterns);
  }
  if (phi.cols() == 0 || y.cols() == 0) return 0.0;
  return 1e-6 * (phi.transpose() * y).cwiseAbs().maxCoeff();
}

Matrix solve(const Matrix& phi, const Matrix& y, Index ny, Index nz, bool coupled,
             const SolveOptions& options, SolveReport* report) {
  const double lambda = choose_lambda(phi, y, options);
  if (phi.cols() == 0 || y.cols() == 0) {
    if (report) {
      *report = SolveReport{};
      report->solver = coupled ? "tv3d" : "tv_rows";
      report->rows = static_cast<int>(y.cols());
      report->rows_converged = report->rows;
      report->objective = 0.5 * y.squaredNorm();
      for (Index r = 0; r < y.cols(); ++r)
        report->max_residual = std::max(report->max_residual, y.col(r).norm());
    }
    if (options.progress) options.progress(1.0);
    return Matrix::Zero(phi.cols(), y.cols());
  }
  TvAdmm admm(phi, y, ny, nz, coupled, lambda);
  return admm.run(options, report);
}

}  // namespace

double default_tv_weight(double noise_sigma, int patterns) {
  if (!(noise_sigma > 0.0) || patterns <= 0 || !std::isfinite(noise_sigma)) return 0.0;
  return kTvWeightPerSigmaPattern * noise_sigma * static_cast<double>(patterns);
}

Matrix solve_tv_rows(const Matrix& phi, const Matrix& y, const SolveOptions& options,
                     SolveReport* report) {
  check_inputs(phi, y, options, "solve_tv_rows");
  return solve(phi, y, 1, std::max<Index>(y.cols(), 1), false, options, report);
}

Matrix solve_tv3d(const Matrix& phi, const Matrix& y, int ny, int nz, const SolveOptions& options,
                  SolveReport* report) {
  check_inputs(phi, y, options, "solve_tv3d");
  if (ny < 0 || nz < 0 || static_cast<Index>(ny) * nz != y.cols())
    throw ValueError("solve_tv3d: Y has " + std::to_string(y.cols()) +
                     " rows, ny * nz = " + std::to_string(ny) + " * " + std::to_string(nz));
  return solve(phi, y, ny, nz, true, options, report);
}

}  // namespace hcsl::recon
