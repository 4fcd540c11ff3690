// LWIR emission of the vehicle parts and the ground: band-integrated Planck radiance (from
// optics/planck.hpp), per-part temperature and emissivity, and the sky reflected by the
// non-black surfaces: L = eps L_band(T) + (1 - eps) L_band(T_sky).
#pragma once

#include <array>
#include <vector>

#include "core/random.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::vehicles {

// Band radiance integral_lo^hi L(lambda, T) d lambda in W / (m^2 sr), by composite Simpson on
// `intervals` (even) sub-intervals of the wavelength range.
double band_radiance_w_per_m2_sr(double temperature_k, double lo_um, double hi_um,
                                 int intervals = 2000);

// A spectral band with a lookup table of its band radiance (linear interpolation on a 0.1 K
// grid between 100 K and 800 K, exact integral outside; relative error < 1e-6 over 200-500 K).
class ThermalBand {
 public:
  ThermalBand(double lo_um = 8.0, double hi_um = 14.0);
  double lo_um() const { return m_lo_um; }
  double hi_um() const { return m_hi_um; }
  // Band radiance of a black body, W / (m^2 sr).
  double radiance(double temperature_k) const;
  // d radiance / dT, W / (m^2 sr K) (central difference of the exact integral).
  double radiance_per_kelvin(double temperature_k) const;

 private:
  double m_lo_um, m_hi_um;
  double m_t0_k = 100.0, m_step_k = 0.1;
  std::vector<double> m_table;
};

struct PartThermal {
  double temperature_k = 300.0;
  double emissivity = 0.9;
};

// One vehicle's temperatures and emissivities, indexed by Part.
struct ThermalSignature {
  std::array<PartThermal, kPartCount> parts{};
  PartThermal& operator[](Part p) { return parts[static_cast<int>(p)]; }
  const PartThermal& operator[](Part p) const { return parts[static_cast<int>(p)]; }
};

// A warm day after a drive: body 304 K (sun on paint), hood/engine 318-335 K (bigger engines
// hotter), glass 297 K with emissivity 0.85 (so it reflects the cold sky and looks cool), tyres
// 318 K, exhaust 370 K, black bed liner in the sun 316 K, occluder (canopy, net) 297 K.
ThermalSignature nominal_signature(VehicleClass c);

// Per-instance temperature variation: one common offset (ambient) plus one per part.
struct ThermalJitter {
  double ambient_sigma_k = 1.5;
  double part_sigma_k = 2.0;    // body, windows, bed, tyres
  double engine_sigma_k = 3.0;  // hood and exhaust
};
ThermalSignature jitter_signature(const ThermalSignature& nominal, const ThermalJitter& jitter,
                                  Rng& rng);

// Leaving radiance of an opaque grey surface under a sky of temperature sky_k (0: no sky term).
double surface_radiance(const ThermalBand& band, const PartThermal& surface, double sky_k);
// The radiance of every part of a signature (indexed by Part), as floats for the renderer.
std::array<float, kPartCount> part_radiances(const ThermalBand& band, const ThermalSignature& s,
                                             double sky_k);

}  // namespace hcsl::vehicles
