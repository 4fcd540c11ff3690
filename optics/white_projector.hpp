// The white stripe projector: N parallel stripes of equal width across the volume's stripe
// axis, each either dark or lit with the same irradiance. It is the full-band special case of
// the hyperspectral projector (one band, every mirror of a stripe on).
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "optics/stripe_codes.hpp"

namespace hcsl::optics {

struct PatternSetSpec {
  std::string name = "white";
  StripeCodes codes;  // M x N
  double exposure_s = 0.01;
  // Set by the full projector model (projector.design): this set's stripe irradiance, and its
  // band's envelope for the capture. 0 = the projector's stripe_irradiance, full band.
  double stripe_irradiance_photons_per_s_mm2 = 0.0;
  double band_min_nm = 0.0;
  double band_max_nm = 0.0;
  // Per material (scene order): the set's effective scattering factor, the material's
  // scattering spectrum weighted by the set's photon spectrum. Empty = every material grey.
  std::vector<double> material_scattering_factors;
  // Per material (scene order): the band-effective extinction sigma_t (1/mm at unit density),
  // the material's sigma_t(lambda) weighted by the set's photon spectrum. Empty = every
  // material's grey extinction (scattering_per_mm + absorption_per_mm).
  std::vector<double> material_extinction_per_mm;
  // Per stripe, from the full model's L(s, lambda): the lit stripe's irradiance relative to
  // the set's mean (stripe_irradiance_photons_per_s_mm2), and per material (scene order) the
  // stripe's own scattering factor. Empty = every stripe gets the set's mean and factors.
  std::vector<double> stripe_irradiance_relative;
  std::vector<std::vector<double>> stripe_material_factors;
};

struct WhiteProjector {
  int stripes = 0;  // N
  // Irradiance of a lit stripe on a surface facing the projector, photons / (s mm^2)
  // (the "stripe intensity scale").
  double stripe_irradiance_photons_per_s_mm2 = 1e11;
  std::vector<PatternSetSpec> pattern_sets;
};

// Reads the "projector" block of a scene file:
//   { "stripes": 32, "stripe_irradiance_photons_per_s_mm2": 1e11,
//     "pattern_sets": [ { "name": "white", "patterns": 24, "probability": 0.5, "seed": 1,
//                         "exposure_s": 0.01 } | { "name": ..., "codes_file": "codes.txt" } ] }
// codes_file paths are relative to `base_dir`. `default_seed` seeds sets without their own.
WhiteProjector parse_white_projector(const ConfigNode& node, const std::string& base_dir,
                                     std::uint64_t default_seed);

}  // namespace hcsl::optics
