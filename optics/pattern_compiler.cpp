#include "optics/pattern_compiler.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace hcsl::optics {

PatternCompiler::PatternCompiler(const ProjectorModel& model, const SpectralSelection& selection,
                                 int bits)
    : m_model(model), m_bits(bits) {
  if (bits != 1 && bits != 8)
    throw ValueError(fmt::format("DMD frames are 1- or 8-bit, got {} bits", bits));
  if (bits == 1 && !selection.binary())
    throw ValueError(
        "an arbitrary spectrum needs 8-bit frames (bits = 8); binary frames pass bands");
  const Dmd& dmd = model.design().dmd;
  const std::size_t n = static_cast<std::size_t>(dmd.rows) * dmd.columns;
  m_stripe.assign(n, -1);
  m_pass.assign(n, 0.0f);
  // The selection depends only on the dispersion line: evaluate it once per line.
  std::vector<float> line_pass(static_cast<std::size_t>(dmd.dispersion_lines()));
  for (int l = 0; l < dmd.dispersion_lines(); ++l) {
    const double nm = model.wavelength_at_position_nm(dmd.dispersion_line_position_um(l) * 1e-3);
    double w = selection.weight(nm);
    w = bits == 1 ? (w >= 0.5 ? 1.0 : 0.0) : std::round(w * 255.0) / 255.0;
    line_pass[static_cast<std::size_t>(l)] = static_cast<float>(w);
    m_passes_light = m_passes_light || w > 0.0;
  }
  for (int r = 0; r < dmd.rows; ++r)
    for (int c = 0; c < dmd.columns; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * dmd.columns + c;
      m_stripe[i] = model.stripe_of(r, c);
      m_pass[i] = line_pass[static_cast<std::size_t>(dmd.dispersion_line(r, c))];
    }
}

void PatternCompiler::compile_into(const std::vector<std::uint8_t>& code, DmdFrame& frame) const {
  if (static_cast<int>(code.size()) != m_model.stripes())
    throw ValueError(fmt::format("a code has {} entries; the projector model has {} stripes",
                                 code.size(), m_model.stripes()));
  const Dmd& dmd = m_model.design().dmd;
  frame.rows = dmd.rows;
  frame.columns = dmd.columns;
  frame.value.resize(m_stripe.size());
  const std::int32_t* stripe = m_stripe.data();
  const float* pass = m_pass.data();
  float* out = frame.value.data();
  for (std::size_t i = 0, n = m_stripe.size(); i < n; ++i) {
    const std::int32_t s = stripe[i];
    out[i] = (s >= 0 && code[static_cast<std::size_t>(s)]) ? pass[i] : 0.0f;
  }
}

std::pair<double, double> dmd_first_order_span_nm(const ProjectorModel& model) {
  const Dmd& dmd = model.design().dmd;
  auto at = [&](int line) {
    return model.wavelength_at_position_nm(dmd.dispersion_line_position_um(line) * 1e-3);
  };
  const double a = at(0), b = at(dmd.dispersion_lines() - 1);
  return {std::min(a, b), std::max(a, b)};
}

DmdFrame PatternCompiler::compile(const std::vector<std::uint8_t>& code) const {
  DmdFrame frame;
  compile_into(code, frame);
  return frame;
}

std::vector<std::vector<double>> lit_stripe_photon_spectra(const ProjectorModel& model,
                                                           const SpectralSelection& band) {
  PatternCompiler compiler(model, band, band.binary() ? 1 : 8);
  StripeRadiance L = model.project(
      compiler.compile(std::vector<std::uint8_t>(static_cast<std::size_t>(model.stripes()), 1)));
  std::vector<double> photons = to_photons_per_s_nm(L.grid, L.w_per_nm);
  const auto count = static_cast<std::size_t>(L.grid.count);
  std::vector<std::vector<double>> out(static_cast<std::size_t>(L.stripes));
  for (std::size_t s = 0; s < out.size(); ++s)
    out[s].assign(photons.begin() + static_cast<std::ptrdiff_t>(s * count),
                  photons.begin() + static_cast<std::ptrdiff_t>((s + 1) * count));
  return out;
}

std::vector<double> lit_stripe_photon_spectrum(const ProjectorModel& model,
                                               const SpectralSelection& band) {
  const auto per_stripe = lit_stripe_photon_spectra(model, band);
  std::vector<double> mean(static_cast<std::size_t>(model.grid().count), 0.0);
  for (const auto& stripe : per_stripe)
    for (std::size_t k = 0; k < mean.size(); ++k)
      mean[k] += stripe[k] / static_cast<double>(per_stripe.size());
  return mean;
}

double stripe_photon_irradiance_per_s_mm2(const ProjectorModel& model,
                                          const std::vector<double>& photons_per_s_nm) {
  const double per_stripe = integrate(model.grid(), photons_per_s_nm);
  const auto& d = model.design();
  return per_stripe / (d.field_width_mm / model.stripes() * d.stripe_length_mm);
}

DecodedFrame decode_frame(const ProjectorModel& model, const DmdFrame& frame) {
  const Dmd& dmd = model.design().dmd;
  if (frame.rows != dmd.rows || frame.columns != dmd.columns)
    throw ValueError(fmt::format("DMD frame is {} x {} (columns x rows); the DMD has {} x {}",
                                 frame.columns, frame.rows, dmd.columns, dmd.rows));
  const int lines = dmd.dispersion_lines();
  const int stripes = model.stripes();
  std::vector<double> on(static_cast<std::size_t>(stripes) * lines, 0.0), all(on.size(), 0.0);
  for (int r = 0; r < dmd.rows; ++r)
    for (int c = 0; c < dmd.columns; ++c) {
      const int s = model.stripe_of(r, c);
      if (s < 0) continue;
      const std::size_t i = static_cast<std::size_t>(s) * lines + dmd.dispersion_line(r, c);
      on[i] += frame.at(r, c);
      all[i] += 1.0;
    }
  DecodedFrame out;
  out.code.assign(static_cast<std::size_t>(stripes), 0);
  out.passbands_nm.resize(static_cast<std::size_t>(stripes));
  const double half_line_mm = 0.5e-3 * dmd.line_spacing_um();
  for (int s = 0; s < stripes; ++s) {
    auto& bands = out.passbands_nm[static_cast<std::size_t>(s)];
    for (int l = 0; l < lines; ++l) {
      const std::size_t i = static_cast<std::size_t>(s) * lines + l;
      if (all[i] == 0.0 || on[i] < 0.5 * all[i]) continue;
      out.code[static_cast<std::size_t>(s)] = 1;
      const double x = dmd.dispersion_line_position_um(l) * 1e-3;
      double a = model.wavelength_at_position_nm(x - half_line_mm);
      double b = model.wavelength_at_position_nm(x + half_line_mm);
      if (a > b) std::swap(a, b);
      if (!bands.empty() && std::abs(bands.back().second - a) < 1e-9 * std::max(1.0, a))
        bands.back().second = b;
      else
        bands.emplace_back(a, b);
    }
  }
  return out;
}

}  // namespace hcsl::optics
