// Which wavelengths a pattern set passes: the full band, wavelength intervals (binary DMD
// frames) or an arbitrary weight spectrum in [0, 1] (8-bit frames).
//   "band": "full" | {"min_nm": 610} | {"max_nm": 570} | {"min_nm": 450, "max_nm": 650}
//         | {"bands_nm": [[a, b], ...]} | {"centers_nm": [...], "width_nm": 10}
//         | {"spectrum": [[nm, weight], ...]} | {"spectrum_csv": "file.csv"}
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "optics/spectrum.hpp"

namespace hcsl::optics {

inline constexpr double kOpenBandMaxNm = 1e5;

struct SpectralSelection {
  enum class Kind { full, intervals, spectrum };
  Kind kind = Kind::full;
  std::vector<std::pair<double, double>> intervals_nm;  // [lo, hi], sorted, disjoint
  SampledSpectrum weights;                              // Kind::spectrum, values in [0, 1]

  // Fraction of light at this wavelength the selection passes, in [0, 1].
  double weight(double wavelength_nm) const;
  bool binary() const { return kind != Kind::spectrum; }
  // "full", "610-inf nm", "400-450,500-550 nm", "spectrum (12 samples)".
  std::string describe() const;
  // The overall [min, max] a capture's band fields record (0, 0 = full); an open upper end is
  // recorded as kOpenBandMaxNm.
  std::pair<double, double> envelope_nm() const;
};

SpectralSelection full_band();
SpectralSelection band_between(double min_nm, double max_nm);
SpectralSelection bands_around(const std::vector<double>& centers_nm, double width_nm);

// Parses the "band" member of `node` (absent = full). Relative CSV paths are from base_dir.
SpectralSelection parse_spectral_selection(const ConfigNode& node, const std::string& key,
                                           const std::string& base_dir);

}  // namespace hcsl::optics
