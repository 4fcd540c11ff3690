// The pattern compiler: stripe codes + a spectral selection -> DMD frames the LightCrafter 4500
// displays (912 x 1140, diamond geometry), and the inverse, a DMD frame -> which stripes and
// wavelengths it passes. A mirror is ON when its stripe's code is 1 and the selection passes the
// first-order wavelength centred on it (8-bit frames: the selection's weight, quantised to 1/255).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "optics/projector.hpp"
#include "optics/spectral_selection.hpp"

namespace hcsl::optics {

class PatternCompiler {
 public:
  // bits: 1 (binary frames) or 8 (duty-cycle frames for an arbitrary spectrum).
  PatternCompiler(const ProjectorModel& model, const SpectralSelection& selection, int bits);

  // One frame for one code (N entries, 0 or 1). Throws ValueError if the code length differs.
  DmdFrame compile(const std::vector<std::uint8_t>& code) const;
  void compile_into(const std::vector<std::uint8_t>& code, DmdFrame& frame) const;

  int bits() const { return m_bits; }
  // Whether any mirror can be ON: false when the selection passes none of the wavelengths the
  // DMD receives (every frame would be black).
  bool passes_light() const { return m_passes_light; }

 private:
  const ProjectorModel& m_model;
  int m_bits;
  bool m_passes_light = false;
  std::vector<std::int32_t> m_stripe;  // per mirror, -1 = never ON
  std::vector<float> m_pass;           // per mirror, the selection's weight
};

// The first-order wavelengths centred on the DMD's first and last dispersion lines, nm
// (ascending): the span a selection must overlap to light any mirror.
std::pair<double, double> dmd_first_order_span_nm(const ProjectorModel& model);

// What a frame passes, read back from the frame alone (the geometry of the model):
// per stripe, whether any mirror is ON, and the first-order wavelength intervals of its
// dispersion lines that are (at least half) ON, merged where adjacent.
struct DecodedFrame {
  std::vector<std::uint8_t> code;
  std::vector<std::vector<std::pair<double, double>>> passbands_nm;  // per stripe
};
DecodedFrame decode_frame(const ProjectorModel& model, const DmdFrame& frame);

// The photon spectrum of a lit stripe for a band: every stripe ON with that band, projected,
// photons / (s nm) averaged over the stripes, on the model's grid. The aligned twin's stripes are
// ideal (no crosstalk), so it takes this mean; docs/optics.md states what that leaves out.
std::vector<double> lit_stripe_photon_spectrum(const ProjectorModel& model,
                                               const SpectralSelection& band);
// The same per stripe: [stripe][wavelength index], photons / (s nm), every stripe lit.
std::vector<std::vector<double>> lit_stripe_photon_spectra(const ProjectorModel& model,
                                                           const SpectralSelection& band);
// Its irradiance on the scene, photons / (s mm^2): integrated over wavelength, over the stripe's
// area (field_width_mm / N x stripe_length_mm).
double stripe_photon_irradiance_per_s_mm2(const ProjectorModel& model,
                                          const std::vector<double>& photons_per_s_nm);

}  // namespace hcsl::optics
