#include "nn/measurement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <fmt/format.h>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"
#include "nn/fwht.hpp"

namespace hcsl::nn {

std::string to_string(MeasurementKind kind) {
  switch (kind) {
    case MeasurementKind::hadamard:
      return "hadamard";
    case MeasurementKind::binary:
      return "binary";
    case MeasurementKind::complementary:
      return "complementary";
  }
  return "?";
}

MeasurementKind measurement_kind_from_string(const std::string& name) {
  if (name == "hadamard") return MeasurementKind::hadamard;
  if (name == "binary") return MeasurementKind::binary;
  if (name == "complementary") return MeasurementKind::complementary;
  throw ValueError("unknown measurement kind '" + name +
                   "' (expected hadamard, binary or complementary)");
}

std::string to_string(NoiseDomain domain) {
  return domain == NoiseDomain::image ? "image" : "detector";
}

NoiseDomain noise_domain_from_string(const std::string& name) {
  if (name == "image") return NoiseDomain::image;
  if (name == "detector") return NoiseDomain::detector;
  throw ValueError("unknown noise domain '" + name + "' (expected image or detector)");
}

std::int64_t measurements_from_fraction(double fraction, std::int64_t n) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw ValueError(
        fmt::format("the measurement fraction M/N must be in (0, 1], got {:g}", fraction));
  return std::max<std::int64_t>(1, std::llround(fraction * static_cast<double>(n)));
}

Measurement::Measurement(const MeasurementSpec& spec) : m_spec(spec) {
  if (spec.pixels < 1) throw ValueError("measurement: the image has no pixels");
  auto pixels = static_cast<std::size_t>(spec.pixels);
  if (!is_power_of_two(pixels) && !spec.zero_pad)
    throw ValueError("the images have " + std::to_string(spec.pixels) +
                     " pixels, not a power of two as the Walsh-Hadamard measurement needs; "
                     "request zero padding (--pad) to pad them to " +
                     std::to_string(next_power_of_two(pixels)));
  m_n = static_cast<std::int64_t>(next_power_of_two(pixels));
  std::int64_t available = spec.exclude_dc ? m_n - 1 : m_n;
  if (spec.measurements < 1)
    throw ValueError("the number of measurements M must be at least 1, got " +
                     std::to_string(spec.measurements));
  if (spec.measurements > available)
    throw ValueError("M = " + std::to_string(spec.measurements) + " measurements exceed the " +
                     std::to_string(available) +
                     " available rows of the N = " + std::to_string(m_n) +
                     " Walsh-Hadamard matrix" + (spec.exclude_dc ? " without its DC row" : ""));
  Rng column_rng(spec.seed, 1);
  m_columns = column_rng.permutation(m_n);
  if (m_n > (std::int64_t{1} << 32)) throw ValueError("measurement: N above 2^32 is not supported");
  m_columns32.assign(m_columns.begin(), m_columns.end());
  Rng row_rng(spec.seed, 2);
  std::vector<std::int64_t> rows = row_rng.permutation(available);
  m_rows.assign(rows.begin(), rows.begin() + spec.measurements);
  if (spec.exclude_dc)
    for (auto& r : m_rows) r += 1;  // rows 1..N-1
}

std::uint64_t Measurement::fingerprint() const {
  std::string bytes = to_string(m_spec.kind) + "/" + std::to_string(m_spec.pixels) + "/" +
                      std::to_string(m_n) + "/" + std::to_string(m_spec.measurements) + "/" +
                      std::to_string(m_spec.seed) + (m_spec.exclude_dc ? "/nodc" : "/dc");
  std::uint64_t h = fnv1a64(bytes);
  h = fnv1a64(std::string(reinterpret_cast<const char*>(m_columns.data()),
                          m_columns.size() * sizeof(std::int64_t)),
              h);
  return fnv1a64(std::string(reinterpret_cast<const char*>(m_rows.data()),
                             m_rows.size() * sizeof(std::int64_t)),
                 h);
}

namespace {

double noise_sigma(double mean_square, double snr_db) {
  return std::sqrt(mean_square / std::pow(10.0, snr_db / 10.0));
}

}  // namespace

void Measurement::apply(const float* x, double* y, std::vector<double>& work,
                        const NoiseOptions& noise, std::uint64_t sample_id) const {
  const auto n = static_cast<std::size_t>(m_n);
  const std::int64_t pixels = m_spec.pixels;
  work.resize(n);
  const bool any_noise = noise.enabled();
  // The noise stream of this sample, only when there is noise to draw.
  std::optional<Rng> rng;
  if (any_noise) rng.emplace(noise.seed, 3, sample_id);
  double sigma_image = 0.0;
  if (any_noise && noise.domain == NoiseDomain::image) {
    double ms = 0.0;
    for (std::int64_t i = 0; i < pixels; ++i) ms += static_cast<double>(x[i]) * x[i];
    sigma_image = noise_sigma(ms / static_cast<double>(pixels), noise.snr_db);
  }
  // x' = P_c x: a gather through the 32-bit permutation; padding positions read zero. Noise on
  // the image is drawn in pixel order (independent of the permutation).
  const std::uint32_t* perm = m_columns32.data();
  double* w = work.data();
  if (sigma_image > 0.0 || pixels != m_n) {
    std::vector<double> padded(n, 0.0);
    for (std::int64_t i = 0; i < pixels; ++i)
      padded[static_cast<std::size_t>(i)] =
          x[i] + (sigma_image > 0.0 ? sigma_image * rng->normal() : 0.0);
    for (std::size_t i = 0; i < n; ++i) w[i] = padded[perm[i]];
  } else {
    for (std::size_t i = 0; i < n; ++i) w[i] = x[perm[i]];
  }
  double sum = 0.0;
  if (m_spec.kind != MeasurementKind::hadamard)
    for (std::size_t i = 0; i < n; ++i) sum += w[i];
  fwht(work.data(), n);
  const double scale = 1.0 / std::sqrt(static_cast<double>(m_n));
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  const bool detector_noise = noise.enabled() && noise.domain == NoiseDomain::detector;
  // White Gaussian detector noise at the requested SNR of these measurements.
  auto add_detector_noise = [&] {
    double ms = 0.0;
    for (std::size_t k = 0; k < m; ++k) ms += y[k] * y[k];
    const double sigma = noise_sigma(ms / static_cast<double>(m), noise.snr_db);
    for (std::size_t k = 0; k < m; ++k) y[k] += sigma * rng->normal();
  };
  switch (m_spec.kind) {
    case MeasurementKind::hadamard: {
      for (std::size_t k = 0; k < m; ++k) y[k] = work[m_rows[k]] * scale;
      if (detector_noise) add_detector_noise();
      break;
    }
    case MeasurementKind::binary: {
      // B x' = (H x' + sum(x') 1) / 2
      for (std::size_t k = 0; k < m; ++k) y[k] = 0.5 * (work[m_rows[k]] + sum) * scale;
      if (detector_noise) add_detector_noise();
      break;
    }
    case MeasurementKind::complementary: {
      // Frames B x' and (1 - B) x' = sum(x') - B x'; feature = their difference = H x'.
      if (!detector_noise) {
        for (std::size_t k = 0; k < m; ++k) y[k] = work[m_rows[k]] * scale;
        break;
      }
      std::vector<double> plus(m), minus(m);
      double ms = 0.0;
      for (std::size_t k = 0; k < m; ++k) {
        plus[k] = 0.5 * (work[m_rows[k]] + sum) * scale;
        minus[k] = sum * scale - plus[k];
        ms += plus[k] * plus[k] + minus[k] * minus[k];
      }
      double sigma = noise_sigma(ms / static_cast<double>(2 * m), noise.snr_db);
      for (std::size_t k = 0; k < m; ++k) {
        double a = plus[k] + sigma * rng->normal();
        double b = minus[k] + sigma * rng->normal();
        y[k] = a - b;
      }
      break;
    }
  }
}

Eigen::MatrixXd Measurement::measure(const Eigen::MatrixXf& images, const NoiseOptions& noise,
                                     const std::vector<std::int64_t>& sample_ids) const {
  if (images.rows() != m_spec.pixels)
    throw ValueError("measurement: images have " + std::to_string(images.rows()) +
                     " pixels, the measurement was defined for " + std::to_string(m_spec.pixels));
  if (!sample_ids.empty() && static_cast<Eigen::Index>(sample_ids.size()) != images.cols())
    throw ValueError("measurement: one sample id per image expected");
  Eigen::MatrixXd y(m_spec.measurements, images.cols());
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, images.cols(), 8),
                    [&](const tbb::blocked_range<Eigen::Index>& range) {
                      std::vector<double> work;
                      for (Eigen::Index j = range.begin(); j != range.end(); ++j) {
                        auto id = sample_ids.empty() ? static_cast<std::uint64_t>(j)
                                                     : static_cast<std::uint64_t>(sample_ids[j]);
                        apply(images.col(j).data(), y.col(j).data(), work, noise, id);
                      }
                    });
  return y;
}

}  // namespace hcsl::nn
