// Reconstruction of the thesis scenes from twin captures: exactness of non-negative L1, the
// failure of least squares, agreement with the exact LP, attenuation correction, noise, and the
// degenerate inputs.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/log.hpp"
#include "recon/attenuation.hpp"
#include "recon/exact_lp.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/problem.hpp"
#include "recon/reconstruct.hpp"
#include "recon/tv.hpp"
#include "scene/scene_file.hpp"
#include "scene/vdb_io.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(HCSL_SOURCE_DIR) / "scenes";

struct Simulated {
  test::TempDir dir{"hcsl-test-recon"};
  Capture capture;
  recon::AlignedProblem problem;
  Matrix truth;  // per-voxel scattering depth, nx x R
};

// Simulates a scene into a capture directory, reads it back as a reconstruction would.
void simulate(Simulated& s, const std::string& scene_file, bool noise, bool attenuation,
              double density_scale = 1.0) {
  scene::SceneOverrides o;
  o.noise = noise;
  o.attenuation = attenuation;
  scene::Scene sc = scene::load_scene(kScenes / scene_file, o);
  for (auto& m : sc.volume.materials) {
    m.material.scattering_per_mm *= density_scale;
    m.material.absorption_per_mm *= density_scale;
  }
  twin::SimulatedFrames frames = twin::simulate_frames(sc);
  twin::write_simulated_capture(sc, frames, s.dir.path / "capture", false);
  s.capture = read_capture(s.dir.path / "capture");
  s.problem = recon::load_aligned_problem(s.capture, "white");
  const auto& m = sc.volume.materials[0];
  s.truth = recon::from_grid(m.density) * (m.material.scattering_per_mm * sc.volume.voxel_size_mm);
}

double relative_error(const Matrix& x, const Matrix& truth) {
  return (x - truth).norm() / truth.norm();
}

}  // namespace

TEST_CASE("recon: noise-free 32^3 from M = 24 and 128^3 from M = 64: L1 exact, LS fails") {
  for (const char* file : {"thesis/bw-two-planes-32.json", "thesis/bw-two-planes-128.json"}) {
    Simulated s;
    simulate(s, file, false, false);
    recon::SolveReport report;
    Matrix l1 = recon::solve_nonneg_l1(s.problem.phi, s.problem.y, {}, &report);
    Matrix ls = recon::solve_least_squares(s.problem.phi, s.problem.y);
    CAPTURE(file);
    CHECK(relative_error(l1, s.truth) <= 1e-3);
    CHECK(relative_error(ls, s.truth) > 0.3);
    CHECK(report.rows_converged == report.rows);
    MESSAGE(file << ": L1 error " << relative_error(l1, s.truth) << ", LS error "
                 << relative_error(ls, s.truth) << ", rows certified unique "
                 << report.rows_certified_unique << "/" << report.rows);
  }
}

TEST_CASE("recon: the fast L1 solver matches the exact LP on 256 sampled rows") {
  Simulated s;
  simulate(s, "thesis/bw-two-planes-128.json", false, false);
  recon::SolveOptions options;
  recon::SolveReport report;
  Matrix fast = recon::solve_nonneg_l1(s.problem.phi, s.problem.y, options, &report);
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> pick(0, s.problem.rows() - 1);
  std::vector<int> rows;
  for (int i = 0; i < 256; ++i) rows.push_back(pick(rng));
  auto exact = recon::solve_l1_lp_exact_rows(s.problem.phi, s.problem.y, rows);
  double worst_gap = 0.0, worst_violation = 0.0;
  int compared = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Vector yr = s.problem.y.col(rows[i]);
    const Vector xr = fast.col(rows[i]);
    if (exact[i].status != recon::LpStatus::kOptimal)
      continue;  // float rounding can make Phi x = y infeasible
    ++compared;
    double gap = std::abs(xr.sum() - exact[i].objective) / std::max(exact[i].objective, 1e-300);
    worst_gap = std::max(worst_gap, gap);
    worst_violation =
        std::max(worst_violation, (s.problem.phi * xr - yr).norm() / std::max(yr.norm(), 1e-300));
    CHECK(xr.minCoeff() >= 0.0);
  }
  MESSAGE("compared " << compared << " rows: worst objective gap " << worst_gap
                      << ", worst relative constraint violation " << worst_violation);
  CHECK(compared >= 200);
  CHECK(worst_gap <= 1e-4);
  CHECK(worst_violation <= options.tolerance);
}

TEST_CASE("recon: attenuation correction reduces the error at least 3x") {
  Simulated s;
  // 4x the thesis material: optical depth 0.56 through the two planes along the line of sight
  // (and 7.8 down the planes along the light path).
  simulate(s, "thesis/bw-two-planes-32.json", false, true, 4.0);
  const double sigma_t_h = 4.0 * (0.06 + 0.01) * 1.0;
  CHECK(2 * sigma_t_h >= 0.5);
  Matrix uncorrected = recon::solve_nonneg_l1(s.problem.phi, s.problem.y, {});
  recon::AttenuationOptions a;
  a.extinction_per_scattering = (0.06 + 0.01) / 0.06;
  recon::AttenuationReport report;
  auto solve = [&](const Matrix* w) {
    return recon::solve_nonneg_l1(s.problem.phi, s.problem.y, {}, nullptr, w);
  };
  Matrix corrected = recon::correct_attenuation(s.problem, uncorrected, solve, true, a, &report);
  double before = relative_error(uncorrected, s.truth), after = relative_error(corrected, s.truth);
  MESSAGE("uncorrected error " << before << ", corrected " << after << " after "
                               << report.iterations << " iterations");
  CHECK(report.converged);
  CHECK(before > 0.05);
  CHECK(after * 3.0 <= before);
  CHECK(after < 1e-3);
}

TEST_CASE(
    "recon: with camera noise every solver degrades gracefully, and 3-D TV beats per-row L1") {
  Simulated s;
  simulate(s, "thesis/bw-two-planes-32.json", false, false);
  // Gaussian noise at 10 dB SNR on the measurements (seeded), sigma from the signal power.
  std::mt19937 rng(7);
  const double signal_rms =
      std::sqrt(s.problem.y.squaredNorm() / static_cast<double>(s.problem.y.size()));
  const double sigma = signal_rms / std::pow(10.0, 10.0 / 20.0);
  std::normal_distribution<double> noise(0.0, sigma);
  Matrix y = s.problem.y;
  for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
  recon::SolveOptions options;
  options.epsilon = sigma * std::sqrt(static_cast<double>(s.problem.patterns()));
  Matrix ls = recon::solve_least_squares(s.problem.phi, y);
  Matrix nnls = recon::solve_nnls(s.problem.phi, y);
  Matrix l1 = recon::solve_nonneg_l1(s.problem.phi, y, options);
  Matrix tv3 = recon::solve_tv3d(s.problem.phi, y, s.problem.ny, s.problem.nz, options);
  double e_ls = relative_error(ls, s.truth), e_nnls = relative_error(nnls, s.truth),
         e_l1 = relative_error(l1, s.truth), e_tv3 = relative_error(tv3, s.truth);
  MESSAGE("10 dB: LS " << e_ls << ", NNLS " << e_nnls << ", L1 " << e_l1 << ", 3-D TV " << e_tv3);
  for (double e : {e_ls, e_nnls, e_l1, e_tv3}) CHECK(std::isfinite(e));
  CHECK(e_l1 < e_ls);
  CHECK(e_tv3 < e_l1);
}

TEST_CASE("recon: adjoint identity <Phi x, y> = <x, Phi^T y> for every operator") {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  auto codes = optics::bernoulli_codes(9, 7, 0.5, 5);
  for (int nx : {7, 14, 5}) {  // N = nx, stripes over 2 voxels, stripes narrower than voxels
    Matrix phi = recon::measurement_matrix(codes, nx);
    Matrix x(nx, 6), y(9, 6);
    for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = g(rng);
    for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = g(rng);
    double lhs = (phi * x).cwiseProduct(y).sum(), rhs = x.cwiseProduct(phi.transpose() * y).sum();
    CHECK(lhs == doctest::Approx(rhs).epsilon(1e-12));
    // Every voxel is covered exactly once: row sums of the coverage are the code's lit fraction.
    Matrix ones = Matrix::Ones(nx, 1);
    for (int m = 0; m < 9; ++m) {
      double lit = 0;
      for (int st = 0; st < 7; ++st) lit += codes[m][st];
      CHECK((phi * ones)(m, 0) == doctest::Approx(lit * nx / 7.0));
    }
    // The attenuated operator Phi diag(t) and its adjoint diag(t) Phi^T.
    Matrix t = recon::attenuation_factors(x.cwiseAbs(), nx, 3, 2, 1.5);
    for (Eigen::Index r = 0; r < 6; ++r) {
      Vector tx = t.col(r).cwiseProduct(x.col(r));
      double a = (phi * tx).dot(y.col(r));
      double b = x.col(r).dot(t.col(r).cwiseProduct(phi.transpose() * y.col(r)));
      CHECK(a == doctest::Approx(b).epsilon(1e-12));
    }
  }
}

TEST_CASE("recon: M = 1, M > N, duplicate and all-zero patterns, all-zero data stay finite") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto finite = [](const Matrix& m) { return m.allFinite(); };
  std::vector<optics::StripeCodes> cases = {
      optics::bernoulli_codes(1, 16, 0.5, 1),   // M = 1
      optics::bernoulli_codes(40, 16, 0.5, 2),  // M > N
  };
  auto dup = optics::bernoulli_codes(8, 16, 0.5, 3);
  dup[3] = dup[1];
  dup[5].assign(16, 0);
  cases.push_back(dup);  // duplicate and all-zero patterns
  for (const auto& codes : cases) {
    Matrix phi = recon::measurement_matrix(codes, 16);
    Matrix x0 = Matrix::Zero(16, 5);
    x0(3, 0) = 0.5, x0(9, 1) = 0.2, x0(4, 2) = 1.0, x0(5, 2) = 1.0;
    for (const Matrix& y : {Matrix(phi * x0), Matrix(Matrix::Zero(phi.rows(), 5))}) {
      recon::SolveOptions o;
      CHECK(finite(recon::solve_least_squares(phi, y)));
      CHECK(finite(recon::solve_nnls(phi, y, o)));
      CHECK(finite(recon::solve_nonneg_l1(phi, y, o)));
      o.epsilon = 0.01;
      CHECK(finite(recon::solve_nonneg_l1(phi, y, o)));
      CHECK(finite(recon::solve_tv_rows(phi, y, o)));
      CHECK(finite(recon::solve_tv3d(phi, y, 5, 1, o)));
    }
  }
  // M > N noise-free: the unique solution is recovered.
  Matrix phi = recon::measurement_matrix(cases[1], 16);
  Matrix x0 = Matrix::Zero(16, 1);
  x0(2, 0) = 0.3, x0(11, 0) = 0.7;
  CHECK((recon::solve_nonneg_l1(phi, phi * x0, {}) - x0).norm() < 1e-9);
}

namespace {

// The duality gap of min w^T x s.t. ||Phi x - y|| <= epsilon, x >= 0 at x (row r): any z with
// Phi^T z <= w gives the lower bound z^T y - epsilon ||z|| (weak duality: w^T x >= z^T Phi x >=
// z^T y - ||z|| ||y - Phi x||). z = (y - Phi x) / max_j (c_j / w_j), c = Phi^T (y - Phi x), is
// feasible by construction; the relative gap (primal - bound) / primal is 0 at the optimum.
// Computed here, independently of the solver.
double relative_duality_gap(const Matrix& phi, const Vector& y, const Vector& x, const Vector& w,
                            double epsilon) {
  const Vector r = y - phi * x;
  const double mu = (phi.transpose() * r).cwiseQuotient(w).maxCoeff();
  const double primal = w.dot(x);
  if (!(mu > 0.0)) return primal == 0.0 ? 0.0 : 1.0;
  const Vector z = r / mu;
  const double bound = z.dot(y) - epsilon * z.norm();
  return (primal - bound) / std::max(primal, 1e-300);
}

}  // namespace

TEST_CASE(
    "recon: noisy L1 on the homotopy path is optimal (duality gap, radius), never above the "
    "regula falsi path, thread-count independent") {
  Simulated s;
  simulate(s, "thesis/bw-two-planes-32.json", false, false);
  for (double db : {20.0, 40.0}) {
    std::mt19937 rng(11);
    const double rms =
        std::sqrt(s.problem.y.squaredNorm() / static_cast<double>(s.problem.y.size()));
    const double sigma = rms / std::pow(10.0, db / 20.0);
    std::normal_distribution<double> noise(0.0, sigma);
    Matrix y = s.problem.y;
    for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
    recon::SolveOptions options;
    options.epsilon = sigma * std::sqrt(static_cast<double>(s.problem.patterns()));
    // Weights as the attenuation correction passes them (1 / t >= 1), seeded.
    std::uniform_real_distribution<double> u(1.0, 3.0);
    Matrix weights(s.problem.nx, y.cols());
    for (Eigen::Index i = 0; i < weights.size(); ++i) weights.data()[i] = u(rng);
    for (const Matrix* w : std::vector<const Matrix*>{nullptr, &weights}) {
      recon::SolveReport homotopy_report, falsi_report;
      const Matrix homotopy =
          recon::solve_nonneg_l1(s.problem.phi, y, options, &homotopy_report, w);
      const Matrix falsi = recon::solve_nonneg_l1(s.problem.phi, y, options, &falsi_report, w,
                                                  recon::NoisyL1Path::kRegulaFalsi);
      double worst_gap = 0.0, worst_radius = 0.0, worst_nnls = 0.0;
      int at_radius = 0;
      for (Eigen::Index r = 0; r < y.cols(); ++r) {
        const Vector yr = y.col(r), xr = homotopy.col(r);
        const Vector wr = w ? Vector(w->col(r)) : Vector::Ones(s.problem.nx);
        REQUIRE(xr.minCoeff() >= 0.0);
        const double residual = (s.problem.phi * xr - yr).norm();
        if (yr.norm() <= options.epsilon) {
          CHECK(xr.isZero(0.0));
          continue;
        }
        if (residual > options.epsilon * (1 + 1e-9)) {
          // Even mu -> 0 cannot reach the radius: the NNLS point, whose residual NNLS gives too.
          const Vector nnls = recon::solve_nnls(s.problem.phi, Matrix(yr)).col(0);
          worst_nnls =
              std::max(worst_nnls, std::abs(residual / (s.problem.phi * nnls - yr).norm() - 1.0));
          continue;
        }
        ++at_radius;
        worst_radius = std::max(worst_radius, std::abs(residual / options.epsilon - 1.0));
        worst_gap =
            std::max(worst_gap, relative_duality_gap(s.problem.phi, yr, xr, wr, options.epsilon));
      }
      MESSAGE(db << " dB" << std::string(w ? ", weighted" : "") << ": " << at_radius
                 << " rows on the radius, worst |residual / epsilon - 1| " << worst_radius
                 << ", worst duality gap " << worst_gap << "; objective "
                 << homotopy_report.objective << " against regula falsi "
                 << falsi_report.objective);
      CHECK(at_radius > y.cols() / 2);
      CHECK(worst_radius <= 1e-8);
      CHECK(worst_gap <= 1e-8);
      CHECK(homotopy_report.objective <= falsi_report.objective * (1 + 1e-12));
      CHECK(homotopy_report.objective >= 0.97 * falsi_report.objective);
      CHECK(worst_nnls <= 1e-5);  // solve_nnls stops at its tolerance 1e-6
    }
    // 1 vs 2 threads: bit-identical.
    auto run = [&](int threads) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(threads));
      return recon::solve_nonneg_l1(s.problem.phi, y, options);
    };
    CHECK((run(1).array() == run(2).array()).all());
  }
}
