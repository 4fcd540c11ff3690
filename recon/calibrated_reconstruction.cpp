#include "recon/calibrated_reconstruction.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/code_whitening.hpp"
#include "recon/output.hpp"
#include "recon/volume_constrained_l1.hpp"
#include "recon/volume_l1.hpp"
#include "recon/volume_solvers.hpp"
#include "recon/volume_tv.hpp"

namespace hcsl::recon {

double estimate_calibrated_memory_bytes(const Capture& capture, const std::string& set_name,
                                        const LightTransportOptions& transport) {
  const PatternSet& set = capture.pattern_set(set_name);
  const geometry::Rig rig = geometry::rig_from_capture(capture.geometry, set.stripes);
  const double superpixels =
      static_cast<double>(rig.camera.superpixel_columns()) * rig.camera.superpixel_rows();
  const auto& v = capture.geometry.volume_voxels;
  const double voxels = static_cast<double>(v[0]) * v[1] * v[2];
  const double measurements = superpixels * static_cast<double>(set.codes.size());
  return estimate_light_transport_bytes(rig, transport) +
         8.0 * (8.0 * measurements + 12.0 * voxels);
}

CalibratedSetResult reconstruct_calibrated_set(const Capture& capture,
                                               const ReconstructOptions& options,
                                               const std::string& set_name,
                                               const SolveOptions& solve_in,
                                               const LightTransportOptions& transport,
                                               const CalibratedL1Options& l1) {
  const auto start = std::chrono::steady_clock::now();
  const std::string file = (capture.directory / "capture.json").string();
  AlignedProblem problem = load_calibrated_measurements(capture, set_name, options.preprocess);
  const PatternSet& set = capture.pattern_set(set_name);
  const geometry::Rig rig = geometry::rig_from_capture(capture.geometry, set.stripes);

  CalibratedSetResult out;
  LightTransport b;
  try {
    b = LightTransport::build(rig, transport, &out.transport);
  } catch (const ValueError& e) {
    throw ValueError(file + ": " + e.what());
  }
  const int superpixels = rig.camera.superpixel_columns() * rig.camera.superpixel_rows();
  if (superpixels != problem.y.cols())
    throw ValueError(file + ": the frames bin to " + std::to_string(problem.y.cols()) +
                     " superpixels, the camera geometry has " + std::to_string(superpixels));
  std::optional<LightTransportOperator> built;
  try {
    built.emplace(std::move(b), set.codes, set.stripe_irradiance_relative);
  } catch (const ValueError& e) {
    throw ValueError(file + ": pattern_sets[" + set_name + "]: " + e.what());
  }
  LightTransportOperator& a = *built;
  const std::string footprint = transport.footprint == FootprintModel::frustum
                                    ? std::string("exact frustum footprints")
                                    : std::to_string(transport.subpixel_samples) + " x " +
                                          std::to_string(transport.subpixel_samples) +
                                          " rays per superpixel";
  char text[300];
  std::snprintf(text, sizeof text,
                "set '%s': light-transport operator %lld entries in %lld (pixel, stripe) runs, %s, "
                "built in %.2f s (%s)",
                set_name.c_str(), static_cast<long long>(out.transport.entries),
                static_cast<long long>(out.transport.runs),
                scene::format_bytes(static_cast<double>(a.memory_bytes())).c_str(),
                out.transport.build_seconds, footprint.c_str());
  log_info(text);

  SolveOptions solve = solve_in;
  solve.epsilon = options.epsilon.value_or(problem.noise_sigma * std::sqrt(problem.patterns()));
  Vector y = Eigen::Map<const Vector>(problem.y.data(), problem.y.size());
  for (std::size_t i = 0; i < problem.valid.size(); ++i)
    if (!problem.valid[i]) y[static_cast<Eigen::Index>(i)] = 0.0;  // as the masked operator
  MaskedOperator masked(a, problem.valid);
  const MeasurementOperator& op =
      problem.valid.empty() ? static_cast<const MeasurementOperator&>(a) : masked;
  // l1-constrained's balls, one per superpixel: the noise model's radius at its own signal level
  // (noise_ball_radii) unless --epsilon is given; then epsilon sqrt(M' / M) for a superpixel with
  // M' of its M measurements valid (as the aligned rows re-solved on their valid measurements).
  const Eigen::Index m_count = problem.patterns();
  Vector group_epsilon;
  if (options.solver == Solver::kConstrainedL1) {
    if (!options.epsilon && problem.noise_sigma > 0.0) {
      group_epsilon = noise_ball_radii(y, problem.valid, m_count, problem.noise_sigma,
                                       problem.noise_variance_slope, l1.ball_quantile_sigmas);
    } else {
      group_epsilon = Vector::Constant(problem.y.cols(), solve.epsilon);
      if (!problem.valid.empty())
        for (Eigen::Index g = 0; g < group_epsilon.size(); ++g) {
          int valid = 0;
          for (Eigen::Index m = 0; m < m_count; ++m)
            valid += problem.valid[static_cast<std::size_t>(g * m_count + m)] ? 1 : 0;
          group_epsilon[g] = solve.epsilon * std::sqrt(valid / static_cast<double>(m_count));
        }
    }
    if (group_epsilon.size() > 0) {
      std::snprintf(text, sizeof text,
                    "set '%s': l1-constrained: %lld superpixel balls, radius %.3g to %.3g "
                    "(%s)",
                    set_name.c_str(), static_cast<long long>(group_epsilon.size()),
                    group_epsilon.minCoeff(), group_epsilon.maxCoeff(),
                    options.epsilon ? "--epsilon" : "noise model quantile");
      log_info(text);
    }
  }
  // The whole-volume L1's radius rho = epsilon sqrt(groups) would count every measurement; the
  // masked ones are zero rows that carry no noise, so rho = sigma sqrt(valid measurements):
  // epsilon scaled by sqrt(valid / all) (1 when every measurement is valid).
  const double valid_radius_scale =
      problem.valid.empty()
          ? 1.0
          : std::sqrt(static_cast<double>(std::count_if(problem.valid.begin(), problem.valid.end(),
                                                        [](std::uint8_t v) { return v != 0; })) /
                      static_cast<double>(problem.valid.size()));
  const Vector* constrained_start = nullptr;  // the attenuation re-solves start from the last x
  auto solve_over = [&](const MeasurementOperator& over, const SolveOptions& o,
                        SolveReport* rep) -> Vector {
    switch (options.solver) {
      case Solver::kLeastSquares:
      case Solver::kNnls: {
        // Columns scaled to unit norm (voxels no measurement sees stay 0): the divergent
        // light's inverse square and the camera's varying chord lengths spread the column norms
        // widely.
        const Vector d = unit_column_scaling(over);
        const ColumnScaledOperator scaled(over, d);
        const Vector z = options.solver == Solver::kLeastSquares
                             ? solve_cgls(scaled, y, o, rep)
                             : solve_nnls_fista(scaled, y, o, rep);
        return z.cwiseProduct(d);
      }
      case Solver::kNonnegL1: {
        const CodeWhiteningMode mode =
            o.epsilon > 0.0 ? l1.noisy_whitening : l1.noise_free_whitening;
        if (!problem.valid.empty()) {
          SolveOptions masked_options = o;
          masked_options.epsilon = o.epsilon * valid_radius_scale;
          return solve_nonneg_l1_volume(over, y, masked_options, rep, nullptr, nullptr, l1.l1);
        }
        if (mode == CodeWhiteningMode::none)
          return solve_nonneg_l1_volume(over, y, o, rep, nullptr, nullptr, l1.l1);
        // W A x = W y: the operator's codes become W K for the solve, then are restored. `over`
        // is `a` itself or a column scaling of it (the attenuation re-solves), so it sees W K.
        const Matrix k = a.code_matrix();
        const CodeWhitening wh = code_whitening(k, mode);
        a.set_code_matrix(wh.w * k);
        const Matrix yw = wh.w * problem.y;
        SolveOptions sw = o;
        sw.epsilon = o.epsilon * wh.noise_gain;
        if (rep) {
          std::snprintf(text, sizeof text,
                        "set '%s': codes whitened (%s) for the L1 solve: K K^T condition %.3g, "
                        "rank %d, noise radius x %.3g",
                        set_name.c_str(), to_string(mode), wh.condition, wh.rank, wh.noise_gain);
          log_info(text);
        }
        Vector x_l1 = solve_nonneg_l1_volume(over, Eigen::Map<const Vector>(yw.data(), yw.size()),
                                             sw, rep, nullptr, nullptr, l1.l1);
        a.set_code_matrix(k);
        if (rep) {
          Vector ax;  // the report's worst superpixel residual, on the unwhitened data
          over.apply(x_l1, ax);
          rep->max_residual = 0.0;
          for (Eigen::Index g = 0; g < ax.size() / problem.patterns(); ++g)
            rep->max_residual =
                std::max(rep->max_residual,
                         (ax - y).segment(g * problem.patterns(), problem.patterns()).norm());
        }
        return x_l1;
      }
      case Solver::kConstrainedL1: {
        // One ball per superpixel; a superpixel with M' of its M measurements valid gets
        // epsilon sqrt(M' / M) (as the aligned rows re-solved on their valid measurements).
        ConstrainedL1Options c;
        c.x0 = constrained_start;
        c.group_epsilon = &group_epsilon;
        Vector penalised;
        if (!c.x0 && l1.constrained_warm_start) {
          // The penalised solution (one ball for the whole capture) as the start point.
          SolveOptions po = o;
          po.progress = nullptr;
          po.tolerance = default_tolerance(Solver::kNonnegL1);
          SolveReport pr;
          penalised = solve_nonneg_l1_volume(over, y, po, &pr, nullptr, nullptr, l1.l1);
          c.x0 = &penalised;
          std::snprintf(text, sizeof text,
                        "set '%s': l1-constrained starts from the penalised L1 (%d iterations, "
                        "%.2f s)",
                        set_name.c_str(), pr.iterations, pr.seconds);
          log_info(text);
        }
        return solve_constrained_l1_volume(over, y, o, rep, c);
      }
      case Solver::kTvRows:
      case Solver::kTv3d:
        // The rows are coupled by the geometry: both run the isotropic 3-D TV of the volume.
        return solve_tv_volume(over, y, {problem.nx, problem.ny, problem.nz}, TvNorm::kIsotropic, o,
                               rep);
    }
    return {};
  };
  SolveReport report;
  Vector x = solve_over(op, solve, &report);
  Vector last_solution = x;
  if (options.solver == Solver::kConstrainedL1) constrained_start = &last_solution;

  // Attenuation (recon/attenuation.hpp): y = A diag(t(x)) x with t the light and view
  // transmittances of the rig, sigma_t h = ratio x.
  const double ratio = extinction_ratio(capture, options, set_name);
  AttenuationOptions attenuation_options = options.attenuation;
  attenuation_options.extinction_per_scattering = ratio;
  // Only L1 depends on the weights 1/t (its objective); the others' x' = t x is reused.
  const bool resolve =
      options.solver == Solver::kNonnegL1 || options.solver == Solver::kConstrainedL1;
  auto factors = [&](const Vector& estimate, bool everywhere) {
    std::vector<std::uint8_t> lit;
    if (!everywhere) {
      lit.resize(static_cast<std::size_t>(estimate.size()));
      for (Eigen::Index v = 0; v < estimate.size(); ++v)
        lit[static_cast<std::size_t>(v)] = estimate[v] > 0.0;
    }
    return rig_attenuation_factors(rig, ratio * estimate.cwiseMax(0.0),
                                   everywhere ? nullptr : &lit);
  };
  const AttenuationDecision decided =
      decide_attenuation(capture, options.attenuation_correction, [&] {
        const Vector t = factors(x, false);
        return -std::log(t.minCoeff());
      });
  log_info("set '" + set_name + "': attenuation correction " + decided.text);
  AttenuationReport attenuation;
  if (decided.correct) {
    const auto t0 = std::chrono::steady_clock::now();
    AttenuatedModel model;
    model.factors = factors;
    if (resolve)
      model.solve = [&](const Vector& t) {
        const ColumnScaledOperator scaled(op, t);
        SolveOptions o = solve;
        o.progress = nullptr;
        Vector solved = solve_over(scaled, o, nullptr);
        last_solution = solved;
        return solved;
      };
    const double y_norm = std::max(y.norm(), 1e-300);
    model.relative_residual = [&](const Vector& estimate, const Vector& t) {
      Vector predicted;
      op.apply(t.cwiseProduct(estimate), predicted);
      return (predicted - y).norm() / y_norm;
    };
    x = correct_attenuation(model, x, attenuation_options, &attenuation);
    std::snprintf(text, sizeof text,
                  "set '%s': attenuation fixed point %s after %d iterations (%d re-solves), "
                  "%.2f s",
                  set_name.c_str(), attenuation.stop_reason.c_str(), attenuation.iterations,
                  attenuation.solves,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    log_info(text);
    if (attenuation.diverged) {
      const std::string line = "set '" + set_name + "': attenuation correction abandoned (" +
                               attenuation.stop_reason +
                               "): keeping the uncorrected reconstruction";
      log_warning(line);
      problem.warnings.push_back(line);
    }
  }
  std::snprintf(
      text, sizeof text,
      "set '%s': %s over the light-transport operator: %d iterations, stopping measure %.3g",
      set_name.c_str(), report.solver.c_str(), report.iterations, report.stopping_measure);
  log_info(text);

  out.set.name = set_name;
  out.set.scattering_depth =
      to_grid(Eigen::Map<const Matrix>(x.data(), problem.nx, problem.ny * problem.nz), problem.nx,
              problem.ny, problem.nz);
  fill_density(capture, problem.voxel_size_mm, out.set);
  SetReport& r = out.report;
  r.set = set_name;
  r.patterns = problem.patterns();
  r.voxels = {problem.nx, problem.ny, problem.nz};
  r.epsilon = solve.epsilon;
  r.noise_sigma = problem.noise_sigma;
  r.tolerance = solve.tolerance;
  r.solve = report;
  r.extinction_per_scattering = ratio;
  r.attenuation = attenuation;
  r.attenuation_decision = decided.text;
  r.warnings = problem.warnings;
  r.saturated_pixels = problem.saturated_pixels;
  r.non_finite_pixels = problem.non_finite_pixels;
  r.dead_pixels = problem.dead_pixels;
  r.missing_measurements = problem.missing_measurements;
  r.operator_bytes = static_cast<double>(a.memory_bytes());
  r.operator_estimated_bytes = out.transport.estimated_bytes;
  r.operator_build_seconds = out.transport.build_seconds;
  r.operator_footprint = to_string(transport.footprint);
  r.operator_subpixel_samples =
      transport.footprint == FootprintModel::point_samples ? transport.subpixel_samples : 0;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace hcsl::recon
