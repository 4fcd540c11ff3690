// Optical glasses by their Sellmeier coefficients (Schott / Malitson), and Fresnel transmission
// of an uncoated interface.
//   n^2(lambda) = 1 + sum_i B_i lambda^2 / (lambda^2 - C_i),  lambda in um, C_i in um^2.
#pragma once

#include <array>
#include <string>

namespace hcsl::optics {

struct Glass {
  std::string name;
  std::array<double, 3> b{};
  std::array<double, 3> c_um2{};
  double index(double wavelength_nm) const;
};

// "N-BK7", "SF5", "fused-silica". Throws ValueError listing the known names otherwise.
const Glass& glass_by_name(const std::string& name);

// Fresnel power transmission from index n1 into n2 at incidence angle theta1 (rad), for s and p
// polarisation. Beyond the critical angle both are 0 (total internal reflection).
struct FresnelTransmission {
  double s = 0.0;
  double p = 0.0;
  double unpolarized() const { return 0.5 * (s + p); }
};
FresnelTransmission fresnel_transmission(double n1, double n2, double theta1_rad);

}  // namespace hcsl::optics
