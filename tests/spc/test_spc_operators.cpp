// The SPC operators and image transforms: adjoint dot-product tests for each, the FWHT operator
// against a dense matrix built here from the Sylvester formula, orthonormality of Haar and DCT,
// the parallel FWHT against nn::fwht (1 and 2 threads), CDF 9/7 against the published filters.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <Eigen/SVD>

#include <bit>
#include <cmath>

#include "core/errors.hpp"
#include "core/random.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"
#include "spc/cdf97_wavelet.hpp"
#include "spc/dct_2d.hpp"
#include "spc/dense_pattern_operator.hpp"
#include "spc/fwht_parallel.hpp"
#include "spc/haar_wavelet.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/image_gradient.hpp"
#include "spc/spc_problem.hpp"

using namespace hcsl;
using namespace hcsl::spc;

namespace {

Eigen::VectorXd random_vector(Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = rng.uniform(-1.0, 1.0);
  return v;
}

// <A x, y> = <x, A^T y> for random x, y: relative difference.
template <typename Apply, typename Adjoint>
double adjoint_mismatch(Eigen::Index n, Eigen::Index m, Apply apply, Adjoint adjoint) {
  const Eigen::VectorXd x = random_vector(n, 11), y = random_vector(m, 12);
  Eigen::VectorXd ax, aty;
  apply(x, ax);
  adjoint(y, aty);
  const double lhs = ax.dot(y), rhs = x.dot(aty);
  return std::abs(lhs - rhs) / std::max(std::abs(lhs), 1e-300);
}

}  // namespace

TEST_CASE("spc: every operator and transform passes the adjoint dot-product test") {
  const Eigen::MatrixXd p =
      Eigen::MatrixXd::NullaryExpr(30, 64, [](Eigen::Index i, Eigen::Index j) {
        return std::sin(1.0 + 3.0 * static_cast<double>(i) + 7.0 * static_cast<double>(j));
      });
  DensePatternOperator dense(p);
  CHECK(adjoint_mismatch(
            64, 30, [&](auto& x, auto& y) { dense.apply(x, y); },
            [&](auto& y, auto& x) { dense.adjoint(y, x); }) < 1e-13);
  nn::MeasurementSpec spec;
  spec.pixels = 64;
  spec.measurements = 20;
  spec.seed = 5;
  nn::Measurement m(spec);
  for (auto w : {HadamardWeights::kPlusMinusOne, HadamardWeights::kZeroOne}) {
    HadamardPatternOperator h(m.column_permutation(), m.rows(), w);
    CHECK(adjoint_mismatch(
              64, 20, [&](auto& x, auto& y) { h.apply(x, y); },
              [&](auto& y, auto& x) { h.adjoint(y, x); }) < 1e-13);
  }
  ImageGradient g(8, 6);
  CHECK(adjoint_mismatch(
            48, 96, [&](auto& x, auto& y) { g.apply(x, y); },
            [&](auto& y, auto& x) { g.adjoint(y, x); }) < 1e-13);
  HaarWavelet haar(8, 4);
  CHECK(haar.levels() == 2);
  CHECK(adjoint_mismatch(
            32, 32, [&](auto& x, auto& y) { haar.apply(x, y); },
            [&](auto& y, auto& x) { haar.adjoint(y, x); }) < 1e-13);
  Dct2d dct(8, 4);
  CHECK(adjoint_mismatch(
            32, 32, [&](auto& x, auto& y) { dct.apply(x, y); },
            [&](auto& y, auto& x) { dct.adjoint(y, x); }) < 1e-13);
}

TEST_CASE("spc: the FWHT pattern operator equals the dense Sylvester-Hadamard rows it stands for") {
  const int n = 64;
  nn::MeasurementSpec spec;
  spec.pixels = n;
  spec.measurements = 25;
  spec.seed = 3;
  spec.exclude_dc = false;
  nn::Measurement m(spec);
  // the capture's patterns are column-major 8 x 8: compose the map as build_spc_problem does
  std::vector<std::int64_t> map(n);
  for (int i = 0; i < n; ++i)
    map[i] = row_major_index(m.column_permutation()[i], PixelOrder::kColumnMajor, 8, 8);
  HadamardPatternOperator pm(map, m.rows(), HadamardWeights::kPlusMinusOne);
  HadamardPatternOperator zo(map, m.rows(), HadamardWeights::kZeroOne);
  // dense: pattern k at capture pixel j_o = perm[i] has weight H(r_k, i) = (-1)^popcount(r_k & i)
  Eigen::MatrixXd h(25, n);
  for (int k = 0; k < 25; ++k)
    for (int i = 0; i < n; ++i)
      h(k, map[i]) = std::popcount(static_cast<unsigned>(m.rows()[k] & i)) % 2 ? -1.0 : 1.0;
  const Eigen::VectorXd x = random_vector(n, 4);
  Eigen::VectorXd y;
  pm.apply(x, y);
  CHECK((y - h * x).cwiseAbs().maxCoeff() < 1e-12);
  zo.apply(x, y);
  CHECK((y - 0.5 * (h.array() + 1.0).matrix() * x).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(
      (zo.gram_diagonal() - (0.5 * (h.array() + 1.0)).matrix().colwise().squaredNorm().transpose())
          .cwiseAbs()
          .maxCoeff() < 1e-12);
  CHECK(pm.norm_estimate() == doctest::Approx(8.0));
}

TEST_CASE("spc: Haar and DCT are orthonormal and the DCT of a constant is its DC term") {
  const Eigen::VectorXd x = random_vector(16 * 8, 9);
  HaarWavelet haar(16, 8);
  Dct2d dct(16, 8);
  Eigen::VectorXd c, back;
  for (const ImageTransform* t : std::vector<const ImageTransform*>{&haar, &dct}) {
    t->apply(x, c);
    CHECK(c.norm() == doctest::Approx(x.norm()).epsilon(1e-13));
    t->adjoint(c, back);
    CHECK((back - x).cwiseAbs().maxCoeff() < 1e-13);
  }
  dct.apply(Eigen::VectorXd::Constant(128, 2.0), c);
  CHECK(c[0] == doctest::Approx(2.0 * std::sqrt(128.0)));
  CHECK(c.tail(127).cwiseAbs().maxCoeff() < 1e-12);
  haar.apply(Eigen::VectorXd::Constant(128, 2.0), c);
  const Eigen::VectorXd w = haar.group_weights();
  for (Eigen::Index i = 0; i < c.size(); ++i)
    if (w[i] > 0.0) CHECK(std::abs(c[i]) < 1e-12);  // only the unpenalised block is non-zero
}

TEST_CASE("spc: total variation of a step image is the step height times its length") {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(10 * 6);
  for (int r = 0; r < 6; ++r)
    for (int q = 5; q < 10; ++q) x[r * 10 + q] = 3.0;
  CHECK(total_variation(x, 10, 6) == doctest::Approx(3.0 * 6));
}

TEST_CASE("spc: the parallel FWHT equals nn::fwht bit for bit, with 1 and 2 threads") {
  const std::size_t n = kFwhtParallelMin;  // the smallest length on the threaded path
  const Eigen::VectorXd x = random_vector(static_cast<Eigen::Index>(n), 21);
  std::vector<double> ref(x.data(), x.data() + n), one = ref, two = ref;
  nn::fwht(ref.data(), n);
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    fwht_parallel(one.data(), n);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    fwht_parallel(two.data(), n);
  }
  CHECK(one == ref);
  CHECK(two == ref);
  // and H x by its definition at a few rows: (H x)_i = sum_j (-1)^popcount(i & j) x_j
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{12345}, n - 1}) {  // O(n) each
    double h = 0.0;
    for (std::size_t j = 0; j < n; ++j)
      h += (std::popcount(i & j) % 2 ? -1.0 : 1.0) * x[static_cast<Eigen::Index>(j)];
    CHECK(two[i] == doctest::Approx(h).epsilon(1e-12));
  }
  std::vector<double> bad(3 * 4096);
  CHECK_THROWS_AS(fwht_parallel(bad.data(), bad.size()), ValueError);
}

namespace {

// One level of the CDF 9/7 analysis by direct convolution with the published filter taps
// (FBI WSQ / JPEG 2000, lowpass DC gain sqrt 2) and whole-sample symmetric extension; written
// independently of the lifting in spc/cdf97_wavelet.cpp.
std::vector<double> cdf97_by_convolution(const std::vector<double>& x) {
  const double lo[5] = {0.85269867900940344, 0.37740285561265380, -0.11062440441842342,
                        -0.02384946501938000, 0.03782845550699546};
  const double hi[4] = {0.78848561640566439, -0.41809227322221221, -0.04068941760955844,
                        0.06453888262893845};
  const int n = static_cast<int>(x.size()), m = n / 2;
  auto at = [&](int k) {
    while (k < 0 || k >= n) k = k < 0 ? -k : 2 * (n - 1) - k;
    return x[static_cast<std::size_t>(k)];
  };
  std::vector<double> out(x.size());
  for (int i = 0; i < m; ++i) {
    double s = lo[0] * at(2 * i), d = hi[0] * at(2 * i + 1);
    for (int k = 1; k <= 4; ++k) s += lo[k] * (at(2 * i - k) + at(2 * i + k));
    for (int k = 1; k <= 3; ++k) d += hi[k] * (at(2 * i + 1 - k) + at(2 * i + 1 + k));
    out[static_cast<std::size_t>(i)] = s;
    out[static_cast<std::size_t>(m + i)] = d;
  }
  return out;
}

}  // namespace

TEST_CASE("spc: one CDF 9/7 level equals the published 9/7 filters applied by convolution") {
  const int w = 16, h = 12;
  const Eigen::VectorXd x = random_vector(w * h, 31);
  Cdf97Wavelet one(w, h, 1);
  REQUIRE(one.levels() == 1);
  Eigen::VectorXd c;
  one.apply(x, c);
  // reference: rows by convolution, then columns
  std::vector<double> img(x.data(), x.data() + x.size());
  for (int r = 0; r < h; ++r) {
    std::vector<double> line(img.begin() + r * w, img.begin() + (r + 1) * w);
    line = cdf97_by_convolution(line);
    std::copy(line.begin(), line.end(), img.begin() + r * w);
  }
  for (int q = 0; q < w; ++q) {
    std::vector<double> line(h);
    for (int r = 0; r < h; ++r) line[r] = img[r * w + q];
    line = cdf97_by_convolution(line);
    for (int r = 0; r < h; ++r) img[r * w + q] = line[r];
  }
  double worst = 0.0;
  for (int i = 0; i < w * h; ++i) worst = std::max(worst, std::abs(c[i] - img[i]));
  CHECK(worst < 1e-11);  // the published taps carry ~14 digits
  // the lowpass of a constant line is sqrt(2) times it, its highpass 0
  Cdf97Wavelet line(8, 2, 1);
  line.apply(Eigen::VectorXd::Constant(16, 1.0), c);
  CHECK(c[0] == doctest::Approx(2.0));  // sqrt 2 by rows, sqrt 2 by columns
  CHECK(c.segment(4, 4).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("spc: CDF 9/7 reconstructs perfectly, passes the adjoint test and bounds its norm") {
  const int w = 32, h = 16;
  const Eigen::VectorXd x = random_vector(w * h, 41);
  Cdf97Wavelet t(w, h);
  CHECK(t.levels() == 2);  // 32 x 16 -> 16 x 8 -> 8 x 4 (the coarsest side stays >= 4)
  Eigen::VectorXd c, back;
  t.apply(x, c);
  t.inverse(c, back);
  CHECK((back - x).cwiseAbs().maxCoeff() < 1e-12);
  CHECK(adjoint_mismatch(
            w * h, w * h, [&](auto& a, auto& b) { t.apply(a, b); },
            [&](auto& b, auto& a) { t.adjoint(b, a); }) < 1e-13);
  // ||W||_2 from the dense matrix built column by column (a second method): the bound holds
  // and is tight to the 2 % margin
  Eigen::MatrixXd dense(w * h, w * h);
  for (int j = 0; j < w * h; ++j) {
    t.apply(Eigen::VectorXd::Unit(w * h, j), c);
    dense.col(j) = c;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
  const double norm = svd.singularValues()[0];
  CHECK(t.norm_bound() >= norm);
  CHECK(t.norm_bound() <= 1.03 * norm);
  // biorthogonal, not orthonormal: the transpose is not the inverse
  CHECK(
      (dense.transpose() * dense - Eigen::MatrixXd::Identity(w * h, w * h)).cwiseAbs().maxCoeff() >
      0.01);
  const Eigen::VectorXd wts = t.group_weights();
  CHECK(wts.sum() == doctest::Approx(w * h - (w / 4) * (h / 4)));
}
