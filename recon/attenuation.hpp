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
//
// Any geometry (calibrated v2 captures, joint unmixing): the attenuated forward model is
//   y = A diag(t(x)) x,   t(v) = T_light(v) T_view(v)                              (per voxel)
// with T_light the transmittance from the projector to voxel v and T_view from v to the camera,
// each exp(-tau outside v) E_box(sigma_t,v, d) along the ray from v's centre towards the
// projector's source and the camera's centre of projection (geometry/voxel_transmittance.hpp;
// rig_attenuation_factors below), E_box the exact average over the voxel of the in-voxel decay
// along the ray's direction d (InVoxelDecay::box_average; the central chord's E(sigma_t chord)
// overstated the decay of oblique light: at 45 deg in a face plane 0.71 h against the mean
// 0.47 h, and the fixed point against the twin's shadow rays diverged, docs/reconstruction.md).
// Approximation (second order): one view transmittance per voxel, along the ray from its centre to
// the camera, for every pixel that sees the voxel; the exact model has one per (pixel ray, voxel)
// pair, which differ across the voxel's footprint by the optical-depth gradient times the ray
// spread inside the volume (a pinhole camera's rays through one voxel diverge by voxel size /
// camera distance: a few mrad on the bench rigs). The ray-march twin is exact per ray
// (tests/recon/test_attenuation.cpp tests against it). On the aligned rig rig_attenuation_factors
// equals attenuation_factors (both rays along volume axes). The fixed point (correct_attenuation
// over an AttenuatedModel): reconstruct, t from the estimate, re-solve over A diag(t) (a
// ColumnScaledOperator; the L1 objective of x then weighs x' = t x by 1/t as the aligned path
// does), and, when t is a column scaling of one operator, reuse x' = t x for the remaining
// iterations (x = x' / t(x)). Before that re-solve a probe runs the fixed point on the first
// solution alone: when it diverges, the correction stops there without paying for the re-solve (a
// 64^3 capture whose re-solve took 85 s to diverge after). When every set has its own t_j (joint
// unmixing: y_j = A_j diag(t_j) sum_k R_jk x_k, sigma_t,j = sum_k ext_jk x_k) it re-solves each
// iteration. The same divergence tests and report as the aligned loop.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "geometry/rig.hpp"
#include "recon/problem.hpp"

namespace hcsl::recon {

// Below this optical depth the correction changes values by < 1 %: `auto` leaves a capture
// without provenance uncorrected.
inline constexpr double kNegligibleOpticalDepth = 0.01;

// Whether to correct attenuation and the decision's text: `requested` (on/off) when given; auto:
// as the capture's provenance says (simulated with or without attenuation); without provenance
// (a real or foreign capture) on only when estimated_depth() (the largest optical depth implied
// by the uncorrected solution) is at least kNegligibleOpticalDepth.
struct AttenuationDecision {
  bool correct = false;
  std::string text;  // "on (requested)", "auto: on (the provenance says ...)", ...
};
AttenuationDecision decide_attenuation(const Capture& capture, const std::optional<bool>& requested,
                                       const std::function<double()>& estimated_depth);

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

// t(v) = T_light(v) T_view(v) of the rig (above) for the optical depth per voxel
// optical_depth[v] = sigma_t,v h (volume layout i + nx (j + ny k)), floored at 1e-12; voxels with
// wanted[v] == 0 (when `wanted` is given) get 1. Bit-identical for any thread count.
Vector rig_attenuation_factors(const geometry::Rig& rig, const Vector& optical_depth,
                               const std::vector<std::uint8_t>* wanted = nullptr);

// The attenuated problem as the generic fixed point sees it.
struct AttenuatedModel {
  // t(x): the factors of an estimate x, each in (0, 1] (x's layout when column_scaling, else the
  // caller's: e.g. one volume per pattern set). everywhere = false (column scaling between
  // re-solves): only the voxels with x > 0 are needed (x = x' / t keeps the others at 0); the
  // others may be 1.
  std::function<Vector(const Vector& x, bool everywhere)> factors;
  // x solved from the measurements with t held fixed (the solver over A diag(t)). Empty: never
  // re-solve (column_scaling only: x' = t x of the first solution is reused throughout).
  std::function<Vector(const Vector& t)> solve;
  // ||A(t) x - y|| / ||y|| of the attenuated model at x with t = factors(x).
  std::function<double(const Vector& x, const Vector& t)> relative_residual;
  // True: y = A diag(t) x with t in x's layout, so x' = t x is the same for every t: after
  // options.weighted_solves re-solves (the first iterations), x = x' / t(x) is iterated without
  // solving. False: every iteration re-solves (at most options.max_iterations).
  bool column_scaling = true;
};

// The fixed point from `first` (the uncorrected solution, t = 1), with the divergence tests of
// the aligned loop (an implied optical depth -ln t above options.max_optical_depth, growth above
// options.max_growth or non-finite values, change and residual rising options.rising_limit
// times): a diverged run keeps `first` and is never reported converged.
Vector correct_attenuation(const AttenuatedModel& model, const Vector& first,
                           const AttenuationOptions& options, AttenuationReport* report = nullptr);

}  // namespace hcsl::recon
