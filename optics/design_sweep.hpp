// Design-space sweeps: a sweep file names a projector file, the parameters to vary (any number
// in the projector file, by key path, each with a list of values; the designs are their
// cartesian product) and a goal (a band to put on the DMD, what to rank by). Every design is
// evaluated with evaluate_design; the results are written as CSV + JSON + a ranked summary.
//   { "projector": "thesis-projector.json",
//     "parameters": { "grating.grooves_per_mm": [300, 600, 1200],
//                     "achromat.focal_length_mm": [50, 75, 100, 150] },
//     "goal": { "band_nm": [400, 750], "rank_by": "resolution" } }
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "optics/design_metrics.hpp"
#include "optics/projector_design.hpp"

namespace hcsl::optics {

struct SweepGoal {
  double band_min_nm = 400.0;
  double band_max_nm = 750.0;
  std::string rank_by = "resolution";  // resolution | throughput | channels | power
  std::string description;             // free text for the summary
};

struct SweepSpec {
  std::filesystem::path file;
  std::filesystem::path projector_file;
  nlohmann::json projector_document;
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> parameters;
  SweepGoal goal;
};

SweepSpec load_sweep(const std::filesystem::path& path);

struct SweepResult {
  std::vector<DesignOverrides> designs;  // the parameter values of each design
  std::vector<DesignReport> reports;
  std::vector<std::size_t> ranking;  // design indices, best first
  double seconds = 0.0;              // evaluation time (parallel over designs)
};

SweepResult run_sweep(const SweepSpec& spec);

// designs.csv, curves.csv, sweep.json and summary.txt into `directory` (which must exist).
void write_sweep_tables(const SweepSpec& spec, const SweepResult& result,
                        const std::filesystem::path& directory);
// The ranked summary (also summary.txt): the goal, then the best designs, one line each.
std::string sweep_summary(const SweepSpec& spec, const SweepResult& result, std::size_t top = 10);

}  // namespace hcsl::optics
