#include "optics/band_design.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "optics/pattern_compiler.hpp"

namespace hcsl::optics {

std::vector<BandMaterial> load_band_materials(const std::filesystem::path& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  std::vector<BandMaterial> out;
  const auto table = [](const ConfigNode& node, const char* key) {
    std::vector<double> nm, value;
    for (const auto& e : node.child(key).elements()) {
      const auto v = e.as_numbers(2);
      nm.push_back(v[0]);
      value.push_back(v[1]);
    }
    try {
      return make_spectrum(std::move(nm), std::move(value), key);
    } catch (const ValueError& e) {
      node.fail_key(key, e.what());
    }
  };
  for (const auto& node : root.child("materials").elements()) {
    BandMaterial m;
    m.name = node.string("name");
    if (m.name.empty()) node.fail_key("name", "must not be empty");
    for (const auto& other : out)
      if (other.name == m.name) node.fail_key("name", "'" + m.name + "' is named twice");
    const int given = int{node.has("scattering_spectrum")} +
                      int{node.has("scattering_spectrum_csv")} +
                      int{node.has("scattering_per_mm_spectrum")};
    if (given > 1)
      node.fail(
          "give one of scattering_spectrum, scattering_spectrum_csv, "
          "scattering_per_mm_spectrum");
    if (node.has("scattering_per_mm_spectrum")) {
      if (node.has("scattering_per_mm"))
        node.fail_key("scattering_per_mm",
                      "give either scattering_per_mm_spectrum or scattering_per_mm, not both");
      m.scattering_spectrum = table(node, "scattering_per_mm_spectrum");
      const double peak =
          *std::max_element(m.scattering_spectrum.value.begin(), m.scattering_spectrum.value.end());
      if (!(peak > 0.0) || !std::isfinite(peak))
        node.fail_key("scattering_per_mm_spectrum", "needs a positive finite peak");
      for (double v : m.scattering_spectrum.value)
        if (v < 0.0) node.fail_key("scattering_per_mm_spectrum", "coefficients must be >= 0");
      m.scattering_per_mm = peak;
      for (double& v : m.scattering_spectrum.value) v /= peak;
    } else {
      m.scattering_per_mm = node.number_in("scattering_per_mm", 0.0, 1e9, 1.0);
      if (node.has("scattering_spectrum"))
        m.scattering_spectrum = table(node, "scattering_spectrum");
      if (node.has("scattering_spectrum_csv"))
        m.scattering_spectrum =
            read_spectrum_csv(path.parent_path() / node.string("scattering_spectrum_csv"));
      for (double f : m.scattering_spectrum.value)
        if (!(f >= 0.0 && f <= 1.0))
          node.fail_key(
              node.has("scattering_spectrum") ? "scattering_spectrum" : "scattering_spectrum_csv",
              "factors must lie in [0, 1] (1 = scatters like the grey material)");
    }
    out.push_back(std::move(m));
  }
  if (out.empty()) root.fail_key("materials", "needs at least one material");
  root.reject_unknown_keys();
  return out;
}

SegmentResponses::SegmentResponses(const ProjectorModel& model, std::vector<BandMaterial> materials,
                                   double min_nm, double max_nm, int lines_per_segment)
    : m_materials(std::move(materials)), m_lines_per_segment(lines_per_segment) {
  if (lines_per_segment < 1)
    throw ValueError(fmt::format("lines per segment must be >= 1, got {}", lines_per_segment));
  const Dmd& dmd = model.design().dmd;
  const int lines = dmd.dispersion_lines();
  // Centred first-order wavelength of each line, as the pattern compiler evaluates it.
  std::vector<double> nm(static_cast<std::size_t>(lines));
  for (int l = 0; l < lines; ++l)
    nm[static_cast<std::size_t>(l)] =
        model.wavelength_at_position_nm(dmd.dispersion_line_position_um(l) * 1e-3);
  std::vector<int> order(static_cast<std::size_t>(lines));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return nm[static_cast<std::size_t>(a)] < nm[static_cast<std::size_t>(b)];
  });
  auto wl = [&](std::size_t p) { return nm[static_cast<std::size_t>(order[p])]; };
  std::size_t p0 = 0;
  while (p0 < order.size() && wl(p0) < min_nm) ++p0;
  std::size_t p1 = p0;
  while (p1 < order.size() && wl(p1) <= max_nm) ++p1;
  if (p1 - p0 < 2) {
    const auto span = dmd_first_order_span_nm(model);
    throw ValueError(fmt::format(
        "band design range {:g}-{:g} nm holds {} DMD dispersion lines (needs 2 or more): the DMD "
        "receives {:.1f}-{:.1f} nm",
        min_nm, max_nm, p1 - p0, span.first, span.second));
  }
  // Edges midway between neighbouring lines; the outer ones half a spacing out.
  auto edge_below = [&](std::size_t p) {
    return p > 0 ? 0.5 * (wl(p - 1) + wl(p)) : wl(p) - 0.5 * (wl(p + 1) - wl(p));
  };
  auto edge_above = [&](std::size_t p) {
    return p + 1 < order.size() ? 0.5 * (wl(p) + wl(p + 1)) : wl(p) + 0.5 * (wl(p) - wl(p - 1));
  };
  std::vector<int> segment_of_line(static_cast<std::size_t>(lines), -1);
  for (std::size_t p = p0; p < p1; p += static_cast<std::size_t>(lines_per_segment)) {
    const std::size_t q = std::min(p1, p + static_cast<std::size_t>(lines_per_segment));
    const int s = static_cast<int>(m_lines.size());
    int first = lines, last = -1;
    for (std::size_t i = p; i < q; ++i) {
      segment_of_line[static_cast<std::size_t>(order[i])] = s;
      first = std::min(first, order[i]);
      last = std::max(last, order[i]);
    }
    m_lines.emplace_back(first, last);
    m_edges_nm.push_back(edge_below(p));
  }
  m_edges_nm.push_back(edge_above(p1 - 1));
  const int count = segments();
  // Project each segment's lines (every stripe ON): photons per (s nm), mean over stripes.
  const WavelengthGrid& grid = model.grid();
  const auto k_count = m_materials.size();
  std::vector<double> d(static_cast<std::size_t>(count));
  std::vector<std::vector<double>> n(k_count, std::vector<double>(static_cast<std::size_t>(count)));
  std::vector<std::vector<double>> factor(k_count);
  for (std::size_t k = 0; k < k_count; ++k)
    for (int i = 0; i < grid.count; ++i)
      factor[k].push_back(
          m_materials[k].scattering_spectrum.empty()
              ? 1.0
              : std::clamp(m_materials[k].scattering_spectrum.at(grid.at(i)), 0.0, 1.0));
  // Per mirror: its segment when it lies in a stripe (-1 otherwise).
  std::vector<int> mirror_segment(static_cast<std::size_t>(dmd.rows) * dmd.columns, -1);
  for (int r = 0; r < dmd.rows; ++r)
    for (int c = 0; c < dmd.columns; ++c)
      if (model.stripe_of(r, c) >= 0)
        mirror_segment[static_cast<std::size_t>(r) * dmd.columns + c] =
            segment_of_line[static_cast<std::size_t>(dmd.dispersion_line(r, c))];
  tbb::parallel_for(0, count, [&](int s) {
    DmdFrame frame;
    frame.rows = dmd.rows;
    frame.columns = dmd.columns;
    frame.value.assign(mirror_segment.size(), 0.0f);
    for (std::size_t i = 0; i < mirror_segment.size(); ++i)
      if (mirror_segment[i] == s) frame.value[i] = 1.0f;
    const StripeRadiance L = model.project(frame);
    const std::vector<double> photons = to_photons_per_s_nm(L.grid, L.w_per_nm);
    std::vector<double> mean(static_cast<std::size_t>(grid.count), 0.0);
    for (int stripe = 0; stripe < L.stripes; ++stripe)
      for (int i = 0; i < grid.count; ++i)
        mean[static_cast<std::size_t>(i)] +=
            photons[static_cast<std::size_t>(stripe) * grid.count + i] / L.stripes;
    d[static_cast<std::size_t>(s)] = integrate(grid, mean);
    std::vector<double> weighted(mean.size());
    for (std::size_t k = 0; k < k_count; ++k) {
      for (std::size_t i = 0; i < mean.size(); ++i) weighted[i] = mean[i] * factor[k][i];
      n[k][static_cast<std::size_t>(s)] = integrate(grid, weighted);
    }
  });
  m_photons.assign(static_cast<std::size_t>(count) + 1, 0.0);
  m_numer.assign(k_count, std::vector<double>(static_cast<std::size_t>(count) + 1, 0.0));
  for (int s = 0; s < count; ++s) {
    const auto i = static_cast<std::size_t>(s);
    m_photons[i + 1] = m_photons[i] + d[i];
    for (std::size_t k = 0; k < k_count; ++k) m_numer[k][i + 1] = m_numer[k][i] + n[k][i];
  }
}

std::vector<double> SegmentResponses::response_per_mm(int a, int b) const {
  const double total = photons_per_s(a, b);
  std::vector<double> out(m_materials.size(), 0.0);
  if (!(total > 0.0)) return out;
  for (std::size_t k = 0; k < m_materials.size(); ++k)
    out[k] = m_materials[k].scattering_per_mm *
             (m_numer[k][static_cast<std::size_t>(b)] - m_numer[k][static_cast<std::size_t>(a)]) /
             total;
  return out;
}

double SegmentResponses::photons_per_s(int a, int b) const {
  return m_photons[static_cast<std::size_t>(b)] - m_photons[static_cast<std::size_t>(a)];
}

std::pair<double, double> SegmentResponses::band_nm(int a, int b) const {
  return {m_edges_nm[static_cast<std::size_t>(a)], m_edges_nm[static_cast<std::size_t>(b)]};
}

std::pair<int, int> SegmentResponses::lines(int a, int b) const {
  int first = std::numeric_limits<int>::max(), last = -1;
  for (int s = a; s < b; ++s) {
    first = std::min(first, m_lines[static_cast<std::size_t>(s)].first);
    last = std::max(last, m_lines[static_cast<std::size_t>(s)].second);
  }
  return {first, last};
}

namespace {

// A candidate: band j is segments [edge[2j], edge[2j + 1]).
struct Score {
  double kappa = std::numeric_limits<double>::infinity();
  double light = 0.0;  // the dimmest band's photons
};

bool better(const Score& a, const Score& b) {
  if (a.kappa < b.kappa * (1.0 - 1e-9)) return true;
  if (b.kappa < a.kappa * (1.0 - 1e-9)) return false;
  return a.light > b.light * (1.0 + 1e-12);
}

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

class Objective {
 public:
  Objective(const SegmentResponses& table, int bands, double min_width_nm,
            const ConditionNumber& condition)
      : m_table(table),
        m_bands(bands),
        m_min_width(min_width_nm),
        m_condition(condition),
        m_r(static_cast<std::size_t>(bands) * table.materials()) {}

  bool feasible(int a, int b) const {
    if (b <= a) return false;
    const auto [lo, hi] = m_table.band_nm(a, b);
    return hi - lo >= m_min_width * (1.0 - 1e-12);
  }

  Score operator()(const std::vector<int>& edge) {
    ++evaluations;
    Score s;
    s.light = std::numeric_limits<double>::infinity();
    const int k_count = m_table.materials();
    for (int j = 0; j < m_bands; ++j) {
      const int a = edge[static_cast<std::size_t>(2 * j)],
                b = edge[static_cast<std::size_t>(2 * j + 1)];
      const std::vector<double> r = m_table.response_per_mm(a, b);
      std::copy(r.begin(), r.end(), m_r.begin() + static_cast<std::ptrdiff_t>(j) * k_count);
      s.light = std::min(s.light, m_table.photons_per_s(a, b));
    }
    const double kappa = m_condition(m_r, m_bands, k_count);
    s.kappa = std::isnan(kappa) ? std::numeric_limits<double>::infinity() : kappa;
    return s;
  }

  long evaluations = 0;

 private:
  const SegmentResponses& m_table;
  int m_bands;
  double m_min_width;
  const ConditionNumber& m_condition;
  std::vector<double> m_r;
};

}  // namespace

BandDesign design_bands(const SegmentResponses& table, const BandDesignOptions& options,
                        const ConditionNumber& condition) {
  const auto start = std::chrono::steady_clock::now();
  const int J = options.bands, K = table.materials(), S = table.segments();
  if (K < 1) throw ValueError("band design needs at least one material");
  if (J < K)
    throw ValueError(fmt::format(
        "{} bands cannot separate {} materials: unmixing needs at least as many bands as "
        "materials (J >= K)",
        J, K));
  const auto [range_lo, range_hi] = table.band_nm(0, S);
  const double min_width = std::max(0.0, options.min_width_nm);
  if (J * min_width > range_hi - range_lo || J > S)
    throw ValueError(fmt::format(
        "the range {:.1f}-{:.1f} nm cannot hold {} bands of at least {:g} nm ({} segments of "
        "{} lines)",
        range_lo, range_hi, J, min_width, S, table.lines_per_segment()));
  Objective objective(table, J, min_width, condition);
  BandDesign out;
  for (const auto& m : table.material_list()) out.materials.push_back(m.name);
  out.range_min_nm = range_lo;
  out.range_max_nm = range_hi;
  out.segments = S;

  // 1. Exhaustive over partitions with cuts on a coarse grid of G cells.
  int G = std::min(S, std::max(J, 1));
  while (G < S && binomial(G, J - 1) <= static_cast<double>(options.max_coarse_candidates)) ++G;
  out.coarse_cells = G;
  std::vector<int> cell(static_cast<std::size_t>(G) + 1);
  for (int i = 0; i <= G; ++i)
    cell[static_cast<std::size_t>(i)] =
        static_cast<int>(std::llround(static_cast<double>(i) * S / G));
  std::vector<int> cut(static_cast<std::size_t>(J) - 1);  // interior cell indices, increasing
  std::iota(cut.begin(), cut.end(), 1);
  std::vector<int> edge(static_cast<std::size_t>(2 * J));
  // The best few coarse partitions, best first: each is a start of the refinement.
  const std::size_t starts = static_cast<std::size_t>(std::max(1, options.refine_starts));
  std::vector<std::pair<Score, std::vector<int>>> top;
  while (true) {
    edge[0] = 0;
    for (int j = 0; j + 1 < J; ++j) {
      edge[static_cast<std::size_t>(2 * j + 1)] = cell[static_cast<std::size_t>(cut[j])];
      edge[static_cast<std::size_t>(2 * j + 2)] = cell[static_cast<std::size_t>(cut[j])];
    }
    edge[static_cast<std::size_t>(2 * J - 1)] = S;
    bool ok = true;
    for (int j = 0; j < J && ok; ++j)
      ok = objective.feasible(edge[static_cast<std::size_t>(2 * j)],
                              edge[static_cast<std::size_t>(2 * j + 1)]);
    if (ok) {
      ++out.coarse_candidates;
      const Score s = objective(edge);
      if (top.size() < starts || better(s, top.back().first)) {
        auto at =
            std::find_if(top.begin(), top.end(), [&](const auto& t) { return better(s, t.first); });
        top.insert(at, {s, edge});
        if (top.size() > starts) top.pop_back();
      }
    }
    // Next combination of J - 1 cuts out of 1 .. G - 1.
    int i = J - 2;
    while (i >= 0 && cut[static_cast<std::size_t>(i)] == G - 1 - (J - 2 - i)) --i;
    if (i < 0) break;
    ++cut[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < J - 1; ++j)
      cut[static_cast<std::size_t>(j)] = cut[static_cast<std::size_t>(j - 1)] + 1;
  }
  if (top.empty())
    throw ValueError(fmt::format(
        "no partition of {:.1f}-{:.1f} nm into {} bands of at least {:g} nm on the coarse grid "
        "of {} cells: lower min_width_nm",
        range_lo, range_hi, J, min_width, G));
  out.coarse_condition_number = top.front().first.kappa;

  // 2. Coordinate refinement of the 2J edges at segment resolution, from each start.
  Score best;
  std::vector<int> best_edge;
  for (const auto& [start_score, start_edge] : top) {
    Score current = start_score;
    edge = start_edge;
    int sweeps = 0;
    while (sweeps < options.max_sweeps) {
      ++sweeps;
      bool improved = false;
      for (int i = 0; i < 2 * J; ++i) {
        const int j = i / 2;
        int lo, hi;
        if (i % 2 == 0) {  // lower edge of band j
          lo = j == 0 ? 0 : edge[static_cast<std::size_t>(2 * j - 1)];
          hi = edge[static_cast<std::size_t>(2 * j + 1)] - 1;
        } else {
          lo = edge[static_cast<std::size_t>(2 * j)] + 1;
          hi = j == J - 1 ? S : edge[static_cast<std::size_t>(2 * j + 2)];
        }
        const int was = edge[static_cast<std::size_t>(i)];
        int chosen = was;
        for (int v = lo; v <= hi; ++v) {
          if (v == was) continue;
          edge[static_cast<std::size_t>(i)] = v;
          if (!objective.feasible(edge[static_cast<std::size_t>(2 * j)],
                                  edge[static_cast<std::size_t>(2 * j + 1)]))
            continue;
          const Score s = objective(edge);
          if (better(s, current)) {
            current = s;
            chosen = v;
          }
        }
        edge[static_cast<std::size_t>(i)] = chosen;
        improved = improved || chosen != was;
      }
      if (!improved) break;
    }
    out.sweeps += sweeps;
    if (best_edge.empty() || better(current, best)) {
      best = current;
      best_edge = edge;
    }
  }
  edge = best_edge;
  out.condition_number = best.kappa;
  out.evaluations = objective.evaluations;
  for (int j = 0; j < J; ++j) {
    const int a = edge[static_cast<std::size_t>(2 * j)],
              b = edge[static_cast<std::size_t>(2 * j + 1)];
    DesignedBand band;
    std::tie(band.min_nm, band.max_nm) = table.band_nm(a, b);
    std::tie(band.first_line, band.last_line) = table.lines(a, b);
    band.scattering_per_mm = table.response_per_mm(a, b);
    band.photons_per_s = table.photons_per_s(a, b);
    out.bands.push_back(std::move(band));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

BandDesign design_bands(const ProjectorModel& model, const std::vector<BandMaterial>& materials,
                        const BandDesignOptions& options, const ConditionNumber& condition) {
  const auto start = std::chrono::steady_clock::now();
  if (materials.empty()) throw ValueError("band design needs at least one material");
  if (options.bands < static_cast<int>(materials.size()))
    throw ValueError(fmt::format(
        "{} bands cannot separate {} materials: unmixing needs at least as many bands as "
        "materials (J >= K)",
        options.bands, materials.size()));
  const auto span = dmd_first_order_span_nm(model);
  const double lo = std::max(span.first, options.min_nm.value_or(model.design().band_min_nm));
  const double hi = std::min(span.second, options.max_nm.value_or(model.design().band_max_nm));
  if (!(hi > lo))
    throw ValueError(fmt::format(
        "band design range {:g}-{:g} nm is off the DMD, which receives {:.1f}-{:.1f} nm",
        options.min_nm.value_or(model.design().band_min_nm),
        options.max_nm.value_or(model.design().band_max_nm), span.first, span.second));
  const SegmentResponses table(model, materials, lo, hi, options.lines_per_segment);
  BandDesign out = design_bands(table, options, condition);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hcsl::optics
