// FWHT against the explicit Sylvester-Hadamard matrix, and the measurement operator's
// properties: orthonormal rows, the 0/1 and complementary forms, seeded permutations, errors.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <set>

#include "core/errors.hpp"
#include "core/hash.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"

using namespace hcsl::nn;

namespace {

// Sylvester construction, built independently: H_1 = [1], H_2n = [[H, H], [H, -H]].
Eigen::MatrixXd sylvester(int n) {
  Eigen::MatrixXd h(1, 1);
  h(0, 0) = 1.0;
  while (h.rows() < n) {
    Eigen::Index k = h.rows();
    Eigen::MatrixXd next(2 * k, 2 * k);
    next << h, h, h, -h;
    h = next;
  }
  return h;
}

// The measurement matrix built column by column from unit images (apply on e_j).
Eigen::MatrixXd operator_matrix(const Measurement& op) {
  Eigen::MatrixXd phi(op.m(), op.pixels());
  std::vector<double> work;
  std::vector<float> e(static_cast<std::size_t>(op.pixels()), 0.0f);
  for (std::int64_t j = 0; j < op.pixels(); ++j) {
    e[static_cast<std::size_t>(j)] = 1.0f;
    op.apply(e.data(), phi.col(j).data(), work);
    e[static_cast<std::size_t>(j)] = 0.0f;
  }
  return phi;
}

}  // namespace

TEST_CASE("nn.measure: fwht equals the explicit Hadamard matrix product for N = 2..4096") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 2; n <= 4096; n *= 2) {
    Eigen::MatrixXd h = sylvester(n);
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x(i) = u(rng);
    Eigen::VectorXd expected = h * x;
    Eigen::VectorXd got = x;
    fwht(got.data(), static_cast<std::size_t>(n));
    CAPTURE(n);
    CHECK((got - expected).cwiseAbs().maxCoeff() <=
          1e-12 * std::sqrt(n) * expected.cwiseAbs().maxCoeff());
    // float version, same ordering
    std::vector<float> xf(x.data(), x.data() + n);
    fwht(xf.data(), static_cast<std::size_t>(n));
    double err = 0.0;
    for (int i = 0; i < n; ++i)
      err = std::max(err, std::abs(xf[static_cast<std::size_t>(i)] - expected(i)));
    CHECK(err <= 1e-5 * std::sqrt(n) * expected.cwiseAbs().maxCoeff());
  }
}

TEST_CASE(
    "nn.measure: fwht of a large length is its own inverse up to N, and rejects non-powers of "
    "two") {
  const std::size_t n = 65536 * 4;
  std::vector<double> x(n), y;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& v : x) v = u(rng);
  y = x;
  fwht(y.data(), n);
  fwht(y.data(), n);  // H H = N I
  double err = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    err = std::max(err, std::abs(y[i] / static_cast<double>(n) - x[i]));
  CHECK(err < 1e-12);
  std::vector<double> bad(12);
  CHECK_THROWS_AS(fwht(bad.data(), 12), hcsl::ValueError);
}

TEST_CASE(
    "nn.measure: measurement rows are orthonormal and are rows of the permuted Hadamard matrix") {
  for (bool dc : {true, false}) {
    MeasurementSpec s;
    s.pixels = 256;
    s.measurements = 100;
    s.seed = 11;
    s.exclude_dc = dc;
    Measurement op(s);
    Eigen::MatrixXd phi = operator_matrix(op);
    Eigen::MatrixXd gram = phi * phi.transpose();
    CHECK((gram - Eigen::MatrixXd::Identity(100, 100)).cwiseAbs().maxCoeff() < 1e-12);
    // Phi = R H P_c / sqrt(N), checked entry by entry against the Sylvester matrix.
    Eigen::MatrixXd h = sylvester(256) / 16.0;
    Eigen::MatrixXd expected(100, 256);
    for (int k = 0; k < 100; ++k)
      for (int i = 0; i < 256; ++i) expected(k, op.column_permutation()[i]) = h(op.rows()[k], i);
    CHECK((phi - expected).cwiseAbs().maxCoeff() < 1e-12);
    std::set<std::int64_t> rows(op.rows().begin(), op.rows().end());
    CHECK(rows.size() == 100);
    CHECK((rows.count(0) == 0) == dc);  // DC row excluded only when asked
  }
}

TEST_CASE("nn.measure: binary (0/1 DMD) and complementary forms match their formulas") {
  MeasurementSpec s;
  s.pixels = 64;
  s.measurements = 20;
  s.seed = 5;
  Measurement had(s);
  s.kind = MeasurementKind::binary;
  Measurement bin(s);
  s.kind = MeasurementKind::complementary;
  Measurement comp(s);
  Eigen::MatrixXd h = sylvester(64);
  Eigen::MatrixXd b = (h.array() + 1.0) / 2.0;  // B = (H + 1) / 2
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 10.0f);
  std::vector<float> x(64);
  for (auto& v : x) v = u(rng);
  Eigen::VectorXd xp(64);  // P_c x
  for (int i = 0; i < 64; ++i) xp(i) = x[static_cast<std::size_t>(had.column_permutation()[i])];
  std::vector<double> yb(20), yc(20), yh(20), work;
  bin.apply(x.data(), yb.data(), work);
  comp.apply(x.data(), yc.data(), work);
  had.apply(x.data(), yh.data(), work);
  for (int k = 0; k < 20; ++k) {
    auto r = had.rows()[k];
    double expected_b = b.row(r).dot(xp) / 8.0;
    double expected_c = (b.row(r).dot(xp) - (1.0 - b.row(r).array()).matrix().dot(xp)) / 8.0;
    CHECK(yb[k] == doctest::Approx(expected_b).epsilon(1e-12));
    CHECK(yc[k] == doctest::Approx(expected_c).epsilon(1e-12));
    CHECK(yc[k] == doctest::Approx(h.row(r).dot(xp) / 8.0).epsilon(1e-12));
    CHECK(yh[k] == doctest::Approx(yc[k]).epsilon(1e-12));
  }
}

TEST_CASE("nn.measure: permutations are seeded and reproducible, other seeds differ") {
  MeasurementSpec s;
  s.pixels = 4096;
  s.measurements = 410;
  s.seed = 123;
  Measurement a(s), b(s);
  CHECK(a.column_permutation() == b.column_permutation());
  CHECK(a.rows() == b.rows());
  CHECK(a.fingerprint() == b.fingerprint());
  s.seed = 124;
  Measurement c(s);
  CHECK(a.column_permutation() != c.column_permutation());
  CHECK(a.rows() != c.rows());
  CHECK(a.fingerprint() != c.fingerprint());
  // a true permutation
  std::set<std::int64_t> cols(a.column_permutation().begin(), a.column_permutation().end());
  CHECK(cols.size() == 4096);
  CHECK(*cols.begin() == 0);
  CHECK(*cols.rbegin() == 4095);
  // Pinned values: the generator is ours (core/random.hpp: SplitMix64 + our Fisher-Yates, no std
  // distribution), so saved models stay valid on every platform; a change here breaks existing
  // models. The values were computed independently by a Python transcription of SplitMix64,
  // mix_seed and the Fisher-Yates of Rng::permutation.
  CHECK(a.column_permutation()[0] == 2383);
  CHECK(a.column_permutation()[1] == 2745);
  CHECK(a.column_permutation()[2] == 2014);
  CHECK(a.rows()[0] == 2891);
  CHECK(a.rows()[1] == 239);
  CHECK(a.rows()[2] == 1359);
  CHECK(hcsl::hex64(a.fingerprint()) == "6ae0edabca4d5785");
}

TEST_CASE(
    "nn.measure: measure() gives the same result for any thread count and per-sample noise at the "
    "SNR") {
  MeasurementSpec s;
  s.pixels = 1024;
  s.measurements = 1023;
  s.seed = 9;
  Measurement op(s);
  Eigen::MatrixXf images = Eigen::MatrixXf::Random(1024, 40).array() + 1.0f;
  NoiseOptions noise;
  noise.snr_db = 10.0;
  noise.seed = 77;
  Eigen::MatrixXd clean = op.measure(images);
  Eigen::MatrixXd noisy = op.measure(images, noise);
  Eigen::MatrixXd again;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    again = op.measure(images, noise);
  }
  CHECK((noisy - again).cwiseAbs().maxCoeff() == 0.0);
  // Image-domain SNR: |noise|^2 / N ~ mean(x^2) / 10 (rows orthonormal, 1023 of 1024 rows kept)
  double signal = 0.0, err = 0.0;
  for (Eigen::Index j = 0; j < 40; ++j) signal += images.col(j).cast<double>().squaredNorm();
  err = (noisy - clean).squaredNorm();
  double snr_measured = 10.0 * std::log10(signal / (err * 1024.0 / 1023.0));
  CHECK(snr_measured == doctest::Approx(10.0).epsilon(0.01));
  noise.domain = NoiseDomain::detector;
  noise.snr_db = 20.0;
  Eigen::MatrixXd det = op.measure(images, noise);
  double snr_det = 10.0 * std::log10(clean.squaredNorm() / (det - clean).squaredNorm());
  CHECK(snr_det == doctest::Approx(20.0).epsilon(0.01));
}

TEST_CASE("nn.measure: measurement errors: non-power-of-two without padding, M > N, M < 1") {
  MeasurementSpec s;
  s.pixels = 3600;
  s.measurements = 10;
  CHECK_THROWS_WITH_AS(Measurement{s}, doctest::Contains("not a power of two"), hcsl::ValueError);
  s.zero_pad = true;
  Measurement padded(s);
  CHECK(padded.n() == 4096);
  Eigen::MatrixXf img = Eigen::MatrixXf::Ones(3600, 1);
  Eigen::MatrixXd y = padded.measure(img);
  CHECK(y.rows() == 10);
  s.pixels = 64;
  s.zero_pad = false;
  s.measurements = 64;  // DC excluded: at most 63
  CHECK_THROWS_WITH_AS(Measurement{s}, doctest::Contains("exceed"), hcsl::ValueError);
  s.exclude_dc = false;
  CHECK_NOTHROW(Measurement{s});
  s.measurements = 0;
  CHECK_THROWS_WITH_AS(Measurement{s}, doctest::Contains("at least 1"), hcsl::ValueError);
}
