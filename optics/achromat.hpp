// The achromat that focuses the dispersed first order onto the DMD (and recollects it on the
// return pass): chromatic focal shift from a cemented-doublet prescription (paraxial trace with
// Sellmeier glasses), or from a measured table, and the defocus blur it leaves on the DMD.
#pragma once

#include <string>

#include "optics/spectrum.hpp"

namespace hcsl::optics {

// A cemented doublet, surfaces in order (radius > 0: centre of curvature to the right).
struct DoubletPrescription {
  double r1_mm = 62.8, r2_mm = -45.7, r3_mm = -128.2;  // Thorlabs AC254-100-A
  double t1_mm = 4.0, t2_mm = 2.5;
  std::string glass1 = "N-BK7", glass2 = "SF5";
};

// Paraxial effective and back focal lengths of the doublet at one wavelength.
struct ParaxialFocus {
  double efl_mm = 0.0;
  double bfl_mm = 0.0;
};
ParaxialFocus paraxial_focus(const DoubletPrescription& lens, double wavelength_nm);

struct Achromat {
  double focal_length_mm = 100.0;      // the design focal length f
  double focus_wavelength_nm = 550.0;  // the DMD sits at this wavelength's focus
  double transmission = 0.98;          // per pass (AR-coated; an assumption unless measured)
  // Chromatic focal shift model: "prescription" (the doublet scaled to focal_length_mm: a
  // scaled lens has proportionally scaled focal shifts), "table" (shift_um vs nm, for this very
  // lens) or "ideal" (no chromatic shift).
  std::string chromatic_model = "prescription";
  DoubletPrescription prescription;
  SampledSpectrum focal_shift_table_um;

  // Back-focus shift relative to focus_wavelength_nm, um (positive: focus beyond the DMD).
  double focal_shift_um(double wavelength_nm) const;
  // Geometric defocus blur diameter on the DMD for a collimated beam of the given diameter,
  // um: |shift| * D / f (thin-lens marginal ray).
  double blur_diameter_um(double wavelength_nm, double beam_diameter_mm) const;
};

}  // namespace hcsl::optics
