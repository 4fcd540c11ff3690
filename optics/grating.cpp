#include "optics/grating.hpp"

#include <cmath>
#include <numbers>

namespace hcsl::optics {

namespace {
double deg(double d) {
  return d * std::numbers::pi / 180.0;
}
double sinc(double x) {
  if (std::abs(x) < 1e-12) return 1.0;
  const double px = std::numbers::pi * x;
  return std::sin(px) / px;
}
}  // namespace

Diffraction diffract(const Grating& g, double wavelength_nm, int order) {
  const double s = order * wavelength_nm / g.period_nm() - std::sin(deg(g.incidence_deg));
  if (std::abs(s) > 1.0) return {true, 0.0};
  return {false, std::asin(s)};
}

double angular_dispersion_rad_per_nm(const Grating& g, double wavelength_nm, int order) {
  Diffraction d = diffract(g, wavelength_nm, order);
  if (d.evanescent) return 0.0;
  return order / (g.period_nm() * std::cos(d.angle_rad));
}

double linear_dispersion_nm_per_mm(const Grating& g, double wavelength_nm, int order,
                                   double focal_length_mm) {
  Diffraction d = diffract(g, wavelength_nm, order);
  if (d.evanescent || order == 0) return HUGE_VAL;
  return g.period_nm() * std::cos(d.angle_rad) / (std::abs(order) * focal_length_mm);
}

double efficiency(const Grating& g, double wavelength_nm, int order) {
  if (diffract(g, wavelength_nm, order).evanescent) return 0.0;
  if (order == 1 && !g.measured_first_order_efficiency.empty())
    return g.measured_first_order_efficiency.at(wavelength_nm);
  const double x = order - g.blaze_wavelength_nm / wavelength_nm;
  return sinc(x) * sinc(x);
}

}  // namespace hcsl::optics
