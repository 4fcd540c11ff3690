#include "optics/dove_prism.hpp"

#include <cmath>
#include <numbers>

namespace hcsl::optics {

namespace {
double rad(double d) {
  return d * std::numbers::pi / 180.0;
}
}  // namespace

Mat2 dove_image_transform(double rotation_deg) {
  const double c = std::cos(2.0 * rad(rotation_deg)), s = std::sin(2.0 * rad(rotation_deg));
  return {{{c, s}, {s, -c}}};
}

double dove_length_to_aperture(const DovePrism& prism, double wavelength_nm) {
  const double n = glass_by_name(prism.glass).index(wavelength_nm);
  const double face = rad(prism.face_angle_deg);
  const double refracted = std::asin(std::sin(face) / n);
  return 1.0 + 1.0 / std::tan(face - refracted);
}

FresnelTransmission dove_transmission(const DovePrism& prism, double wavelength_nm) {
  if (!prism.enabled) return {1.0, 1.0};
  const double n = glass_by_name(prism.glass).index(wavelength_nm);
  const double face = rad(prism.face_angle_deg);
  const double inside = std::asin(std::sin(face) / n);
  // The internal ray meets the base at 90 deg - (face - inside) from its normal.
  const double base_incidence = std::numbers::pi / 2 - (face - inside);
  if (n * std::sin(base_incidence) < 1.0) return {0.0, 0.0};
  FresnelTransmission in = fresnel_transmission(1.0, n, face);
  FresnelTransmission out = fresnel_transmission(n, 1.0, inside);
  return {in.s * out.s, in.p * out.p};
}

double dove_rotated_direction_deg(double stripe_deg, double rotation_deg) {
  double d = 2.0 * rotation_deg - stripe_deg;  // reflection of a direction about the line
  d = std::fmod(d, 180.0);                     // a stripe direction is defined modulo 180 deg
  return d < 0.0 ? d + 180.0 : d;
}

}  // namespace hcsl::optics
