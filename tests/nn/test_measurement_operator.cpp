// nn/measurement.hpp as an operator: the adjoint passes the dot-product test and equals the
// transpose of the matrix apply() builds; the detector readings give the features; and noise,
// now added by measure() (image domain) and by the SNR detector (nn/detector_model.hpp, detector
// domain), gives bit for bit what the earlier noise-inside-apply code gave (transcribed below).
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "core/random.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"

using namespace hcsl;
using namespace hcsl::nn;

namespace {

MeasurementSpec spec_of(MeasurementKind kind, std::int64_t pixels, bool pad, std::int64_t m) {
  MeasurementSpec s;
  s.pixels = pixels;
  s.measurements = m;
  s.seed = 17;
  s.zero_pad = pad;
  s.kind = kind;
  return s;
}

// The measurement with noise as nn/measurement.cpp computed it before the noise moved into the
// detector model (commit 2ef9997's Measurement::apply), transcribed.
void old_apply(const Measurement& op, const float* x, double* y, const NoiseOptions& noise,
               std::uint64_t sample_id) {
  const auto n = static_cast<std::size_t>(op.n());
  const std::int64_t pixels = op.pixels();
  std::vector<double> work(n);
  const bool any_noise = noise.enabled();
  std::optional<Rng> rng;
  if (any_noise) rng.emplace(noise.seed, 3, sample_id);
  auto noise_sigma = [](double ms, double snr) {
    return std::sqrt(ms / std::pow(10.0, snr / 10.0));
  };
  double sigma_image = 0.0;
  if (any_noise && noise.domain == NoiseDomain::image) {
    double ms = 0.0;
    for (std::int64_t i = 0; i < pixels; ++i) ms += static_cast<double>(x[i]) * x[i];
    sigma_image = noise_sigma(ms / static_cast<double>(pixels), noise.snr_db);
  }
  const auto& perm = op.column_permutation();
  std::vector<double> padded(n, 0.0);
  for (std::int64_t i = 0; i < pixels; ++i)
    padded[static_cast<std::size_t>(i)] =
        x[i] + (sigma_image > 0.0 ? sigma_image * rng->normal() : 0.0);
  for (std::size_t i = 0; i < n; ++i) work[i] = padded[static_cast<std::size_t>(perm[i])];
  double sum = 0.0;
  if (op.spec().kind != MeasurementKind::hadamard)
    for (std::size_t i = 0; i < n; ++i) sum += work[i];
  fwht(work.data(), n);
  const double scale = 1.0 / std::sqrt(static_cast<double>(n));
  const auto m = static_cast<std::size_t>(op.m());
  const auto& rows = op.rows();
  const bool detector = any_noise && noise.domain == NoiseDomain::detector;
  auto add = [&] {
    double ms = 0.0;
    for (std::size_t k = 0; k < m; ++k) ms += y[k] * y[k];
    const double sigma = noise_sigma(ms / static_cast<double>(m), noise.snr_db);
    for (std::size_t k = 0; k < m; ++k) y[k] += sigma * rng->normal();
  };
  switch (op.spec().kind) {
    case MeasurementKind::hadamard:
      for (std::size_t k = 0; k < m; ++k) y[k] = work[rows[k]] * scale;
      if (detector) add();
      break;
    case MeasurementKind::binary:
      for (std::size_t k = 0; k < m; ++k) y[k] = 0.5 * (work[rows[k]] + sum) * scale;
      if (detector) add();
      break;
    case MeasurementKind::complementary: {
      if (!detector) {
        for (std::size_t k = 0; k < m; ++k) y[k] = work[rows[k]] * scale;
        break;
      }
      std::vector<double> plus(m), minus(m);
      double ms = 0.0;
      for (std::size_t k = 0; k < m; ++k) {
        plus[k] = 0.5 * (work[rows[k]] + sum) * scale;
        minus[k] = sum * scale - plus[k];
        ms += plus[k] * plus[k] + minus[k] * minus[k];
      }
      const double sigma = noise_sigma(ms / static_cast<double>(2 * m), noise.snr_db);
      for (std::size_t k = 0; k < m; ++k) {
        const double a = plus[k] + sigma * rng->normal();
        const double b = minus[k] + sigma * rng->normal();
        y[k] = a - b;
      }
      break;
    }
  }
}

}  // namespace

TEST_CASE("nn.operator: the adjoint passes the dot-product test and equals the transpose") {
  for (MeasurementKind kind :
       {MeasurementKind::hadamard, MeasurementKind::binary, MeasurementKind::complementary}) {
    for (bool pad : {false, true}) {
      const std::int64_t pixels = pad ? 200 : 256;  // 200 zero-padded to 256
      const Measurement op(spec_of(kind, pixels, pad, 70));
      Rng rng(41, static_cast<std::uint64_t>(kind), pad ? 1 : 0);
      std::vector<double> work;
      for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> x(static_cast<std::size_t>(pixels)), y(70), ax(70), aty(x.size());
        for (auto& v : x) v = rng.normal();
        for (auto& v : y) v = rng.normal();
        op.apply(x.data(), ax.data(), work);
        op.adjoint(y.data(), aty.data(), work);
        double lhs = 0.0, rhs = 0.0, scale = 0.0;
        for (std::size_t k = 0; k < y.size(); ++k) {
          lhs += ax[k] * y[k];
          scale += std::abs(ax[k] * y[k]);
        }
        for (std::size_t j = 0; j < x.size(); ++j) rhs += x[j] * aty[j];
        CHECK(std::abs(lhs - rhs) <= 1e-12 * scale);
      }
      // Phi from apply on unit images; Phi^T from adjoint on unit vectors: the transpose.
      Eigen::MatrixXd phi(70, pixels), phit(pixels, 70);
      std::vector<double> e(static_cast<std::size_t>(pixels), 0.0), col(70), u(70, 0.0),
          row(e.size());
      for (std::int64_t j = 0; j < pixels; ++j) {
        e[static_cast<std::size_t>(j)] = 1.0;
        op.apply(e.data(), col.data(), work);
        for (int k = 0; k < 70; ++k) phi(k, j) = col[static_cast<std::size_t>(k)];
        e[static_cast<std::size_t>(j)] = 0.0;
      }
      for (int k = 0; k < 70; ++k) {
        u[static_cast<std::size_t>(k)] = 1.0;
        op.adjoint(u.data(), row.data(), work);
        for (std::int64_t j = 0; j < pixels; ++j) phit(j, k) = row[static_cast<std::size_t>(j)];
        u[static_cast<std::size_t>(k)] = 0.0;
      }
      CHECK((phi.transpose() - phit).cwiseAbs().maxCoeff() <= 1e-14);
    }
  }
}

TEST_CASE("nn.operator: the detector readings give the features") {
  for (MeasurementKind kind :
       {MeasurementKind::hadamard, MeasurementKind::binary, MeasurementKind::complementary}) {
    const Measurement op(spec_of(kind, 64, false, 20));
    CHECK(op.reading_count() == (kind == MeasurementKind::complementary ? 40 : 20));
    std::vector<double> x(64), r(static_cast<std::size_t>(op.reading_count())), y(20), f(20), work;
    Rng rng(5);
    for (auto& v : x) v = rng.uniform();
    op.apply(x.data(), y.data(), work);
    op.readings(x.data(), r.data(), work);
    op.features_from_readings(r.data(), f.data());
    for (int k = 0; k < 20; ++k) CHECK(f[k] == doctest::Approx(y[k]).epsilon(1e-12));
    if (kind == MeasurementKind::complementary) {
      // every frame pair sums to the all-on frame sum(x) / sqrt(N)
      double sum = 0.0;
      for (double v : x) sum += v;
      for (int k = 0; k < 20; ++k) CHECK(r[2 * k] + r[2 * k + 1] == doctest::Approx(sum / 8.0));
    }
  }
}

TEST_CASE(
    "nn.operator: noise in measure and the detector model is bit-identical to the old apply") {
  Eigen::MatrixXf images = (Eigen::MatrixXf::Random(200, 12).array() + 1.0f).matrix();
  for (MeasurementKind kind :
       {MeasurementKind::hadamard, MeasurementKind::binary, MeasurementKind::complementary}) {
    for (bool pad : {false, true}) {
      const std::int64_t pixels = pad ? 200 : 128;
      const Measurement op(spec_of(kind, pixels, pad, 50));
      const Eigen::MatrixXf x = images.topRows(pixels);
      for (NoiseDomain domain : {NoiseDomain::image, NoiseDomain::detector}) {
        NoiseOptions noise;
        noise.snr_db = 15.0;
        noise.domain = domain;
        noise.seed = 8;
        const std::vector<std::int64_t> ids{3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5, 8};
        INFO("kind " << static_cast<int>(kind) << " pad " << pad << " domain "
                     << static_cast<int>(domain));
        const Eigen::MatrixXd y = op.measure(x, noise, ids);
        Eigen::MatrixXd expected(50, 12);
        for (int j = 0; j < 12; ++j)
          old_apply(op, x.col(j).data(), expected.col(j).data(), noise,
                    static_cast<std::uint64_t>(ids[static_cast<std::size_t>(j)]));
        // Bit-identical, except complementary frames with detector noise: the old code summed
        // the mean square as ms += (plus^2 + minus^2), the detector model sums reading by
        // reading, ((ms + plus^2) + minus^2), so sigma may differ in its last bit.
        const bool reordered =
            kind == MeasurementKind::complementary && domain == NoiseDomain::detector;
        const double tolerance = reordered ? 1e-13 * expected.cwiseAbs().maxCoeff() : 0.0;
        CHECK((y - expected).cwiseAbs().maxCoeff() <= tolerance);
      }
      const Eigen::MatrixXd clean = op.measure(x);
      Eigen::MatrixXd expected(50, 12);
      for (int j = 0; j < 12; ++j) old_apply(op, x.col(j).data(), expected.col(j).data(), {}, 0);
      CHECK((clean - expected).cwiseAbs().maxCoeff() == 0.0);
    }
  }
}
