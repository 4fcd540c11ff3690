// One study point with one seed: simulate -> reconstruct -> evaluate, keeping only the figures.
//   1. the point's scene: the base scene document with its key-path changes, its projector
//      design changes and the seed (scene::load_scene with SceneOverrides::document)
//   2. twin::simulate_frames, written as a capture into a scratch directory (recon/ reads
//      captures from a directory only: there is no in-memory reconstruction API), then
//      recon::reconstruct_capture with the point's solver options
//   3. per pattern set, recon::evaluate against the capture's truth.vdb exactly as
//      `hcsl reconstruct` evaluates it (recon::write_reconstruction): a set with per-material
//      scattering factors (a spectral set) against the scattering depth its band sees
//      (sum_g density_g sigma_s,g factor_g h), otherwise its density against its truth grid
//   4. the scratch directory is removed (moved to `keep_dir` with the reconstruction beside it
//      when the study keeps points).
// A classification study (study/classification_point.hpp) renders the point's data set into the
// scratch directory instead, trains and tests, and records classification_accuracy; an spc
// study (study/spc_point.hpp) simulates its readings and reconstructs in memory.
// The figures depend only on the study file, the point and the seed: the twin and the solvers
// are deterministic whatever the thread count, and no state is shared between points.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "study/classification_point.hpp"
#include "study/spc_point.hpp"
#include "study/study_spec.hpp"

namespace hcsl::study {

struct PointSetup {
  scene::Scene scene;
  recon::ReconstructOptions options;
};

// The scene and solver options of `point` with `seed`. Throws ConfigError/ValueError naming
// the study file, the point and its changes for a change the scene, design or solver refuses.
PointSetup prepare_point(const StudySpec& spec, std::size_t point, std::uint64_t seed);
// The same for a classification study: the set-up document with the point's changes.
ClassificationSetup prepare_classification_point(const StudySpec& spec, std::size_t point,
                                                 std::uint64_t seed);
// And for a single-pixel-camera study.
SpcSetup prepare_spc_point(const StudySpec& spec, std::size_t point, std::uint64_t seed);

struct PointResult {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  Changes changes;
  // Column name -> value, in a fixed order: acquisition_s, the means over sets, then per set
  // "<set>.relative_l2", ..., "<set>.structureN.fraction_recovered", then the wall times.
  std::vector<std::pair<std::string, double>> figures;
  // "<set>.structureN" -> the structure's name (e.g. "plane 1 (x 10-10)").
  std::vector<std::pair<std::string, std::string>> structures;
};

// Runs one point. `scratch` is a directory that does not exist yet (its parent does); it is
// removed before returning, or moved to `keep_dir` when given.
PointResult run_point(const StudySpec& spec, std::size_t point, std::uint64_t seed,
                      const std::filesystem::path& scratch,
                      const std::optional<std::filesystem::path>& keep_dir = std::nullopt);

}  // namespace hcsl::study
