// Attenuation correction (Gu et al. 2008): reconstruct, estimate the transmittances from the
// estimate, fold them into each row's operator, reconstruct again; repeat until the estimate
// stops changing.
//
// With the aligned geometry the measured row is y_r = Phi diag(t_r) x_r, where
// t(i, r) = T1 E(a) T2 E(a) is the exact attenuation factor of voxel i (docs/twin.md; a = sigma_t
// h, T1 from the light's entry face along z, T2 towards the camera along x). Substituting x' = t x
// gives the unattenuated problem Phi x' = y with weights 1/t in the L1 objective, so every solver
// of solvers.hpp serves unchanged, and x = x' / t.
//
// sigma_t is estimated from the scattering estimate: sigma_t h = ratio * x, ratio =
// (sigma_s + sigma_a) / sigma_s of the material (from the capture's ground_truth block when it
// has one material, else 1: a purely scattering medium).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "recon/problem.hpp"

namespace hcsl::recon {

struct AttenuationOptions {
  double extinction_per_scattering = 1.0;  // ratio above
  int max_iterations = 100;                // 4x-dense thesis target: 45 iterations to 1e-6
  double tolerance = 1e-6;                 // stop when ||x_n - x_{n-1}|| <= tolerance ||x_n||
  // Weighted re-solves (with weights 1/t) before x' is reused for the remaining fixed-point
  // iterations (one is as accurate as six on the thesis captures: docs/results.md). Rows
  // certified unique never need one.
  int weighted_solves = 1;
  // Divergence tests (each abandons the correction and keeps the uncorrected solution):
  double max_optical_depth = 12.0;  // bound on -ln t of any voxel (t >= 6e-6)
  double max_growth = 1e3;          // ||x_n|| / ||x'|| above this
  int rising_limit = 5;             // iterations in a row with change and residual both rising
};

struct AttenuationReport {
  int iterations = 0;
  bool converged = false;
  std::string stop_reason;  // "converged", "iteration limit", or why it was abandoned; "" = not run
  int solves = 0;           // weighted re-solves
  bool diverged = false;    // abandoned: the result is the uncorrected solution
  double max_optical_depth = 0.0;         // largest -ln t seen
  std::vector<double> relative_change;    // per iteration
  std::vector<double> relative_residual;  // ||Phi (t x) - y|| / ||y|| per iteration
};

// t(i, r) for an estimate x (nx x R, scattering depth per voxel), floored at 1e-12 so that its
// inverse stays finite.
Matrix attenuation_factors(const Matrix& x, int nx, int ny, int nz, double ratio);

// Largest optical depth sigma_t h summed along any voxel row (line of sight) or column along the
// light path of the estimate x (sigma_t h = ratio * x).
double max_optical_depth(const Matrix& x, int nx, int ny, int nz, double ratio);

// The fixed point stops, keeping `first` (report: diverged, converged false, stop_reason naming
// the test), when an implied optical depth exceeds options.max_optical_depth, the values grow
// more than options.max_growth-fold or turn non-finite, or the change and the residual of the
// attenuated model rise together for options.rising_limit iterations. A diverged run is never
// reported as converged.
// first = the solution x' of Phi x' = y without weights; solve(weights) re-solves it with
// weights = 1/t. `weights_matter` false (e.g. every row certified unique, or a solver that
// ignores weights) lets the loop reuse `first`.
Matrix correct_attenuation(const AlignedProblem& problem, const Matrix& first,
                           const std::function<Matrix(const Matrix* weights)>& solve,
                           bool weights_matter, const AttenuationOptions& options,
                           AttenuationReport* report = nullptr);

}  // namespace hcsl::recon
