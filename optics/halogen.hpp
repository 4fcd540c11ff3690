// Quartz-tungsten-halogen lamp: Planck radiance x tungsten emissivity (de Vos 1954, as fitted
// piecewise around band centres by Ojanen et al., Metrologia 49 (2012) S53) with the filament
// recycling correction eps / (1 - r (1 - eps)) x the quartz envelope transmission, times an
// optional fiber transmission table. Valid for 340-2600 nm; 0 outside (not modelled, not
// assumed).
#pragma once

#include "optics/spectrum.hpp"

namespace hcsl::optics {

struct HalogenSource {
  double filament_temperature_k = 3000.0;
  double recycling_factor = 0.5;  // r; 0 gives de Vos' bare-filament emissivity
  bool quartz_envelope = true;
  SampledSpectrum fiber_transmission;  // optional; empty = no fiber
  double fiber_coupling = 1.0;         // wavelength-independent coupling loss into the fiber
};

inline constexpr double kHalogenMinWavelengthNm = 340.0;
inline constexpr double kHalogenMaxWavelengthNm = 2600.0;

// de Vos tungsten emissivity (no recycling correction), 340-2600 nm; 0 outside.
double tungsten_emissivity_de_vos(double wavelength_nm, double temperature_k);

// Quartz envelope transmission (Ojanen fig. 1 polynomial), clamped to [0, 1]: the fit exceeds 1
// by up to 0.8 % above 570 nm and no passive stage may create light.
double quartz_envelope_transmission(double wavelength_nm);

// Spectral radiance leaving the source (fiber end if any), W / (m^2 sr nm).
double halogen_radiance_w_per_m2_sr_nm(const HalogenSource& source, double wavelength_nm);

}  // namespace hcsl::optics
