#include "recon/unmixing.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/attenuation.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/set_operators.hpp"
#include "recon/unmixing_operator.hpp"
#include "recon/volume_solvers.hpp"

namespace hcsl::recon {

namespace {

std::vector<std::string> set_names(const Capture& c, const std::vector<std::string>& sets) {
  std::vector<std::string> names = sets;
  if (names.empty())
    for (const auto& s : c.pattern_sets) names.push_back(s.name);
  return names;
}

}  // namespace

bool can_unmix(const Capture& capture, const std::vector<std::string>& sets) {
  const auto r = read_response_matrix(capture, set_names(capture, sets));
  return r && r->scattering_per_mm.rows() >= r->scattering_per_mm.cols();
}

UnmixingResult unmix_capture(const Capture& capture, const UnmixingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string file = (capture.directory / "capture.json").string();
  const std::vector<std::string> names = set_names(capture, options.sets);
  const auto response = read_response_matrix(capture, names);
  if (!response)
    throw ValueError(file +
                     ": unmixing needs the materials' spectral responses "
                     "(pattern_sets[].material_responses); this capture carries none");
  const Separability sep = analyse_separability(*response, options.max_condition);
  const Eigen::Index j_count = response->scattering_per_mm.rows();
  const Eigen::Index k_count = response->scattering_per_mm.cols();
  if (j_count < k_count) throw ValueError(file + ": cannot unmix: " + sep.reason);

  UnmixingResult out;
  UnmixingReport& rep = out.report;
  rep.sets = names;
  rep.materials = response->materials;
  rep.scattering_per_mm = response->scattering_per_mm;
  rep.condition_number = sep.condition_number;
  rep.separable = sep.separable;
  if (!sep.separable) {
    rep.warnings.push_back("unmixing: " + sep.reason);
    log_warning(rep.warnings.back());
  }

  const auto& v = capture.geometry.volume_voxels;
  const int nx = v[0], ny = v[1], nz = v[2];
  const double h = capture.geometry.voxel_size_mm;
  const Matrix r_depth = response->scattering_per_mm * h;  // scattering depth per unit density

  // Per set: the operator A_j, the measurements y_j and their validity.
  std::vector<SetOperator> loaded = load_set_operators(capture, names, options.preprocess);
  std::vector<std::shared_ptr<const MeasurementOperator>> ops;
  std::vector<AlignedProblem> problems;
  for (auto& l : loaded) {
    ops.push_back(l.a);
    problems.push_back(std::move(l.problem));
  }
  double variance = 0.0;  // per voxel row: sum_j M_j sigma_j^2
  bool missing = false;
  for (const auto& p : problems) {
    variance += p.patterns() * p.noise_sigma * p.noise_sigma;
    missing = missing || !p.valid.empty();
    rep.warnings.insert(rep.warnings.end(), p.warnings.begin(), p.warnings.end());
  }
  const UnmixingOperator u(ops, r_depth);

  SolveOptions solve;
  solve.tolerance = options.tolerance;
  solve.max_iterations = options.max_iterations;
  Vector y_all(u.measurements());
  for (std::size_t j = 0; j < problems.size(); ++j)
    y_all.segment(u.measurement_offset(j), problems[j].y.size()) =
        Eigen::Map<const Vector>(problems[j].y.data(), problems[j].y.size());
  const Eigen::Index rows = static_cast<Eigen::Index>(ny) * nz;
  const Eigen::Index volume = u.volume_voxels();
  const std::optional<Matrix> phi = u.joint_phi();
  const bool per_row = phi && !missing;
  Matrix y_joint;
  std::vector<std::uint8_t> valid;
  if (per_row) {
    rep.solver = "joint-rows-nonneg-l1";
    solve.epsilon = options.epsilon.value_or(std::sqrt(variance));
    // Ill-conditioned bands amplify the model's fit error: insist on exact fits there.
    solve.tolerance = sep.separable ? options.row_fit_tolerance : options.tolerance;
    y_joint.resize(phi->rows(), rows);
    Eigen::Index row = 0;
    for (const auto& p : problems) {
      y_joint.middleRows(row, p.patterns()) = p.y;
      row += p.patterns();
    }
  } else {
    rep.solver = "joint-fista-nnls";
    solve.epsilon = options.epsilon.value_or(std::sqrt(variance * ny * nz));
    if (missing) {
      valid.assign(static_cast<std::size_t>(u.measurements()), 1);
      for (std::size_t j = 0; j < problems.size(); ++j)
        for (std::size_t i = 0; i < problems[j].valid.size(); ++i)
          valid[static_cast<std::size_t>(u.measurement_offset(j)) + i] = problems[j].valid[i];
    }
  }
  // The joint block operator with set j's columns scaled by t_j (t: J volumes, or none).
  auto attenuated_operator = [&](const Vector* t, std::vector<Vector>& t_sets) {
    std::vector<std::shared_ptr<const MeasurementOperator>> scaled;
    t_sets.clear();
    if (!t) return std::make_unique<UnmixingOperator>(ops, r_depth);
    for (std::size_t j = 0; j < ops.size(); ++j)
      t_sets.push_back(t->segment(static_cast<Eigen::Index>(j) * volume, volume));
    for (std::size_t j = 0; j < ops.size(); ++j)
      scaled.push_back(std::make_shared<ColumnScaledOperator>(*ops[j], t_sets[j]));
    return std::make_unique<UnmixingOperator>(scaled, r_depth);
  };
  // x (layout [x_1; ...; x_K], each nx R) solved with the set factors t held fixed (none: dilute).
  auto solve_joint = [&](const Vector* t, SolveReport* report) -> Vector {
    Vector x(u.voxels());
    if (per_row) {
      Matrix x_joint;
      if (!t) {
        x_joint = solve_nonneg_l1(*phi, y_joint, solve, report);
      } else {
        // Every row has its own joint matrix: block (j, k) = R_jk Phi_j diag(t_j,r).
        x_joint.resize(k_count * nx, rows);
        std::vector<int> iterations(static_cast<std::size_t>(rows), 0);
        tbb::parallel_for(Eigen::Index{0}, rows, [&](Eigen::Index r) {
          Matrix phi_r = *phi;
          Eigen::Index row = 0;
          for (std::size_t j = 0; j < problems.size(); ++j) {
            const Eigen::Index m_j = problems[j].patterns();
            for (Eigen::Index k = 0; k < k_count; ++k)
              for (int i = 0; i < nx; ++i)
                phi_r.block(row, k * nx + i, m_j, 1) *=
                    (*t)[static_cast<Eigen::Index>(j) * volume + i + nx * r];
            row += m_j;
          }
          SolveReport row_report;
          x_joint.col(r) =
              solve_nonneg_l1(phi_r, Matrix(y_joint.col(r)), solve, &row_report).col(0);
          iterations[static_cast<std::size_t>(r)] = row_report.iterations;
        });
        if (report) {
          report->solver = "nonneg-l1";
          report->rows = static_cast<int>(rows);
          report->iterations = *std::max_element(iterations.begin(), iterations.end());
        }
      }
      for (Eigen::Index k = 0; k < k_count; ++k)
        Eigen::Map<Matrix>(x.data() + k * volume, nx, rows) = x_joint.middleRows(k * nx, nx);
      return x;
    }
    std::vector<Vector> t_sets;
    const auto joint = attenuated_operator(t, t_sets);
    const Vector gram = joint->gram_diagonal();
    Vector d(gram.size());
    for (Eigen::Index i = 0; i < gram.size(); ++i)
      d[i] = gram[i] > 0.0 ? 1.0 / std::sqrt(gram[i]) : 0.0;
    const MaskedOperator masked(*joint, valid);
    const ColumnScaledOperator scaled(masked, d);
    return solve_nnls_fista(scaled, y_all, solve, report).cwiseProduct(d);
  };
  Vector x = solve_joint(nullptr, &rep.solve);

  // Attenuation (recon/attenuation.hpp): y_j = A_j diag(t_j) sum_k R_jk x_k with t_j from set j's
  // extinction sigma_t,j h = sum_k ext_jk h x_k: the aligned closed form on aligned captures, the
  // rig's light and view transmittances otherwise. Every iteration re-solves (one t per set) unless
  // the sets share one extinction row.
  const Matrix ext_depth = response->extinction_per_mm * h;  // J x K, optical depth per density
  std::vector<geometry::Rig> rigs;
  if (!is_aligned_capture(capture))
    for (const auto& name : names)
      rigs.push_back(
          geometry::rig_from_capture(capture.geometry, capture.pattern_set(name).stripes));
  auto factors = [&](const Vector& estimate, bool /*everywhere: always*/) {
    Vector t(static_cast<Eigen::Index>(names.size()) * volume);
    for (std::size_t j = 0; j < names.size(); ++j) {
      Vector depth = Vector::Zero(volume);
      for (Eigen::Index k = 0; k < k_count; ++k)
        depth += ext_depth(static_cast<Eigen::Index>(j), k) *
                 estimate.segment(k * volume, volume).cwiseMax(0.0);
      Vector t_j;
      if (rigs.empty()) {
        const Matrix aligned =
            attenuation_factors(Eigen::Map<const Matrix>(depth.data(), nx, rows), nx, ny, nz, 1.0);
        t_j = Eigen::Map<const Vector>(aligned.data(), volume);
      } else {
        t_j = rig_attenuation_factors(rigs[j], depth);
      }
      t.segment(static_cast<Eigen::Index>(j) * volume, volume) = t_j;
    }
    return t;
  };
  rep.attenuation_decision = decide_attenuation(capture, options.attenuation_correction, [&] {
    return -std::log(factors(x, true).minCoeff());
  });
  log_info("unmixing: attenuation correction " + rep.attenuation_decision.text);
  const double y_norm_all = std::max(y_all.norm(), 1e-300);
  // Every set with the same extinction row (grey extinction): t_j = t for all j, so y_j =
  // A_j sum_k R_jk (t x_k) is the dilute problem in x'_k = t x_k, and the fixed point reuses x'
  // (column scaling in x's layout, one weighted re-solve) instead of re-solving every iteration.
  const double ext_scale = ext_depth.cwiseAbs().maxCoeff();
  bool same_extinction = true;
  for (Eigen::Index j = 1; j < ext_depth.rows(); ++j)
    same_extinction =
        same_extinction &&
        (ext_depth.row(j) - ext_depth.row(0)).cwiseAbs().maxCoeff() <= 1e-12 * ext_scale;
  const Eigen::Index sets = static_cast<Eigen::Index>(names.size());
  // t in x's layout (K copies of set 0's volume) -> the set layout (J copies), and back.
  auto to_sets = [&](const Vector& t_x) {
    Vector t(sets * volume);
    for (Eigen::Index j = 0; j < sets; ++j) t.segment(j * volume, volume) = t_x.head(volume);
    return t;
  };
  if (rep.attenuation_decision.correct) {
    AttenuatedModel model;
    model.column_scaling = same_extinction;
    if (same_extinction) {
      model.factors = [&](const Vector& estimate, bool everywhere) {
        const Vector t = factors(estimate, everywhere);
        Vector t_x(k_count * volume);
        for (Eigen::Index k = 0; k < k_count; ++k) t_x.segment(k * volume, volume) = t.head(volume);
        return t_x;
      };
      model.solve = [&](const Vector& t_x) {
        const Vector t = to_sets(t_x);
        return solve_joint(&t, nullptr);
      };
    } else {
      model.factors = factors;
      model.solve = [&](const Vector& t) { return solve_joint(&t, nullptr); };
    }
    model.relative_residual = [&](const Vector& estimate, const Vector& t_model) {
      const Vector t = same_extinction ? to_sets(t_model) : t_model;
      std::vector<Vector> t_sets;
      const auto joint = attenuated_operator(&t, t_sets);
      Vector predicted;
      joint->apply(estimate, predicted);
      return (predicted - y_all).norm() / y_norm_all;
    };
    const auto t0 = std::chrono::steady_clock::now();
    x = correct_attenuation(model, x, options.attenuation, &rep.attenuation);
    char line[300];
    std::snprintf(line, sizeof line,
                  "unmixing: attenuation fixed point %s after %d iterations (%d joint solves), "
                  "%.2f s",
                  rep.attenuation.stop_reason.c_str(), rep.attenuation.iterations,
                  rep.attenuation.solves,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    log_info(line);
    if (rep.attenuation.diverged) {
      rep.warnings.push_back("unmixing: attenuation correction abandoned (" +
                             rep.attenuation.stop_reason +
                             "): keeping the uncorrected (dilute) unmixing");
      log_warning(rep.warnings.back());
    }
  }
  Matrix x_joint(k_count * nx, rows);
  for (Eigen::Index k = 0; k < k_count; ++k)
    x_joint.middleRows(k * nx, nx) = Eigen::Map<const Matrix>(x.data() + k * volume, nx, rows);
  rep.epsilon = solve.epsilon;
  // Residual of the joint model (attenuated when corrected).
  rep.relative_residual = rep.attenuation_decision.correct && !rep.attenuation.diverged &&
                                  !rep.attenuation.relative_residual.empty()
                              ? rep.attenuation.relative_residual.back()
                              : [&] {
                                  Vector predicted;
                                  u.apply(x, predicted);
                                  return (predicted - y_all).norm() / y_norm_all;
                                }();
  for (Eigen::Index k = 0; k < k_count; ++k)
    out.materials.push_back({response->materials[static_cast<std::size_t>(k)],
                             to_grid(x_joint.middleRows(k * nx, nx), nx, ny, nz)});
  char text[300];
  std::snprintf(text, sizeof text,
                "unmixing %d materials from %d sets (%s): condition number %.4g, relative "
                "residual %.3g",
                static_cast<int>(k_count), static_cast<int>(j_count), rep.solver.c_str(),
                rep.condition_number, rep.relative_residual);
  log_info(text);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

nlohmann::json to_json(const UnmixingReport& r) {
  nlohmann::json responses = nlohmann::json::array();
  for (Eigen::Index j = 0; j < r.scattering_per_mm.rows(); ++j) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < r.scattering_per_mm.cols(); ++k)
      row.push_back(r.scattering_per_mm(j, k));
    responses.push_back(row);
  }
  nlohmann::json j = {{"sets", r.sets},
                      {"materials", r.materials},
                      {"scattering_per_mm", responses},
                      {"separable", r.separable},
                      {"solver", r.solver},
                      {"epsilon", r.epsilon},
                      {"relative_residual", r.relative_residual},
                      {"iterations", r.solve.iterations},
                      {"attenuation",
                       {{"decision", r.attenuation_decision.text},
                        {"corrected", r.attenuation_decision.correct},
                        {"iterations", r.attenuation.iterations},
                        {"converged", r.attenuation.converged},
                        {"diverged", r.attenuation.diverged},
                        {"stop_reason", r.attenuation.stop_reason},
                        {"joint_solves", r.attenuation.solves},
                        {"max_optical_depth", r.attenuation.max_optical_depth},
                        {"relative_change", r.attenuation.relative_change},
                        {"relative_residual", r.attenuation.relative_residual}}},
                      {"warnings", r.warnings},
                      {"seconds", r.seconds}};
  // +inf (rank deficient) is written as null.
  j["condition_number"] = std::isfinite(r.condition_number) ? nlohmann::json(r.condition_number)
                                                            : nlohmann::json(nullptr);
  return j;
}

}  // namespace hcsl::recon
