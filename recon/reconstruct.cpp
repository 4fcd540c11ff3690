#include "recon/reconstruct.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tbb/parallel_for.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "recon/calibrated_reconstruction.hpp"
#include "recon/evaluate.hpp"
#include "recon/figures.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/tv.hpp"
#include "recon/unmixing_figures.hpp"
#include "scene/vdb_io.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

namespace fs = std::filesystem;

namespace {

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

double extinction_ratio(const Capture& c, const ReconstructOptions& o,
                        const std::string& set_name) {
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
    double sa =
        c.ground_truth->absorption_per_mm.empty() ? 0.0 : c.ground_truth->absorption_per_mm[0];
    return (c.ground_truth->scattering_per_mm[0] + sa) / c.ground_truth->scattering_per_mm[0];
  }
  return 1.0;
}

void validate(const ReconstructOptions& o) {
  if (o.epsilon)
    require(std::isfinite(*o.epsilon) && *o.epsilon >= 0, "epsilon", "a number >= 0", *o.epsilon);
  if (o.tolerance)
    require(std::isfinite(*o.tolerance) && *o.tolerance > 0 && *o.tolerance < 1, "tolerance",
            "a number in (0, 1)", *o.tolerance);
  if (o.tv_weight)
    require(std::isfinite(*o.tv_weight) && *o.tv_weight > 0, "TV weight", "a number > 0",
            *o.tv_weight);
  if (o.extinction_per_scattering)
    require(std::isfinite(*o.extinction_per_scattering) && *o.extinction_per_scattering >= 1,
            "extinction ratio (sigma_s + sigma_a) / sigma_s", "a number >= 1 (sigma_a >= 0)",
            *o.extinction_per_scattering);
  if (o.max_iterations < 1)
    require(false, "maximum iterations", "an integer >= 1", o.max_iterations);
}

double estimate_memory_bytes(const Capture& capture, const ReconstructOptions& options,
                             const std::string& set_name) {
  if (!is_aligned_capture(capture)) {
    LightTransportOptions transport;
    transport.subpixel_samples = options.light_transport_samples;
    transport.footprint = options.light_transport_footprint.value_or(FootprintModel::frustum);
    return estimate_calibrated_memory_bytes(capture, set_name, transport);
  }
  const auto& v = capture.geometry.volume_voxels;
  const double voxels = static_cast<double>(v[0]) * v[1] * v[2];
  const double rows = static_cast<double>(v[1]) * v[2];
  const double patterns = static_cast<double>(capture.pattern_set(set_name).codes.size());
  // Matrices of the size of X (nx x R doubles) the solver holds at once, besides Y, its fit
  // copy and the residual (3 of M x R): l1 keeps x, the NNLS pass and supports; TV's ADMM its
  // iterate, copy, duals and the differences of three directions; the attenuation loop four.
  double volume_copies = 4.0;
  if (options.solver == Solver::kTvRows) volume_copies = 10.0;
  if (options.solver == Solver::kTv3d) volume_copies = 16.0;
  if (options.attenuation_correction.value_or(true)) volume_copies += 4.0;
  const double frame = static_cast<double>(capture.geometry.frame_width_px) *
                       capture.geometry.frame_height_px * sizeof(float);
  return 8.0 * (3.0 * patterns * rows + volume_copies * voxels) + 4.0 * frame +
         2.0 * voxels * sizeof(float);  // output grids (scattering depth, density)
}

void fill_density(const Capture& capture, double voxel_size_mm, ReconstructedSet& set) {
  if (!capture.ground_truth || capture.ground_truth->scattering_per_mm.size() != 1 ||
      !(capture.ground_truth->scattering_per_mm[0] > 0))
    return;
  set.density = set.scattering_depth;
  const float to_density =
      static_cast<float>(1.0 / (capture.ground_truth->scattering_per_mm[0] * voxel_size_mm));
  for (float& v : set.density.values) v *= to_density;
}

Reconstruction reconstruct_capture(const Capture& capture, const ReconstructOptions& options) {
  validate(options);
  std::vector<std::string> names = options.sets;
  if (names.empty())
    for (const auto& s : capture.pattern_sets) names.push_back(s.name);
  // Refuse up front what cannot fit, rather than failing with "out of memory" half-way.
  const std::uint64_t available = scene::available_memory_bytes();
  for (const auto& name : names) {
    const double need = estimate_memory_bytes(capture, options, name);
    if (available > 0 && need > static_cast<double>(available)) {
      const auto& v = capture.geometry.volume_voxels;
      throw ValueError((capture.directory / "capture.json").string() + ": reconstructing set '" +
                       name + "' (" + std::to_string(v[0]) + " x " + std::to_string(v[1]) + " x " +
                       std::to_string(v[2]) + " voxels, " +
                       std::to_string(capture.pattern_set(name).codes.size()) +
                       " patterns) needs about " + scene::format_bytes(need) + ", but only " +
                       scene::format_bytes(static_cast<double>(available)) + " is available");
    }
  }
  Reconstruction out;
  out.report.capture = capture.directory.string();
  // Auto: unmix whenever the capture carries responses for K materials and J >= K of the chosen
  // sets; the joint problem corrects attenuation itself (recon/unmixing.hpp).
  const bool unmix = options.unmix.value_or(can_unmix(capture, options.sets));
  if (unmix) {
    UnmixingOptions u;
    u.sets = options.sets;
    u.epsilon = options.epsilon;
    u.tolerance = options.tolerance.value_or(default_tolerance(Solver::kNonnegL1));
    u.max_iterations = options.max_iterations;
    u.preprocess = options.preprocess;
    u.attenuation_correction = options.attenuation_correction;
    u.attenuation = options.attenuation;
    if (options.solver != Solver::kNonnegL1)
      log_warning(
          "unmixing solves the joint problem with its own solver (recon/unmixing.hpp): "
          "--solver " +
          std::string(to_string(options.solver)) +
          " applies to per-set "
          "volumes (--no-unmix)");
    out.unmixing = unmix_capture(capture, u);
    return out;
  }
  out.report.solver = options.solver;
  out.report.attenuation_correction = attenuation_mode_to_string(options.attenuation_correction);
  for (const auto& name : names) {
    auto start = std::chrono::steady_clock::now();
    if (!is_aligned_capture(capture)) {
      // A calibrated (v2) capture off the aligned layout: the light-transport operator of its
      // rig over the whole volume (recon/calibrated_reconstruction.hpp); attenuation correction
      // is not available there.
      SolveOptions solve;
      solve.tolerance = options.tolerance.value_or(default_tolerance(options.solver));
      solve.max_iterations = options.max_iterations;
      solve.tv_weight = options.tv_weight.value_or(0.0);
      solve.progress = options.progress;
      LightTransportOptions transport;
      transport.subpixel_samples = options.light_transport_samples;
      transport.footprint = options.light_transport_footprint.value_or(FootprintModel::frustum);
      CalibratedSetResult result =
          reconstruct_calibrated_set(capture, options, name, solve, transport);
      result.report.extinction_per_scattering = extinction_ratio(capture, options, name);
      out.report.sets.push_back(std::move(result.report));
      out.sets.push_back(std::move(result.set));
      continue;
    }
    AlignedProblem problem = load_aligned_problem(capture, name, options.preprocess);
    // Aligned: the constrained form's balls are the voxel rows' (one superpixel sees one row),
    // which the per-row eq. 11 solver solves exactly.
    const Solver solver =
        options.solver == Solver::kConstrainedL1 ? Solver::kNonnegL1 : options.solver;
    if (solver != options.solver)
      log_info("set '" + name + "': aligned capture: l1-constrained is eq. 11 per voxel row, " +
               "solved by the per-row solver (recon/nonneg_l1.hpp)");
    const double ratio = extinction_ratio(capture, options, name);
    SolveOptions solve;
    solve.tolerance = options.tolerance.value_or(default_tolerance(solver));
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
        while (target > before && !shown->compare_exchange_weak(before, target)) {
        }
        if (target > before) progress->step(target - before);
      };
    solve.epsilon = options.epsilon.value_or(problem.noise_sigma * std::sqrt(problem.patterns()));
    SolveReport report;
    bool weights_matter = true;
    // Rows with missing measurements (censored pixels): the per-row solvers re-solve them on
    // their valid measurements alone; the TV solvers, which couple rows, see those measurements
    // imputed from the row's NNLS fit to its valid ones.
    const Eigen::Index m_count = problem.patterns();
    std::vector<Eigen::Index> incomplete;
    if (!problem.valid.empty())
      for (Eigen::Index r = 0; r < problem.rows(); ++r)
        for (Eigen::Index m = 0; m < m_count; ++m)
          if (!problem.valid[static_cast<std::size_t>(r * m_count + m)]) {
            incomplete.push_back(r);
            break;
          }
    auto reduced = [&](Eigen::Index r, Matrix& phi_r, Vector& y_r) {
      std::vector<Eigen::Index> keep;
      for (Eigen::Index m = 0; m < m_count; ++m)
        if (problem.valid[static_cast<std::size_t>(r * m_count + m)]) keep.push_back(m);
      phi_r.resize(static_cast<Eigen::Index>(keep.size()), problem.phi.cols());
      y_r.resize(static_cast<Eigen::Index>(keep.size()));
      for (std::size_t k = 0; k < keep.size(); ++k) {
        phi_r.row(static_cast<Eigen::Index>(k)) = problem.phi.row(keep[k]);
        y_r[static_cast<Eigen::Index>(k)] = problem.y(keep[k], r);
      }
    };
    const bool coupled = solver == Solver::kTvRows || solver == Solver::kTv3d;
    Matrix y_fit = problem.y;
    if (coupled && !incomplete.empty())
      tbb::parallel_for(std::size_t{0}, incomplete.size(), [&](std::size_t k) {
        const Eigen::Index r = incomplete[k];
        Matrix phi_r;
        Vector y_r;
        reduced(r, phi_r, y_r);
        if (phi_r.rows() == 0) return;
        ActiveSetResult fit = nnls_row(phi_r, y_r, 1e-12 * (phi_r.norm() * y_r.norm() + 1e-300));
        const Vector predicted = problem.phi * fit.x;
        for (Eigen::Index m = 0; m < m_count; ++m)
          if (!problem.valid[static_cast<std::size_t>(r * m_count + m)]) y_fit(m, r) = predicted[m];
      });
    auto solve_rows = [&](const Matrix& phi, const Matrix& y, const SolveOptions& o,
                          SolveReport* rep, const Matrix* weights) -> Matrix {
      switch (solver) {
        case Solver::kLeastSquares:
          return solve_least_squares(phi, y, rep);
        case Solver::kNnls:
          return solve_nnls(phi, y, o, rep);
        case Solver::kTvRows:
          return solve_tv_rows(phi, y, o, rep);
        case Solver::kTv3d:
          return solve_tv3d(phi, y, problem.ny, problem.nz, o, rep);
        case Solver::kNonnegL1:
        case Solver::kConstrainedL1:  // mapped to kNonnegL1 above
          break;
      }
      return solve_nonneg_l1(phi, y, o, rep, weights);
    };
    auto run = [&](const Matrix* weights) -> Matrix {
      Matrix x = solve_rows(problem.phi, y_fit, solve, &report, weights);
      // Certified-unique rows do not depend on the weights: reuse them in the correction loop.
      if (solver == Solver::kNonnegL1 && report.rows_certified_unique == report.rows &&
          incomplete.empty())
        weights_matter = false;
      if (coupled || incomplete.empty()) return x;
      tbb::parallel_for(std::size_t{0}, incomplete.size(), [&](std::size_t k) {
        const Eigen::Index r = incomplete[k];
        Matrix phi_r;
        Vector y_r;
        reduced(r, phi_r, y_r);
        if (phi_r.rows() == 0) {
          x.col(r).setZero();  // nothing measured: the smallest non-negative answer
          return;
        }
        SolveOptions o = solve;
        o.progress = nullptr;
        o.epsilon = solve.epsilon *
                    std::sqrt(static_cast<double>(phi_r.rows()) / static_cast<double>(m_count));
        Matrix w_r;
        if (weights) w_r = weights->col(r);
        x.col(r) = solve_rows(phi_r, Matrix(y_r), o, nullptr, weights ? &w_r : nullptr).col(0);
      });
      double worst = 0.0;
      for (Eigen::Index r = 0; r < problem.rows(); ++r) {
        double sq = 0.0;
        const Vector pred = problem.phi * x.col(r);
        for (Eigen::Index m = 0; m < m_count; ++m)
          if (problem.valid[static_cast<std::size_t>(r * m_count + m)])
            sq += (pred[m] - problem.y(m, r)) * (pred[m] - problem.y(m, r));
        worst = std::max(worst, std::sqrt(sq));
      }
      report.max_residual = worst;
      return x;
    };
    // Attenuation: requested on/off, or auto (recon/reconstruct.hpp).
    Matrix x = run(nullptr);
    const AttenuationDecision decided = decide_attenuation(
        capture, options.attenuation_correction,
        [&] { return max_optical_depth(x, problem.nx, problem.ny, problem.nz, ratio); });
    const bool correct = decided.correct;
    const std::string& decision = decided.text;
    log_info("set '" + name + "': attenuation correction " + decision);
    AttenuationReport attenuation;
    if (correct) {
      AttenuationOptions a = options.attenuation;
      a.extinction_per_scattering = ratio;
      // Only L1 uses the weights; the other solvers' x' does not depend on them.
      x = correct_attenuation(problem, x, run, solver == Solver::kNonnegL1 && weights_matter, a,
                              &attenuation);
      if (attenuation.diverged) {
        const std::string line = "set '" + name + "': attenuation correction abandoned (" +
                                 attenuation.stop_reason +
                                 "): keeping the uncorrected reconstruction";
        log_warning(line);
        problem.warnings.push_back(line);
      }
    }
    progress->finish();
    ReconstructedSet set;
    set.name = name;
    set.scattering_depth = to_grid(x, problem.nx, problem.ny, problem.nz);
    fill_density(capture, problem.voxel_size_mm, set);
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
    r.attenuation_decision = decision;
    r.warnings = problem.warnings;
    r.saturated_pixels = problem.saturated_pixels;
    r.non_finite_pixels = problem.non_finite_pixels;
    r.dead_pixels = problem.dead_pixels;
    r.missing_measurements = problem.missing_measurements;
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
  if (reconstruction.unmixing) {  // one density grid per material, evaluated against its truth
    const auto& u = *reconstruction.unmixing;
    for (const auto& m : u.materials) grids.push_back({m.name, &m.density});
    scene::write_vdb(dir / "volume.vdb", grids, capture.geometry.voxel_size_mm);
    nlohmann::json report = to_json(reconstruction.report);
    report["unmixing"] = to_json(u.report);
    std::string table;
    nlohmann::json evaluation = nlohmann::json::array();
    write_response_matrix_figure(dir / "response_matrix.png", u.report.scattering_per_mm,
                                 u.report.sets, u.report.materials, u.report.condition_number);
    std::vector<scene::DenseGrid> truths;  // every material's truth, for the crosstalk table
    for (const auto& m : u.materials) {
      const fs::path figures = dir / m.name;
      fs::create_directories(figures);
      write_reconstruction_figures(figures, m.density);
      if (!capture.ground_truth) continue;
      const auto& g = capture.ground_truth->grids;
      if (std::find(g.begin(), g.end(), m.name) == g.end()) continue;
      truths.push_back(scene::read_vdb_grid(capture.directory / capture.ground_truth->file, m.name,
                                            capture.geometry.volume_voxels,
                                            capture.geometry.voxel_size_mm));
      const scene::DenseGrid& truth = truths.back();
      Metrics metrics = evaluate(m.density, truth);
      evaluation.push_back({{"material", m.name},
                            {"truth_grid", m.name},
                            {"metrics", nlohmann::json::parse(metrics_json(metrics))}});
      table += "material '" + m.name + "' (unmixed) against truth grid '" + m.name + "':\n" +
               metrics_table(metrics);
    }
    if (truths.size() == u.materials.size() && truths.size() > 1) {
      std::vector<const scene::DenseGrid*> recovered, truth;
      for (std::size_t k = 0; k < truths.size(); ++k) {
        recovered.push_back(&u.materials[k].density);
        truth.push_back(&truths[k]);
      }
      const CrosstalkTable crosstalk = unmixing_crosstalk(u.report.materials, recovered, truth);
      nlohmann::json rows = nlohmann::json::object();
      for (std::size_t k = 0; k < crosstalk.materials.size(); ++k)
        for (std::size_t l = 0; l < crosstalk.materials.size(); ++l)
          rows[crosstalk.materials[k]][crosstalk.materials[l]] =
              std::isfinite(crosstalk.of[k][l]) ? nlohmann::json(crosstalk.of[k][l])
                                                : nlohmann::json(nullptr);
      write_text_file(dir / "crosstalk.json", rows.dump(2) + "\n");
      table +=
          "crosstalk (mean recovered density inside each material's support / its own true "
          "level):\n" +
          crosstalk_text(crosstalk);
    }
    write_text_file(dir / "reconstruction.json", report.dump(2) + "\n");
    if (!evaluation.empty()) write_text_file(dir / "evaluation.json", evaluation.dump(2) + "\n");
    staged.commit();
    return table;
  }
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
        scene::DenseGrid d =
            scene::read_vdb_grid(capture.directory / info.file, info.grids[g],
                                 capture.geometry.volume_voxels, capture.geometry.voxel_size_mm);
        const float w = static_cast<float>(info.scattering_per_mm[g] * factors[g] *
                                           capture.geometry.voxel_size_mm);
        for (std::size_t v = 0; v < d.values.size(); ++v) truth.values[v] += w * d.values[v];
      }
      Metrics metrics = evaluate(s.scattering_depth, truth);
      evaluation.push_back({{"set", s.name},
                            {"truth_grid", "scattering depth seen by the band"},
                            {"metrics", nlohmann::json::parse(metrics_json(metrics))}});
      table += "set '" + s.name + "' against the scattering depth its band sees:\n" +
               metrics_table(metrics);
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
      evaluation.push_back({{"set", s.name},
                            {"truth_grid", truth_info.grids[g]},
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
