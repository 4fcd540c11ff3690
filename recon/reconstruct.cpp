#include "recon/reconstruct.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/progress.hpp"
#include "recon/evaluate.hpp"
#include "recon/figures.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/tv.hpp"
#include "scene/vdb_io.hpp"

namespace hcsl::recon {

namespace fs = std::filesystem;

namespace {

double extinction_ratio(const Capture& c, const ReconstructOptions& o, const std::string& set_name) {
  if (o.extinction_per_scattering) return *o.extinction_per_scattering;
  // A spectral set (scattering_factors): the ratio of the material its band sees most, whose
  // extinction stays grey while its scattering is scaled by the factor (capture-format.md).
  const auto& f = c.pattern_set(set_name).scattering_factors;
  if (c.ground_truth && !f.empty() && c.ground_truth->scattering_per_mm.size() == f.size()) {
    const auto& t = *c.ground_truth;
    std::size_t best = 0;
    for (std::size_t g = 1; g < f.size(); ++g)
      if (t.scattering_per_mm[g] * f[g] > t.scattering_per_mm[best] * f[best]) best = g;
    const double seen = t.scattering_per_mm[best] * f[best];
    const double sa = t.absorption_per_mm.size() == f.size() ? t.absorption_per_mm[best] : 0.0;
    if (seen > 0) return (t.scattering_per_mm[best] + sa) / seen;
  }
  if (c.ground_truth && c.ground_truth->scattering_per_mm.size() == 1 &&
      c.ground_truth->scattering_per_mm[0] > 0) {
    double sa = c.ground_truth->absorption_per_mm.empty() ? 0.0 : c.ground_truth->absorption_per_mm[0];
    return (c.ground_truth->scattering_per_mm[0] + sa) / c.ground_truth->scattering_per_mm[0];
  }
  return 1.0;
}

void require(bool ok, const std::string& what, const std::string& expected, double value) {
  if (!ok) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", value);
    throw ValueError(what + ": expected " + expected + ", got " + text);
  }
}

}  // namespace

std::optional<bool> attenuation_mode_from_string(std::string_view text) {
  if (text == "auto") return std::nullopt;
  if (text == "on") return true;
  if (text == "off") return false;
  throw ValueError("attenuation correction: unknown mode '" + std::string(text) +
                   "' (expected auto, on or off)");
}

std::string_view attenuation_mode_to_string(const std::optional<bool>& mode) {
  return !mode ? "auto" : *mode ? "on" : "off";
}

void validate(const ReconstructOptions& o) {
  if (o.epsilon) require(std::isfinite(*o.epsilon) && *o.epsilon >= 0, "epsilon", "a number >= 0", *o.epsilon);
  if (o.tolerance)
    require(std::isfinite(*o.tolerance) && *o.tolerance > 0 && *o.tolerance < 1, "tolerance",
            "a number in (0, 1)", *o.tolerance);
  if (o.tv_weight)
    require(std::isfinite(*o.tv_weight) && *o.tv_weight > 0, "TV weight", "a number > 0", *o.tv_weight);
  if (o.extinction_per_scattering)
    require(std::isfinite(*o.extinction_per_scattering) && *o.extinction_per_scattering >= 1,
            "extinction ratio (sigma_s + sigma_a) / sigma_s", "a number >= 1 (sigma_a >= 0)",
            *o.extinction_per_scattering);
  if (o.max_iterations < 1)
    require(false, "maximum iterations", "an integer >= 1", o.max_iterations);
}

Reconstruction reconstruct_capture(const Capture& capture, const ReconstructOptions& options) {
  validate(options);
  std::vector<std::string> names = options.sets;
  if (names.empty())
    for (const auto& s : capture.pattern_sets) names.push_back(s.name);
  bool correct = true;
  std::string decision;
  if (options.attenuation_correction) {
    correct = *options.attenuation_correction;
    decision = correct ? "on (requested)" : "off (requested)";
  } else if (capture.provenance && !capture.provenance->attenuation) {
    correct = false;
    decision = "auto: off (the capture's provenance says it was simulated without attenuation)";
  } else {
    decision = capture.provenance ? "auto: on (the capture's provenance says it is attenuated)"
                                  : "auto: on (no provenance)";
  }

  Reconstruction out;
  out.report.capture = capture.directory.string();
  out.report.solver = options.solver;
  out.report.attenuation_correction = correct;
  out.report.attenuation_decision = decision;
  for (const auto& name : names) {
    auto start = std::chrono::steady_clock::now();
    AlignedProblem problem = load_aligned_problem(capture, name, options.preprocess);
    const double ratio = extinction_ratio(capture, options, name);
    SolveOptions solve;
    solve.tolerance = options.tolerance.value_or(default_tolerance(options.solver));
    solve.tv_weight = options.tv_weight.value_or(0.0);
    solve.max_iterations = options.max_iterations;
    solve.progress = options.progress;
    // A progress bar on a terminal (silent otherwise); solvers report fractions of their work.
    auto progress = std::make_shared<Progress>("reconstructing " + name, 1000);
    auto shown = std::make_shared<std::atomic<std::int64_t>>(0);
    if (!solve.progress)
      solve.progress = [progress, shown](double fraction) {
        auto target = static_cast<std::int64_t>(std::min(1.0, fraction) * 1000.0);
        std::int64_t before = shown->load();
        while (target > before && !shown->compare_exchange_weak(before, target)) {}
        if (target > before) progress->step(target - before);
      };
    solve.epsilon = options.epsilon.value_or(problem.noise_sigma * std::sqrt(problem.patterns()));
    SolveReport report;
    bool weights_matter = true;
    auto run = [&](const Matrix* weights) -> Matrix {
      switch (options.solver) {
        case Solver::kLeastSquares: return solve_least_squares(problem.phi, problem.y, &report);
        case Solver::kNnls: return solve_nnls(problem.phi, problem.y, solve, &report);
        case Solver::kTvRows: return solve_tv_rows(problem.phi, problem.y, solve, &report);
        case Solver::kTv3d:
          return solve_tv3d(problem.phi, problem.y, problem.ny, problem.nz, solve, &report);
        case Solver::kNonnegL1: break;
      }
      Matrix x = solve_nonneg_l1(problem.phi, problem.y, solve, &report, weights);
      // Certified-unique rows do not depend on the weights: reuse them in the correction loop.
      if (report.rows_certified_unique == report.rows) weights_matter = false;
      return x;
    };
    Matrix x;
    AttenuationReport attenuation;
    if (correct) {
      AttenuationOptions a = options.attenuation;
      a.extinction_per_scattering = ratio;
      // Only L1 uses the weights; the other solvers' x' does not depend on them.
      Matrix first = run(nullptr);
      x = correct_attenuation(problem, first, run,
                              options.solver == Solver::kNonnegL1 && weights_matter, a,
                              &attenuation);
    } else {
      x = run(nullptr);
    }
    progress->finish();
    ReconstructedSet set;
    set.name = name;
    set.scattering_depth = to_grid(x, problem.nx, problem.ny, problem.nz);
    if (capture.ground_truth && capture.ground_truth->scattering_per_mm.size() == 1 &&
        capture.ground_truth->scattering_per_mm[0] > 0) {
      set.density = set.scattering_depth;
      float to_density = static_cast<float>(
          1.0 / (capture.ground_truth->scattering_per_mm[0] * problem.voxel_size_mm));
      for (float& v : set.density.values) v *= to_density;
    }
    SetReport r;
    r.set = name;
    r.patterns = problem.patterns();
    r.voxels = {problem.nx, problem.ny, problem.nz};
    r.epsilon = solve.epsilon;
    r.noise_sigma = problem.noise_sigma;
    r.tolerance = solve.tolerance;
    r.solve = report;
    r.extinction_per_scattering = ratio;
    r.attenuation = attenuation;
    r.warnings = problem.warnings;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.report.sets.push_back(std::move(r));
    out.sets.push_back(std::move(set));
  }
  return out;
}

std::string write_reconstruction(const fs::path& out, const Capture& capture,
                                 const Reconstruction& reconstruction, bool overwrite) {
  StagedDirectory staged(out, overwrite);
  const fs::path& dir = staged.staging();
  std::vector<scene::NamedGrid> grids;
  for (const auto& s : reconstruction.sets) {
    grids.push_back({s.name, &s.scattering_depth});
    if (!s.density.values.empty()) grids.push_back({s.name + "_density", &s.density});
  }
  scene::write_vdb(dir / "volume.vdb", grids, capture.geometry.voxel_size_mm);
  nlohmann::json report = to_json(reconstruction.report);
  std::string table;
  nlohmann::json evaluation = nlohmann::json::array();
  for (std::size_t i = 0; i < reconstruction.sets.size(); ++i) {
    const auto& s = reconstruction.sets[i];
    fs::path figures = reconstruction.sets.size() == 1 ? dir : dir / s.name;
    fs::create_directories(figures);
    const scene::DenseGrid& shown = s.density.values.empty() ? s.scattering_depth : s.density;
    write_reconstruction_figures(figures, shown);
    const auto& factors = capture.pattern_set(s.name).scattering_factors;
    if (capture.ground_truth && !factors.empty() &&
        capture.ground_truth->scattering_per_mm.size() == capture.ground_truth->grids.size()) {
      // A spectral set: its truth is the scattering depth its band sees,
      // sum_g density_g * scattering_per_mm_g * factor_g * h (capture-format.md).
      const auto& info = *capture.ground_truth;
      scene::DenseGrid truth(capture.geometry.volume_voxels);
      for (std::size_t g = 0; g < info.grids.size(); ++g) {
        scene::DenseGrid d = scene::read_vdb_grid(capture.directory / info.file, info.grids[g],
                                                  capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
        const float w = static_cast<float>(info.scattering_per_mm[g] * factors[g] * capture.geometry.voxel_size_mm);
        for (std::size_t v = 0; v < d.values.size(); ++v) truth.values[v] += w * d.values[v];
      }
      Metrics metrics = evaluate(s.scattering_depth, truth);
      evaluation.push_back({{"set", s.name}, {"truth_grid", "scattering depth seen by the band"},
                            {"metrics", nlohmann::json::parse(metrics_json(metrics))}});
      table += "set '" + s.name + "' against the scattering depth its band sees:\n" + metrics_table(metrics);
      continue;
    }
    // Ground truth: the set's own grid when there is one per set, else the first.
    if (capture.ground_truth && !s.density.values.empty()) {
      const auto& truth_info = *capture.ground_truth;
      std::size_t g = truth_info.grids.size() == reconstruction.sets.size() ? i : 0;
      scene::DenseGrid truth =
          scene::read_vdb_grid(capture.directory / truth_info.file, truth_info.grids[g],
                               capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
      Metrics metrics = evaluate(s.density, truth);
      evaluation.push_back({{"set", s.name}, {"truth_grid", truth_info.grids[g]},
                            {"metrics", nlohmann::json::parse(metrics_json(metrics))}});
      table += "set '" + s.name + "' against truth grid '" + truth_info.grids[g] + "':\n" +
               metrics_table(metrics);
    }
  }
  write_text_file(dir / "reconstruction.json", report.dump(2) + "\n");
  if (!evaluation.empty()) write_text_file(dir / "evaluation.json", evaluation.dump(2) + "\n");
  staged.commit();
  return table;
}

}  // namespace hcsl::recon
