// Study files: an end-to-end design study of a scene. Every point changes the base scene, its
// projector design or the solver by key path (study/key_path.hpp), is simulated with each seed,
// reconstructed and evaluated against the ground truth (study/point_run.hpp).
//   { "scene": "../thesis/red-cyan-planes-32.json",
//     "parameters": { "projector.design.grating.grooves_per_mm": [300, 600, 1200] },  // grid
//     "points": [ { "projector.pattern_sets.*.patterns": 8 }, ... ],                    // list
//     "seeds": [1, 2],
//     "solver": { "name": "l1" },
//     "figures": ["relative_l2", "psnr_db", "iou", "structures", "acquisition_s"],
//     "rank_by": "relative_l2",
//     "keep": false,
//     "description": "free text" }
// The points are every entry of "points" (one empty entry when absent) combined with every
// combination of "parameters" (their cartesian product, keys in sorted order since JSON objects
// are unordered, the last key fastest: the order of
// `hcsl optics sweep`); point i = list entry i / G, grid combination i mod G. A key set by both
// takes the grid's value. A study file's seeds override simulation.seed (the noise and any
// pattern set without its own seed).
// Instead of "scene", a study may give "classification": a vehicle data set and a compressive
// classifier (study/classification_point.hpp); its points change keys of that document
// (dataset.*, classifier.*, test.*) and record classification_accuracy. Or "spc": a known
// image measured by a single-pixel camera and reconstructed (study/spc_point.hpp; keys
// image, patterns.*, detector.*, solver.*; figures relative_l2, psnr_db, acquisition_s,
// recon_seconds).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/figure.hpp"
#include "study/key_path.hpp"

namespace hcsl::study {

struct StudySpec {
  std::filesystem::path file;
  std::string file_fnv1a64;  // of the study file's bytes: identifies the study's results
  std::string description;
  std::filesystem::path scene_file;  // the base scene (relative to the study file)
  // A classification study's set-up document (study/classification_point.hpp); null for a
  // scene study.
  nlohmann::json classification;
  // A single-pixel-camera study's set-up document (study/spc_point.hpp); null otherwise.
  nlohmann::json spc;
  nlohmann::json solver = nlohmann::json::object();
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;
  std::vector<Changes> list;  // never empty (one empty entry without "points")
  std::vector<std::uint64_t> seeds;
  std::vector<Figure> figures;
  std::string rank_by = "relative_l2";  // a column of the results table
  bool keep = false;                    // keep each point's capture and reconstruction

  std::size_t grid_size() const;
  std::size_t point_count() const { return list.size() * grid_size(); }
  // The changes of point i, list entry first, then the grid's keys in sorted order.
  Changes point_changes(std::size_t point) const;
  // Every key the study changes: the grid's keys, then those only the list sets (first use).
  std::vector<std::string> changed_keys() const;
  bool records(Figure figure) const;
  bool is_classification() const { return !classification.is_null(); }
  bool is_spc() const { return !spc.is_null(); }
};

// Reads and checks a study file: syntax, keys (unknown keys refused), seeds, figures (refusing
// one a scene study cannot produce), rank_by. Then checks every point before any runs
// (check_points). Throws ConfigError naming the file and key.
StudySpec load_study(const std::filesystem::path& path);

// Builds every point's scene and solver options once (with the first seed), so that a key path
// naming nothing, a value of the wrong type or a rank_by column that no point has fails before
// any point runs. The error names the point and its changes.
void check_points(const StudySpec& spec);

}  // namespace hcsl::study
