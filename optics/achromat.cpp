#include "optics/achromat.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "optics/glass.hpp"

namespace hcsl::optics {

ParaxialFocus paraxial_focus(const DoubletPrescription& lens, double wavelength_nm) {
  const double n1 = glass_by_name(lens.glass1).index(wavelength_nm);
  const double n2 = glass_by_name(lens.glass2).index(wavelength_nm);
  // Paraxial marginal ray from infinity: height y, reduced angle nu = n u.
  // Refraction: nu' = nu - y (n' - n) / R; transfer: y += t * nu' / n'.
  double y = 1.0, nu = 0.0;
  nu -= y * (n1 - 1.0) / lens.r1_mm;
  y += lens.t1_mm * nu / n1;
  nu -= y * (n2 - n1) / lens.r2_mm;
  y += lens.t2_mm * nu / n2;
  nu -= y * (1.0 - n2) / lens.r3_mm;
  if (nu >= 0.0)
    throw ValueError("achromat prescription: the doublet does not focus (not positive)");
  return {1.0 / -nu, y / -nu};
}

double Achromat::focal_shift_um(double wavelength_nm) const {
  if (chromatic_model == "ideal") return 0.0;
  if (chromatic_model == "table")
    return focal_shift_table_um.at(wavelength_nm) - focal_shift_table_um.at(focus_wavelength_nm);
  const double scale = focal_length_mm / paraxial_focus(prescription, 587.6).efl_mm;
  return (paraxial_focus(prescription, wavelength_nm).bfl_mm -
          paraxial_focus(prescription, focus_wavelength_nm).bfl_mm) *
         scale * 1e3;
}

double Achromat::blur_diameter_um(double wavelength_nm, double beam_diameter_mm) const {
  return std::abs(focal_shift_um(wavelength_nm)) * beam_diameter_mm / focal_length_mm;
}

}  // namespace hcsl::optics
