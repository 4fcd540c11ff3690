#include "study/regression.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

namespace hcsl::study {

namespace {

constexpr const char* kBaselineFormat = "hcsl-study-baseline";

std::string last_segment(const std::string& column) {
  const auto dot = column.rfind('.');
  return dot == std::string::npos ? column : column.substr(dot + 1);
}

Better better_from_string(const std::string& s, const std::string& source) {
  if (s == "lower") return Better::kLower;
  if (s == "higher") return Better::kHigher;
  if (s == "closer_to_one") return Better::kCloserToOne;
  throw ConfigError(source, 0, "better",
                    "expected \"lower\", \"higher\" or \"closer_to_one\", got '" + s + "'");
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

Tolerance default_tolerance(const std::string& column) {
  const std::string last = last_segment(column);
  if (last == "relative_l2") return {1e-4, 0.02};
  if (last == "psnr_db") return {0.2, 0.0};
  if (last == "iou" || last == "fraction_recovered") return {0.01, 0.0};
  if (last == "mass_ratio") return {0.02, 0.0};
  if (last == "acquisition_s") return {0.0, 1e-9};
  return {0.0, 0.01};
}

Baseline make_baseline(const StudyOutput& output, const std::optional<Tolerance>& override) {
  Baseline b;
  b.study_file = output.layout.study_file;
  for (const auto& r : output.results) {
    BaselineRow row;
    row.point = r.point;
    row.seed = r.seed;
    row.changes = changes_label(r.changes);
    for (const auto& [column, value] : r.figures) {
      const std::string last = last_segment(column);
      if (last == "twin_seconds" || last == "recon_seconds" || !std::isfinite(value)) continue;
      row.figures.push_back(
          {column, value, override.value_or(default_tolerance(column)), better_direction(column)});
    }
    b.rows.push_back(std::move(row));
  }
  return b;
}

nlohmann::json to_json(const Baseline& b) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : b.rows) {
    nlohmann::json figures = nlohmann::json::array();
    for (const auto& f : r.figures)
      figures.push_back({{"column", f.column},
                         {"value", f.value},
                         {"absolute", f.tolerance.absolute},
                         {"relative", f.tolerance.relative},
                         {"better", to_string(f.better)}});
    rows.push_back(
        {{"point", r.point}, {"seed", r.seed}, {"changes", r.changes}, {"figures", figures}});
  }
  return {
      {"format", kBaselineFormat}, {"version", 1}, {"study_file", b.study_file}, {"rows", rows}};
}

Baseline baseline_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object() || j.value("format", "") != kBaselineFormat || j.value("version", 0) != 1)
    throw ConfigError(source, 0, "format", "not a study baseline (format hcsl-study-baseline 1)");
  try {
    Baseline b;
    b.study_file = j.at("study_file").get<std::string>();
    for (const auto& r : j.at("rows")) {
      BaselineRow row;
      row.point = r.at("point").get<std::size_t>();
      row.seed = r.at("seed").get<std::uint64_t>();
      row.changes = r.at("changes").get<std::string>();
      for (const auto& f : r.at("figures")) {
        BaselineFigure fig;
        fig.column = f.at("column").get<std::string>();
        fig.value = f.at("value").get<double>();
        fig.tolerance.absolute = f.at("absolute").get<double>();
        fig.tolerance.relative = f.at("relative").get<double>();
        if (!(fig.tolerance.absolute >= 0.0) || !(fig.tolerance.relative >= 0.0))
          throw ConfigError(source, 0, "rows.figures." + fig.column,
                            "tolerances must be numbers >= 0");
        fig.better = better_from_string(f.at("better").get<std::string>(), source);
        row.figures.push_back(std::move(fig));
      }
      b.rows.push_back(std::move(row));
    }
    return b;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(source, 0, "", std::string("malformed baseline: ") + e.what());
  }
}

Baseline read_baseline(const std::filesystem::path& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path.string(), 0, "", std::string("not valid JSON: ") + e.what());
  }
  return baseline_from_json(j, path.string());
}

CheckResult check_against_baseline(const StudyOutput& output, const Baseline& baseline) {
  CheckResult result;
  std::map<std::pair<std::size_t, std::uint64_t>, const PointResult*> rows;
  for (const auto& r : output.results) rows[{r.point, r.seed}] = &r;
  for (const auto& b : baseline.rows) {
    ++result.rows;
    Regression base_reg;
    base_reg.point = b.point;
    base_reg.seed = b.seed;
    base_reg.changes = b.changes;
    auto it = rows.find({b.point, b.seed});
    if (it == rows.end()) {
      base_reg.message = "row missing from the study output";
      result.regressions.push_back(base_reg);
      continue;
    }
    const PointResult& r = *it->second;
    if (changes_label(r.changes) != b.changes) {
      base_reg.message = "the point's changes differ from the baseline's (" +
                         changes_label(r.changes) + " vs " + b.changes +
                         "): the study was edited, make a new baseline";
      result.regressions.push_back(base_reg);
      continue;
    }
    for (const auto& f : b.figures) {
      ++result.figures;
      Regression reg = base_reg;
      reg.column = f.column;
      reg.baseline = f.value;
      reg.tolerance = std::max(f.tolerance.absolute, f.tolerance.relative * std::abs(f.value));
      const double* v = nullptr;
      for (const auto& [k, x] : r.figures)
        if (k == f.column) v = &x;
      if (!v || !std::isfinite(*v)) {
        reg.message = f.column + (v ? " is not finite" : " is missing");
        result.regressions.push_back(reg);
        continue;
      }
      reg.value = *v;
      double worse = 0.0;  // > 0: moved the bad way by this much
      switch (f.better) {
        case Better::kLower:
          worse = *v - f.value;
          break;
        case Better::kHigher:
          worse = f.value - *v;
          break;
        case Better::kCloserToOne:
          worse = std::abs(*v - 1.0) - std::abs(f.value - 1.0);
          break;
      }
      reg.message =
          fmt::format("{}: {:.6g} against baseline {:.6g} ({} is better, tolerance {:.3g})",
                      f.column, *v, f.value, to_string(f.better), reg.tolerance);
      if (worse > reg.tolerance)
        result.regressions.push_back(reg);
      else if (-worse > reg.tolerance)
        result.improvements.push_back(reg);
    }
  }
  return result;
}

std::string junit_xml(const Baseline& baseline, const CheckResult& result,
                      const std::string& suite_name) {
  std::map<std::pair<std::size_t, std::uint64_t>, std::vector<const Regression*>> failed;
  for (const auto& r : result.regressions) failed[{r.point, r.seed}].push_back(&r);
  std::string cases;
  for (const auto& b : baseline.rows) {
    const std::string name = fmt::format("point {} seed {}{}{}", b.point, b.seed,
                                         b.changes.empty() ? "" : ": ", b.changes);
    cases += fmt::format("    <testcase classname=\"{}\" name=\"{}\"", xml_escape(suite_name),
                         xml_escape(name));
    auto it = failed.find({b.point, b.seed});
    if (it == failed.end()) {
      cases += "/>\n";
      continue;
    }
    std::string text;
    for (const auto* r : it->second) text += r->message + "\n";
    cases += fmt::format(
        ">\n      <failure message=\"{} regression(s)\">{}</failure>\n    </testcase>\n",
        it->second.size(), xml_escape(text));
  }
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\"{}\" "
      "tests=\"{}\" failures=\"{}\">\n{}  </testsuite>\n</testsuites>\n",
      xml_escape(suite_name), baseline.rows.size(), failed.size(), cases);
}

}  // namespace hcsl::study
