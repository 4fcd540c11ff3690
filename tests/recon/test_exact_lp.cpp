// The exact LP reference (recon/exact_lp.hpp): hand-solved cases, sparse recovery, degenerate
// systems (M = 1, M > N, duplicate and all-zero rows), infeasible and unbounded problems, weights,
// the epsilon ball and the batched rows.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "recon/exact_lp.hpp"

using hcsl::recon::ExactLpResult;
using hcsl::recon::Matrix;
using hcsl::recon::solve_l1_lp_exact;
using hcsl::recon::solve_l1_lp_exact_rows;
using hcsl::recon::Vector;

namespace {

Matrix rows_of(std::initializer_list<std::initializer_list<double>> rows) {
  Matrix m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index j = 0;
    for (double v : r) m(i, j++) = v;
    ++i;
  }
  return m;
}

Vector vec(std::initializer_list<double> v) {
  Vector out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out(i++) = x;
  return out;
}

// Seeded 0/1 Bernoulli(0.5) codes and k-sparse non-negative signals, from raw mt19937_64 output
// (the same numbers on every platform, unlike std's distributions).
Matrix bernoulli_phi(int m, int n, std::mt19937_64& rng) {
  Matrix phi(m, n);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) phi(i, j) = static_cast<double>(rng() >> 63);
  return phi;
}

// Values in [0.5, 1.5); `dyadic` rounds them to multiples of 1/64 so that Phi x is exact in
// double (glp_exact takes the doubles as exact rationals: a rounded y can lie just outside the
// cone Phi x, x >= 0, and then the rational answer is, correctly, "infeasible").
Vector sparse_signal(int n, int k, std::mt19937_64& rng, bool dyadic = false) {
  Vector x = Vector::Zero(n);
  std::set<std::uint64_t> support;
  while (support.size() < static_cast<std::size_t>(k))
    support.insert(rng() % static_cast<std::uint64_t>(n));
  for (std::uint64_t i : support) {
    const double u = static_cast<double>(rng() >> 11) * 0x1p-53;
    x(static_cast<Eigen::Index>(i)) = 0.5 + (dyadic ? std::floor(u * 64) / 64 : u);
  }
  return x;
}

}  // namespace

namespace {
// An error result: kError and a message saying what went wrong.
bool is_error(const ExactLpResult& r) {
  return r.status == hcsl::recon::LpStatus::kError && !r.error.empty();
}
}  // namespace

TEST_CASE("exact lp: 2x3 system solved by hand") {
  // x1 + x2 = 1, x2 + x3 = 1, x >= 0: x = (1 - t, t, 1 - t), t in [0, 1], sum = 2 - t.
  // Optimum t = 1: x = (0, 1, 0), objective 1 (unique).
  const Matrix phi = rows_of({{1, 1, 0}, {0, 1, 1}});
  const ExactLpResult r = solve_l1_lp_exact(phi, vec({1, 1}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({0, 1, 0})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(r.seconds >= 0.0);
  // Rational simplex: the same vertex.
  const ExactLpResult e = solve_l1_lp_exact(phi, vec({1, 1}), {}, 0.0, true);
  REQUIRE(e.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((e.x - vec({0, 1, 0})).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("exact lp: sparse non-negative signal recovered from Bernoulli codes") {
  std::mt19937_64 rng(20240611);
  const Matrix phi = bernoulli_phi(32, 64, rng);
  for (int trial = 0; trial < 5; ++trial) {
    const Vector x0 = sparse_signal(64, 6, rng);
    const Vector y = phi * x0;
    const ExactLpResult r = solve_l1_lp_exact(phi, y);
    REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
    CHECK((r.x - x0).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(std::abs(r.objective - x0.sum()) < 1e-8);
    CHECK((phi * r.x - y).cwiseAbs().maxCoeff() < 1e-9);
  }
  // Rational simplex on exactly representable data: x0 to the last bit.
  for (int trial = 0; trial < 3; ++trial) {
    const Vector x0 = sparse_signal(64, 6, rng, true);
    const ExactLpResult e = solve_l1_lp_exact(phi, phi * x0, {}, 0.0, true);
    REQUIRE(e.status == hcsl::recon::LpStatus::kOptimal);
    CHECK((e.x - x0).cwiseAbs().maxCoeff() == 0.0);
    CHECK(e.objective == x0.sum());
  }
}

TEST_CASE("exact lp: infeasible and unbounded problems are reported, not aborted") {
  const Matrix phi = rows_of({{1, 1, 0}, {0, 1, 1}});
  // Phi >= 0 and x >= 0 give Phi x >= 0: y_1 = -1 is unreachable.
  const ExactLpResult r = solve_l1_lp_exact(phi, vec({-1, 1}));
  CHECK(r.status == hcsl::recon::LpStatus::kInfeasible);
  CHECK(r.x.size() == 3);
  CHECK(r.x.cwiseAbs().maxCoeff() == 0.0);
  CHECK(solve_l1_lp_exact(phi, vec({-1, 1}), {}, 0.0, true).status ==
        hcsl::recon::LpStatus::kInfeasible);
  // Column 1 is all zero and costs -1: x1 -> infinity.
  const Matrix free_col = rows_of({{0, 1, 1}});
  CHECK(solve_l1_lp_exact(free_col, vec({1}), vec({-1, 1, 1})).status ==
        hcsl::recon::LpStatus::kUnbounded);
}

TEST_CASE("exact lp: bad input gives an error status") {
  const Matrix phi = rows_of({{1, 1, 0}, {0, 1, 1}});
  CHECK(is_error(solve_l1_lp_exact(phi, vec({1}))));
  CHECK(is_error(solve_l1_lp_exact(phi, vec({1, 1}), vec({1, 1}))));
  CHECK(is_error(solve_l1_lp_exact(phi, vec({1, std::nan("")}))));
  Matrix inf_phi = phi;
  inf_phi(0, 0) = std::numeric_limits<double>::infinity();
  CHECK(is_error(solve_l1_lp_exact(inf_phi, vec({1, 1}))));
  CHECK(is_error(solve_l1_lp_exact(phi, vec({1, 1}), {}, -1.0)));
  CHECK(is_error(solve_l1_lp_exact(Matrix(2, 0), vec({1, 1}))));
  const ExactLpResult r = solve_l1_lp_exact(phi, vec({1}));
  CHECK(r.x.size() == 3);
}

TEST_CASE("exact lp: one measurement (M = 1)") {
  // x1 + 2 x2 + 3 x3 = 6: the cheapest unit of y is x3, so x = (0, 0, 2), objective 2.
  const ExactLpResult r = solve_l1_lp_exact(rows_of({{1, 2, 3}}), vec({6}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({0, 0, 2})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(2.0).epsilon(1e-9));
}

TEST_CASE("exact lp: more measurements than unknowns (M > N)") {
  // Full column rank: the only feasible point is x0 = (1, 0, 2), objective 3.
  const Matrix phi = rows_of({{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, 1, 1}});
  const ExactLpResult r = solve_l1_lp_exact(phi, vec({1, 0, 2, 1, 3}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({1, 0, 2})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(3.0).epsilon(1e-9));
  // Inconsistent overdetermined data (row 5 says 4): no solution.
  CHECK(solve_l1_lp_exact(phi, vec({1, 0, 2, 1, 4})).status == hcsl::recon::LpStatus::kInfeasible);
}

TEST_CASE("exact lp: duplicate rows and an all-zero row") {
  // The 2x3 hand case with row 1 repeated: the same optimum (0, 1, 0).
  const Matrix dup = rows_of({{1, 1, 0}, {1, 1, 0}, {0, 1, 1}});
  ExactLpResult r = solve_l1_lp_exact(dup, vec({1, 1, 1}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({0, 1, 0})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(solve_l1_lp_exact(dup, vec({1, 2, 1})).status ==
        hcsl::recon::LpStatus::kInfeasible);  // contradicting copies

  // An all-zero pattern with y = 0 constrains nothing; with y != 0 it cannot be met.
  const Matrix zero_row = rows_of({{1, 1, 0}, {0, 0, 0}, {0, 1, 1}});
  r = solve_l1_lp_exact(zero_row, vec({1, 0, 1}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({0, 1, 0})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(solve_l1_lp_exact(zero_row, vec({1, 0.5, 1})).status == hcsl::recon::LpStatus::kInfeasible);
  // Phi = 0, y = 0: x = 0.
  r = solve_l1_lp_exact(Matrix::Zero(2, 4), Vector::Zero(2));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK(r.x.cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("exact lp: weights move the optimum as predicted") {
  // Same feasible set x = (1 - t, t, 1 - t); with w = (1, 3, 1) the cost is 2 + t, so the optimum
  // moves from t = 1 to t = 0: x = (1, 0, 1), objective 2.
  const Matrix phi = rows_of({{1, 1, 0}, {0, 1, 1}});
  const ExactLpResult r = solve_l1_lp_exact(phi, vec({1, 1}), vec({1, 3, 1}));
  REQUIRE(r.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((r.x - vec({1, 0, 1})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(r.objective == doctest::Approx(2.0).epsilon(1e-9));
  // w = (1, 1.5, 1): cost 2 - 2t + 1.5t = 2 - 0.5 t, so t = 1 again: x = (0, 1, 0), objective 1.5.
  const ExactLpResult s = solve_l1_lp_exact(phi, vec({1, 1}), vec({1, 1.5, 1}));
  REQUIRE(s.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((s.x - vec({0, 1, 0})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(s.objective == doctest::Approx(1.5).epsilon(1e-9));
}

TEST_CASE("exact lp: an epsilon ball lowers the objective") {
  // M = 1 by hand: 5.5 <= x1 + 2 x2 + 3 x3 <= 6.5, so x3 = 5.5 / 3.
  const ExactLpResult h = solve_l1_lp_exact(rows_of({{1, 2, 3}}), vec({6}), {}, 0.5);
  REQUIRE(h.status == hcsl::recon::LpStatus::kOptimal);
  CHECK((h.x - vec({0, 0, 5.5 / 3})).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(h.objective == doctest::Approx(5.5 / 3).epsilon(1e-9));

  std::mt19937_64 rng(7);
  const Matrix phi = bernoulli_phi(32, 64, rng);
  const Vector y = phi * sparse_signal(64, 6, rng);
  const ExactLpResult eq = solve_l1_lp_exact(phi, y);
  const ExactLpResult ball = solve_l1_lp_exact(phi, y, {}, 0.1);
  REQUIRE(eq.status == hcsl::recon::LpStatus::kOptimal);
  REQUIRE(ball.status == hcsl::recon::LpStatus::kOptimal);
  CHECK(ball.objective <= eq.objective + 1e-12);
  CHECK(ball.objective < eq.objective - 1e-3);  // the ball is loose enough to matter
  CHECK((phi * ball.x - y).cwiseAbs().maxCoeff() <= 0.1 + 1e-9);
  CHECK(ball.x.minCoeff() >= 0.0);
}

TEST_CASE("exact lp: rows in parallel equal the one-by-one calls") {
  std::mt19937_64 rng(99);
  const Matrix phi = bernoulli_phi(24, 48, rng);
  Matrix x(48, 12);
  for (int c = 0; c < 12; ++c) x.col(c) = sparse_signal(48, 1 + c % 5, rng);
  Matrix y = phi * x;
  y(0, 3) = -1.0;  // one infeasible row among the optimal ones
  const std::vector<int> columns = {11, 0, 3, 5, 5, 2, 7, 1, 9, 4, 6, 8, 10};
  for (double eps : {0.0, 0.05}) {
    const std::vector<ExactLpResult> batch = solve_l1_lp_exact_rows(phi, y, columns, eps);
    REQUIRE(batch.size() == columns.size());
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const ExactLpResult one = solve_l1_lp_exact(phi, y.col(columns[k]), {}, eps);
      CHECK(batch[k].status == one.status);
      CHECK(batch[k].objective == one.objective);
      CHECK((batch[k].x - one.x).cwiseAbs().maxCoeff() == 0.0);
    }
    CHECK(batch[2].status == hcsl::recon::LpStatus::kInfeasible);
  }
  const std::vector<ExactLpResult> bad = solve_l1_lp_exact_rows(phi, y, {0, 12, -1});
  CHECK(bad[0].status == hcsl::recon::LpStatus::kOptimal);
  CHECK(is_error(bad[1]));
  CHECK(is_error(bad[2]));
}
