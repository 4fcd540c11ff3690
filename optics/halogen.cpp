#include "optics/halogen.hpp"

#include <algorithm>
#include <array>

#include "optics/planck.hpp"

namespace hcsl::optics {

namespace {

// de Vos emissivity fit per band: centre (nm), a0, a1, b0, b1, b2, c0, c1 in
// eps = a0 + a1 dt + (b0 + b1 dt + b2 dt^2) dl + (c0 + c1 dt) dl^2,
// dt = (T - 2200 K) / 1000 K, dl = lambda - centre in um (Ojanen et al. 2012, table 1).
struct DeVosBand {
  double upper_nm;  // the band applies below this wavelength
  std::array<double, 8> k;
};
constexpr std::array<DeVosBand, 8> kBands{{
    {420.0, {380.0, 0.47245, -0.0155, -0.0086, -0.0229, 0.0, -2.860, 0.0}},
    {480.0, {450.0, 0.46361, -0.0172, -0.1304, 0.0, 0.0, 0.520, 0.0}},
    {580.0, {530.0, 0.45549, -0.0173, -0.1150, 0.0, 0.0, -0.500, 0.0}},
    {640.0, {610.0, 0.44297, -0.0177, -0.1482, 0.0, 0.0, 0.723, 0.0}},
    {760.0, {700.0, 0.43151, -0.0207, -0.1441, -0.0551, 0.0, -0.278, -0.190}},
    {940.0, {850.0, 0.40610, -0.0259, -0.1889, 0.0087, 0.0290, -0.126, 0.246}},
    {1600.0, {1270.0, 0.32835, 0.0, -0.1686, 0.0737, 0.0, 0.046, 0.016}},
    {2600.0 + 1e-9, {2100.0, 0.22631, 0.0431, -0.0829, 0.0241, 0.0, 0.040, -0.026}},
}};

}  // namespace

double tungsten_emissivity_de_vos(double wavelength_nm, double temperature_k) {
  if (wavelength_nm < kHalogenMinWavelengthNm || wavelength_nm > kHalogenMaxWavelengthNm)
    return 0.0;
  const double dt = (temperature_k - 2200.0) / 1000.0;
  for (const auto& band : kBands) {
    if (wavelength_nm >= band.upper_nm) continue;
    const auto& k = band.k;
    const double dl = (wavelength_nm - k[0]) * 1e-3;
    const double eps =
        k[1] + k[2] * dt + (k[3] + k[4] * dt + k[5] * dt * dt) * dl + (k[6] + k[7] * dt) * dl * dl;
    return std::clamp(eps, 0.0, 1.0);
  }
  return 0.0;
}

double quartz_envelope_transmission(double wavelength_nm) {
  const double l = wavelength_nm * 1e-3;
  const double t = 0.6 + l * (2.17 + l * (-4.49 + l * (4.25 + l * -1.53)));
  return std::clamp(t, 0.0, 1.0);
}

double halogen_radiance_w_per_m2_sr_nm(const HalogenSource& source, double wavelength_nm) {
  double eps = tungsten_emissivity_de_vos(wavelength_nm, source.filament_temperature_k);
  if (eps <= 0.0) return 0.0;
  const double r = source.recycling_factor;
  eps = eps / (1.0 - r * (1.0 - eps));  // light reflected back onto the filament is re-emitted
  double radiance =
      planck_radiance_w_per_m2_sr_nm(wavelength_nm, source.filament_temperature_k) * eps;
  if (source.quartz_envelope) radiance *= quartz_envelope_transmission(wavelength_nm);
  if (!source.fiber_transmission.empty())
    radiance *= std::clamp(source.fiber_transmission.at(wavelength_nm), 0.0, 1.0);
  return radiance * std::clamp(source.fiber_coupling, 0.0, 1.0);
}

}  // namespace hcsl::optics
