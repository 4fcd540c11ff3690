// The whole-volume constrained L1 (recon/volume_constrained_l1.hpp, PDHG with one ball per
// superpixel) against independent references: the per-row eq. 11 solver on aligned problems
// (homotopy lasso at the radius, exact to rounding), GLPK's simplex on the LP that eps = 0
// makes of it, and a noisy perspective capture simulated by the ray-march twin at a finer
// sampling than recon's operator, solved next to the penalised whole-volume L1.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "core/capture.hpp"
#include "core/errors.hpp"
#include "geometry/capture_rig.hpp"
#include "optics/stripe_codes.hpp"
#include "recon/calibrated_reconstruction.hpp"
#include "recon/exact_lp.hpp"
#include "recon/light_transport.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/operator.hpp"
#include "recon/problem.hpp"
#include "recon/solver.hpp"
#include "recon/volume_constrained_l1.hpp"
#include "recon/volume_l1.hpp"
#include "scene/scene_file.hpp"
#include "tests/recon/small_perspective_capture.hpp"
#include "tests/recon/small_perspective_rig.hpp"
#include "tests/recon/volume_fixtures.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;

using hcsl::test::bernoulli_codes;
using hcsl::test::flat;
using hcsl::test::sparse_rows;

namespace {

// max_g ||A_g x - y_g|| / eps - 1 (< 0: every ball holds).
double worst_ball_excess(const recon::MeasurementOperator& a, const Vector& x, const Vector& y,
                         double eps) {
  Vector ax;
  a.apply(x, ax);
  const Eigen::Index m = a.group_size();
  double worst = -1.0;
  for (Eigen::Index g = 0; g < y.size() / m; ++g)
    worst = std::max(worst, (ax - y).segment(g * m, m).norm() / eps - 1.0);
  return worst;
}

}  // namespace

TEST_CASE("constrained l1: on an aligned capture it agrees with the per-row eq. 11 solver") {
  // Noisy aligned rows: eq. 11 with one ball per row is what the per-row solver solves (the
  // homotopy lasso ended at the radius, checked against its KKT conditions to 1e-9). At
  // epsilon = 1.5 sigma sqrt(M) every ball holds the truth; at sigma sqrt(M) (the default
  // radius) some rows' data lie farther than epsilon from the cone {Phi x : x >= 0}: the per-row
  // solver ends there at the NNLS fit, the whole-volume solver's elastic balls at the same point.
  std::mt19937 rng(51);
  const int nx = 32, rows = 24, M = 24;
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(M, nx, 0.5, 11), nx);
  const Matrix x_true = sparse_rows(nx, rows, 3, rng);
  Matrix y = phi * x_true;
  const double sigma = 0.02;
  std::normal_distribution<double> noise(0.0, sigma);
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
  const recon::AlignedOperator a(phi, rows);
  for (const double factor : {1.5, 1.0}) {
    CAPTURE(factor);
    recon::SolveOptions o;
    o.epsilon = factor * sigma * std::sqrt(static_cast<double>(M));
    o.max_iterations = 100000;
    recon::SolveReport per_row;
    const Matrix x_rows = recon::solve_nonneg_l1(phi, y, o, &per_row);
    o.tolerance = 1e-6;
    recon::SolveReport whole;
    recon::ConstrainedL1Stats stats;
    const Vector x = recon::solve_constrained_l1_volume(a, flat(y), o, &whole, {}, &stats);
    const double f_rows = x_rows.sum(), f_whole = x.sum();
    // Per row: the excess over the ball of the whole-volume solution against the per-row one.
    Vector ax;
    a.apply(x, ax);
    const Matrix fit_rows = phi * x_rows - y;
    double worst = -1.0, worst_vs_rows = 0.0;
    int unmet = 0;
    for (int r = 0; r < rows; ++r) {
      const double e_whole = (ax - flat(y)).segment(r * M, M).norm() / o.epsilon - 1.0;
      const double e_rows = fit_rows.col(r).norm() / o.epsilon - 1.0;
      worst = std::max(worst, e_whole);
      worst_vs_rows = std::max(worst_vs_rows, e_whole - std::max(e_rows, 0.0));
      unmet += e_rows > 1e-9;
    }
    MESSAGE("radius " << factor << " sigma sqrt(M): per-row objective " << f_rows
                      << ", whole-volume PDHG " << f_whole << " (" << whole.iterations
                      << " iterations, " << stats.restarts << " restarts; " << whole.stop_reason
                      << "), worst ball excess " << worst << ", rows whose ball is unmet "
                      << unmet);
    CHECK(std::abs(f_whole - f_rows) <= 1e-4 * f_rows);
    CHECK(worst_vs_rows <= 1e-4);
    CHECK(whole.stopping_measure <= o.tolerance);
    CHECK(stats.elastic_groups == unmet);
    CHECK(whole.rows_converged == rows - unmet);
    CHECK(whole.solver == "nonneg-l1-constrained-pdhg");
    CHECK(whole.objective == doctest::Approx(f_whole).epsilon(1e-12));
    CHECK((x.array() >= 0.0).all());
    CHECK((x - flat(x_rows)).norm() <= 1e-3 * x_rows.norm());
    if (factor > 1.0) {
      CHECK(unmet == 0);
      CHECK(worst <= 1e-4);  // every ball holds
    } else {
      CHECK(unmet > 0);
    }
    if (factor > 1.0) {
      // Warm-started from the penalised whole-volume solution (one ball for the whole
      // capture): the same optimum.
      const Vector x_pen = recon::solve_nonneg_l1_volume(a, flat(y), o);
      recon::ConstrainedL1Options warm;
      warm.x0 = &x_pen;
      recon::SolveReport warm_report;
      const Vector x_warm = recon::solve_constrained_l1_volume(a, flat(y), o, &warm_report, warm);
      MESSAGE("warm start from the penalised solution (objective "
              << x_pen.sum() << ", worst ball excess "
              << worst_ball_excess(a, x_pen, flat(y), o.epsilon) << "): " << warm_report.iterations
              << " iterations, objective " << x_warm.sum());
      CHECK(std::abs(x_warm.sum() - f_rows) <= 1e-4 * f_rows);
      CHECK(worst_ball_excess(a, x_warm, flat(y), o.epsilon) <= 1e-4);
    }
  }
}

TEST_CASE("constrained l1: with eps = 0 it reaches the exact LP objective") {
  // min w^T x s.t. A x = y, x >= 0 on small random operators, against GLPK's simplex: a
  // non-negative A (the preconditioned steps) and a signed one (scalar steps from ||A||), with
  // random weights and a dense truth, so that the LP optimum is not the truth.
  std::mt19937 rng(52);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g;
  for (const bool signed_entries : {false, true}) {
    CAPTURE(signed_entries);
    const int measurements = 30, voxels = 60;
    Matrix dense(measurements, voxels);
    for (Eigen::Index i = 0; i < dense.size(); ++i)
      dense.data()[i] = signed_entries ? g(rng) : (u(rng) < 0.4 ? u(rng) : 0.0);
    Vector x_true = Vector::Zero(voxels), w(voxels);
    for (int v = 0; v < voxels; ++v) {
      if (u(rng) < 0.4) x_true[v] = 0.5 + u(rng);
      w[v] = 0.5 + u(rng);
    }
    const Vector y = dense * x_true;
    const recon::ExactLpResult lp = recon::solve_l1_lp_exact(dense, y, w);
    REQUIRE(lp.status == recon::LpStatus::kOptimal);
    const recon::SparseOperator a(dense.sparseView().cast<float>(), 5);
    // The operator holds float weights: the reference LP on the same (rounded) matrix.
    const Matrix rounded = dense.cast<float>().cast<double>();
    const Vector y_r = rounded * x_true;
    const recon::ExactLpResult ref = recon::solve_l1_lp_exact(rounded, y_r, w);
    REQUIRE(ref.status == recon::LpStatus::kOptimal);
    recon::SolveOptions o;
    o.tolerance = 1e-7;
    o.max_iterations = 200000;
    recon::ConstrainedL1Options c;
    c.weights = &w;
    recon::SolveReport report;
    recon::ConstrainedL1Stats stats;
    const Vector x = recon::solve_constrained_l1_volume(a, y_r, o, &report, c, &stats);
    MESSAGE("LP objective " << ref.objective << " (float matrix; " << lp.objective
                            << " in doubles), PDHG " << w.dot(x) << ", " << report.iterations
                            << " iterations, " << stats.restarts << " restarts, truth "
                            << w.dot(x_true) << "; " << report.stop_reason);
    CHECK(report.stopping_measure <= o.tolerance);
    CHECK(std::abs(w.dot(x) - ref.objective) <= 1e-4 * ref.objective);
    CHECK(w.dot(x_true) > ref.objective * (1.0 + 1e-3));  // the optimum is not the truth
    Vector ax;
    a.apply(x, ax);
    CHECK((ax - y_r).norm() <= 1e-4 * y_r.norm());
    CHECK((x.array() >= 0.0).all());
  }
}

TEST_CASE("constrained l1: zero data, unreachable groups and bad input") {
  const Matrix phi = recon::measurement_matrix(optics::bernoulli_codes(6, 8, 0.5, 3), 8);
  const recon::AlignedOperator a(phi, 4);
  recon::SolveOptions o;
  o.epsilon = 0.1;
  recon::SolveReport r;
  const Vector x0 = recon::solve_constrained_l1_volume(a, Vector::Zero(24), o, &r);
  CHECK(x0.isZero(0.0));
  CHECK(r.objective == 0.0);
  // A group that sees no voxel (its rows of A are 0) with data outside its ball: not
  // enforceable, counted, and the others are solved.
  std::vector<std::uint8_t> valid(24, 1);
  for (int m = 0; m < 6; ++m) valid[6 + m] = 0;
  const recon::MaskedOperator masked(a, valid);
  Matrix x_true = Matrix::Zero(8, 4);
  x_true(2, 0) = x_true(5, 2) = x_true(7, 3) = 1.0;
  Matrix y_rows = phi * x_true;
  y_rows.col(1).setConstant(1.0);  // the unreachable group's data: outside its ball
  const Vector y = flat(y_rows);
  recon::ConstrainedL1Stats stats;
  o.max_iterations = 50000;
  const Vector x = recon::solve_constrained_l1_volume(masked, y, o, &r, {}, &stats);
  CHECK(x.allFinite());
  CHECK(stats.unreachable_groups == 1);
  CHECK(stats.violated_groups == 0);
  CHECK(r.rows_converged == 3);
  CHECK_THROWS_AS(recon::solve_constrained_l1_volume(a, Vector::Zero(23), o), ValueError);
  Vector nan = Vector::Zero(24);
  nan[3] = NAN;
  CHECK_THROWS_AS(recon::solve_constrained_l1_volume(a, nan, o), ValueError);
  const Vector bad_eps = Vector::Constant(4, -1.0);
  recon::ConstrainedL1Options c;
  c.group_epsilon = &bad_eps;
  CHECK_THROWS_AS(recon::solve_constrained_l1_volume(a, y, o, nullptr, c), ValueError);
  const Vector short_eps = Vector::Constant(3, 0.1);
  c.group_epsilon = &short_eps;
  CHECK_THROWS_AS(recon::solve_constrained_l1_volume(a, y, o, nullptr, c), ValueError);
  CHECK(recon::solver_from_string("l1-constrained") == recon::Solver::kConstrainedL1);
  CHECK(recon::to_string(recon::Solver::kConstrainedL1) == "l1-constrained");
}

TEST_CASE("constrained l1: bit-identical on 1 and 2 threads") {
  std::mt19937 rng(53);
  const auto codes = bernoulli_codes(10, 16, rng);
  const recon::LightTransportOperator a(recon::LightTransport::build(test::small_perspective_rig()),
                                        codes);
  Vector x_true = Vector::Zero(a.voxels());
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j) x_true[5 + 12 * (j + 10 * k)] = 0.05;
  Vector y;
  a.apply(x_true, y);
  std::normal_distribution<double> g(0.0, 0.002);
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] += g(rng);
  recon::SolveOptions o;
  o.epsilon = 0.002 * std::sqrt(10.0);
  o.max_iterations = 2000;
  auto run = [&](int threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
    recon::SolveReport r;
    const Vector x = recon::solve_constrained_l1_volume(a, y, o, &r);
    return std::make_pair(x, r.iterations);
  };
  const auto one = run(1), two = run(2);
  CHECK(one.second == two.second);
  CHECK(one.first == two.first);
}

TEST_CASE("constrained l1: a noisy perspective capture meets every superpixel ball") {
  // The 16^3 perspective capture (tests/recon/small_perspective_capture.hpp) at 0.3 % of the
  // scene's irradiance, twin at 32 x 32 rays per superpixel, recon's frustum operator.
  test::TempDir dir("hcsl-constrained");
  const scene::Scene s = test::simulate_small_perspective(dir.path / "capture", 0.003, true, 32);
  const Capture capture = read_capture(dir.path / "capture");
  const std::string set = capture.pattern_sets.at(0).name;
  const auto& truth = s.volume.materials[0].density.values;
  auto error = [&](const recon::CalibratedSetResult& r) {
    double diff = 0.0, norm = 0.0;
    for (std::size_t v = 0; v < truth.size(); ++v) {
      const double d = static_cast<double>(r.set.density.values[v]) - truth[v];
      diff += d * d;
      norm += static_cast<double>(truth[v]) * truth[v];
    }
    return std::sqrt(diff / norm);
  };
  recon::ReconstructOptions options;
  options.attenuation_correction = false;
  options.progress = [](double) {};
  recon::SolveOptions solve;
  solve.max_iterations = 20000;
  options.solver = recon::Solver::kNonnegL1;
  solve.tolerance = recon::default_tolerance(options.solver);
  const recon::CalibratedSetResult penalised =
      recon::reconstruct_calibrated_set(capture, options, set, solve);
  options.solver = recon::Solver::kConstrainedL1;
  solve.tolerance = recon::default_tolerance(options.solver);
  const recon::CalibratedSetResult constrained =
      recon::reconstruct_calibrated_set(capture, options, set, solve);
  // Every ball, checked independently: recon's operator rebuilt from the capture, the radii of
  // the noise model from the loaded measurements.
  const recon::AlignedProblem p = recon::load_calibrated_measurements(capture, set);
  const auto& ps = capture.pattern_sets.at(0);
  const recon::LightTransportOperator a(
      recon::LightTransport::build(geometry::rig_from_capture(capture.geometry, ps.stripes)),
      ps.codes, ps.stripe_irradiance_relative);
  const Vector y = flat(p.y);
  const Eigen::Index M = p.patterns();
  Vector reach;
  a.apply(Vector::Ones(a.voxels()), reach);
  // Balls missed by x (excess over the radius above 1e-4), over the superpixels that see voxels.
  auto missed = [&](const Vector& x, const Vector& radii, double& worst) {
    Vector ax;
    a.apply(x, ax);
    worst = -1.0;
    int outside = 0;
    for (Eigen::Index g = 0; g < radii.size(); ++g) {
      if (reach.segment(g * M, M).maxCoeff() <= 0.0) continue;
      const double e = (ax - y).segment(g * M, M).norm() / radii[g] - 1.0;
      worst = std::max(worst, e);
      outside += e > 1e-4;
    }
    return outside;
  };
  auto depth = [&](const recon::CalibratedSetResult& r) {
    Vector x(a.voxels());
    for (Eigen::Index v = 0; v < x.size(); ++v)
      x[v] = r.set.scattering_depth.values[static_cast<std::size_t>(v)];
    return x;
  };
  Vector x_truth(a.voxels());
  const double to_depth = s.volume.materials[0].material.scattering_per_mm * s.volume.voxel_size_mm;
  for (Eigen::Index v = 0; v < x_truth.size(); ++v)
    x_truth[v] = truth[static_cast<std::size_t>(v)] * to_depth;

  // 1. The noise model's radii (the default): the truth itself lies outside some of them (the
  // model's sigma is an estimate, and the twin's footprints are not recon's), so a few balls
  // cannot be met; the solver reports them as elastic and meets every other ball.
  const Vector radii =
      recon::noise_ball_radii(y, p.valid, M, p.noise_sigma, p.noise_variance_slope);
  double w_truth = 0.0, w_c = 0.0, w_p = 0.0;
  const int out_truth = missed(x_truth, radii, w_truth);
  const int out_c = missed(depth(constrained), radii, w_c);
  const int out_p = missed(depth(penalised), radii, w_p);
  const auto& rc = constrained.report.solve;
  const auto& rp = penalised.report.solve;
  MESSAGE("noise-model radii " << radii.minCoeff() << " to " << radii.maxCoeff()
                               << " (sigma sqrt(M) = " << p.noise_sigma * std::sqrt(24.0)
                               << "); the truth misses " << out_truth << " of " << radii.size()
                               << " balls (worst excess " << w_truth << ")");
  MESSAGE("penalised L1: error " << error(penalised) << ", " << rp.iterations << " iterations, "
                                 << rp.seconds << " s, misses " << out_p << " balls (worst " << w_p
                                 << "; " << rp.stop_reason << ")");
  MESSAGE("constrained L1: error " << error(constrained) << ", " << rc.iterations << " iterations, "
                                   << rc.seconds << " s, misses " << out_c << " balls (worst "
                                   << w_c << "; " << rc.stop_reason << ")");
  CHECK(rc.solver == "nonneg-l1-constrained-pdhg");
  CHECK(rc.stopping_measure <= solve.tolerance);
  CHECK(out_c < out_p);
  CHECK(out_c <= out_truth);
  int unseen = 0;  // superpixels that see no voxel: no ball to enforce
  for (Eigen::Index g = 0; g < radii.size(); ++g)
    unseen += reach.segment(g * M, M).maxCoeff() <= 0.0;
  CHECK(rc.rows_converged == rc.rows - out_c - unseen);
  CHECK(error(constrained) < 4.0 * error(penalised));

  // 2. Balls that hold the truth: one radius, 1.5 x the largest noise-model radius. Every ball
  // is met.
  const double eps = 1.5 * radii.maxCoeff();
  const Vector uniform = Vector::Constant(radii.size(), eps);
  double w_truth2 = 0.0, w_c2 = 0.0;
  REQUIRE(missed(x_truth, uniform, w_truth2) == 0);
  options.epsilon = eps;
  const recon::CalibratedSetResult wide =
      recon::reconstruct_calibrated_set(capture, options, set, solve);
  const int out_wide = missed(depth(wide), uniform, w_c2);
  MESSAGE("epsilon " << eps << " (truth's worst excess " << w_truth2 << "): constrained error "
                     << error(wide) << ", " << wide.report.solve.iterations
                     << " iterations, worst excess " << w_c2 << " ("
                     << wide.report.solve.stop_reason << ")");
  CHECK(out_wide == 0);
  CHECK(w_c2 <= 1e-4);
  CHECK(wide.report.solve.stopping_measure <= solve.tolerance);
  CHECK(wide.report.solve.stop_reason.find("cannot meet") == std::string::npos);
}
