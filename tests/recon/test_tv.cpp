// TV solvers against an exact brute-force reference (enumeration of the TV sign patterns, see
// below), exact recovery of noise-free piecewise-constant rows, 3-D TV against per-row TV and
// least squares on a noisy two-plane volume, the numerical extremes, and thread-count
// independence.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "core/errors.hpp"
#include "recon/tv.hpp"

using hcsl::recon::Matrix;
using hcsl::recon::SolveOptions;
using hcsl::recon::SolveReport;
using hcsl::recon::Vector;
using Index = Eigen::Index;

namespace {

// 0/1 Bernoulli(1/2) matrix from a seed (top bit of mt19937_64: the same on every platform).
Matrix bernoulli(Index m, Index n, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  Matrix p(m, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) p(i, j) = static_cast<double>(g() >> 63);
  return p;
}

// Standard normal by Box-Muller on mt19937_64 (platform-independent, unlike std::normal_...).
struct Gauss {
  std::mt19937_64 g;
  explicit Gauss(std::uint64_t seed) : g(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(g() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(g() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
  }
};

Matrix gaussian(Index m, Index n, std::uint64_t seed) {
  Gauss gauss(seed);
  Matrix a(m, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) a(i, j) = gauss();
  return a;
}

// The TV edges (a, b) of an nx x ny x nz volume stored like X (voxel index i + nx * r,
// r = k * ny + j); coupled = false keeps the x edges only (per-row TV).
std::vector<std::pair<Index, Index>> tv_edges(Index nx, Index ny, Index nz, bool coupled) {
  std::vector<std::pair<Index, Index>> edges;
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j) {
      const Index r = k * ny + j;
      for (Index i = 0; i < nx; ++i) {
        const Index v = i + nx * r;
        if (i + 1 < nx) edges.emplace_back(v, v + 1);
        if (coupled && j + 1 < ny) edges.emplace_back(v, v + nx);
        if (coupled && k + 1 < nz) edges.emplace_back(v, v + nx * ny);
      }
    }
  return edges;
}

// 1/2 ||Phi X - Y||_F^2 + lambda TV(X), straight from the definition.
double tv_objective(const Matrix& phi, const Matrix& y, const Matrix& x, Index ny, Index nz,
                    bool coupled, double lambda) {
  double tv = 0.0;
  for (const auto& [a, b] : tv_edges(x.rows(), ny, nz, coupled))
    tv += std::fabs(x.data()[b] - x.data()[a]);
  return 0.5 * (phi * x - y).squaredNorm() + lambda * tv;
}

struct Reference {
  Matrix x;
  double objective = std::numeric_limits<double>::infinity();
};

// Exact minimiser by enumeration, for tiny problems with Phi of full column rank. For every
// assignment of each TV edge to {fused, +, -} (and, with nonneg, of each fused group to
// {free, zero}), the objective restricted to that face is a strictly convex quadratic whose
// minimiser is found by a linear solve; the restricted objective bounds the true one from above
// and equals it at the true minimiser's own face, whose restricted minimiser is therefore the true
// minimiser. So the best true objective over all candidates (feasible ones, with nonneg) is the
// optimum. Without nonneg it is the unconstrained optimum (the caller checks it is >= 0, so it
// solves the constrained problem too).
Reference brute_force(const Matrix& phi, const Matrix& y, Index ny, Index nz, bool coupled,
                      double lambda, bool nonneg) {
  const Index nx = phi.cols(), rows = y.cols(), n = nx * rows;
  const auto edges = tv_edges(nx, ny, nz, coupled);
  const std::size_t e_count = edges.size();
  Matrix hessian = Matrix::Zero(n, n);
  Vector gradient0(n);  // Phi^T Y, stacked
  const Matrix h1 = phi.transpose() * phi;
  const Matrix g1 = phi.transpose() * y;
  for (Index r = 0; r < rows; ++r) {
    hessian.block(r * nx, r * nx, nx, nx) = h1;
    gradient0.segment(r * nx, nx) = g1.col(r);
  }
  Reference best;
  std::vector<int> state(e_count, 0);  // 0 fused, 1 plus, 2 minus
  std::vector<Index> parent(static_cast<std::size_t>(n));
  for (;;) {
    std::iota(parent.begin(), parent.end(), Index{0});
    auto find = [&](Index v) {
      while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)];
      return v;
    };
    Vector linear = gradient0;
    for (std::size_t e = 0; e < e_count; ++e) {
      const auto [a, b] = edges[e];
      if (state[e] == 0) {
        parent[static_cast<std::size_t>(find(a))] = find(b);
      } else {
        const double s = state[e] == 1 ? lambda : -lambda;  // lambda s (x_b - x_a)
        linear(b) -= s, linear(a) += s;
      }
    }
    std::vector<Index> group(static_cast<std::size_t>(n), -1), roots;
    for (Index v = 0; v < n; ++v) {
      const Index root = find(v);
      auto it = std::find(roots.begin(), roots.end(), root);
      group[static_cast<std::size_t>(v)] = it - roots.begin();
      if (it == roots.end()) roots.push_back(root);
    }
    const Index groups = static_cast<Index>(roots.size());
    const std::uint64_t subsets = nonneg ? (std::uint64_t{1} << groups) : 1;
    for (std::uint64_t zero = 0; zero < subsets; ++zero) {
      std::vector<Index> free_index(static_cast<std::size_t>(groups), -1);
      Index free_count = 0;
      for (Index g = 0; g < groups; ++g)
        if (!((zero >> g) & 1)) free_index[static_cast<std::size_t>(g)] = free_count++;
      Matrix basis = Matrix::Zero(n, free_count);
      for (Index v = 0; v < n; ++v) {
        const Index f = free_index[static_cast<std::size_t>(group[static_cast<std::size_t>(v)])];
        if (f >= 0) basis(v, f) = 1.0;
      }
      Vector xv = Vector::Zero(n);
      if (free_count > 0) {
        const Matrix reduced = basis.transpose() * hessian * basis;
        xv = basis * reduced.llt().solve(basis.transpose() * linear);
      }
      if (nonneg && xv.minCoeff() < 0.0) continue;
      const Matrix x = Eigen::Map<const Matrix>(xv.data(), nx, rows);
      const double f = tv_objective(phi, y, x, ny, nz, coupled, lambda);
      if (f < best.objective) best.objective = f, best.x = x;
    }
    std::size_t e = 0;  // next assignment
    while (e < e_count && state[e] == 2) state[e++] = 0;
    if (e == e_count) break;
    ++state[e];
  }
  return best;
}

// Per-row TV: the rows are independent, so each is brute-forced on its own.
Reference brute_force_rows(const Matrix& phi, const Matrix& y, double lambda, bool nonneg) {
  Reference ref;
  ref.x.resize(phi.cols(), y.cols());
  ref.objective = 0.0;
  for (Index r = 0; r < y.cols(); ++r) {
    const Reference one = brute_force(phi, y.col(r), 1, 1, false, lambda, nonneg);
    ref.x.col(r) = one.x;
    ref.objective += one.objective;
  }
  return ref;
}

SolveOptions tight(double lambda) {
  SolveOptions o;
  o.tv_weight = lambda;
  o.tolerance = 1e-10;
  o.max_iterations = 200000;
  return o;
}

double relative_l2(const Matrix& a, const Matrix& truth) {
  return (a - truth).norm() / truth.norm();
}

// Volume nx x ny x nz with a plane of depth 1 at x = front (a rectangular hole in it) and one of
// depth 0.6 at x = back.
Matrix two_planes(Index nx, Index ny, Index nz, Index front, Index back) {
  Matrix x = Matrix::Zero(nx, ny * nz);
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j) {
      const Index r = k * ny + j;
      const bool hole = j >= ny / 4 && j < ny / 2 + 2 && k >= nz / 4 && k < 3 * nz / 4;
      if (!hole) x(front, r) = 1.0;
      x(back, r) = 0.6;
    }
  return x;
}

struct NoisyVolume {
  Matrix truth, phi, y;
  double sigma = 0.0;
};

// Two planes at x = 10 and 21 in an nx = 32 volume, Y with Gaussian noise at `snr_db` (power of
// Y over that of the noise), M = 24 seeded Bernoulli patterns.
NoisyVolume noisy_two_planes(double snr_db, std::uint64_t seed, Index ny = 16, Index nz = 16) {
  NoisyVolume v;
  v.truth = two_planes(32, ny, nz, 10, 21);
  v.phi = bernoulli(24, 32, seed);
  v.y = v.phi * v.truth;
  v.sigma = std::sqrt(v.y.squaredNorm() / static_cast<double>(v.y.size()) /
                      std::pow(10.0, snr_db / 10.0));
  Gauss gauss(seed + 1000);
  for (Index i = 0; i < v.y.size(); ++i) v.y.data()[i] += v.sigma * gauss();
  return v;
}

}  // namespace

TEST_CASE("tv: per-row TV with Phi = I is the exact 1-D TV denoiser (brute force)") {
  // Positive data: the minimiser lies within [min y, max y], so x >= 0 is inactive.
  const Matrix phi = Matrix::Identity(8, 8);
  Matrix y(8, 2);
  y.col(0) << 1.0, 1.2, 0.9, 3.0, 3.1, 2.7, 1.5, 1.6;
  y.col(1) << 2.0, 0.5, 2.2, 0.4, 2.1, 2.5, 2.4, 0.3;
  for (double lambda : {0.05, 0.3, 1.0}) {
    CAPTURE(lambda);
    const Reference ref = brute_force_rows(phi, y, lambda, false);
    REQUIRE(ref.x.minCoeff() > 0.0);
    SolveReport report;
    const Matrix x = hcsl::recon::solve_tv_rows(phi, y, tight(lambda), &report);
    const double f = tv_objective(phi, y, x, 1, 2, false, lambda);
    CHECK(std::fabs(f - ref.objective) <= 1e-4 * ref.objective);
    CHECK(relative_l2(x, ref.x) < 1e-3);
    CHECK(report.objective == doctest::Approx(f).epsilon(1e-12));
    CHECK(report.rows_converged == 2);
    CHECK(report.rows == 2);
  }
  // Large lambda: every row collapses to its mean.
  const Matrix x = hcsl::recon::solve_tv_rows(phi, y, tight(100.0));
  for (Index r = 0; r < 2; ++r)
    for (Index i = 0; i < 8; ++i) CHECK(x(i, r) == doctest::Approx(y.col(r).mean()).epsilon(1e-6));
}

TEST_CASE("tv: per-row TV with active non-negativity matches brute force") {
  const Matrix phi = gaussian(8, 6, 7);
  Matrix truth(6, 3);
  truth.col(0) << 0.0, 0.0, 1.0, 1.0, 0.0, 0.0;
  truth.col(1) << 2.0, 2.0, 0.5, 0.5, 0.5, 0.0;
  truth.col(2) << 0.0, 0.8, 0.8, 0.8, 0.0, 1.5;
  const Matrix y = phi * truth + 0.3 * gaussian(8, 3, 8);
  const double lambda = 0.4;
  const Reference ref = brute_force_rows(phi, y, lambda, true);
  const Reference unconstrained = brute_force_rows(phi, y, lambda, false);
  REQUIRE(unconstrained.x.minCoeff() < -1e-3);  // the constraint matters here
  SolveReport report;
  const Matrix x = hcsl::recon::solve_tv_rows(phi, y, tight(lambda), &report);
  CHECK(x.minCoeff() >= 0.0);
  const double f = tv_objective(phi, y, x, 1, 3, false, lambda);
  CHECK(std::fabs(f - ref.objective) <= 1e-4 * ref.objective);
  CHECK(relative_l2(x, ref.x) < 1e-3);
  CHECK(report.max_residual ==
        doctest::Approx(std::sqrt((phi * x - y).colwise().squaredNorm().maxCoeff())).epsilon(1e-9));
}

TEST_CASE("tv: 3-D TV matches brute force along x, y and z") {
  struct Shape {
    Index nx, ny, nz;
  };
  for (const Shape s : {Shape{3, 2, 1}, Shape{2, 1, 3}, Shape{1, 2, 2}}) {
    CAPTURE(s.nx);
    CAPTURE(s.ny);
    CAPTURE(s.nz);
    const Matrix phi = gaussian(s.nx + 2, s.nx, 21);
    Matrix truth = Matrix::Constant(s.nx, s.ny * s.nz, 2.0) + gaussian(s.nx, s.ny * s.nz, 22);
    truth = truth.cwiseMax(0.5);
    const Matrix y = phi * truth + 0.2 * gaussian(s.nx + 2, s.ny * s.nz, 23);
    for (double lambda : {0.1, 0.5}) {
      CAPTURE(lambda);
      const Reference ref = brute_force(phi, y, s.ny, s.nz, true, lambda, false);
      REQUIRE(ref.x.minCoeff() > 0.0);
      SolveReport report;
      const Matrix x = hcsl::recon::solve_tv3d(phi, y, static_cast<int>(s.ny),
                                               static_cast<int>(s.nz), tight(lambda), &report);
      const double f = tv_objective(phi, y, x, s.ny, s.nz, true, lambda);
      CHECK(std::fabs(f - ref.objective) <= 1e-4 * ref.objective);
      CHECK(relative_l2(x, ref.x) < 1e-3);
      CHECK(report.objective == doctest::Approx(f).epsilon(1e-12));
      CHECK(report.rows_converged == s.ny * s.nz);
    }
  }
}

TEST_CASE("tv: noise-free piecewise-constant rows are recovered from M = 24 of N = 32") {
  const Matrix phi = bernoulli(24, 32, 5);
  Matrix truth = Matrix::Zero(32, 6);
  const int starts[6][4] = {{4, 12, 20, 27},  {0, 9, 16, 30},  {2, 5, 18, 24},
                            {10, 14, 22, 31}, {1, 16, 17, 29}, {6, 13, 19, 26}};
  for (Index r = 0; r < 6; ++r)
    for (int p = 0; p < 3; ++p)
      for (int i = starts[r][p]; i < starts[r][p + 1]; ++i)
        truth(i, r) = p == 1 ? 0.3 + 0.1 * static_cast<double>(r) : 1.0 - 0.5 * (p == 2);
  const Matrix y = phi * truth;
  SolveOptions options;
  options.tolerance = 1e-5;
  SUBCASE("explicit small lambda") {
    options.tv_weight = 1e-4;
  }
  SUBCASE("lambda chosen for noise-free data (tv_weight = epsilon = 0)") {}
  SolveReport report;
  const Matrix x = hcsl::recon::solve_tv_rows(phi, y, options, &report);
  CHECK(relative_l2(x, truth) < 1e-2);
  CHECK(report.max_residual < 1e-2 * y.norm());
  // Least squares cannot: the system is underdetermined.
  const Matrix ls = Eigen::CompleteOrthogonalDecomposition<Matrix>(phi).solve(y);
  CHECK(relative_l2(ls, truth) > 0.1);
}

TEST_CASE("tv: on a noisy two-plane volume 3-D TV beats per-row TV and least squares") {
  // 32 x 16 x 16, planes at x = 10 (with a hole) and x = 21, M = 24, SNR 10 dB on Y.
  const NoisyVolume v = noisy_two_planes(10.0, 31);
  SolveOptions options;
  options.tolerance = 1e-5;
  options.tv_weight = hcsl::recon::default_tv_weight(v.sigma, 24);
  int progress_calls = 0;
  double last_progress = -1.0;
  bool monotone = true;
  options.progress = [&](double f) {
    monotone = monotone && f >= last_progress && f <= 1.0;
    last_progress = f;
    ++progress_calls;
  };
  SolveReport r3, rr;
  const Matrix x3 = hcsl::recon::solve_tv3d(v.phi, v.y, 16, 16, options, &r3);
  CHECK(progress_calls > 1);
  CHECK(monotone);
  CHECK(last_progress == 1.0);
  options.progress = nullptr;
  const Matrix xr = hcsl::recon::solve_tv_rows(v.phi, v.y, options, &rr);
  const Matrix ls = Eigen::CompleteOrthogonalDecomposition<Matrix>(v.phi).solve(v.y);
  const double e3 = relative_l2(x3, v.truth), er = relative_l2(xr, v.truth),
               els = relative_l2(ls, v.truth);
  MESSAGE("relative L2 error: tv3d " << e3 << " (" << r3.iterations << " it), tv_rows " << er
                                     << " (" << rr.iterations << " it), least squares " << els);
  CHECK(e3 < 0.8 * er);
  CHECK(e3 < 0.5 * els);
  CHECK(er < els);
  CHECK(r3.rows_converged == 256);
  CHECK(rr.rows_converged == 256);
  CHECK(r3.iterations < options.max_iterations);
  CHECK(x3.minCoeff() >= 0.0);
  // The reported objective is the solver's own, and tv3d's is no larger than at the truth.
  CHECK(r3.objective ==
        doctest::Approx(tv_objective(v.phi, v.y, x3, 16, 16, true, options.tv_weight))
            .epsilon(1e-12));
  CHECK(r3.objective <= tv_objective(v.phi, v.y, v.truth, 16, 16, true, options.tv_weight));
}

TEST_CASE("tv: default lambda from sigma and M, and from epsilon when tv_weight = 0") {
  CHECK(hcsl::recon::default_tv_weight(0.1, 16) ==
        doctest::Approx(hcsl::recon::kTvWeightPerSigmaPattern * 1.6));
  CHECK(hcsl::recon::default_tv_weight(0.0, 16) == 0.0);
  CHECK(hcsl::recon::default_tv_weight(0.1, 0) == 0.0);
  const NoisyVolume v = noisy_two_planes(10.0, 31);
  SolveOptions by_epsilon;
  by_epsilon.tolerance = 1e-5;
  by_epsilon.epsilon = v.sigma * std::sqrt(24.0);
  SolveOptions by_weight = by_epsilon;
  by_weight.tv_weight = hcsl::recon::default_tv_weight(v.sigma, 24);
  SolveReport ra, rb;
  const Matrix a = hcsl::recon::solve_tv3d(v.phi, v.y, 16, 16, by_epsilon, &ra);
  const Matrix b = hcsl::recon::solve_tv3d(v.phi, v.y, 16, 16, by_weight, &rb);
  CHECK(relative_l2(a, b) < 1e-3);
}

TEST_CASE("tv: degenerate inputs give finite results") {
  const Matrix y1 = gaussian(1, 12, 41).cwiseAbs();
  SUBCASE("M = 1") {
    const Matrix phi = bernoulli(1, 8, 3) + Matrix::Constant(1, 8, 0.5);
    for (double lambda : {0.0, 0.1}) {
      SolveOptions o;
      o.tv_weight = lambda;
      o.max_iterations = 2000;
      SolveReport r1, r3;
      const Matrix a = hcsl::recon::solve_tv_rows(phi, y1, o, &r1);
      const Matrix b = hcsl::recon::solve_tv3d(phi, y1, 3, 4, o, &r3);
      CHECK(a.allFinite());
      CHECK(b.allFinite());
      CHECK(a.minCoeff() >= 0.0);
      CHECK(b.minCoeff() >= 0.0);
      CHECK(std::isfinite(r1.objective));
      CHECK(std::isfinite(r3.max_residual));
    }
  }
  SUBCASE("M > N, Phi with zero rows, all-zero Phi") {
    Matrix phi = bernoulli(40, 8, 4);
    phi.row(3).setZero();
    phi.row(17).setZero();
    const Matrix y = phi * Matrix::Constant(8, 6, 0.5) + 0.01 * gaussian(40, 6, 5);
    SolveOptions o;
    o.tv_weight = 0.05;
    CHECK(hcsl::recon::solve_tv_rows(phi, y, o).allFinite());
    CHECK(hcsl::recon::solve_tv3d(phi, y, 2, 3, o).allFinite());
    const Matrix zero_phi = Matrix::Zero(5, 8);
    const Matrix y5 = gaussian(5, 6, 6);
    SolveReport r;
    const Matrix x = hcsl::recon::solve_tv3d(zero_phi, y5, 3, 2, o, &r);
    CHECK(x.allFinite());
    CHECK(x.cwiseAbs().maxCoeff() == 0.0);
    CHECK(std::isfinite(r.objective));
  }
  SUBCASE("all-zero Y") {
    const Matrix phi = bernoulli(24, 32, 6);
    const Matrix y = Matrix::Zero(24, 20);
    SolveOptions o;  // tv_weight = epsilon = 0: lambda from max |Phi^T Y| = 0
    SolveReport r1, r3;
    const Matrix a = hcsl::recon::solve_tv_rows(phi, y, o, &r1);
    const Matrix b = hcsl::recon::solve_tv3d(phi, y, 4, 5, o, &r3);
    CHECK(a.allFinite());
    CHECK(b.allFinite());
    CHECK(a.cwiseAbs().maxCoeff() == 0.0);
    CHECK(b.cwiseAbs().maxCoeff() == 0.0);
    CHECK(r1.objective == 0.0);
    CHECK(r3.max_residual == 0.0);
    CHECK(r3.rows_converged == 20);
    CHECK(r1.iterations <= 10);
  }
  SUBCASE("empty and mismatched inputs") {
    const Matrix phi = bernoulli(4, 6, 7);
    CHECK(hcsl::recon::solve_tv3d(phi, Matrix(4, 0), 0, 0, SolveOptions{}).size() == 0);
    CHECK_THROWS_AS(hcsl::recon::solve_tv3d(phi, Matrix::Zero(4, 6), 2, 2, SolveOptions{}),
                    hcsl::ValueError);
    CHECK_THROWS_AS(hcsl::recon::solve_tv_rows(phi, Matrix::Zero(5, 6), SolveOptions{}),
                    hcsl::ValueError);
    Matrix bad = Matrix::Zero(4, 6);
    bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(hcsl::recon::solve_tv_rows(phi, bad, SolveOptions{}), hcsl::ValueError);
    SolveOptions negative;
    negative.tv_weight = -1.0;
    CHECK_THROWS_AS(hcsl::recon::solve_tv_rows(phi, Matrix::Zero(4, 6), negative),
                    hcsl::ValueError);
  }
}

TEST_CASE("tv: results are bit-identical with 1 and 2 TBB threads") {
  // 32 x 64 x 16: several column blocks, several row blocks of the z transform.
  const NoisyVolume v = noisy_two_planes(10.0, 51, 64, 16);
  SolveOptions options;
  options.tolerance = 1e-4;
  options.tv_weight = hcsl::recon::default_tv_weight(v.sigma, 24);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    SolveReport r3, rr;
    std::pair<Matrix, Matrix> out{hcsl::recon::solve_tv3d(v.phi, v.y, 64, 16, options, &r3),
                                  hcsl::recon::solve_tv_rows(v.phi, v.y, options, &rr)};
    return std::make_pair(out, std::make_pair(r3.iterations, rr.iterations));
  };
  const auto one = run(1);
  const auto two = run(2);
  CHECK((one.first.first.array() == two.first.first.array()).all());
  CHECK((one.first.second.array() == two.first.second.array()).all());
  CHECK(one.second == two.second);
}
