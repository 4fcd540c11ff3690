// A study's output files, built from its point results alone, so that one run and the merge of
// its shards write the same bytes:
//   points/p<point>-s<seed>.json  one result (written atomically as each point finishes)
//   results.csv                   one row per point and seed: point, seed, the changed keys'
//                                 values, then every figure column (empty where a point lacks it)
//   results.json                  the same rows, with the structures' names
//   summary.txt                   points ranked by the mean over seeds of rank_by, best first
//   pareto.csv                    the points no other point beats in both the mean of rank_by
//                                 and acquisition_s (when recorded), by acquisition time
// Numbers are written with 17 significant digits (exact round trip through JSON and CSV).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/point_run.hpp"

namespace hcsl::study {

// What the tables need to know of a study besides its points (manifest.json of OUT).
struct StudyLayout {
  std::string study_file;
  std::string study_fnv1a64;
  std::string description;
  std::vector<std::string> keys;  // changed keys, table columns in this order
  std::size_t points = 0;
  std::vector<std::uint64_t> seeds;
  std::string rank_by;
};

StudyLayout study_layout(const StudySpec& spec);
nlohmann::json to_json(const StudyLayout& layout);
// Throws ConfigError naming `source` for a manifest this hcsl did not write.
StudyLayout layout_from_json(const nlohmann::json& json, const std::string& source);

// points/p<point>-s<seed>.json, relative to OUT.
std::string point_file_name(std::size_t point, std::uint64_t seed);
nlohmann::json to_json(const PointResult& result, const StudyLayout& layout);
// Throws ConfigError naming `source` when the file is not a point of this study (another
// study's hash) or is malformed.
PointResult point_from_json(const nlohmann::json& json, const StudyLayout& layout,
                            const std::string& source);

// Points ranked by the mean over their seeds of layout.rank_by (better first; ties by point).
struct RankedPoint {
  std::size_t point = 0;
  double mean = 0.0;           // of rank_by over the seeds that have it
  double acquisition_s = 0.0;  // mean over seeds (NaN when not recorded)
  std::size_t seeds = 0;
};
std::vector<RankedPoint> rank_points(const StudyLayout& layout,
                                     const std::vector<PointResult>& results);
// The Pareto front of (mean rank_by, acquisition_s), sorted by acquisition time.
std::vector<RankedPoint> pareto_front(const StudyLayout& layout,
                                      const std::vector<RankedPoint>& ranked);

std::string study_summary(const StudyLayout& layout, const std::vector<PointResult>& results,
                          std::size_t top);

// results.csv, results.json, summary.txt and pareto.csv into `directory`, each atomically.
// `results` must be sorted by (point, seed).
void write_study_tables(const StudyLayout& layout, const std::vector<PointResult>& results,
                        const std::filesystem::path& directory);

}  // namespace hcsl::study
