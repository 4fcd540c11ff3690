#include "nn/detector_model.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "core/errors.hpp"

namespace hcsl::nn {

std::string to_string(DetectorNoise noise) {
  switch (noise) {
    case DetectorNoise::kNone:
      return "none";
    case DetectorNoise::kPhysical:
      return "physical";
    case DetectorNoise::kSnr:
      return "snr";
  }
  return "?";
}

DetectorNoise detector_noise_from_string(const std::string& name) {
  if (name == "none") return DetectorNoise::kNone;
  if (name == "physical") return DetectorNoise::kPhysical;
  if (name == "snr") return DetectorNoise::kSnr;
  throw ValueError("unknown detector noise '" + name + "' (expected none, physical or snr)");
}

double DetectorModel::saturation_dn() const {
  return bits > 0 ? std::ldexp(1.0, bits) - 1.0 : std::numeric_limits<double>::infinity();
}

void validate(const DetectorModel& m) {
  auto finite_at_least = [](double v, double lo) { return std::isfinite(v) && v >= lo; };
  if (!(finite_at_least(m.quantum_efficiency, 0.0) && m.quantum_efficiency <= 1.0 &&
        m.quantum_efficiency > 0.0))
    throw ValueError(
        fmt::format("detector quantum_efficiency {}: expected 0 < eta <= 1", m.quantum_efficiency));
  if (!(finite_at_least(m.gain_dn_per_electron, 0.0) && m.gain_dn_per_electron > 0.0))
    throw ValueError(fmt::format("detector gain_dn_per_electron {}: expected a finite number > 0",
                                 m.gain_dn_per_electron));
  if (!finite_at_least(m.offset_dn, 0.0))
    throw ValueError(
        fmt::format("detector offset_dn {}: expected a finite number >= 0", m.offset_dn));
  if (!finite_at_least(m.read_noise_electrons, 0.0))
    throw ValueError(fmt::format("detector read_noise_electrons {}: expected a finite number >= 0",
                                 m.read_noise_electrons));
  if (!finite_at_least(m.full_well_electrons, 0.0))
    throw ValueError(fmt::format("detector full_well_electrons {}: expected a finite number >= 0",
                                 m.full_well_electrons));
  if (m.bits < 0 || m.bits > 32)
    throw ValueError(fmt::format("detector bits {}: expected 0 .. 32", m.bits));
  if (m.noise == DetectorNoise::kSnr && !std::isfinite(m.snr_db))
    throw ValueError("detector snr_db: expected a finite number of dB");
}

void add_noise_at_snr(double* s, std::size_t n, double snr_db, Rng& rng) {
  if (n == 0) return;
  double ms = 0.0;
  for (std::size_t k = 0; k < n; ++k) ms += s[k] * s[k];
  const double sigma = std::sqrt(ms / static_cast<double>(n) / std::pow(10.0, snr_db / 10.0));
  for (std::size_t k = 0; k < n; ++k) s[k] += sigma * rng.normal();
}

void expose_readings(const DetectorModel& m, double* v, std::size_t n, Rng& rng) {
  const double k = m.gain_dn_per_electron;
  if (m.noise == DetectorNoise::kNone) {
    for (std::size_t i = 0; i < n; ++i) v[i] = k * m.quantum_efficiency * v[i];
    return;
  }
  if (m.noise == DetectorNoise::kSnr) {
    for (std::size_t i = 0; i < n; ++i) v[i] = k * m.quantum_efficiency * v[i];
    add_noise_at_snr(v, n, m.snr_db, rng);
    return;
  }
  const double max_dn = m.saturation_dn();
  for (std::size_t i = 0; i < n; ++i) {
    const double mean = std::max(0.0, m.quantum_efficiency * v[i]);
    double electrons = 0.0;
    if (mean >= 1e7) {
      // Poisson of a huge mean is Normal to far better than the DN rounding.
      electrons = mean + std::sqrt(mean) * rng.normal();
    } else if (mean > 0.0) {
      std::poisson_distribution<std::int64_t> shot(mean);
      electrons = static_cast<double>(shot(rng));
    }
    if (m.full_well_electrons > 0.0) electrons = std::min(electrons, m.full_well_electrons);
    if (m.read_noise_electrons > 0.0) electrons += m.read_noise_electrons * rng.normal();
    double dn = m.offset_dn + k * electrons;
    if (m.bits > 0) dn = std::clamp(std::nearbyint(dn), 0.0, max_dn);
    v[i] = dn;
  }
}

}  // namespace hcsl::nn
