#include "study/point_run.hpp"

#include <algorithm>
#include <chrono>
#include <string>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "core/capture.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "recon/evaluate.hpp"
#include "scene/vdb_io.hpp"
#include "study/solver_options.hpp"
#include "twin/simulate.hpp"

namespace hcsl::study {

namespace fs = std::filesystem;

namespace {

std::string point_label(const StudySpec& spec, std::size_t point, const Changes& changes) {
  return fmt::format(" [study {} point {}{}{}]", spec.file.string(), point,
                     changes.empty() ? "" : ": ", changes_label(changes));
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PointSetup prepare_point(const StudySpec& spec, std::size_t point, std::uint64_t seed) {
  const Changes changes = spec.point_changes(point);
  const std::string label = point_label(spec, point, changes);
  fs::path scene_file = spec.scene_file;
  nlohmann::json solver = spec.solver;
  optics::DesignOverrides design;
  std::vector<std::pair<std::string, nlohmann::json>> scene_changes;
  for (const auto& [key, value] : changes) {
    const KeyPath k = parse_key_path(key);
    switch (k.target) {
      case KeyTarget::kSceneFile:
        if (!value.is_string())
          throw ValueError(spec.file.string() + label +
                           ": 'scene' expects a scene file name, got " + json_type_name(value));
        scene_file = spec.file.parent_path() / value.get<std::string>();
        break;
      case KeyTarget::kProjectorDesign:
        design.emplace_back(k.rest, value);
        break;
      case KeyTarget::kSolver:
        solver[k.rest] = value;
        break;
      case KeyTarget::kScene:
        scene_changes.emplace_back(k.rest, value);
        break;
    }
  }
  PointSetup setup;
  scene::SceneOverrides overrides;
  overrides.seed = seed;
  overrides.projector_design = design;
  overrides.document_label = label;
  {
    nlohmann::json document = ConfigNode::load_file(scene_file).json();
    for (const auto& [key, value] : scene_changes) {
      try {
        set_key_path(document, key, value);
      } catch (const ValueError& e) {
        throw ValueError(scene_file.string() + label + ": " + e.what());
      }
    }
    overrides.document = std::move(document);
  }
  try {
    setup.scene = scene::load_scene(scene_file, overrides);
  } catch (const ValueError& e) {  // e.g. a projector design key that names nothing
    throw ValueError(std::string(e.what()) + label);
  }
  setup.options = parse_solver_options(solver, spec.file.string() + " solver" + label);
  setup.options.progress = [](double) {};  // the study draws its own progress
  return setup;
}

namespace {

// A set-up document (classification or spc) with the point's changes; a key whose target is
// not `allowed` is refused with the set-up's key list.
nlohmann::json changed_setup(const nlohmann::json& base, const Changes& changes,
                             const std::string& label, const std::vector<KeyTarget>& allowed,
                             const std::string& what, const std::string& keys) {
  nlohmann::json document = base;
  for (const auto& [key, value] : changes) {
    const KeyTarget target = parse_key_path(key).target;
    if (std::find(allowed.begin(), allowed.end(), target) == allowed.end())
      throw ValueError(label + ": '" + key + "' does not apply to " + what + " (its keys: " + keys +
                       ")");
    try {
      set_key_path(document, key, value);
    } catch (const ValueError& e) {
      throw ValueError(label + ": " + e.what());
    }
  }
  return document;
}

}  // namespace

ClassificationSetup prepare_classification_point(const StudySpec& spec, std::size_t point,
                                                 std::uint64_t seed) {
  const Changes changes = spec.point_changes(point);
  const std::string label =
      spec.file.string() + " classification" + point_label(spec, point, changes);
  const nlohmann::json document =
      changed_setup(spec.classification, changes, label, {KeyTarget::kScene},
                    "a classification set-up", "dataset.*, classifier.*, test.*");
  return parse_classification_setup(document, label, seed);
}

SpcSetup prepare_spc_point(const StudySpec& spec, std::size_t point, std::uint64_t seed) {
  const Changes changes = spec.point_changes(point);
  const std::string label = spec.file.string() + " spc" + point_label(spec, point, changes);
  const nlohmann::json document =
      changed_setup(spec.spc, changes, label, {KeyTarget::kScene, KeyTarget::kSolver},
                    "an spc set-up", "image, patterns.*, detector.*, solver.*");
  return parse_spc_setup(document, label, spec.file.parent_path(), seed);
}

namespace {

void keep_or_remove(const fs::path& scratch, const std::optional<fs::path>& keep_dir) {
  std::error_code ec;
  if (!keep_dir) {
    fs::remove_all(scratch, ec);
    return;
  }
  fs::create_directories(keep_dir->parent_path());
  fs::remove_all(*keep_dir, ec);
  fs::rename(scratch, *keep_dir, ec);
  if (ec) throw IoError(keep_dir->string(), "cannot keep the point's files: " + ec.message());
}

PointResult run_classification_point(const StudySpec& spec, std::size_t point, std::uint64_t seed,
                                     const fs::path& scratch,
                                     const std::optional<fs::path>& keep_dir) {
  PointResult result;
  result.point = point;
  result.seed = seed;
  result.changes = spec.point_changes(point);
  const ClassificationSetup setup = prepare_classification_point(spec, point, seed);
  ClassificationFigures figures;
  try {
    figures = run_classification(setup, scratch);
  } catch (...) {
    keep_or_remove(scratch, std::nullopt);
    throw;
  }
  keep_or_remove(scratch, keep_dir);
  result.figures.emplace_back("classification_accuracy", figures.network_accuracy);
  result.figures.emplace_back("smashed_filter.classification_accuracy",
                              figures.smashed_filter_accuracy);
  return result;
}

}  // namespace

PointResult run_point(const StudySpec& spec, std::size_t point, std::uint64_t seed,
                      const fs::path& scratch, const std::optional<fs::path>& keep_dir) {
  if (spec.is_classification())
    return run_classification_point(spec, point, seed, scratch, keep_dir);
  if (spec.is_spc()) {  // in memory: nothing is written, nothing to keep
    PointResult result;
    result.point = point;
    result.seed = seed;
    result.changes = spec.point_changes(point);
    const SpcSetup setup = prepare_spc_point(spec, point, seed);
    const auto start = std::chrono::steady_clock::now();
    const SpcFigures f = run_spc(setup);
    const double seconds = seconds_since(start);
    if (spec.records(Figure::kAcquisitionSeconds))
      result.figures.emplace_back("acquisition_s", f.acquisition_s);
    if (spec.records(Figure::kRelativeL2))
      result.figures.emplace_back("relative_l2", f.relative_l2);
    if (spec.records(Figure::kPsnrDb)) result.figures.emplace_back("psnr_db", f.psnr_db);
    if (spec.records(Figure::kReconSeconds)) result.figures.emplace_back("recon_seconds", seconds);
    return result;
  }
  PointResult result;
  result.point = point;
  result.seed = seed;
  result.changes = spec.point_changes(point);
  auto start = std::chrono::steady_clock::now();
  PointSetup setup = prepare_point(spec, point, seed);
  const scene::Scene& scene = setup.scene;
  twin::SimulatedFrames simulated = twin::simulate_frames(scene);
  const double twin_seconds = seconds_since(start);
  twin::write_simulated_capture(scene, simulated, scratch, false);
  simulated = {};
  struct Cleanup {
    const fs::path& dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{scratch};

  start = std::chrono::steady_clock::now();
  const Capture capture = read_capture(scratch);
  recon::Reconstruction reconstruction = recon::reconstruct_capture(capture, setup.options);
  const double recon_seconds = seconds_since(start);

  double acquisition_s = 0.0;
  for (const auto& set : capture.pattern_sets)
    acquisition_s += set.exposure_s * static_cast<double>(set.codes.size());

  // Per set (or, unmixed, per material), against the truth `hcsl reconstruct` evaluates it
  // against.
  struct Evaluated {
    std::string name;
    recon::Metrics metrics;
  };
  std::vector<Evaluated> evaluated;
  const auto& info = capture.ground_truth;
  if (reconstruction.unmixing) {
    for (const auto& m : reconstruction.unmixing->materials) {
      if (!info || std::find(info->grids.begin(), info->grids.end(), m.name) == info->grids.end())
        throw ValueError(spec.file.string() + point_label(spec, point, result.changes) +
                         ": material '" + m.name +
                         "' has no ground-truth grid to evaluate against");
      const scene::DenseGrid truth =
          scene::read_vdb_grid(capture.directory / info->file, m.name,
                               capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
      evaluated.push_back({m.name, recon::evaluate(m.density, truth)});
    }
  }
  for (std::size_t i = 0; i < reconstruction.sets.size(); ++i) {
    const auto& s = reconstruction.sets[i];
    const auto& factors = capture.pattern_set(s.name).scattering_factors;
    recon::Metrics metrics;
    if (info && !factors.empty() && info->scattering_per_mm.size() == info->grids.size()) {
      scene::DenseGrid truth(capture.geometry.volume_voxels);
      for (std::size_t g = 0; g < info->grids.size(); ++g) {
        scene::DenseGrid d =
            scene::read_vdb_grid(capture.directory / info->file, info->grids[g],
                                 capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
        const float w = static_cast<float>(info->scattering_per_mm[g] * factors[g] *
                                           capture.geometry.voxel_size_mm);
        for (std::size_t v = 0; v < d.values.size(); ++v) truth.values[v] += w * d.values[v];
      }
      metrics = recon::evaluate(s.scattering_depth, truth);
    } else if (info && !s.density.values.empty()) {
      const std::size_t g = info->grids.size() == reconstruction.sets.size() ? i : 0;
      scene::DenseGrid truth =
          scene::read_vdb_grid(capture.directory / info->file, info->grids[g],
                               capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
      metrics = recon::evaluate(s.density, truth);
    } else {
      throw ValueError(spec.file.string() + point_label(spec, point, result.changes) + ": set '" +
                       s.name +
                       "' has no ground truth to evaluate against (the scene states no single "
                       "sigma_s for it)");
    }
    evaluated.push_back({s.name, metrics});
  }
  std::vector<std::pair<std::string, double>> per_set;
  double sum_l2 = 0.0, sum_psnr = 0.0, sum_iou = 0.0;
  for (const auto& [name, metrics] : evaluated) {
    sum_l2 += metrics.relative_l2;
    sum_psnr += metrics.psnr_db;
    sum_iou += metrics.iou;
    if (spec.records(Figure::kRelativeL2))
      per_set.emplace_back(name + ".relative_l2", metrics.relative_l2);
    if (spec.records(Figure::kPsnrDb)) per_set.emplace_back(name + ".psnr_db", metrics.psnr_db);
    if (spec.records(Figure::kIou)) per_set.emplace_back(name + ".iou", metrics.iou);
    if (spec.records(Figure::kStructures))
      for (std::size_t k = 0; k < metrics.structures.size(); ++k) {
        const std::string column = fmt::format("{}.structure{}", name, k + 1);
        per_set.emplace_back(column + ".fraction_recovered",
                             metrics.structures[k].fraction_recovered);
        per_set.emplace_back(column + ".mass_ratio", metrics.structures[k].mass_ratio);
        result.structures.emplace_back(column, metrics.structures[k].name);
      }
  }
  const int evaluated_count = static_cast<int>(evaluated.size());
  if (spec.records(Figure::kAcquisitionSeconds))
    result.figures.emplace_back("acquisition_s", acquisition_s);
  const double n = std::max(evaluated_count, 1);
  if (reconstruction.unmixing) {  // only the points that unmix record these two
    if (spec.records(Figure::kUnmixingError))
      result.figures.emplace_back("unmixing_error", sum_l2 / n);
    if (spec.records(Figure::kResponseCondition))  // +inf (rank deficient) recorded as 1e300
      result.figures.emplace_back(
          "response_condition", std::min(reconstruction.unmixing->report.condition_number, 1e300));
  }
  if (spec.records(Figure::kRelativeL2)) result.figures.emplace_back("relative_l2", sum_l2 / n);
  if (spec.records(Figure::kPsnrDb)) result.figures.emplace_back("psnr_db", sum_psnr / n);
  if (spec.records(Figure::kIou)) result.figures.emplace_back("iou", sum_iou / n);
  result.figures.insert(result.figures.end(), per_set.begin(), per_set.end());
  if (spec.records(Figure::kTwinSeconds)) result.figures.emplace_back("twin_seconds", twin_seconds);
  if (spec.records(Figure::kReconSeconds))
    result.figures.emplace_back("recon_seconds", recon_seconds);

  if (keep_dir) {
    recon::write_reconstruction(scratch / "reconstruction", capture, reconstruction, false);
    fs::create_directories(keep_dir->parent_path());
    std::error_code ec;
    fs::remove_all(*keep_dir, ec);
    fs::rename(scratch, *keep_dir, ec);
    if (ec) throw IoError(keep_dir->string(), "cannot keep the point's capture: " + ec.message());
  }
  return result;
}

}  // namespace hcsl::study
