#include "optics/design_sweep.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl::optics {

namespace {

std::string value_text(const nlohmann::json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// A number for CSV/JSON: infinities (an evanescent goal end) become empty / null.
std::string csv_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.6g}", v) : "";
}
nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

SweepSpec load_sweep(const std::filesystem::path& path) {
  ConfigNode root = ConfigNode::load_file(path);
  SweepSpec spec;
  spec.file = path;
  spec.projector_file = path.parent_path() / root.string("projector");
  ConfigNode projector = ConfigNode::load_file(spec.projector_file);
  spec.projector_document = projector.json();
  ConfigNode params = root.child("parameters");
  if (!params.is_object() || params.json().empty())
    params.fail("expected an object of \"key.path\": [values]");
  for (const auto& [key, value] : params.json().items()) {
    ConfigNode values = params.child(key);
    if (!values.is_array() || values.json().empty())
      params.fail_key(key, "expected a non-empty list of values");
    if (!spec.projector_document.contains(key_path_pointer(key)))
      params.fail_key(key, "names no key of " + spec.projector_file.string() +
                               " (sweep parameters override keys the projector file sets)");
    spec.parameters.emplace_back(key, std::vector<nlohmann::json>(value.begin(), value.end()));
  }
  if (auto goal = root.optional_child("goal")) {
    if (goal->has("band_nm")) {
      auto band = goal->child("band_nm").as_numbers(2);
      if (!(band[1] > band[0]))
        goal->fail_key("band_nm", "expected [min_nm, max_nm] with min < max");
      spec.goal.band_min_nm = band[0];
      spec.goal.band_max_nm = band[1];
    }
    spec.goal.rank_by =
        goal->choice("rank_by", {"resolution", "throughput", "channels", "power"}, "resolution");
    spec.goal.description = goal->string("description", "");
  }
  root.reject_unknown_keys();
  std::size_t designs = 1;
  for (const auto& p : spec.parameters) designs *= p.second.size();
  if (designs > 100000)
    root.fail_key("parameters", fmt::format("{} designs is too many (at most 100000)", designs));
  return spec;
}

SweepResult run_sweep(const SweepSpec& spec) {
  SweepResult result;
  std::size_t count = 1;
  for (const auto& p : spec.parameters) count *= p.second.size();
  for (std::size_t i = 0; i < count; ++i) {
    DesignOverrides o;
    std::size_t rest = i;
    for (auto it = spec.parameters.rbegin(); it != spec.parameters.rend(); ++it) {
      o.emplace_back(it->first, it->second[rest % it->second.size()]);
      rest /= it->second.size();
    }
    std::reverse(o.begin(), o.end());
    result.designs.push_back(std::move(o));
  }
  // The designs are parsed (and checked) up front so that a bad value fails before any work.
  std::vector<ProjectorDesign> designs;
  designs.reserve(count);
  const std::string base = spec.projector_file.parent_path().string();
  for (const auto& o : result.designs) {
    ProjectorDesign d =
        parse_projector(spec.projector_document, spec.projector_file.string(), base, o);
    d.band_min_nm = spec.goal.band_min_nm;
    d.band_max_nm = spec.goal.band_max_nm;
    designs.push_back(std::move(d));
  }
  result.reports.resize(count);
  auto start = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t{0}, count,
                    [&](std::size_t i) { result.reports[i] = evaluate_design(designs[i]); });
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  result.ranking.resize(count);
  std::iota(result.ranking.begin(), result.ranking.end(), std::size_t{0});
  auto score = [&](const DesignSummary& s) {
    if (spec.goal.rank_by == "throughput") return -s.throughput_mean;
    if (spec.goal.rank_by == "channels") return -s.spectral_channels;
    if (spec.goal.rank_by == "power") return -s.power_w;
    return s.resolution_median_nm;
  };
  std::stable_sort(result.ranking.begin(), result.ranking.end(), [&](std::size_t a, std::size_t b) {
    const auto& sa = result.reports[a].summary;
    const auto& sb = result.reports[b].summary;
    if (sa.goal_fits != sb.goal_fits) return sa.goal_fits;
    return score(sa) < score(sb);
  });
  return result;
}

std::string sweep_summary(const SweepSpec& spec, const SweepResult& result, std::size_t top) {
  std::string out =
      fmt::format("goal: {:g}-{:g} nm on the DMD, ranked by {}{}\n", spec.goal.band_min_nm,
                  spec.goal.band_max_nm, spec.goal.rank_by,
                  spec.goal.description.empty() ? "" : " (" + spec.goal.description + ")");
  std::size_t fits = 0;
  for (const auto& r : result.reports) fits += r.summary.goal_fits ? 1 : 0;
  out += fmt::format("{} designs, {} fit the band\n", result.reports.size(), fits);
  out +=
      "rank  design  fits  span_mm  median_res_nm  channels  mean_throughput  stripes  "
      "parameters\n";
  for (std::size_t r = 0; r < std::min(top, result.ranking.size()); ++r) {
    const std::size_t i = result.ranking[r];
    const auto& s = result.reports[i].summary;
    std::string params;
    for (const auto& [k, v] : result.designs[i]) {
      if (!params.empty()) params += ' ';
      params.append(k).append("=").append(value_text(v));
    }
    out += fmt::format(
        "{:>4}  {:>6}  {:>4}  {:>7}  {:>13.3f}  {:>8.1f}  {:>15.3f}  {:>7}  {}\n", r + 1, i,
        s.goal_fits ? "yes" : "no",
        std::isfinite(s.goal_span_mm) ? fmt::format("{:.2f}", s.goal_span_mm) : "evan.",
        s.resolution_median_nm, s.spectral_channels, s.throughput_mean, s.stripes, params);
  }
  return out;
}

void write_sweep_tables(const SweepSpec& spec, const SweepResult& result,
                        const std::filesystem::path& dir) {
  std::string designs = "design";
  for (const auto& p : spec.parameters) designs.append(",").append(p.first);
  designs +=
      ",goal_fits,goal_span_mm,dmd_axis_mm,band_on_dmd_min_nm,band_on_dmd_max_nm,nm_per_column_"
      "pitch,"
      "nm_per_row_pitch,slit_limited_nm,blur_limited_max_nm,resolution_median_nm,resolution_max_nm,"
      "throughput_min,throughput_mean,spectral_channels,stripes,second_order_min_nm,second_order_"
      "max_nm,"
      "second_order_fraction,power_w,rank\n";
  std::vector<std::size_t> rank_of(result.ranking.size());
  for (std::size_t r = 0; r < result.ranking.size(); ++r) rank_of[result.ranking[r]] = r + 1;
  std::string curves =
      "design,wavelength_nm,position_mm,resolution_nm,slit_limited_nm,blur_limited_nm,"
      "mirror_limited_nm,throughput,photons_per_s_nm\n";
  nlohmann::json json;
  json["format"] = "hcsl-optics-sweep";
  json["version"] = 1;
  json["sweep_file"] = spec.file.string();
  json["projector_file"] = spec.projector_file.string();
  json["goal"] = {{"band_nm", {spec.goal.band_min_nm, spec.goal.band_max_nm}},
                  {"rank_by", spec.goal.rank_by},
                  {"description", spec.goal.description}};
  json["evaluation_seconds"] = result.seconds;
  json["ranking"] = result.ranking;
  json["designs"] = nlohmann::json::array();
  for (std::size_t i = 0; i < result.reports.size(); ++i) {
    const auto& s = result.reports[i].summary;
    const auto& c = result.reports[i].curves;
    designs += std::to_string(i);
    nlohmann::json params = nlohmann::json::object();
    for (const auto& [k, v] : result.designs[i]) {
      designs.append(",").append(value_text(v));
      params[k] = v;
    }
    designs += fmt::format(
        ",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", s.goal_fits ? 1 : 0,
        csv_number(s.goal_span_mm), csv_number(s.dmd_axis_mm), csv_number(s.band_on_dmd_min_nm),
        csv_number(s.band_on_dmd_max_nm), csv_number(s.nm_per_column_pitch),
        csv_number(s.nm_per_row_pitch), csv_number(s.slit_limited_nm),
        csv_number(s.blur_limited_max_nm), csv_number(s.resolution_median_nm),
        csv_number(s.resolution_max_nm), csv_number(s.throughput_min),
        csv_number(s.throughput_mean), csv_number(s.spectral_channels), s.stripes,
        csv_number(s.second_order_min_nm), csv_number(s.second_order_max_nm),
        csv_number(s.second_order_fraction), csv_number(s.power_w), rank_of[i]);
    for (std::size_t k = 0; k < c.wavelength_nm.size(); ++k)
      curves += fmt::format("{},{},{},{},{},{},{},{},{}\n", i, csv_number(c.wavelength_nm[k]),
                            csv_number(c.position_mm[k]), csv_number(c.resolution_nm[k]),
                            csv_number(c.slit_limited_nm[k]), csv_number(c.blur_limited_nm[k]),
                            csv_number(c.mirror_limited_nm[k]), csv_number(c.throughput[k]),
                            csv_number(c.photons_per_s_nm[k]));
    json["designs"].push_back(
        {{"design", i},
         {"parameters", params},
         {"goal_fits", s.goal_fits},
         {"goal_span_mm", json_number(s.goal_span_mm)},
         {"dmd_axis_mm", s.dmd_axis_mm},
         {"band_on_dmd_nm", {json_number(s.band_on_dmd_min_nm), json_number(s.band_on_dmd_max_nm)}},
         {"nm_per_column_pitch", json_number(s.nm_per_column_pitch)},
         {"nm_per_row_pitch", json_number(s.nm_per_row_pitch)},
         {"slit_limited_nm", json_number(s.slit_limited_nm)},
         {"blur_limited_max_nm", json_number(s.blur_limited_max_nm)},
         {"resolution_median_nm", s.resolution_median_nm},
         {"resolution_max_nm", s.resolution_max_nm},
         {"throughput_min", s.throughput_min},
         {"throughput_mean", s.throughput_mean},
         {"spectral_channels", s.spectral_channels},
         {"stripes", s.stripes},
         {"second_order_nm", {s.second_order_min_nm, s.second_order_max_nm}},
         {"second_order_fraction", s.second_order_fraction},
         {"power_w", s.power_w},
         {"rank", rank_of[i]}});
  }
  write_text_file(dir / "designs.csv", designs);
  write_text_file(dir / "curves.csv", curves);
  write_text_file(dir / "sweep.json", json.dump(1) + "\n");
  write_text_file(dir / "summary.txt", sweep_summary(spec, result, result.reports.size()));
}

}  // namespace hcsl::optics
