// The Dove prism that rotates the stripes: the image turns by twice the prism angle with one
// inversion, i.e. a reflection about the line at angle theta,
//   T(theta) = [[cos 2theta, sin 2theta], [sin 2theta, -cos 2theta]],
// so T(theta) = R(2 theta) T(0) and T(theta)^2 = I. Transmission: Fresnel at the two 45-deg
// faces (uncoated), total internal reflection at the base.
#pragma once

#include <array>
#include <string>

#include "optics/glass.hpp"

namespace hcsl::optics {

using Mat2 = std::array<std::array<double, 2>, 2>;

struct DovePrism {
  bool enabled = true;
  double rotation_deg = 0.0;
  std::string glass = "N-BK7";
  double face_angle_deg = 45.0;
};

Mat2 dove_image_transform(double rotation_deg);
// Length to aperture height L/H = 1 + cot(face - asin(sin(face) / n)) for a ray along the axis.
double dove_length_to_aperture(const DovePrism& prism, double wavelength_nm);
// s and p transmission through both faces for a ray along the prism axis; 0 if the base does not
// reflect totally (then the prism is unusable at that wavelength).
FresnelTransmission dove_transmission(const DovePrism& prism, double wavelength_nm);
// The direction (deg) a stripe of direction `stripe_deg` has after the prism.
double dove_rotated_direction_deg(double stripe_deg, double rotation_deg);

}  // namespace hcsl::optics
