// Regression suites: a baseline stores, per row (point, seed) of a study output, each figure of
// merit with its tolerance; a check compares a new output with it.
// A figure regresses when it moves the bad way (figure.hpp's Better) by more than
//   tol = max(absolute, relative |baseline|):
//   lower is better:     value > baseline + tol
//   higher is better:    value < baseline - tol
//   closer to one:       |value - 1| > |baseline - 1| + tol
// A missing row or figure, a non-finite value, or a row whose changes differ from the
// baseline's (a reordered study) is a regression too. Wall times (twin_seconds,
// recon_seconds) are not put in baselines: they vary from run to run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/figure.hpp"
#include "study/study_run.hpp"

namespace hcsl::study {

struct Tolerance {
  double absolute = 0.0;
  double relative = 0.0;
};

// Default tolerances by figure (the column's last segment): relative_l2 abs 1e-4 rel 2 %,
// psnr_db abs 0.2 dB, iou and fraction_recovered abs 0.01, mass_ratio abs 0.02,
// acquisition_s rel 1e-9; anything else rel 1 %.
Tolerance default_tolerance(const std::string& column);

struct BaselineFigure {
  std::string column;
  double value = 0.0;
  Tolerance tolerance;
  Better better = Better::kLower;
};
struct BaselineRow {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  std::string changes;  // changes_label of the point
  std::vector<BaselineFigure> figures;
};
struct Baseline {
  std::string study_file;
  std::vector<BaselineRow> rows;
};

// From a study output; `override` replaces every figure's default tolerance when set.
Baseline make_baseline(const StudyOutput& output, const std::optional<Tolerance>& override);
nlohmann::json to_json(const Baseline& baseline);
// Throws ConfigError naming `source` and the key for a malformed baseline.
Baseline baseline_from_json(const nlohmann::json& json, const std::string& source);
Baseline read_baseline(const std::filesystem::path& path);

struct Regression {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  std::string changes;
  std::string column;  // empty: the whole row
  double baseline = 0.0, value = 0.0, tolerance = 0.0;
  std::string message;  // one line: what moved, by how much, against what tolerance
};
struct CheckResult {
  std::size_t rows = 0, figures = 0;
  std::vector<Regression> regressions;
  std::vector<Regression> improvements;  // better than the baseline by more than tol
};

CheckResult check_against_baseline(const StudyOutput& output, const Baseline& baseline);

// JUnit XML (one testcase per baseline row, a <failure> per regressed row).
std::string junit_xml(const Baseline& baseline, const CheckResult& result,
                      const std::string& suite_name);

}  // namespace hcsl::study
