// The measurement-operator seam (recon/operator.hpp): the adjoint dot-product test for every
// operator on seeded random data, the aligned operator against the explicit sparse I (x) Phi,
// the norm estimate and the diagonal of A^T A against dense references, and 1-vs-2-thread
// bit-identity of the sparse products.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <memory>
#include <random>

#include "optics/stripe_codes.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/operator.hpp"
#include "recon/volume_solvers.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;

namespace {

Vector random_vector(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vector v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

// A random sparse operator: each measurement sees ~6 voxels of any row (a perspective ray).
recon::SparseMatrixF random_sparse(Eigen::Index m, Eigen::Index n, std::mt19937& rng) {
  std::uniform_int_distribution<Eigen::Index> col(0, n - 1);
  std::uniform_real_distribution<float> w(0.0f, 1.0f);
  std::vector<Eigen::Triplet<float, std::int64_t>> t;
  for (Eigen::Index r = 0; r < m; ++r)
    for (int k = 0; k < 6; ++k) t.emplace_back(r, col(rng), w(rng));
  recon::SparseMatrixF a(m, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

}  // namespace

TEST_CASE("operator: adjoint dot-product test <A x, y> = <x, A^T y> to 1e-6 for every operator") {
  std::mt19937 rng(17);
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(12, 16, 0.5, 4), 16);
  std::vector<std::unique_ptr<recon::MeasurementOperator>> ops;
  ops.push_back(std::make_unique<recon::AlignedOperator>(phi, 30));
  ops.push_back(std::make_unique<recon::SparseOperator>(recon::aligned_as_sparse(phi, 30), 12));
  ops.push_back(std::make_unique<recon::SparseOperator>(random_sparse(12 * 30, 16 * 30, rng), 12));
  for (const auto& op : ops) {
    for (int trial = 0; trial < 5; ++trial) {
      const Vector x = random_vector(op->voxels(), rng), y = random_vector(op->measurements(), rng);
      Vector ax, aty;
      op->apply(x, ax);
      op->adjoint(y, aty);
      const double lhs = ax.dot(y), rhs = x.dot(aty);
      CHECK(std::abs(lhs - rhs) <= 1e-6 * std::max(1.0, std::abs(lhs)));
    }
  }
}

TEST_CASE("operator: the aligned operator equals the explicit sparse I (x) Phi") {
  std::mt19937 rng(5);
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(9, 7, 0.5, 5), 14);
  recon::AlignedOperator aligned(phi, 11);
  recon::SparseOperator sparse(recon::aligned_as_sparse(phi, 11), 9);
  const Vector x = random_vector(aligned.voxels(), rng);
  Vector a, b;
  aligned.apply(x, a);
  sparse.apply(x, b);
  CHECK((a - b).norm() <= 1e-6 * a.norm());  // float weights in the sparse copy
  // Column layout: Y = Phi X with X nx x R column-major.
  const Matrix y = phi * Eigen::Map<const Matrix>(x.data(), 14, 11);
  CHECK((Eigen::Map<const Matrix>(a.data(), 9, 11) - y).norm() <= 1e-12 * y.norm());
  // Diagonal of A^T A and the norm against dense references.
  const Matrix dense = Matrix(sparse.matrix().cast<double>());
  const Vector diag = (dense.transpose() * dense).diagonal();
  CHECK((aligned.gram_diagonal() - diag).norm() <= 1e-6 * diag.norm());
  CHECK((sparse.gram_diagonal() - diag).norm() <= 1e-6 * diag.norm());
  const double exact = Eigen::JacobiSVD<Matrix>(phi).singularValues()(0);
  CHECK(aligned.norm_estimate() == doctest::Approx(exact).epsilon(1e-12));
  // The power-iteration estimate is an upper estimate within a few per cent.
  CHECK(sparse.norm_estimate() >= exact * 0.999);
  CHECK(sparse.norm_estimate() <= exact * 1.05);
  CHECK(sparse.memory_bytes() > 0);
}

TEST_CASE("operator: sparse products are bit-identical on 1 and 2 threads") {
  std::mt19937 rng(23);
  recon::SparseOperator op(random_sparse(5000, 4000, rng), 10);
  const Vector x = random_vector(op.voxels(), rng), y = random_vector(op.measurements(), rng);
  Vector a1, t1, a2, t2;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    op.apply(x, a1);
    op.adjoint(y, t1);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    op.apply(x, a2);
    op.adjoint(y, t2);
  }
  CHECK(a1 == a2);
  CHECK(t1 == t2);
}

TEST_CASE("operator: bad sizes are refused") {
  const Matrix phi = Matrix::Ones(3, 4);
  recon::AlignedOperator op(phi, 2);
  Vector y;
  CHECK_THROWS(op.apply(Vector::Ones(5), y));
  CHECK_THROWS(recon::SparseOperator(recon::aligned_as_sparse(phi, 2), 4));  // 6 % 4 != 0
}

TEST_CASE(
    "volume solvers: on an aligned problem CGLS and FISTA NNLS agree with the per-row solvers "
    "(objective within 1e-4)") {
  std::mt19937 rng(41);
  const int nx = 16, m = 12, rows = 40;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(m, 16, 0.5, 9), nx);
  // Sparse non-negative truth plus noise: the NNLS constraint is active.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  Matrix truth = Matrix::Zero(nx, rows), y(m, rows);
  for (int r = 0; r < rows; ++r) {
    truth(r % nx, r) = 0.5 + u(rng);
    truth((3 * r + 5) % nx, r) = u(rng);
  }
  y = phi * truth;
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
  recon::AlignedOperator op(phi, rows);
  const Vector yv = Eigen::Map<const Vector>(y.data(), y.size());
  recon::SolveOptions o;
  o.tolerance = 1e-10;
  o.max_iterations = 20000;

  recon::SolveReport per_row, whole;
  const Matrix ls = recon::solve_least_squares(phi, y, &per_row);
  const Vector cg = recon::solve_cgls(op, yv, o, &whole);
  MESSAGE("CGLS: " << whole.iterations << " iterations, measure " << whole.stopping_measure);
  CHECK(whole.objective == doctest::Approx(per_row.objective).epsilon(1e-4));  // ||x||^2, min norm
  CHECK((cg - Eigen::Map<const Vector>(ls.data(), ls.size())).norm() <= 1e-4 * ls.norm());

  const Matrix nnls = recon::solve_nnls(phi, y, o);
  const double f_rows = 0.5 * (phi * nnls - y).squaredNorm();
  o.tolerance = 1e-9;
  const Vector fista = recon::solve_nnls_fista(op, yv, o, &whole);
  MESSAGE("FISTA: " << whole.iterations << " iterations, measure " << whole.stopping_measure
                    << ", objective " << whole.objective << " against " << f_rows);
  CHECK(fista.minCoeff() >= 0.0);
  CHECK(whole.objective == doctest::Approx(f_rows).epsilon(1e-4));
  // Warm start from the answer: converges at once.
  recon::SolveReport warm;
  recon::solve_nnls_fista(op, yv, o, &warm, &fista);
  CHECK(warm.iterations <= whole.iterations / 10 + 2);
  // The same solver on the explicit sparse operator gives the same objective.
  recon::SparseOperator sparse(recon::aligned_as_sparse(phi, rows), m);
  recon::SolveReport s;
  recon::solve_nnls_fista(sparse, yv, o, &s);
  CHECK(s.objective == doctest::Approx(f_rows).epsilon(1e-4));
}
