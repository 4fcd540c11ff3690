#include "study/study_tables.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace hcsl::study {

namespace {

constexpr const char* kManifestFormat = "hcsl-study";
constexpr const char* kPointFormat = "hcsl-study-point";
constexpr const char* kResultsFormat = "hcsl-study-results";

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_number(double v) {
  return std::isfinite(v) ? fmt::format("{:.17g}", v) : "";
}
nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

const double* find_figure(const PointResult& r, const std::string& name) {
  for (const auto& [k, v] : r.figures)
    if (k == name) return &v;
  return nullptr;
}

const nlohmann::json* find_change(const PointResult& r, const std::string& key) {
  for (const auto& [k, v] : r.changes)
    if (k == key) return &v;
  return nullptr;
}

std::vector<std::string> figure_columns(const std::vector<PointResult>& results) {
  std::vector<std::string> columns;
  for (const auto& r : results)
    for (const auto& [k, v] : r.figures)
      if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
  return columns;
}

// Smaller is better after this transform.
double badness(const std::string& column, double v) {
  switch (better_direction(column)) {
    case Better::kLower:
      return v;
    case Better::kHigher:
      return -v;
    case Better::kCloserToOne:
      return std::abs(v - 1.0);
  }
  return v;
}

[[noreturn]] void malformed(const std::string& source, const std::string& key,
                            const std::string& why) {
  throw ConfigError(source, 0, key, why);
}

}  // namespace

StudyLayout study_layout(const StudySpec& spec) {
  StudyLayout l;
  l.study_file = spec.file.string();
  l.study_fnv1a64 = spec.file_fnv1a64;
  l.description = spec.description;
  l.keys = spec.changed_keys();
  l.points = spec.point_count();
  l.seeds = spec.seeds;
  l.rank_by = spec.rank_by;
  return l;
}

nlohmann::json to_json(const StudyLayout& l) {
  return {{"format", kManifestFormat},    {"version", 1},
          {"study_file", l.study_file},   {"study_fnv1a64", l.study_fnv1a64},
          {"description", l.description}, {"keys", l.keys},
          {"points", l.points},           {"seeds", l.seeds},
          {"rank_by", l.rank_by}};
}

StudyLayout layout_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kManifestFormat || j.value("version", 0) != 1)
    malformed(source, "format", "not a study manifest written by hcsl (format hcsl-study 1)");
  try {
    StudyLayout l;
    l.study_file = j.at("study_file").get<std::string>();
    l.study_fnv1a64 = j.at("study_fnv1a64").get<std::string>();
    l.description = j.at("description").get<std::string>();
    l.keys = j.at("keys").get<std::vector<std::string>>();
    l.points = j.at("points").get<std::size_t>();
    l.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    l.rank_by = j.at("rank_by").get<std::string>();
    return l;
  } catch (const nlohmann::json::exception& e) {
    malformed(source, "", std::string("malformed study manifest: ") + e.what());
  }
}

std::string point_file_name(std::size_t point, std::uint64_t seed) {
  return fmt::format("points/p{:06d}-s{}.json", point, seed);
}

nlohmann::json to_json(const PointResult& r, const StudyLayout& layout) {
  nlohmann::json changes = nlohmann::json::array();
  for (const auto& [k, v] : r.changes) changes.push_back({k, v});
  nlohmann::json figures = nlohmann::json::array();
  for (const auto& [k, v] : r.figures) figures.push_back({k, json_number(v)});
  nlohmann::json structures = nlohmann::json::array();
  for (const auto& [k, v] : r.structures) structures.push_back({k, v});
  return {{"format", kPointFormat},  {"study_fnv1a64", layout.study_fnv1a64},
          {"point", r.point},        {"seed", r.seed},
          {"changes", changes},      {"figures", figures},
          {"structures", structures}};
}

PointResult point_from_json(const nlohmann::json& j, const StudyLayout& layout,
                            const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kPointFormat)
    malformed(source, "format", "not a study point written by hcsl");
  if (j.value("study_fnv1a64", "") != layout.study_fnv1a64)
    malformed(source, "study_fnv1a64",
              "a point of another study (or of another version of the study file " +
                  layout.study_file + "): use a new output directory");
  try {
    PointResult r;
    r.point = j.at("point").get<std::size_t>();
    r.seed = j.at("seed").get<std::uint64_t>();
    for (const auto& c : j.at("changes"))
      r.changes.emplace_back(c.at(0).get<std::string>(), c.at(1));
    for (const auto& f : j.at("figures"))
      r.figures.emplace_back(
          f.at(0).get<std::string>(),
          f.at(1).is_null() ? std::numeric_limits<double>::quiet_NaN() : f.at(1).get<double>());
    for (const auto& s : j.at("structures"))
      r.structures.emplace_back(s.at(0).get<std::string>(), s.at(1).get<std::string>());
    return r;
  } catch (const nlohmann::json::exception& e) {
    malformed(source, "", std::string("malformed study point: ") + e.what());
  }
}

std::vector<RankedPoint> rank_points(const StudyLayout& layout,
                                     const std::vector<PointResult>& results) {
  std::map<std::size_t, RankedPoint> by_point;
  std::map<std::size_t, std::size_t> acquisitions;
  for (const auto& r : results) {
    auto& p = by_point[r.point];
    p.point = r.point;
    if (const double* v = find_figure(r, layout.rank_by); v && std::isfinite(*v)) {
      p.mean += *v;
      ++p.seeds;
    }
    if (const double* a = find_figure(r, "acquisition_s")) {
      p.acquisition_s += *a;
      ++acquisitions[r.point];
    }
  }
  std::vector<RankedPoint> ranked;
  for (auto& [i, p] : by_point) {
    p.mean =
        p.seeds ? p.mean / static_cast<double>(p.seeds) : std::numeric_limits<double>::quiet_NaN();
    p.acquisition_s = acquisitions[i] ? p.acquisition_s / static_cast<double>(acquisitions[i])
                                      : std::numeric_limits<double>::quiet_NaN();
    ranked.push_back(p);
  }
  std::stable_sort(ranked.begin(), ranked.end(), [&](const RankedPoint& a, const RankedPoint& b) {
    const bool fa = std::isfinite(a.mean), fb = std::isfinite(b.mean);
    if (fa != fb) return fa;
    return fa && badness(layout.rank_by, a.mean) < badness(layout.rank_by, b.mean);
  });
  return ranked;
}

std::vector<RankedPoint> pareto_front(const StudyLayout& layout,
                                      const std::vector<RankedPoint>& ranked) {
  std::vector<RankedPoint> front;
  for (const auto& p : ranked) {
    if (!std::isfinite(p.mean) || !std::isfinite(p.acquisition_s)) continue;
    bool dominated = false;
    for (const auto& q : ranked) {
      if (!std::isfinite(q.mean) || !std::isfinite(q.acquisition_s) || q.point == p.point) continue;
      const double bq = badness(layout.rank_by, q.mean), bp = badness(layout.rank_by, p.mean);
      if (bq <= bp && q.acquisition_s <= p.acquisition_s &&
          (bq < bp || q.acquisition_s < p.acquisition_s))
        dominated = true;
    }
    if (!dominated) front.push_back(p);
  }
  std::stable_sort(front.begin(), front.end(), [](const RankedPoint& a, const RankedPoint& b) {
    return a.acquisition_s < b.acquisition_s ||
           (a.acquisition_s == b.acquisition_s && a.point < b.point);
  });
  return front;
}

namespace {

std::string changes_of(const std::vector<PointResult>& results, std::size_t point) {
  for (const auto& r : results)
    if (r.point == point) return changes_label(r.changes);
  return "";
}

}  // namespace

std::string study_summary(const StudyLayout& layout, const std::vector<PointResult>& results,
                          std::size_t top) {
  const auto ranked = rank_points(layout, results);
  std::string out = fmt::format("study {}{}\n", layout.study_file,
                                layout.description.empty() ? "" : ": " + layout.description);
  out += fmt::format(
      "{} points x {} seeds ({} rows), ranked by the mean over seeds of {} ({} is better)\n",
      layout.points, layout.seeds.size(), results.size(), layout.rank_by,
      to_string(better_direction(layout.rank_by)));
  out += fmt::format("{:>4}  {:>6}  {:>14}  {:>13}  changes\n", "rank", "point", layout.rank_by,
                     "acquisition_s");
  for (std::size_t r = 0; r < std::min(top, ranked.size()); ++r) {
    const auto& p = ranked[r];
    // acquisition_s not recorded: "-" (not "nan").
    out += fmt::format(
        "{:>4}  {:>6}  {:>14.6g}  {:>13}  {}\n", r + 1, p.point, p.mean,
        std::isfinite(p.acquisition_s) ? fmt::format("{:.6g}", p.acquisition_s) : std::string("-"),
        changes_of(results, p.point));
  }
  const auto front = pareto_front(layout, ranked);
  if (!front.empty()) {
    out += fmt::format("Pareto front ({} against acquisition_s), fastest first:\n", layout.rank_by);
    for (const auto& p : front)
      out += fmt::format("  point {:>6}  {:>13.6g} s  {:>14.6g}  {}\n", p.point, p.acquisition_s,
                         p.mean, changes_of(results, p.point));
  }
  return out;
}

void write_study_tables(const StudyLayout& layout, const std::vector<PointResult>& results,
                        const std::filesystem::path& dir) {
  const auto columns = figure_columns(results);
  std::string csv = "point,seed";
  for (const auto& k : layout.keys) csv.append(",").append(csv_field(k));
  for (const auto& c : columns) csv.append(",").append(csv_field(c));
  csv += "\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : results) {
    csv += fmt::format("{},{}", r.point, r.seed);
    nlohmann::json params = nlohmann::json::object();
    for (const auto& k : layout.keys) {
      const nlohmann::json* v = find_change(r, k);
      csv.append(",").append((v ? csv_field(value_text(*v)) : std::string()));
      if (v) params[k] = *v;
    }
    nlohmann::json figures = nlohmann::json::object();
    for (const auto& c : columns) {
      const double* v = find_figure(r, c);
      csv.append(",").append((v ? csv_number(*v) : std::string()));
      if (v) figures[c] = json_number(*v);
    }
    csv += "\n";
    nlohmann::json structures = nlohmann::json::object();
    for (const auto& [k, v] : r.structures) structures[k] = v;
    rows.push_back({{"point", r.point},
                    {"seed", r.seed},
                    {"parameters", params},
                    {"figures", figures},
                    {"structures", structures}});
  }
  const auto ranked = rank_points(layout, results);
  nlohmann::json ranking = nlohmann::json::array();
  for (const auto& p : ranked)
    ranking.push_back({{"point", p.point},
                       {"mean", json_number(p.mean)},
                       {"acquisition_s", json_number(p.acquisition_s)},
                       {"seeds", p.seeds}});
  const auto front = pareto_front(layout, ranked);
  std::string pareto = "point,";
  pareto.append(csv_field(layout.rank_by)).append(",acquisition_s");
  for (const auto& k : layout.keys) pareto.append(",").append(csv_field(k));
  pareto += "\n";
  for (const auto& p : front) {
    pareto += fmt::format("{},{},{}", p.point, csv_number(p.mean), csv_number(p.acquisition_s));
    const PointResult* first = nullptr;
    for (const auto& r : results)
      if (r.point == p.point) {
        first = &r;
        break;
      }
    for (const auto& k : layout.keys) {
      const nlohmann::json* v = first ? find_change(*first, k) : nullptr;
      pareto.append(",").append((v ? csv_field(value_text(*v)) : std::string()));
    }
    pareto += "\n";
  }
  nlohmann::json json = {{"format", kResultsFormat},
                         {"version", 1},
                         {"study_file", layout.study_file},
                         {"study_fnv1a64", layout.study_fnv1a64},
                         {"description", layout.description},
                         {"points", layout.points},
                         {"seeds", layout.seeds},
                         {"keys", layout.keys},
                         {"rank_by", layout.rank_by},
                         {"rows", rows},
                         {"ranking", ranking}};
  write_text_file(dir / "results.csv", csv);
  write_text_file(dir / "results.json", json.dump(1) + "\n");
  write_text_file(dir / "summary.txt", study_summary(layout, results, results.size()));
  write_text_file(dir / "pareto.csv", pareto);
}

}  // namespace hcsl::study
