#include "optics/projector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "optics/planck.hpp"

namespace hcsl::optics {

namespace {

constexpr double kPi = std::numbers::pi;

// Nodes and weights of the semicircle density (2 / pi) sqrt(1 - t^2) on [-1, 1]
// (Gauss-Chebyshev of the second kind: t_i = cos(i pi / (n + 1)), c_i = 2 / (n + 1) sin^2). The
// 1-D projection of a uniform disc is this density, so a defocus disc of radius R blurs f into
// sum_i c_i f(x - R t_i). The nodes must be denser than the features of f (else the discrete
// kernel leaves ripples): tables of n = 8 .. 256 nodes, the smallest that suffices is used.
struct DiscQuadrature {
  std::vector<double> t, c;
  explicit DiscQuadrature(int n) {
    for (int i = 1; i <= n; ++i) {
      const double a = i * kPi / (n + 1);
      t.push_back(std::cos(a));
      c.push_back(2.0 / (n + 1) * std::sin(a) * std::sin(a));
    }
  }
};
const std::array<DiscQuadrature, 6> kDiscTables = {DiscQuadrature(8),   DiscQuadrature(16),
                                                   DiscQuadrature(32),  DiscQuadrature(64),
                                                   DiscQuadrature(128), DiscQuadrature(256)};
// Node spacing is about pi R / (n + 1); ask for at most half the smoothing width.
const DiscQuadrature& disc_for(double radius, double smoothing) {
  for (const auto& q : kDiscTables)
    if (kPi * radius / static_cast<double>(q.t.size() + 1) <= 0.5 * smoothing) return q;
  return kDiscTables.back();
}

// Cumulative of the diamond's profile w(x) = 2 (h - |x|) on [-h, h] (area 2 h^2).
double diamond_cumulative(double x, double h) {
  if (x <= -h) return 0.0;
  if (x >= h) return 2.0 * h * h;
  if (x <= 0.0) return (x + h) * (x + h);
  return 2.0 * h * h - (h - x) * (h - x);
}

// The slit rect (unit integral, width w) seen through the diamond profile.
double rect_through_diamond(double offset_um, double w, double h) {
  if (w < 1e-9) return std::max(0.0, 2.0 * (h - std::abs(offset_um)));
  return (diamond_cumulative(offset_um + 0.5 * w, h) - diamond_cumulative(offset_um - 0.5 * w, h)) /
         w;
}

}  // namespace

double mirror_line_response(double offset_um, double w, double b, double h) {
  if (b < 1e-9) return rect_through_diamond(offset_um, w, h);
  // The sharpest feature of the slit image seen through a mirror is its edge ramp (2 h wide).
  const DiscQuadrature& disc = disc_for(0.5 * b, 2.0 * h);
  double q = 0.0;
  for (std::size_t i = 0; i < disc.t.size(); ++i)
    q += disc.c[i] * rect_through_diamond(offset_um - 0.5 * b * disc.t[i], w, h);
  return q;
}

double StripeRadiance::stripe_power_w(int stripe) const {
  std::vector<double> row(w_per_nm.begin() + static_cast<std::ptrdiff_t>(stripe) * grid.count,
                          w_per_nm.begin() + static_cast<std::ptrdiff_t>(stripe + 1) * grid.count);
  return integrate(grid, row);
}

double StripeRadiance::total_power_w() const {
  double sum = 0.0;
  for (int s = 0; s < stripes; ++s) sum += stripe_power_w(s);
  return sum;
}

std::vector<double> to_photons_per_s_nm(const WavelengthGrid& grid,
                                        const std::vector<double>& w_per_nm) {
  std::vector<double> out(w_per_nm.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double nm = grid.at(static_cast<int>(i % static_cast<std::size_t>(grid.count)));
    out[i] = w_per_nm[i] / (kPlanckJs * kSpeedOfLightMPerS / (nm * 1e-9));
  }
  return out;
}

ProjectorModel::ProjectorModel(const ProjectorDesign& design, int stripes, Tables tables)
    : m_design(design), m_stripes(stripes), m_frames(tables == Tables::frames) {
  const Dmd& dmd = m_design.dmd;
  const double f_ratio = m_design.achromat.focal_length_mm / m_design.collimator_focal_length_mm;
  m_slit_image_height_um = m_design.slit_height_mm * 1e3 * f_ratio;
  // Slit lines under the slit image, centred on the array.
  m_line_lit.assign(static_cast<std::size_t>(dmd.slit_lines()), 0);
  int lit = 0, first_lit = -1;
  for (int l = 0; l < dmd.slit_lines(); ++l)
    if (std::abs(dmd.slit_line_position_um(l)) <= 0.5 * m_slit_image_height_um) {
      m_line_lit[static_cast<std::size_t>(l)] = 1;
      if (first_lit < 0) first_lit = l;
      ++lit;
    }
  if (stripes < 1) throw ValueError("projector: the number of stripes must be at least 1");
  if (lit < stripes)
    throw ValueError(fmt::format(
        "{}: {} stripes need at least {} mirror lines along the DMD's slit axis; the slit image "
        "({:.3g} mm high on the DMD) covers {}",
        m_design.label(), stripes, stripes, m_slit_image_height_um * 1e-3, lit));
  m_lines_per_stripe = lit / stripes;
  m_first_line = first_lit + (lit - stripes * m_lines_per_stripe) / 2;
  build_wavelength_tables();
}

void ProjectorModel::build_wavelength_tables() {
  const auto& d = m_design;
  const Grating& g = d.grating;
  const int m = g.order;
  const double f_mm = d.achromat.focal_length_mm;
  // The centre of the DMD: a given wavelength, or the middle (in angle) of the design band.
  auto first_order_angle = [&](double nm, const char* what) {
    Diffraction r = diffract(g, nm, m);
    if (r.evanescent)
      throw ValueError(fmt::format("{}: order {} of {:g} grooves/mm is evanescent at {} = {:g} nm",
                                   d.label(), m, g.grooves_per_mm, what, nm));
    return r.angle_rad;
  };
  m_center_angle = d.center_wavelength_nm > 0.0
                       ? first_order_angle(d.center_wavelength_nm, "center_wavelength_nm")
                       : 0.5 * (first_order_angle(d.band_min_nm, "band min") +
                                first_order_angle(d.band_max_nm, "band max"));
  const double alpha = d.grating.incidence_deg * kPi / 180.0;
  const double slit_area_m2 = d.slit_width_um * 1e-6 * d.slit_height_mm * 1e-3;
  const double na = d.accepted_numerical_aperture();
  const double etendue_m2_sr = slit_area_m2 * kPi * na * na;
  const double f_ratio = d.achromat.focal_length_mm / d.collimator_focal_length_mm;

  const std::size_t n = static_cast<std::size_t>(d.grid.count);
  m_slit_power.assign(n, 0.0);
  m_throughput1.assign(n, 0.0);
  m_throughput2.assign(n, 0.0);
  m_position1.assign(n, HUGE_VAL);
  m_position2.assign(n, HUGE_VAL);
  m_blur_um.assign(n, 0.0);
  m_weights1.assign(n, {});
  m_weights2.assign(n, {});
  for (std::size_t k = 0; k < n; ++k) {
    const double nm = d.grid.at(static_cast<int>(k));
    m_slit_power[k] = d.source_radiance_w_per_m2_sr_nm(nm) * etendue_m2_sr;
    const double dove = dove_transmission(d.dove_prism, nm).unpolarized();
    const double filter = d.filter_transmission_at(nm);
    // Every stage but the DMD fill factor (carried by the mirror profile); two passes through
    // the grating, the achromat and the DMD window.
    const double common = d.collimator_transmission * d.achromat.transmission *
                          d.achromat.transmission * d.dmd.window_transmission *
                          d.dmd.window_transmission * d.dmd.mirror_reflectivity *
                          d.dmd.diffraction_efficiency * d.lens2_transmission * dove *
                          d.cylindrical_transmission * filter;
    for (int order : {m, 2 * m}) {
      Diffraction r = diffract(g, nm, order);
      if (r.evanescent) continue;
      const double turn = r.angle_rad - m_center_angle;
      if (std::abs(turn) >= 0.49 * kPi) continue;  // leaves the achromat sideways
      const double eta = efficiency(g, nm, order);
      const double position_mm = f_mm * std::tan(turn);
      const double slit_image_width_um =
          d.slit_width_um * f_ratio * std::cos(alpha) / std::cos(r.angle_rad);
      const double blur_um = defocus_blur_um(nm, position_mm);
      if (order == m)
        m_blur_um[k] = blur_um;  // the return pass' spatial blur uses the first order's
      auto weights = m_frames ? line_weights(position_mm * 1e3, slit_image_width_um, blur_um)
                              : std::vector<LineWeight>{};
      if (order == m) {
        m_throughput1[k] = common * eta * eta;
        m_position1[k] = position_mm;
        m_weights1[k] = std::move(weights);
      } else {
        m_throughput2[k] = common * eta * eta;
        m_position2[k] = position_mm;
        m_weights2[k] = std::move(weights);
      }
    }
  }
}

double ProjectorModel::defocus_blur_um(double wavelength_nm, double position_mm) const {
  const auto& d = m_design;
  double defocus_um = d.achromat.focal_shift_um(wavelength_nm);
  const double tilt = std::sin(d.dmd.array_tilt_deg * kPi / 180.0);
  if (tilt != 0.0) {
    if (d.dmd.dispersion_axis == DispersionAxis::columns) {
      defocus_um += position_mm * 1e3 * tilt;  // the array's x axis carries wavelength
    } else {
      // x is the slit axis: the defocus varies from stripe to stripe; the model (per
      // wavelength) takes its rms over the lit slit image, added in quadrature.
      const double half_um = 0.5 * std::min(m_slit_image_height_um, d.dmd.width_um());
      defocus_um = std::hypot(defocus_um, half_um * tilt / std::sqrt(3.0));
    }
  }
  return std::abs(defocus_um) * d.beam_diameter_mm() / d.achromat.focal_length_mm;
}

std::vector<ProjectorModel::LineWeight> ProjectorModel::line_weights(double u_um, double w_um,
                                                                     double blur_um) const {
  const Dmd& dmd = m_design.dmd;
  const double h = 0.5 * std::sqrt(dmd.fill_factor) * dmd.column_pitch_um();
  const double reach = 0.5 * w_um + 0.5 * blur_um + h;
  const double s = dmd.line_spacing_um();
  const double centre_line = u_um / s + 0.5 * (dmd.dispersion_lines() - 1);
  const int lo = std::max(0, static_cast<int>(std::floor(centre_line - reach / s)));
  const int hi =
      std::min(dmd.dispersion_lines() - 1, static_cast<int>(std::ceil(centre_line + reach / s)));
  std::vector<LineWeight> out;
  for (int line = lo; line <= hi; ++line) {
    const double q =
        mirror_line_response(dmd.dispersion_line_position_um(line) - u_um, w_um, blur_um, h);
    if (q > 0.0) out.push_back({line, q / m_slit_image_height_um});
  }
  return out;
}

int ProjectorModel::stripe_of(int row, int column) const {
  const int line = m_design.dmd.slit_line(row, column);
  if (!m_line_lit[static_cast<std::size_t>(line)]) return -1;
  const int rel = line - m_first_line;
  if (rel < 0) return -1;
  const int s = rel / m_lines_per_stripe;
  return s < m_stripes ? s : -1;
}

double ProjectorModel::wavelength_at_position_nm(double position_mm) const {
  const auto& g = m_design.grating;
  const double beta = m_center_angle + std::atan(position_mm / m_design.achromat.focal_length_mm);
  return g.period_nm() * (std::sin(g.incidence_deg * kPi / 180.0) + std::sin(beta)) / g.order;
}

double ProjectorModel::mirror_wavelength_nm(int row, int column) const {
  const Dmd& dmd = m_design.dmd;
  return wavelength_at_position_nm(
      dmd.dispersion_line_position_um(dmd.dispersion_line(row, column)) * 1e-3);
}

DmdFrame ProjectorModel::white_frame() const {
  DmdFrame f;
  f.rows = m_design.dmd.rows;
  f.columns = m_design.dmd.columns;
  f.value.assign(static_cast<std::size_t>(f.rows) * f.columns, 1.0f);
  return f;
}

StripeRadiance ProjectorModel::project(const DmdFrame& frame) const {
  if (!m_frames)
    throw ValueError("ProjectorModel built for per-wavelength tables only cannot project frames");
  const Dmd& dmd = m_design.dmd;
  if (frame.rows != dmd.rows || frame.columns != dmd.columns ||
      frame.value.size() != static_cast<std::size_t>(frame.rows) * frame.columns)
    throw ValueError(fmt::format("DMD frame is {} x {} (columns x rows); the DMD has {} x {}",
                                 frame.columns, frame.rows, dmd.columns, dmd.rows));
  // Histogram of ON mirrors per (stripe, dispersion line).
  const int lines = dmd.dispersion_lines();
  std::vector<double> hist(static_cast<std::size_t>(m_stripes) * lines, 0.0);
  for (int r = 0; r < dmd.rows; ++r)
    for (int c = 0; c < dmd.columns; ++c) {
      const float v = frame.at(r, c);
      if (v == 0.0f) continue;
      const int s = stripe_of(r, c);
      if (s < 0) continue;
      hist[static_cast<std::size_t>(s) * lines + dmd.dispersion_line(r, c)] +=
          std::clamp(v, 0.0f, 1.0f);
    }
  StripeRadiance out;
  out.grid = m_design.grid;
  out.stripes = m_stripes;
  const int n = m_design.grid.count;
  out.w_per_nm.assign(static_cast<std::size_t>(m_stripes) * n, 0.0);
  const double stripe_height_um = m_lines_per_stripe * dmd.line_spacing_um();
  std::vector<double> column(static_cast<std::size_t>(m_stripes));
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    for (int s = 0; s < m_stripes; ++s) {
      const double* h = &hist[static_cast<std::size_t>(s) * lines];
      double first = 0.0, second = 0.0;
      for (const auto& lw : m_weights1[kk]) first += h[lw.line] * lw.weight;
      for (const auto& lw : m_weights2[kk]) second += h[lw.line] * lw.weight;
      column[static_cast<std::size_t>(s)] =
          m_slit_power[kk] * (m_throughput1[kk] * first + m_throughput2[kk] * second);
    }
    // Return-pass defocus blurs the stripe edges: stripe s' puts the fraction
    // sum_i c_i tri(R t_i / H - j) of its light into stripe s' + j (tri = autocorrelation of
    // two stripe-wide rects / H); what falls past the outer stripes leaves the stripe set.
    const double radius_um = 0.5 * m_blur_um[kk];
    const DiscQuadrature& disc = disc_for(radius_um, stripe_height_um);
    const int reach = static_cast<int>(std::ceil(radius_um / stripe_height_um)) + 1;
    for (int j = -reach; j <= reach; ++j) {
      double share = 0.0;
      for (std::size_t i = 0; i < disc.t.size(); ++i)
        share +=
            disc.c[i] * std::max(0.0, 1.0 - std::abs(radius_um * disc.t[i] / stripe_height_um - j));
      if (share <= 0.0) continue;
      for (int s = 0; s < m_stripes; ++s) {
        const int target = s + j;
        if (target < 0 || target >= m_stripes) continue;
        out.w_per_nm[static_cast<std::size_t>(target) * n + kk] +=
            share * column[static_cast<std::size_t>(s)];
      }
    }
  }
  return out;
}

}  // namespace hcsl::optics
