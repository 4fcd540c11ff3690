// What a design-space study reports for one projector design: the band on the DMD, nm per mirror
// pitch, slit-, blur- and mirror-limited spectral resolution, throughput per wavelength,
// independent spectral channels and stripes, second-order contamination, and whether a goal band
// fits. Computed from the same ProjectorModel that projects frames.
#pragma once

#include <vector>

#include "optics/projector.hpp"

namespace hcsl::optics {

struct DesignCurves {  // one entry per wavelength of the design's grid inside the goal band
  std::vector<double> wavelength_nm;
  std::vector<double> position_mm;        // first order on the DMD, from the centre
  std::vector<double> resolution_nm;      // FWHM of one mirror line's spectral response
  std::vector<double> slit_limited_nm;    // slit image width x linear dispersion
  std::vector<double> blur_limited_nm;    // achromat defocus blur diameter x linear dispersion
  std::vector<double> mirror_limited_nm;  // diamond FWHM (half diagonal) x linear dispersion
  std::vector<double> throughput;         // first order, fill factor included (<= 1)
  std::vector<double> photons_per_s_nm;   // all stripes of the white frame, first order
};

struct DesignSummary {
  double band_on_dmd_min_nm = 0.0;  // first-order wavelengths at the two ends of the axis
  double band_on_dmd_max_nm = 0.0;
  double dmd_axis_mm = 0.0;          // length of the dispersion axis
  double goal_span_mm = 0.0;         // |x(goal max) - x(goal min)|; HUGE_VAL if evanescent
  bool goal_fits = false;            // both goal ends on the DMD
  double nm_per_column_pitch = 0.0;  // linear dispersion x 10.8 um (one column step) at the centre
  double nm_per_row_pitch = 0.0;     // x 5.4 um (one row / half-column step)
  double slit_limited_nm = 0.0;      // at the centre wavelength
  double blur_limited_max_nm = 0.0;  // worst over the goal band
  double resolution_median_nm = 0.0;
  double resolution_max_nm = 0.0;
  double throughput_min = 0.0;  // over the goal band (0 where off the DMD)
  double throughput_mean = 0.0;
  double spectral_channels =
      0.0;          // integral of d(lambda) / resolution over the goal band on the DMD
  int stripes = 0;  // independent stripes along the slit axis
  double second_order_min_nm = 0.0;  // light whose second order lands on the DMD (0, 0 = none)
  double second_order_max_nm = 0.0;
  double second_order_fraction = 0.0;  // its power / first-order power on the DMD (white frame)
  double power_w = 0.0;                // white-frame first-order power in the goal band
};

struct DesignReport {
  DesignSummary summary;
  DesignCurves curves;
};

// The goal band comes from the design (band_min_nm, band_max_nm).
DesignReport evaluate_design(const ProjectorDesign& design);

}  // namespace hcsl::optics
