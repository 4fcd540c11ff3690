// Wavelength grids and sampled spectra (wavelength in nm): linear interpolation, trapezoid
// integration, and tables read from CSV (measured lamp, filter, QE or material curves).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hcsl::optics {

// A uniform wavelength grid: start_nm, start_nm + step_nm, ..., count samples.
struct WavelengthGrid {
  double start_nm = 400.0;
  double step_nm = 1.0;
  int count = 351;

  double at(int i) const { return start_nm + step_nm * i; }
  double end_nm() const { return at(count - 1); }
  // The grid covering [min_nm, max_nm] (both ends included) with the given step.
  static WavelengthGrid covering(double min_nm, double max_nm, double step_nm);
};

// Trapezoid rule over the grid (units: value x nm).
double integrate(const WavelengthGrid& grid, const std::vector<double>& values);

// A tabulated spectrum: strictly increasing wavelengths with values; linear interpolation,
// `outside` beyond the table (default 0: nothing is assumed where nothing was measured).
struct SampledSpectrum {
  std::vector<double> wavelength_nm;
  std::vector<double> value;
  double outside = 0.0;

  double at(double nm) const;
  bool empty() const { return wavelength_nm.empty(); }
  std::vector<double> sample(const WavelengthGrid& grid) const;
};

// Builds a spectrum from (nm, value) pairs; throws ValueError naming `what` unless the
// wavelengths are strictly increasing and finite.
SampledSpectrum make_spectrum(std::vector<double> wavelength_nm, std::vector<double> value,
                              const std::string& what);

// Reads a two-column CSV "wavelength_nm,value" (one optional header line, '#' comments).
// Errors name the file and the line.
SampledSpectrum read_spectrum_csv(const std::filesystem::path& path);

}  // namespace hcsl::optics
