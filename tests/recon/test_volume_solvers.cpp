// The whole-volume solvers over a measurement operator (recon/volume_l1.hpp,
// recon/volume_tv.hpp): on aligned problems they agree with the per-row solvers (a second,
// independent method: the active-set/LP nonneg L1 of recon/nonneg_l1.hpp and the ADMM 3-D TV of
// recon/tv.hpp); the noisy L1 meets its discrepancy radius; the adjoint dot-product test for
// the column-scaled operator and the TV gradient; degenerate inputs stay finite.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "optics/stripe_codes.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/operator.hpp"
#include "recon/tv.hpp"
#include "recon/volume_l1.hpp"
#include "recon/volume_tv.hpp"
#include "tests/recon/volume_fixtures.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;

using hcsl::test::flat;
using hcsl::test::sparse_rows;

TEST_CASE("volume solvers: noise-free whole-volume L1 agrees with the per-row LP solver") {
  std::mt19937 rng(41);
  const int nx = 32, rows = 24, M = 24;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(M, nx, 0.5, 7), nx);
  const Matrix x_true = sparse_rows(nx, rows, 3, rng);
  const Matrix y = phi * x_true;
  recon::SolveOptions o;
  o.tolerance = 1e-10;
  o.max_iterations = 20000;
  recon::SolveReport per_row, whole;
  const Matrix x_rows = recon::solve_nonneg_l1(phi, y, o, &per_row);
  const recon::AlignedOperator a(phi, rows);
  const Vector x = recon::solve_nonneg_l1_volume(a, flat(y), o, &whole);
  const double objective_rows = x_rows.sum(), objective_whole = x.sum();
  MESSAGE("per-row objective " << objective_rows << ", whole-volume " << objective_whole << " ("
                               << whole.iterations << " iterations, " << whole.stop_reason << ")");
  CHECK(std::abs(objective_whole - objective_rows) <= 1e-4 * objective_rows);
  CHECK((x - flat(x_rows)).norm() <= 1e-4 * x_rows.norm());
  CHECK(whole.solver == "nonneg-l1-fista");
  CHECK(whole.stopping_measure <= o.tolerance);
  CHECK((x.array() >= 0.0).all());
}

TEST_CASE("volume solvers: noisy whole-volume L1 puts the residual on the noise radius") {
  std::mt19937 rng(42);
  const int nx = 32, rows = 30, M = 24;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(M, nx, 0.5, 8), nx);
  const Matrix x_true = sparse_rows(nx, rows, 3, rng);
  Matrix y = phi * x_true;
  const double sigma = 0.02;
  std::normal_distribution<double> noise(0.0, sigma);
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
  recon::SolveOptions o;
  o.epsilon = sigma * std::sqrt(static_cast<double>(M));
  const recon::AlignedOperator a(phi, rows);
  recon::SolveReport report;
  const Vector x = recon::solve_nonneg_l1_volume(a, flat(y), o, &report);
  Vector ax;
  a.apply(x, ax);
  const double rho = o.epsilon * std::sqrt(static_cast<double>(rows));
  const double residual = (ax - flat(y)).norm();
  MESSAGE("residual " << residual << " against rho " << rho << ", lambda " << report.lambda
                      << ", error " << (x - flat(x_true)).norm() / x_true.norm());
  CHECK(residual <= rho * (1.0 + 1e-9));
  CHECK(residual >= 0.9 * rho);
  CHECK(report.stop_reason.find("discrepancy") != std::string::npos);
  // The L1 prior beats the unregularised fit, which the noise corrupts.
  CHECK((x - flat(x_true)).norm() <= 0.2 * x_true.norm());
}

TEST_CASE("volume solvers: whole-volume anisotropic TV agrees with the ADMM 3-D TV") {
  std::mt19937 rng(43);
  const int nx = 12, ny = 6, nz = 5, M = 8;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(M, nx, 0.5, 9), nx);
  Matrix x_true = Matrix::Zero(nx, ny * nz);
  for (int r = 0; r < ny * nz; ++r)
    for (int i = 3; i < 7; ++i) x_true(i, r) = 1.0;
  Matrix y = phi * x_true;
  std::normal_distribution<double> noise(0.0, 0.05);
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
  recon::SolveOptions o;
  o.tv_weight = 0.3;
  o.tolerance = 1e-9;
  o.max_iterations = 20000;
  recon::SolveReport admm, pdhg;
  const Matrix x_admm = recon::solve_tv3d(phi, y, ny, nz, o, &admm);
  const recon::AlignedOperator a(phi, ny * nz);
  o.tolerance = 1e-7;
  const Vector x =
      recon::solve_tv_volume(a, flat(y), {nx, ny, nz}, recon::TvNorm::kAnisotropic, o, &pdhg);
  auto objective = [&](const Vector& v) {
    Vector av;
    a.apply(v, av);
    return 0.5 * (av - flat(y)).squaredNorm() +
           o.tv_weight * recon::total_variation(v, {nx, ny, nz}, recon::TvNorm::kAnisotropic);
  };
  const double f_admm = objective(flat(x_admm)), f_pdhg = objective(x);
  MESSAGE("ADMM objective " << f_admm << " (" << admm.iterations << " iterations), PDHG " << f_pdhg
                            << " (" << pdhg.iterations << " iterations, measure "
                            << pdhg.stopping_measure << ")");
  CHECK(std::abs(f_pdhg - f_admm) <= 1e-4 * f_admm);
  CHECK(std::abs(pdhg.objective - f_pdhg) <= 1e-12 * f_pdhg);
  CHECK((x.array() >= 0.0).all());
}

TEST_CASE("volume solvers: isotropic TV of a known field and its gradient's adjoint") {
  // TV of the linear ramp x = i + 2 j + 2 k: every voxel off the last slices has the gradient
  // (1, 2, 2), norm 3; along the last slice of an axis that component is 0.
  const int nx = 4, ny = 3, nz = 2;
  Vector x(nx * ny * nz);
  double expected = 0.0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        x[i + nx * (j + ny * k)] = i + 2.0 * j + 2.0 * k;
        const double a = i + 1 < nx ? 1.0 : 0.0, b = j + 1 < ny ? 2.0 : 0.0,
                     c = k + 1 < nz ? 2.0 : 0.0;
        expected += std::sqrt(a * a + b * b + c * c);
      }
  CHECK(recon::total_variation(x, {nx, ny, nz}, recon::TvNorm::kIsotropic) ==
        doctest::Approx(expected).epsilon(1e-14));
  // Column scaling: <A D x, y> = <x, D A^T y>.
  std::mt19937 rng(44);
  std::normal_distribution<double> g;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(6, 8, 0.5, 3), 8);
  const recon::AlignedOperator a(phi, 5);
  const Vector d = recon::unit_column_scaling(a);
  const recon::ColumnScaledOperator b(a, d);
  CHECK(b.nonnegative());
  Vector u(b.voxels()), v(b.measurements()), bu, btv;
  for (Eigen::Index i = 0; i < u.size(); ++i) u[i] = g(rng);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = g(rng);
  b.apply(u, bu);
  b.adjoint(v, btv);
  CHECK(std::abs(bu.dot(v) - u.dot(btv)) <= 1e-12 * std::abs(bu.dot(v)));
  const Vector diag = b.gram_diagonal();
  for (Eigen::Index i = 0; i < diag.size(); ++i)
    CHECK(diag[i] == doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("volume solvers: zero data and an operator with unseen voxels stay finite") {
  Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(6, 8, 0.5, 5), 8);
  phi.col(3).setZero();  // a voxel no measurement sees
  const recon::AlignedOperator a(phi, 4);
  recon::SolveOptions o;
  const Vector zero = Vector::Zero(a.measurements());
  recon::SolveReport report;
  const Vector x = recon::solve_nonneg_l1_volume(a, zero, o, &report);
  CHECK(x.allFinite());
  CHECK(x.norm() == 0.0);
  Vector y(a.measurements());
  y.setConstant(1.0);
  const Vector x1 = recon::solve_nonneg_l1_volume(a, y, o, &report);
  CHECK(x1.allFinite());
  for (int r = 0; r < 4; ++r) CHECK(x1[3 + 8 * r] == 0.0);
  const Vector t = recon::solve_tv_volume(a, y, {8, 2, 2}, recon::TvNorm::kIsotropic, o, &report);
  CHECK(t.allFinite());
  CHECK_THROWS_AS(recon::solve_tv_volume(a, y, {8, 2, 3}, recon::TvNorm::kIsotropic, o),
                  hcsl::ValueError);
}
