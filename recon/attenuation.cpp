#include "recon/attenuation.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "geometry/voxel_grid.hpp"
#include "geometry/voxel_transmittance.hpp"

namespace hcsl::recon {

using geometry::decay_average;

Matrix attenuation_factors(const Matrix& x, int nx, int ny, int nz, double ratio) {
  Matrix t(nx, static_cast<Eigen::Index>(ny) * nz);
  // Columns j independent: walk z (the light direction) in order, x (towards the camera) inside.
  tbb::parallel_for(0, ny, [&](int j) {
    std::vector<double> t1(nx, 1.0);
    for (int k = 0; k < nz; ++k) {
      const Eigen::Index r = static_cast<Eigen::Index>(k) * ny + j;
      double t2 = 1.0;
      for (int i = 0; i < nx; ++i) {
        double a = std::max(0.0, x(i, r)) * ratio;
        double e = decay_average(a), q = std::exp(-a);
        t(i, r) = std::max(1e-12, t1[i] * e * t2 * e);
        t2 *= q;
        t1[i] *= q;
      }
    }
  });
  return t;
}

double max_optical_depth(const Matrix& x, int nx, int ny, int nz, double ratio) {
  double worst = 0.0;
  // Line of sight (x, within a column) and light path (z, across columns of one j).
  for (Eigen::Index r = 0; r < x.cols(); ++r)
    worst = std::max(worst, ratio * x.col(r).cwiseMax(0.0).sum());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double sum = 0.0;
      for (int k = 0; k < nz; ++k)
        sum += std::max(0.0, x(i, static_cast<Eigen::Index>(k) * ny + j));
      worst = std::max(worst, ratio * sum);
    }
  return worst;
}

Matrix correct_attenuation(const AlignedProblem& problem, const Matrix& first,
                           const std::function<Matrix(const Matrix* weights)>& solve,
                           bool weights_matter, const AttenuationOptions& options,
                           AttenuationReport* report) {
  Matrix attenuated = first;  // x' of the first pass (t = 1)
  Matrix x = attenuated;
  AttenuationReport local;
  const double first_norm = std::max(first.norm(), 1e-300);
  const double y_norm = std::max(problem.y.norm(), 1e-300);
  auto give_up = [&](const std::string& why) {
    local.converged = false;
    local.diverged = true;
    local.stop_reason = "diverged: " + why;
    if (report) *report = local;
    return first;  // the uncorrected solution
  };
  int rising = 0;
  for (int it = 1; it <= options.max_iterations; ++it) {
    Matrix t = attenuation_factors(x, problem.nx, problem.ny, problem.nz,
                                   options.extinction_per_scattering);
    // An implied optical depth beyond the bound: t has (nearly) reached its floor and x = x'/t
    // would amplify x' by more than exp(bound): no physical solution near this estimate.
    const double depth = -std::log(t.minCoeff());
    local.max_optical_depth = std::max(local.max_optical_depth, depth);
    char text[160];
    if (!(depth <= options.max_optical_depth)) {
      std::snprintf(text, sizeof text,
                    "implied optical depth %.3g above the bound %.3g at iteration %d", depth,
                    options.max_optical_depth, it);
      return give_up(text);
    }
    // Re-solve with weights 1/t for the first options.weighted_solves iterations, then reuse x'.
    if (weights_matter && local.solves < options.weighted_solves) {
      Matrix weights = t.cwiseInverse();
      attenuated = solve(&weights);
      ++local.solves;
    }
    Matrix next = attenuated.cwiseQuotient(t);
    if (!next.allFinite()) return give_up("non-finite values at iteration " + std::to_string(it));
    const double growth = next.norm() / first_norm;
    if (growth > options.max_growth) {
      std::snprintf(text, sizeof text,
                    "values grew %.3g-fold over the uncorrected solution at iteration %d", growth,
                    it);
      return give_up(text);
    }
    double change = (next - x).norm() / std::max(next.norm(), 1e-300);
    // Residual of the attenuated forward model at the new estimate: Phi (t(x) x) - y per row.
    const Matrix t_next = attenuation_factors(next, problem.nx, problem.ny, problem.nz,
                                              options.extinction_per_scattering);
    const double residual = (problem.phi * t_next.cwiseProduct(next) - problem.y).norm() / y_norm;
    local.relative_residual.push_back(residual);
    x = std::move(next);
    local.iterations = it;
    local.relative_change.push_back(change);
    if (change <= options.tolerance) {
      local.converged = true;
      break;
    }
    // Diverging: the change and the residual both rising for several iterations in a row.
    const std::size_t n = local.relative_change.size();
    if (n >= 2 && local.relative_change[n - 1] > local.relative_change[n - 2] &&
        local.relative_residual[n - 1] > local.relative_residual[n - 2])
      ++rising;
    else
      rising = 0;
    if (rising >= options.rising_limit) {
      std::snprintf(text, sizeof text,
                    "the change and the residual rose for %d iterations (residual %.3g at "
                    "iteration %d)",
                    rising, residual, it);
      return give_up(text);
    }
  }
  local.stop_reason = local.converged ? "converged" : "iteration limit";
  if (report) *report = local;
  return x;
}

AttenuationDecision decide_attenuation(const Capture& capture, const std::optional<bool>& requested,
                                       const std::function<double()>& estimated_depth) {
  AttenuationDecision d;
  if (requested) {
    d.correct = *requested;
    d.text = d.correct ? "on (requested)" : "off (requested)";
  } else if (capture.provenance) {
    d.correct = capture.provenance->attenuation;
    d.text = d.correct ? "auto: on (the provenance says the capture is attenuated)"
                       : "auto: off (the provenance says the capture was simulated without "
                         "attenuation)";
  } else {
    const double depth = estimated_depth();
    d.correct = depth >= kNegligibleOpticalDepth;
    char text[200];
    std::snprintf(text, sizeof text, "auto: %s (no provenance; estimated optical depth %.3g %s %g)",
                  d.correct ? "on" : "off", depth, d.correct ? ">=" : "<", kNegligibleOpticalDepth);
    d.text = text;
  }
  return d;
}

Vector rig_attenuation_factors(const geometry::Rig& rig, const Vector& optical_depth,
                               const std::vector<std::uint8_t>* wanted) {
  const auto& n = rig.volume.voxels;
  const std::size_t count = static_cast<std::size_t>(n[0]) * n[1] * n[2];
  if (static_cast<std::size_t>(optical_depth.size()) != count)
    throw std::invalid_argument("rig_attenuation_factors: optical depth of the wrong size");
  const double h = rig.volume.voxel_size_mm;
  std::vector<double> extinction(count);
  for (std::size_t v = 0; v < count; ++v)
    extinction[v] = std::max(0.0, optical_depth[static_cast<Eigen::Index>(v)]) / h;
  const geometry::BlockMask mask(n, [&](int i, int j, int k) {
    return extinction[static_cast<std::size_t>(i) +
                      static_cast<std::size_t>(n[0]) * (static_cast<std::size_t>(j) +
                                                        static_cast<std::size_t>(n[1]) * k)] != 0.0;
  });
  auto want = [&](std::size_t v) { return !wanted || (*wanted)[v] != 0; };
  std::atomic<std::uint64_t> rays{0}, steps{0};
  const std::vector<double> light = geometry::voxel_transmittance_grid(
      rig.volume, mask, extinction, geometry::towards_light(rig.projector), want, rays, steps,
      geometry::InVoxelDecay::box_average);
  const std::vector<double> view = geometry::voxel_transmittance_grid(
      rig.volume, mask, extinction, geometry::towards_camera(rig.camera), want, rays, steps,
      geometry::InVoxelDecay::box_average);
  Vector t(static_cast<Eigen::Index>(count));
  for (std::size_t v = 0; v < count; ++v)
    t[static_cast<Eigen::Index>(v)] = want(v) ? std::max(1e-12, light[v] * view[v]) : 1.0;
  return t;
}

namespace {

// The fixed point of correct_attenuation below; `resolve` false: never re-solve (column scaling).
Vector attenuation_fixed_point(const AttenuatedModel& model, const Vector& first,
                               const AttenuationOptions& options, bool resolve,
                               AttenuationReport& local) {
  const double first_norm = std::max(first.norm(), 1e-300);
  auto give_up = [&](const std::string& why) {
    local.converged = false;
    local.diverged = true;
    local.stop_reason = "diverged: " + why;
    return first;  // the uncorrected solution
  };
  Vector x = first;
  Vector attenuated = first;  // x' = t x (column scaling), of the first pass (t = 1)
  // t is needed everywhere for a re-solve, else only where x > 0 (x = x' / t keeps 0 at 0).
  auto needs_all = [&] {
    return !model.column_scaling || (resolve && local.solves < options.weighted_solves);
  };
  Vector t = model.factors(x, needs_all());
  int rising = 0;
  char text[200];
  for (int it = 1; it <= options.max_iterations; ++it) {
    const double depth = t.size() > 0 ? -std::log(t.minCoeff()) : 0.0;
    local.max_optical_depth = std::max(local.max_optical_depth, depth);
    if (!(depth <= options.max_optical_depth)) {
      std::snprintf(text, sizeof text,
                    "implied optical depth %.3g above the bound %.3g at iteration %d", depth,
                    options.max_optical_depth, it);
      return give_up(text);
    }
    Vector next;
    if (model.column_scaling) {
      if (resolve && local.solves < options.weighted_solves) {
        attenuated = t.cwiseProduct(model.solve(t));
        ++local.solves;
      }
      next = attenuated.cwiseQuotient(t);
    } else {
      next = model.solve(t);
      ++local.solves;
    }
    if (!next.allFinite()) return give_up("non-finite values at iteration " + std::to_string(it));
    const double growth = next.norm() / first_norm;
    if (growth > options.max_growth) {
      std::snprintf(text, sizeof text,
                    "values grew %.3g-fold over the uncorrected solution at iteration %d", growth,
                    it);
      return give_up(text);
    }
    const double change = (next - x).norm() / std::max(next.norm(), 1e-300);
    Vector t_next = model.factors(next, needs_all());
    const double residual = model.relative_residual(next, t_next);
    local.relative_residual.push_back(residual);
    local.relative_change.push_back(change);
    local.iterations = it;
    x = std::move(next);
    t = std::move(t_next);
    if (change <= options.tolerance) {
      local.converged = true;
      break;
    }
    const std::size_t n = local.relative_change.size();
    if (n >= 2 && local.relative_change[n - 1] > local.relative_change[n - 2] &&
        local.relative_residual[n - 1] > local.relative_residual[n - 2])
      ++rising;
    else
      rising = 0;
    if (rising >= options.rising_limit) {
      std::snprintf(text, sizeof text,
                    "the change and the residual rose for %d iterations (residual %.3g at "
                    "iteration %d)",
                    rising, residual, it);
      return give_up(text);
    }
  }
  local.stop_reason = local.converged ? "converged" : "iteration limit";
  return x;
}

}  // namespace

Vector correct_attenuation(const AttenuatedModel& model, const Vector& first,
                           const AttenuationOptions& options, AttenuationReport* report) {
  AttenuationReport local;
  const bool resolves = model.column_scaling && model.solve && options.weighted_solves > 0;
  if (resolves) {
    // The probe: the fixed point on the first solution alone (no solve). When it diverges
    // there, the capture has no fixed point near its uncorrected solution: stop before paying
    // for the weighted re-solve.
    AttenuationReport probe;
    attenuation_fixed_point(model, first, options, false, probe);
    if (probe.diverged) {
      probe.stop_reason += " (without the weighted re-solve)";
      if (report) *report = probe;
      return first;
    }
  }
  Vector x = attenuation_fixed_point(model, first, options, resolves, local);
  if (report) *report = local;
  return x;
}

}  // namespace hcsl::recon
