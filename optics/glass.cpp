#include "optics/glass.hpp"

#include <cmath>
#include <vector>

#include "core/errors.hpp"

namespace hcsl::optics {

double Glass::index(double wavelength_nm) const {
  const double l2 = (wavelength_nm * 1e-3) * (wavelength_nm * 1e-3);
  double n2 = 1.0;
  for (int i = 0; i < 3; ++i)
    n2 += b[static_cast<std::size_t>(i)] * l2 / (l2 - c_um2[static_cast<std::size_t>(i)]);
  return std::sqrt(n2);
}

const Glass& glass_by_name(const std::string& name) {
  // Schott datasheet coefficients (N-BK7, SF5); Malitson 1965 for fused silica.
  static const std::vector<Glass> glasses = {
      {"N-BK7", {1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}},
      {"SF5", {1.52481889, 0.187085527, 1.42729015}, {0.011254756, 0.0588995392, 129.141675}},
      {"fused-silica",
       {0.6961663, 0.4079426, 0.8974794},
       {0.0684043 * 0.0684043, 0.1162414 * 0.1162414, 9.896161 * 9.896161}},
  };
  for (const auto& g : glasses)
    if (g.name == name) return g;
  throw ValueError("unknown glass '" + name + "' (known: N-BK7, SF5, fused-silica)");
}

FresnelTransmission fresnel_transmission(double n1, double n2, double theta1_rad) {
  const double sin_t = n1 / n2 * std::sin(theta1_rad);
  if (std::abs(sin_t) >= 1.0) return {0.0, 0.0};
  const double ci = std::cos(theta1_rad), ct = std::sqrt(1.0 - sin_t * sin_t);
  const double rs = (n1 * ci - n2 * ct) / (n1 * ci + n2 * ct);
  const double rp = (n2 * ci - n1 * ct) / (n2 * ci + n1 * ct);
  return {1.0 - rs * rs, 1.0 - rp * rp};
}

}  // namespace hcsl::optics
