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

template <typename T>
double Measurement::transform(const T* x, std::vector<double>& work) const {
  const auto n = static_cast<std::size_t>(m_n);
  const auto pixels = static_cast<std::uint32_t>(m_spec.pixels);
  work.resize(n);
  // x' = P_c x: a gather through the 32-bit permutation; padding positions read zero.
  const std::uint32_t* perm = m_columns32.data();
  double* w = work.data();
  if (pixels != n) {
    for (std::size_t i = 0; i < n; ++i)
      w[i] = perm[i] < pixels ? static_cast<double>(x[perm[i]]) : 0.0;
  } else {
    for (std::size_t i = 0; i < n; ++i) w[i] = x[perm[i]];
  }
  double sum = 0.0;
  if (m_spec.kind != MeasurementKind::hadamard)
    for (std::size_t i = 0; i < n; ++i) sum += w[i];
  fwht(w, n);
  return sum;
}

void Measurement::apply(const float* x, double* y, std::vector<double>& work) const {
  const double sum = transform(x, work);
  const double scale = 1.0 / std::sqrt(static_cast<double>(m_n));
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  if (m_spec.kind == MeasurementKind::binary) {
    // B x' = (H x' + sum(x') 1) / 2
    for (std::size_t k = 0; k < m; ++k) y[k] = 0.5 * (work[m_rows[k]] + sum) * scale;
  } else {
    // hadamard, and complementary: B x' - (1 - B) x' = H x'
    for (std::size_t k = 0; k < m; ++k) y[k] = work[m_rows[k]] * scale;
  }
}

void Measurement::apply(const double* x, double* y, std::vector<double>& work) const {
  const double sum = transform(x, work);
  const double scale = 1.0 / std::sqrt(static_cast<double>(m_n));
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  if (m_spec.kind == MeasurementKind::binary) {
    for (std::size_t k = 0; k < m; ++k) y[k] = 0.5 * (work[m_rows[k]] + sum) * scale;
  } else {
    for (std::size_t k = 0; k < m; ++k) y[k] = work[m_rows[k]] * scale;
  }
}

void Measurement::adjoint(const double* y, double* x, std::vector<double>& work) const {
  const auto n = static_cast<std::size_t>(m_n);
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  work.assign(n, 0.0);
  double sum_y = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    work[static_cast<std::size_t>(m_rows[k])] = y[k];
    sum_y += y[k];
  }
  fwht(work.data(), n);  // H^T = H
  const double scale = 1.0 / std::sqrt(static_cast<double>(m_n));
  const bool binary = m_spec.kind == MeasurementKind::binary;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t j = m_columns[i];
    if (j >= m_spec.pixels) continue;  // a padding position
    x[j] = binary ? 0.5 * (work[i] + sum_y) * scale : work[i] * scale;
  }
}

std::int64_t Measurement::reading_count() const {
  return m_spec.kind == MeasurementKind::complementary ? 2 * m_spec.measurements
                                                       : m_spec.measurements;
}

void Measurement::readings(const double* x, double* r, std::vector<double>& work) const {
  if (m_spec.kind != MeasurementKind::complementary) {
    apply(x, r, work);
    return;
  }
  // Frames B x' and (1 - B) x' = sum(x') - B x', interleaved.
  const double sum = transform(x, work);
  const double scale = 1.0 / std::sqrt(static_cast<double>(m_n));
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  for (std::size_t k = 0; k < m; ++k) {
    const double plus = 0.5 * (work[m_rows[k]] + sum) * scale;
    r[2 * k] = plus;
    r[2 * k + 1] = sum * scale - plus;
  }
}

void Measurement::features_from_readings(const double* r, double* y) const {
  const auto m = static_cast<std::size_t>(m_spec.measurements);
  if (m_spec.kind == MeasurementKind::complementary) {
    for (std::size_t k = 0; k < m; ++k) y[k] = r[2 * k] - r[2 * k + 1];
  } else {
    std::copy(r, r + m, y);
  }
}

DetectorModel Measurement::detector_for(const NoiseOptions& noise) {
  DetectorModel d;
  d.noise = DetectorNoise::kSnr;
  d.snr_db = noise.snr_db;
  d.quantum_efficiency = 1.0;
  d.gain_dn_per_electron = 1.0;
  d.offset_dn = 0.0;
  d.bits = 0;
  return d;
}

void Measurement::measure_one(const float* x, double* y, const NoiseOptions& noise,
                              std::uint64_t sample_id, std::vector<double>& work,
                              std::vector<double>& noisy, std::vector<double>& r) const {
  if (!noise.enabled()) {
    apply(x, y, work);
    return;
  }
  Rng rng(noise.seed, 3, sample_id);
  const std::int64_t pixels = m_spec.pixels;
  if (noise.domain == NoiseDomain::image) {
    // Noise on the image, drawn in pixel order (independent of the permutation).
    double ms = 0.0;
    for (std::int64_t i = 0; i < pixels; ++i) ms += static_cast<double>(x[i]) * x[i];
    const double sigma = noise_sigma(ms / static_cast<double>(pixels), noise.snr_db);
    noisy.resize(static_cast<std::size_t>(pixels));
    for (std::int64_t i = 0; i < pixels; ++i)
      noisy[static_cast<std::size_t>(i)] = x[i] + (sigma > 0.0 ? sigma * rng.normal() : 0.0);
    apply(noisy.data(), y, work);
    return;
  }
  noisy.assign(x, x + pixels);
  r.resize(static_cast<std::size_t>(reading_count()));
  readings(noisy.data(), r.data(), work);
  expose_readings(detector_for(noise), r.data(), r.size(), rng);
  features_from_readings(r.data(), y);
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
                      std::vector<double> work, noisy, r;
                      for (Eigen::Index j = range.begin(); j != range.end(); ++j) {
                        auto id = sample_ids.empty() ? static_cast<std::uint64_t>(j)
                                                     : static_cast<std::uint64_t>(sample_ids[j]);
                        measure_one(images.col(j).data(), y.col(j).data(), noise, id, work, noisy,
                                    r);
                      }
                    });
  return y;
}

}  // namespace hcsl::nn
