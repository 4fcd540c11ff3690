// Attenuation correction (Gu et al. 2008): reconstruct, estimate the transmittances from the
// estimate, fold them into each row's operator, reconstruct again; repeat until the estimate
// stops changing.
//
// With the aligned geometry the measured row is y_r = Phi diag(t_r) x_r, where
// t(i, r) = T1 E(a) T2 E(a) is the exact attenuation factor of voxel i (docs/twin.md; a = sigma_t h,
// T1 from the light's entry face along z, T2 towards the camera along x). Substituting
// x' = t x gives the unattenuated problem Phi x' = y with weights 1/t in the L1 objective, so
// every solver of solvers.hpp serves unchanged, and x = x' / t.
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
  int max_iterations = 100;  // 4x-dense thesis target: 45 iterations to 1e-6
  double tolerance = 1e-6;  // stop when ||x_n - x_{n-1}|| <= tolerance ||x_n||
  // Weighted re-solves (with weights 1/t) before x' is reused for the remaining fixed-point
  // iterations. Measured on the noisy thesis 128^3 capture: 1 re-solve gives 14.07 % error in
  // 24 s, re-solving until t changes by < 1e-3 (6 re-solves) 14.46 % in 100 s; 32^3: 1.23 %
  // against 1.31 %. Rows certified unique never need one.
  int weighted_solves = 1;
};

struct AttenuationReport {
  int iterations = 0;
  bool converged = false;
  std::string stop_reason;  // "converged", "iteration limit", or why it was abandoned; "" = not run
  int solves = 0;  // weighted re-solves
  std::vector<double> relative_change;  // per iteration
};

// t(i, r) for an estimate x (nx x R, scattering depth per voxel), floored at 1e-12 so that its
// inverse stays finite.
Matrix attenuation_factors(const Matrix& x, int nx, int ny, int nz, double ratio);

// first = the solution x' of Phi x' = y without weights; solve(weights) re-solves it with
// weights = 1/t. `weights_matter` false (e.g. every row certified unique, or a solver that
// ignores weights) lets the loop reuse `first`.
Matrix correct_attenuation(const AlignedProblem& problem, const Matrix& first,
                           const std::function<Matrix(const Matrix* weights)>& solve,
                           bool weights_matter, const AttenuationOptions& options,
                           AttenuationReport* report = nullptr);

}  // namespace hcsl::recon
