#include "optics/spectral_selection.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace hcsl::optics {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

SpectralSelection from_intervals(std::vector<std::pair<double, double>> iv,
                                 const std::string& what) {
  for (const auto& [lo, hi] : iv)
    if (!(hi > lo) || std::isnan(lo) || std::isnan(hi))
      throw ValueError(what + ": a band needs min_nm < max_nm");
  std::sort(iv.begin(), iv.end());
  for (std::size_t i = 1; i < iv.size(); ++i)
    if (iv[i].first < iv[i - 1].second)
      throw ValueError(fmt::format("{}: bands {:g}-{:g} nm and {:g}-{:g} nm overlap", what,
                                   iv[i - 1].first, iv[i - 1].second, iv[i].first, iv[i].second));
  SpectralSelection s;
  s.kind = SpectralSelection::Kind::intervals;
  s.intervals_nm = std::move(iv);
  return s;
}
}  // namespace

double SpectralSelection::weight(double nm) const {
  switch (kind) {
    case Kind::full:
      return 1.0;
    case Kind::intervals:
      for (const auto& [lo, hi] : intervals_nm)
        if (nm >= lo && nm <= hi) return 1.0;
      return 0.0;
    case Kind::spectrum:
      return std::clamp(weights.at(nm), 0.0, 1.0);
  }
  return 0.0;
}

std::string SpectralSelection::describe() const {
  if (kind == Kind::full) return "full";
  if (kind == Kind::spectrum) return fmt::format("spectrum ({} samples)", weights.value.size());
  std::string out;
  for (const auto& [lo, hi] : intervals_nm) {
    if (!out.empty()) out += ",";
    out += std::isinf(hi) ? fmt::format("{:g}-inf", lo) : fmt::format("{:g}-{:g}", lo, hi);
  }
  return out + " nm";
}

std::pair<double, double> SpectralSelection::envelope_nm() const {
  if (kind == Kind::full) return {0.0, 0.0};
  if (kind == Kind::spectrum) return {weights.wavelength_nm.front(), weights.wavelength_nm.back()};
  double lo = intervals_nm.front().first, hi = intervals_nm.back().second;
  return {lo, std::min(hi, kOpenBandMaxNm)};  // capture.json keeps finite numbers
}

SpectralSelection full_band() {
  return {};
}

SpectralSelection band_between(double min_nm, double max_nm) {
  return from_intervals({{min_nm, max_nm}}, "band");
}

SpectralSelection bands_around(const std::vector<double>& centers_nm, double width_nm) {
  std::vector<std::pair<double, double>> iv;
  for (double c : centers_nm) iv.emplace_back(c - 0.5 * width_nm, c + 0.5 * width_nm);
  return from_intervals(std::move(iv), "bands");
}

SpectralSelection parse_spectral_selection(const ConfigNode& node, const std::string& key,
                                           const std::string& base_dir) {
  if (!node.has(key)) return full_band();
  ConfigNode b = node.child(key);
  const std::string where = b.file_name() + ":" + std::to_string(b.line()) + ": " + b.key_path();
  try {
    if (b.is_string()) {
      if (b.as_string() != "full") b.fail("expected \"full\" or an object describing the band");
      return full_band();
    }
    if (!b.is_object()) b.fail("expected \"full\" or an object describing the band");
    if (b.has("min_nm") || b.has("max_nm"))
      return band_between(b.number("min_nm", 0.0), b.number("max_nm", kInf));
    if (b.has("bands_nm")) {
      std::vector<std::pair<double, double>> iv;
      for (const auto& e : b.child("bands_nm").elements()) {
        auto v = e.as_numbers(2);
        iv.emplace_back(v[0], v[1]);
      }
      if (iv.empty()) b.fail_key("bands_nm", "needs at least one [min_nm, max_nm] pair");
      return from_intervals(std::move(iv), "bands_nm");
    }
    if (b.has("centers_nm")) {
      auto centers = b.child("centers_nm").as_numbers();
      if (centers.empty()) b.fail_key("centers_nm", "needs at least one centre wavelength");
      return bands_around(centers, b.number_in("width_nm", 1e-3, 1e4));
    }
    SpectralSelection s;
    s.kind = SpectralSelection::Kind::spectrum;
    if (b.has("spectrum")) {
      std::vector<double> nm, w;
      for (const auto& e : b.child("spectrum").elements()) {
        auto v = e.as_numbers(2);
        nm.push_back(v[0]);
        w.push_back(v[1]);
      }
      s.weights = make_spectrum(std::move(nm), std::move(w), where + ".spectrum");
    } else if (b.has("spectrum_csv")) {
      s.weights = read_spectrum_csv(std::filesystem::path(base_dir) / b.string("spectrum_csv"));
    } else {
      b.fail(
          "expected one of min_nm/max_nm, bands_nm, centers_nm + width_nm, spectrum, spectrum_csv");
    }
    for (double w : s.weights.value)
      if (w < 0.0 || w > 1.0) b.fail("spectrum weights must lie in [0, 1] (1 = every mirror on)");
    return s;
  } catch (const ConfigError&) {
    throw;
  } catch (const ValueError& e) {
    throw ValueError(where + ": " + e.what());
  }
}

}  // namespace hcsl::optics
