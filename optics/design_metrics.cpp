#include "optics/design_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "optics/planck.hpp"

namespace hcsl::optics {

namespace {

// Half width at half maximum of the (symmetric, unimodal) mirror-line response, by bisection.
double response_hwhm_um(double w, double b, double h) {
  const double half = 0.5 * mirror_line_response(0.0, w, b, h);
  double lo = 0.0, hi = 0.5 * w + 0.5 * b + h;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (mirror_line_response(mid, w, b, h) > half ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

DesignReport evaluate_design(const ProjectorDesign& design) {
  ProjectorModel model(design, 1, ProjectorModel::Tables::per_wavelength_only);
  const Dmd& dmd = design.dmd;
  const Grating& g = design.grating;
  const WavelengthGrid& grid = model.grid();
  DesignReport report;
  DesignSummary& s = report.summary;
  DesignCurves& c = report.curves;

  const double axis_um =
      dmd.dispersion_axis == DispersionAxis::columns ? dmd.width_um() : dmd.height_um();
  const double half_axis_mm = 0.5e-3 * axis_um;
  s.dmd_axis_mm = 2.0 * half_axis_mm;
  s.band_on_dmd_min_nm = model.wavelength_at_position_nm(-half_axis_mm);
  s.band_on_dmd_max_nm = model.wavelength_at_position_nm(half_axis_mm);
  if (s.band_on_dmd_min_nm > s.band_on_dmd_max_nm)
    std::swap(s.band_on_dmd_min_nm, s.band_on_dmd_max_nm);

  const double f_mm = design.achromat.focal_length_mm;
  auto position = [&](double nm) {
    Diffraction d = diffract(g, nm, g.order);
    if (d.evanescent) return HUGE_VAL;
    return f_mm * std::tan(d.angle_rad - model.center_angle_rad());
  };
  const double xa = position(design.band_min_nm), xb = position(design.band_max_nm);
  s.goal_span_mm = std::isinf(xa) || std::isinf(xb) ? HUGE_VAL : std::abs(xb - xa);
  s.goal_fits = std::abs(xa) <= half_axis_mm && std::abs(xb) <= half_axis_mm;

  const double centre_nm = model.wavelength_at_position_nm(0.0);
  const double disp_nm_per_um = linear_dispersion_nm_per_mm(g, centre_nm, g.order, f_mm) * 1e-3;
  s.nm_per_column_pitch = disp_nm_per_um * dmd.column_pitch_um();
  s.nm_per_row_pitch = disp_nm_per_um * dmd.line_spacing_um();
  const double f_ratio = f_mm / design.collimator_focal_length_mm;
  const double alpha = g.incidence_deg * 3.14159265358979323846 / 180.0;
  const double h = 0.5 * std::sqrt(dmd.fill_factor) * dmd.column_pitch_um();
  s.slit_limited_nm = design.slit_width_um * f_ratio * std::cos(alpha) /
                      std::cos(diffract(g, centre_nm, g.order).angle_rad) * disp_nm_per_um;

  // Stripes along the slit axis: lit extent / max(line spacing, blur FWHM (sqrt 3 R for a disc)).
  const double slit_axis_um =
      dmd.dispersion_axis == DispersionAxis::columns ? dmd.height_um() : dmd.width_um();
  const double lit_um = std::min(slit_axis_um, design.slit_height_mm * 1e3 * f_ratio);
  std::vector<double> blurs;

  double first_power = 0.0, second_power = 0.0, thr_sum = 0.0, thr_min = HUGE_VAL;
  int in_band = 0;
  s.second_order_min_nm = HUGE_VAL;
  s.second_order_max_nm = 0.0;
  for (int k = 0; k < grid.count; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const double nm = grid.at(k);
    const double phi = model.slit_power_w_per_nm()[kk];
    const bool first_on = std::abs(model.position_mm(1, k)) <= half_axis_mm;
    const bool second_on = std::abs(model.position_mm(2, k)) <= half_axis_mm;
    const double t1 = model.throughput(1)[kk] * dmd.fill_factor;
    const double t2 = model.throughput(2)[kk] * dmd.fill_factor;
    if (first_on) first_power += phi * t1 * grid.step_nm;
    if (second_on && phi * t2 > 0.0) {
      second_power += phi * t2 * grid.step_nm;
      s.second_order_min_nm = std::min(s.second_order_min_nm, nm);
      s.second_order_max_nm = std::max(s.second_order_max_nm, nm);
    }
    if (nm < design.band_min_nm - 1e-9 || nm > design.band_max_nm + 1e-9) continue;
    Diffraction d = diffract(g, nm, g.order);
    const double disp =
        d.evanescent ? 0.0 : linear_dispersion_nm_per_mm(g, nm, g.order, f_mm) * 1e-3;
    const double w = d.evanescent
                         ? 0.0
                         : design.slit_width_um * f_ratio * std::cos(alpha) / std::cos(d.angle_rad);
    const double b = model.blur_diameter_um(k);
    blurs.push_back(b);
    const double thr = first_on ? t1 : 0.0;
    c.wavelength_nm.push_back(nm);
    c.position_mm.push_back(d.evanescent ? HUGE_VAL : model.position_mm(1, k));
    c.resolution_nm.push_back(2.0 * response_hwhm_um(w, b, h) * disp);
    c.slit_limited_nm.push_back(w * disp);
    c.blur_limited_nm.push_back(b * disp);
    c.mirror_limited_nm.push_back(h * disp);
    c.throughput.push_back(thr);
    const double slit_fraction = std::min(1.0, lit_um / (design.slit_height_mm * 1e3 * f_ratio));
    const double photon_j = kPlanckJs * kSpeedOfLightMPerS / (nm * 1e-9);
    c.photons_per_s_nm.push_back(phi * thr * slit_fraction / photon_j);
    thr_sum += thr;
    thr_min = std::min(thr_min, thr);
    ++in_band;
    if (first_on && c.resolution_nm.back() > 0.0)
      s.spectral_channels += grid.step_nm / c.resolution_nm.back();
    s.power_w += phi * thr * slit_fraction * grid.step_nm;
    s.blur_limited_max_nm = std::max(s.blur_limited_max_nm, b * disp);
  }
  if (s.second_order_max_nm == 0.0) s.second_order_min_nm = 0.0;
  s.second_order_fraction = first_power > 0.0 ? second_power / first_power : 0.0;
  s.throughput_mean = in_band ? thr_sum / in_band : 0.0;
  s.throughput_min = in_band ? thr_min : 0.0;
  s.resolution_median_nm = median(c.resolution_nm);
  s.resolution_max_nm = c.resolution_nm.empty()
                            ? 0.0
                            : *std::max_element(c.resolution_nm.begin(), c.resolution_nm.end());
  const double spatial_um = std::max(dmd.line_spacing_um(), std::sqrt(3.0) * 0.5 * median(blurs));
  s.stripes = static_cast<int>(std::floor(lit_um / spatial_um));
  return report;
}

}  // namespace hcsl::optics
