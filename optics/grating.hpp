// Transmission diffraction grating: the grating equation m lambda = d (sin alpha + sin beta),
// its angular and linear dispersion, and a first-order efficiency model (scalar blaze by default,
// a measured table optional). Angles in radians unless the name says _deg.
#pragma once

#include <optional>

#include "optics/spectrum.hpp"

namespace hcsl::optics {

struct Grating {
  double grooves_per_mm = 300.0;
  double incidence_deg = 0.0;                       // alpha, from the grating normal
  int order = 1;                                    // the order the projector uses
  double blaze_wavelength_nm = 530.0;               // scalar-blaze peak of the first order
  SampledSpectrum measured_first_order_efficiency;  // optional table; replaces the blaze model

  double period_nm() const { return 1e6 / grooves_per_mm; }
};

// The diffracted direction of order m at a wavelength; evanescent when
// |m lambda / d - sin alpha| > 1 (the order does not exist and carries no power).
struct Diffraction {
  bool evanescent = false;
  double angle_rad = 0.0;  // beta; 0 when evanescent
};
Diffraction diffract(const Grating& g, double wavelength_nm, int order);

// d beta / d lambda = m / (d cos beta), rad per nm (0 for an evanescent order).
double angular_dispersion_rad_per_nm(const Grating& g, double wavelength_nm, int order);

// Linear dispersion on a focal plane at focal length f: d lambda / dx = d cos(beta) / (m f),
// in nm per mm. Infinite (HUGE_VAL) when evanescent.
double linear_dispersion_nm_per_mm(const Grating& g, double wavelength_nm, int order,
                                   double focal_length_mm);

// Single-pass diffraction efficiency of order m: the measured table for the first order when
// given, else the scalar blaze model eta_m = sinc^2(m - lambda_b / lambda) (sinc x = sin(pi x) /
// (pi x)), which peaks at 1 for lambda = lambda_b / m. 0 for an evanescent order.
double efficiency(const Grating& g, double wavelength_nm, int order);

}  // namespace hcsl::optics
