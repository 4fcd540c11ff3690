// The fast path of the whole-volume nonneg L1 on a light-transport operator: the column
// restriction of the operator (recon/light_transport.hpp) against the full operator's columns,
// the code whitening (recon/code_whitening.hpp) against its closed form, and the working-set
// solver (recon/volume_l1.hpp) against the full-volume solver before working sets on the same
// problem, noise-free and noisy.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "core/errors.hpp"
#include "recon/code_whitening.hpp"
#include "recon/light_transport.hpp"
#include "recon/volume_l1.hpp"
#include "tests/recon/small_perspective_rig.hpp"
#include "tests/recon/volume_fixtures.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;

using hcsl::test::bernoulli_codes;

namespace {

Matrix as_matrix(const std::vector<std::vector<std::uint8_t>>& codes) {
  Matrix k(static_cast<Eigen::Index>(codes.size()), static_cast<Eigen::Index>(codes[0].size()));
  for (Eigen::Index m = 0; m < k.rows(); ++m)
    for (Eigen::Index s = 0; s < k.cols(); ++s) k(m, s) = codes[m][s];
  return k;
}

}  // namespace

TEST_CASE("light transport: the restricted operator is the full operator on those columns") {
  std::mt19937 rng(21);
  const auto codes = bernoulli_codes(9, 16, rng);
  const recon::LightTransportOperator a(recon::LightTransport::build(test::small_perspective_rig()),
                                        codes);
  std::vector<std::uint32_t> columns;
  std::bernoulli_distribution keep(0.3);
  for (Eigen::Index v = 0; v < a.voxels(); ++v)
    if (keep(rng)) columns.push_back(static_cast<std::uint32_t>(v));
  REQUIRE(columns.size() > 50);
  const auto r = a.restricted(columns);
  REQUIRE(r->voxels() == static_cast<Eigen::Index>(columns.size()));
  REQUIRE(r->measurements() == a.measurements());
  std::normal_distribution<double> g;
  Vector xw(r->voxels()), full = Vector::Zero(a.voxels()), y(a.measurements());
  for (Eigen::Index k = 0; k < xw.size(); ++k) full[columns[k]] = xw[k] = g(rng);
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = g(rng);
  Vector ar, af, atr, atf;
  r->apply(xw, ar);
  a.apply(full, af);
  r->adjoint(y, atr);
  a.adjoint(y, atf);
  CHECK((ar - af).norm() <= 1e-12 * af.norm());
  const Vector gram = a.gram_diagonal(), gram_r = r->gram_diagonal();
  double worst = 0.0, worst_gram = 0.0;
  for (Eigen::Index k = 0; k < xw.size(); ++k) {
    worst = std::max(worst, std::abs(atr[k] - atf[columns[k]]));
    worst_gram = std::max(worst_gram, std::abs(gram_r[k] - gram[columns[k]]) / gram[columns[k]]);
  }
  CHECK(worst <= 1e-12 * atf.cwiseAbs().maxCoeff());
  CHECK(worst_gram <= 1e-12);
  // The generic restriction (gather and scatter through the full operator) agrees too.
  const auto generic = a.recon::MeasurementOperator::restricted(columns);
  Vector ag;
  generic->apply(xw, ag);
  CHECK((ag - af).norm() <= 1e-12 * af.norm());
  CHECK_THROWS_AS(a.restricted({3, 2}), hcsl::ValueError);
}

TEST_CASE("code whitening: whitened codes have unit gain on the row space of the codes") {
  std::mt19937 rng(5);
  const Matrix k = as_matrix(bernoulli_codes(12, 20, rng));
  const recon::CodeWhitening full = recon::code_whitening(k, recon::CodeWhiteningMode::full);
  CHECK(full.rank == 12);
  // (W K)(W K)^T = I: the closed form of W = (K K^T)^(-1/2).
  const Matrix wk = full.w * k;
  CHECK((wk * wk.transpose() - Matrix::Identity(12, 12)).norm() <= 1e-10);
  // The noise gain is sqrt(tr((K K^T)^-1) / M).
  CHECK(full.noise_gain ==
        doctest::Approx(std::sqrt((k * k.transpose()).inverse().trace() / 12.0)).epsilon(1e-10));
  // Duplicate codes: rank M - 1, W K K^T W the projector (eigenvalues 0 and 1).
  Matrix dup = k;
  dup.row(11) = dup.row(0);
  const recon::CodeWhitening pinv = recon::code_whitening(dup, recon::CodeWhiteningMode::full);
  CHECK(pinv.rank == 11);
  const Matrix p = (pinv.w * dup) * (pinv.w * dup).transpose();
  CHECK((p * p - p).norm() <= 1e-9);
  CHECK(p.trace() == doctest::Approx(11.0).epsilon(1e-9));
  // mean: the largest eigenvalue of K K^T deflated to the second, the others kept.
  const recon::CodeWhitening mean = recon::code_whitening(k, recon::CodeWhiteningMode::mean);
  const Eigen::SelfAdjointEigenSolver<Matrix> before(k * k.transpose());
  const Eigen::SelfAdjointEigenSolver<Matrix> after((mean.w * k) * (mean.w * k).transpose());
  CHECK(after.eigenvalues()[11] == doctest::Approx(before.eigenvalues()[10]).epsilon(1e-9));
  CHECK(after.eigenvalues()[0] == doctest::Approx(before.eigenvalues()[0]).epsilon(1e-9));
  CHECK(recon::code_whitening(k, recon::CodeWhiteningMode::none).w == Matrix::Identity(12, 12));
  CHECK(recon::code_whitening_mode_from_string("mean") == recon::CodeWhiteningMode::mean);
  CHECK_THROWS_AS(recon::code_whitening_mode_from_string("partial"), hcsl::ValueError);
}

TEST_CASE("volume solvers: working-set L1 reaches the full-volume solution on a perspective rig") {
  // A sparse non-negative truth (two slabs) on the small perspective rig, noise-free and with
  // white noise: the working-set solver with its relaxed noise-free stage gaps against the
  // full-volume solver before working sets (stage gaps 1e-3) on the same data.
  std::mt19937 rng(9);
  const auto codes = bernoulli_codes(12, 16, rng);
  const recon::LightTransportOperator a(recon::LightTransport::build(test::small_perspective_rig()),
                                        codes);
  Vector x_true = Vector::Zero(a.voxels());
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i : {3, 8}) x_true[i + 12 * (j + 10 * k)] = 0.05 + 0.01 * ((i + j + k) % 3);
  Vector y;
  a.apply(x_true, y);
  recon::SolveOptions o;
  o.max_iterations = 20000;
  for (const bool noisy : {false, true}) {
    CAPTURE(noisy);
    Vector data = y;
    if (noisy) {
      std::normal_distribution<double> g(0.0, 0.002);
      for (Eigen::Index i = 0; i < data.size(); ++i) data[i] += g(rng);
      o.epsilon = 0.002 * std::sqrt(12.0);
    }
    recon::SolveReport fast, legacy;
    const Vector x_fast = recon::solve_nonneg_l1_volume(a, data, o, &fast);
    const Vector x_legacy = recon::solve_nonneg_l1_volume(a, data, o, &legacy, nullptr, nullptr,
                                                          recon::VolumeL1Options::legacy());
    const double e_fast = (x_fast - x_true).norm() / x_true.norm(),
                 e_legacy = (x_legacy - x_true).norm() / x_true.norm();
    MESSAGE(std::string(noisy ? "noisy" : "noise-free")
            << ": working sets " << fast.iterations << " iterations, error " << e_fast << " ("
            << fast.stop_reason << "); legacy " << legacy.iterations << " iterations, error "
            << e_legacy);
    CHECK(fast.stop_reason.find("working sets") != std::string::npos);
    if (!noisy) {
      CHECK(fast.iterations < legacy.iterations);  // the relaxed stage gaps
      // Both debias onto the same support: the same eq. 11 optimum (here the truth).
      CHECK((x_fast - x_legacy).norm() <= 1e-4 * x_legacy.norm());
      CHECK(e_fast <= 1e-4);
    } else {
      // Same lambda rule and stage gaps: the same P_lambda optimum to the stage gap.
      CHECK(fast.iterations <= legacy.iterations);
      CHECK(std::abs(e_fast - e_legacy) <= 0.05 * e_legacy);
      CHECK(fast.lambda == doctest::Approx(legacy.lambda).epsilon(1e-6));
    }
  }
}

TEST_CASE("volume solvers: the working-set L1 is bit-identical on 1 and 2 threads") {
  std::mt19937 rng(17);
  const auto codes = bernoulli_codes(10, 16, rng);
  const recon::LightTransportOperator a(recon::LightTransport::build(test::small_perspective_rig()),
                                        codes);
  Vector x_true = Vector::Zero(a.voxels());
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j) x_true[5 + 12 * (j + 10 * k)] = 0.05;
  Vector y;
  a.apply(x_true, y);
  recon::SolveOptions o;
  o.max_iterations = 3000;
  auto run = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    recon::SolveReport r;
    const Vector x = recon::solve_nonneg_l1_volume(a, y, o, &r);
    return std::make_pair(x, r.iterations);
  };
  const auto one = run(1), two = run(2);
  CHECK(one.second == two.second);
  CHECK(one.first == two.first);
}
