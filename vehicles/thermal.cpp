#include "vehicles/thermal.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "optics/planck.hpp"

namespace hcsl::vehicles {

double band_radiance_w_per_m2_sr(double temperature_k, double lo_um, double hi_um, int intervals) {
  if (!(hi_um > lo_um && lo_um > 0.0)) throw ValueError("a band needs 0 < lo_um < hi_um");
  if (intervals < 2) intervals = 2;
  if (intervals % 2) ++intervals;
  const double a = lo_um * 1000.0, b = hi_um * 1000.0, h = (b - a) / intervals;
  double sum = optics::planck_radiance_w_per_m2_sr_nm(a, temperature_k) +
               optics::planck_radiance_w_per_m2_sr_nm(b, temperature_k);
  for (int i = 1; i < intervals; ++i)
    sum += (i % 2 ? 4.0 : 2.0) * optics::planck_radiance_w_per_m2_sr_nm(a + i * h, temperature_k);
  return sum * h / 3.0;
}

ThermalBand::ThermalBand(double lo_um, double hi_um) : m_lo_um(lo_um), m_hi_um(hi_um) {
  if (!(hi_um > lo_um && lo_um > 0.0))
    throw ValueError("the spectral band must satisfy 0 < lo < hi (got " + std::to_string(lo_um) +
                     " to " + std::to_string(hi_um) + " um)");
  const int n = static_cast<int>(std::lround((800.0 - m_t0_k) / m_step_k)) + 1;
  m_table.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    m_table[static_cast<std::size_t>(i)] =
        band_radiance_w_per_m2_sr(m_t0_k + i * m_step_k, lo_um, hi_um, 400);
}

double ThermalBand::radiance(double temperature_k) const {
  const double u = (temperature_k - m_t0_k) / m_step_k;
  if (u <= 0.0 || u >= static_cast<double>(m_table.size() - 1))
    return band_radiance_w_per_m2_sr(temperature_k, m_lo_um, m_hi_um, 400);
  const auto i = static_cast<std::size_t>(u);
  const double f = u - static_cast<double>(i);
  return m_table[i] + f * (m_table[i + 1] - m_table[i]);
}

double ThermalBand::radiance_per_kelvin(double temperature_k) const {
  const double dt = 0.01;
  return (band_radiance_w_per_m2_sr(temperature_k + dt, m_lo_um, m_hi_um, 400) -
          band_radiance_w_per_m2_sr(temperature_k - dt, m_lo_um, m_hi_um, 400)) /
         (2.0 * dt);
}

ThermalSignature nominal_signature(VehicleClass c) {
  ThermalSignature s;
  s[Part::Body] = {304.0, 0.90};
  s[Part::Windows] = {297.0, 0.85};
  s[Part::Tires] = {318.0, 0.95};
  s[Part::Exhaust] = {370.0, 0.90};
  s[Part::Bed] = {316.0, 0.95};
  s[Part::Occluder] = {297.0, 0.97};
  switch (c) {
    case VehicleClass::FullSizePickup:
      s[Part::Hood] = {335.0, 0.90};
      break;
    case VehicleClass::CompactSedan:
      s[Part::Hood] = {318.0, 0.90};
      break;
    case VehicleClass::MidSizePickup:
      s[Part::Hood] = {328.0, 0.90};
      break;
  }
  return s;
}

ThermalSignature jitter_signature(const ThermalSignature& nominal, const ThermalJitter& j,
                                  Rng& rng) {
  ThermalSignature s = nominal;
  const double ambient = rng.normal(0.0, j.ambient_sigma_k);
  for (int p = 0; p < kPartCount; ++p) {
    const auto part = static_cast<Part>(p);
    if (part == Part::Occluder) continue;
    const bool engine = part == Part::Hood || part == Part::Exhaust;
    s.parts[p].temperature_k +=
        ambient + rng.normal(0.0, engine ? j.engine_sigma_k : j.part_sigma_k);
  }
  return s;
}

double surface_radiance(const ThermalBand& band, const PartThermal& surface, double sky_k) {
  const double emitted = surface.emissivity * band.radiance(surface.temperature_k);
  const double reflected = sky_k > 0.0 ? (1.0 - surface.emissivity) * band.radiance(sky_k) : 0.0;
  return emitted + reflected;
}

std::array<float, kPartCount> part_radiances(const ThermalBand& band, const ThermalSignature& s,
                                             double sky_k) {
  std::array<float, kPartCount> out{};
  for (int p = 0; p < kPartCount; ++p)
    out[static_cast<std::size_t>(p)] =
        static_cast<float>(surface_radiance(band, s.parts[p], sky_k));
  return out;
}

}  // namespace hcsl::vehicles
