#include "optics/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"

namespace hcsl::optics {

WavelengthGrid WavelengthGrid::covering(double min_nm, double max_nm, double step_nm) {
  if (!(step_nm > 0.0) || !(max_nm >= min_nm) || !std::isfinite(min_nm) || !std::isfinite(max_nm))
    throw ValueError("wavelength grid: expected min_nm <= max_nm and step_nm > 0");
  WavelengthGrid g;
  g.start_nm = min_nm;
  g.step_nm = step_nm;
  g.count = static_cast<int>(std::floor((max_nm - min_nm) / step_nm + 1e-9)) + 1;
  return g;
}

double integrate(const WavelengthGrid& grid, const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  double sum = 0.5 * (values.front() + values.back());
  for (std::size_t i = 1; i + 1 < values.size(); ++i) sum += values[i];
  return sum * grid.step_nm;
}

double SampledSpectrum::at(double nm) const {
  if (wavelength_nm.empty() || nm < wavelength_nm.front() || nm > wavelength_nm.back())
    return outside;
  auto it = std::upper_bound(wavelength_nm.begin(), wavelength_nm.end(), nm);
  if (it == wavelength_nm.end()) return value.back();
  std::size_t i = static_cast<std::size_t>(it - wavelength_nm.begin());
  double t = (nm - wavelength_nm[i - 1]) / (wavelength_nm[i] - wavelength_nm[i - 1]);
  return value[i - 1] + t * (value[i] - value[i - 1]);
}

std::vector<double> SampledSpectrum::sample(const WavelengthGrid& grid) const {
  std::vector<double> out(static_cast<std::size_t>(grid.count));
  for (int i = 0; i < grid.count; ++i) out[static_cast<std::size_t>(i)] = at(grid.at(i));
  return out;
}

SampledSpectrum make_spectrum(std::vector<double> wavelength_nm, std::vector<double> value,
                              const std::string& what) {
  if (wavelength_nm.size() != value.size() || wavelength_nm.empty())
    throw ValueError(what + ": expected at least one (wavelength_nm, value) pair");
  for (std::size_t i = 0; i < wavelength_nm.size(); ++i) {
    if (!std::isfinite(wavelength_nm[i]) || !std::isfinite(value[i]))
      throw ValueError(what + ": entry " + std::to_string(i) + " is not finite");
    if (i > 0 && !(wavelength_nm[i] > wavelength_nm[i - 1]))
      throw ValueError(what + ": wavelengths must increase strictly (entry " + std::to_string(i) +
                       ")");
  }
  SampledSpectrum s;
  s.wavelength_nm = std::move(wavelength_nm);
  s.value = std::move(value);
  return s;
}

SampledSpectrum read_spectrum_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open the spectrum table");
  std::vector<double> nm, v;
  std::string line;
  int line_no = 0;
  bool header_allowed = true;  // only the first non-comment line may be a header
  while (std::getline(in, line)) {
    ++line_no;
    auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double a = 0.0, b = 0.0;
    if (!(fields >> a >> b)) {
      if (header_allowed) {
        header_allowed = false;
        continue;
      }
      throw ValueError(path.string() + ":" + std::to_string(line_no) +
                       ": expected two numbers 'wavelength_nm,value'");
    }
    header_allowed = false;
    nm.push_back(a);
    v.push_back(b);
  }
  return make_spectrum(std::move(nm), std::move(v), path.string());
}

}  // namespace hcsl::optics
