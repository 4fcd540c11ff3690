// Planck's law for blackbody radiance, in the units hcsl uses (wavelength in nm).
// L(lambda, T) = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1)   [W / (m^2 sr m)]
// Shared by the halogen source (visible) and the thermal vehicle renderer (LWIR).
#pragma once

#include <cmath>

namespace hcsl::optics {

inline constexpr double kPlanckJs = 6.62607015e-34;            // h, J s
inline constexpr double kSpeedOfLightMPerS = 299792458.0;      // c, m/s
inline constexpr double kBoltzmannJPerK = 1.380649e-23;        // k, J/K
inline constexpr double kStefanBoltzmann = 5.670374419e-8;     // sigma, W / (m^2 K^4)
inline constexpr double kWienDisplacementMK = 2.897771955e-3;  // b, m K

// Spectral radiance in W / (m^2 sr nm). Finite for every T >= 0 and wavelength > 0
// (0 at T = 0; expm1 keeps the Rayleigh-Jeans end accurate).
inline double planck_radiance_w_per_m2_sr_nm(double wavelength_nm, double temperature_k) {
  if (temperature_k <= 0.0 || wavelength_nm <= 0.0) return 0.0;
  const double lambda_m = wavelength_nm * 1e-9;
  const double x = kPlanckJs * kSpeedOfLightMPerS / (lambda_m * kBoltzmannJPerK * temperature_k);
  if (x > 700.0) return 0.0;  // exp overflows; the radiance underflows to 0 long before
  const double per_m = 2.0 * kPlanckJs * kSpeedOfLightMPerS * kSpeedOfLightMPerS /
                       (lambda_m * lambda_m * lambda_m * lambda_m * lambda_m) / std::expm1(x);
  return per_m * 1e-9;
}

// Photon spectral radiance in photons / (s m^2 sr nm): L / (h c / lambda).
inline double planck_photon_radiance_per_s_m2_sr_nm(double wavelength_nm, double temperature_k) {
  const double photon_energy_j = kPlanckJs * kSpeedOfLightMPerS / (wavelength_nm * 1e-9);
  return planck_radiance_w_per_m2_sr_nm(wavelength_nm, temperature_k) / photon_energy_j;
}

}  // namespace hcsl::optics
