// recon_bench: the reconstruction of the thesis 128^3 target from M = 64 patterns.
// Noise-free part: whole-volume time of every solver; the exact LP's time per row on a sample
// (one thread and all threads) extrapolated to the volume; the fast L1's speed ratio and its
// objective gap against the exact LP on that sample; the growth to 256^3 from M = 128; memory.
// Noisy part: (a) the demo's capture (the scene's EMVA 1288 camera, attenuation off in the twin)
// reconstructed by non-negative L1 on the homotopy path and on the regula falsi path (the method
// before it), medians of `repeats` runs in the same process; (b) every solver at 20, 30 and 40 dB
// (seeded Gaussian noise on the noise-free measurements, epsilon = sigma sqrt(M)): relative L2
// error against the truth and time.
// Usage: recon_bench [SCENE.json (default scenes/thesis/bw-two-planes-128.json)] [sample rows]
//                    [--noisy-only] [--no-tv] [--repeats N (default 3)]
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>

#include "bench/median_seconds.hpp"
#include "core/capture.hpp"

#include "optics/stripe_codes.hpp"
#include "recon/exact_lp.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/problem.hpp"
#include "recon/tv.hpp"
#include "scene/scene_file.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(const std::function<void()>& f) {
  auto t = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// The problem straight from the twin (noise-free, no attenuation): Y = Phi X, in depth units.
struct Problem {
  Matrix phi, y, truth;
  int ny = 0, nz = 0;
};

Problem make_problem(scene::Scene s) {
  s.camera.noise = false;
  s.simulation.attenuation = false;
  const auto& codes = s.projector.pattern_sets[0].codes;
  twin::StripeBasis basis = twin::build_aligned_basis(s.volume, s.projector.stripes, {false});
  std::vector<std::vector<float>> frames;
  basis.render_patterns(codes, 1.0, frames);
  Problem p;
  p.ny = s.volume.voxels[1];
  p.nz = s.volume.voxels[2];
  p.phi = recon::measurement_matrix(codes, s.volume.voxels[0]);
  p.truth = Matrix::Zero(s.volume.voxels[0], p.ny * p.nz);
  for (const auto& m : s.volume.materials)
    p.truth +=
        recon::from_grid(m.density) * (m.material.scattering_per_mm * s.volume.voxel_size_mm);
  p.y.resize(static_cast<Eigen::Index>(codes.size()), static_cast<Eigen::Index>(basis.pixels()));
  for (std::size_t m = 0; m < codes.size(); ++m)
    for (std::size_t r = 0; r < basis.pixels(); ++r)
      p.y(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(r)) = frames[m][r];
  return p;
}

double relative_error(const Matrix& x, const Matrix& truth) {
  return (x - truth).norm() / truth.norm();
}

// (a) the demo's noisy capture: homotopy against regula falsi, same process.
void demo_capture(const scene::Scene& s, int repeats) {
  namespace fs = std::filesystem;
  scene::Scene noisy = s;
  noisy.camera.noise = true;
  noisy.simulation.attenuation = false;
  const fs::path dir =
      fs::temp_directory_path() / ("hcsl-recon-bench-" + std::to_string(::getpid()));
  twin::write_simulated_capture(noisy, twin::simulate_frames(noisy), dir, true);
  recon::AlignedProblem p = recon::load_aligned_problem(read_capture(dir), "white");
  fs::remove_all(dir);
  Matrix all_truth = Matrix::Zero(p.nx, p.rows());
  for (const auto& m : s.volume.materials)
    all_truth +=
        recon::from_grid(m.density) * (m.material.scattering_per_mm * s.volume.voxel_size_mm);
  // The rows whose every measurement is valid (the camera clips at its full well: hcsl
  // reconstruct re-solves the others on their valid measurements alone).
  std::vector<Eigen::Index> complete;
  const Eigen::Index m_count = p.patterns();
  for (Eigen::Index r = 0; r < p.rows(); ++r) {
    bool ok = true;
    for (Eigen::Index m = 0; m < m_count && !p.valid.empty(); ++m)
      ok = ok && p.valid[static_cast<std::size_t>(r * m_count + m)];
    if (ok) complete.push_back(r);
  }
  Matrix truth(p.nx, static_cast<Eigen::Index>(complete.size()));
  Matrix y(m_count, truth.cols());
  for (std::size_t c = 0; c < complete.size(); ++c) {
    truth.col(static_cast<Eigen::Index>(c)) = all_truth.col(complete[c]);
    y.col(static_cast<Eigen::Index>(c)) = p.y.col(complete[c]);
  }
  p.y = y;
  recon::SolveOptions options;
  options.epsilon = p.noise_sigma * std::sqrt(static_cast<double>(p.patterns()));
  const double snr = 20.0 * std::log10((p.phi * truth).norm() / (p.phi * truth - p.y).norm());
  std::printf(
      "noisy: the demo's capture (EMVA 1288 camera, SNR %.1f dB, epsilon %.3g; %ld of %d rows "
      "with every measurement valid), %d runs\n",
      snr, options.epsilon, static_cast<long>(complete.size()), p.rows(), repeats);
  Matrix x[2];
  double t[2];
  recon::SolveReport report[2];
  const recon::NoisyL1Path paths[2] = {recon::NoisyL1Path::kRegulaFalsi,
                                       recon::NoisyL1Path::kHomotopy};
  const char* names[2] = {"regula falsi (before)", "homotopy"};
  for (int k = 0; k < 2; ++k) {
    t[k] = bench::median_seconds(repeats, [&] {
      x[k] = recon::solve_nonneg_l1(p.phi, p.y, options, &report[k], nullptr, paths[k]);
    });
    std::printf(
        "  nonneg L1, %-22s %8.3f s   rel. L2 %.4e, objective %.6e, max residual / epsilon "
        "%.6f, %d steps max\n",
        names[k], t[k], relative_error(x[k], truth), report[k].objective,
        report[k].max_residual / options.epsilon, report[k].iterations);
  }
  std::printf("  homotopy speed-up                 %8.2fx  (objective ratio %.6f)\n", t[0] / t[1],
              report[1].objective / report[0].objective);
}

// (b) every solver at 20, 30 and 40 dB.
void snr_table(const Problem& p, int repeats, bool tv, bool l1_only) {
  std::printf("noisy: Gaussian noise on the measurements, epsilon = sigma sqrt(M)\n");
  std::printf("  snr_db  solver                  rel_l2      seconds   note\n");
  const double rms = std::sqrt(p.y.squaredNorm() / static_cast<double>(p.y.size()));
  for (double db : {20.0, 30.0, 40.0}) {
    const double sigma = rms / std::pow(10.0, db / 20.0);
    std::mt19937 rng(static_cast<unsigned>(db));
    std::normal_distribution<double> noise(0.0, sigma);
    Matrix y = p.y;
    for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += noise(rng);
    recon::SolveOptions options;
    options.epsilon = sigma * std::sqrt(static_cast<double>(p.phi.rows()));
    recon::SolveReport report;
    Matrix x;
    auto line = [&](const char* name, double t, const std::string& note) {
      std::printf("  %6.0f  %-22s  %.4e  %8.3f   %s\n", db, name, relative_error(x, p.truth), t,
                  note.c_str());
    };
    if (l1_only) {  // profiling: the homotopy L1 alone
      double t = bench::median_seconds(
          repeats, [&] { x = recon::solve_nonneg_l1(p.phi, y, options, &report); });
      line("nonneg L1 homotopy", t, "");
      continue;
    }
    double t = bench::median_seconds(repeats, [&] { x = recon::solve_least_squares(p.phi, y); });
    line("least squares", t, "");
    t = bench::median_seconds(repeats, [&] { x = recon::solve_nnls(p.phi, y, options, &report); });
    line("NNLS", t, "");
    t = bench::median_seconds(repeats, [&] {
      x = recon::solve_nonneg_l1(p.phi, y, options, &report, nullptr,
                                 recon::NoisyL1Path::kRegulaFalsi);
    });
    line("nonneg L1 regula falsi", t, "objective " + std::to_string(report.objective));
    t = bench::median_seconds(repeats,
                              [&] { x = recon::solve_nonneg_l1(p.phi, y, options, &report); });
    line("nonneg L1 homotopy", t, "objective " + std::to_string(report.objective));
    if (!tv) continue;
    recon::SolveOptions o = options;
    o.tolerance = 1e-4;      // the TV solvers' default in hcsl reconstruct
    o.max_iterations = 300;  // bounded, as in the noise-free part
    t = seconds([&] { x = recon::solve_tv_rows(p.phi, y, o, &report); });
    line("TV per row", t, std::to_string(report.iterations) + " iterations, 1 run");
    t = seconds([&] { x = recon::solve_tv3d(p.phi, y, p.ny, p.nz, o, &report); });
    line("3-D TV", t, std::to_string(report.iterations) + " iterations, 1 run");
  }
}
}  // namespace

int main(int argc, char** argv) {
  std::string path = "scenes/thesis/bw-two-planes-128.json";
  int sample = 200, repeats = 3, positional = 0;
  bool noise_free = true, with_tv = true, l1_only = false;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--noisy-only")) {
      noise_free = false;
    } else if (!std::strcmp(argv[a], "--l1-only")) {
      l1_only = true;
    } else if (!std::strcmp(argv[a], "--no-tv")) {
      with_tv = false;
    } else if (!std::strcmp(argv[a], "--repeats") && a + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++a]));
    } else if (positional++ == 0) {
      path = argv[a];
    } else {
      sample = std::atoi(argv[a]);
    }
  }
  const int threads = tbb::info::default_concurrency();
  scene::Scene s = scene::load_scene(path);
  Problem p = make_problem(s);
  const auto rows = p.y.cols();
  std::printf("recon_bench: %s, %d x %d x %d voxels, M = %d, %ld rows, %d threads\n", path.c_str(),
              s.volume.voxels[0], p.ny, p.nz, static_cast<int>(p.phi.rows()),
              static_cast<long>(rows), threads);
  if (!noise_free) {
    if (!l1_only) demo_capture(s, repeats);
    snr_table(p, repeats, with_tv, l1_only);
    return 0;
  }

  recon::SolveOptions options;
  recon::SolveReport report;
  Matrix x;
  double t_ls = seconds([&] { x = recon::solve_least_squares(p.phi, p.y, &report); });
  std::printf("  least squares (min norm)          %8.3f s\n", t_ls);
  double t_nnls = seconds([&] { x = recon::solve_nnls(p.phi, p.y, options, &report); });
  std::printf("  NNLS (Lawson-Hanson)              %8.3f s\n", t_nnls);
  Matrix fast;
  double t_l1 = seconds([&] { fast = recon::solve_nonneg_l1(p.phi, p.y, options, &report); });
  std::printf(
      "  non-negative L1 (fast)            %8.3f s   (%d/%ld rows certified unique, %d by "
      "exact LP)\n",
      t_l1, report.rows_certified_unique, static_cast<long>(rows), report.rows_exact_lp);
  recon::SolveOptions tv = options;
  tv.tv_weight = 1e-6;
  tv.max_iterations = 300;  // a bounded run: the TV solvers are timed per iteration here
  double t_tv = seconds([&] { x = recon::solve_tv_rows(p.phi, p.y, tv, &report); });
  std::printf("  TV per row (300 iterations max)    %8.3f s   (%d iterations)\n", t_tv,
              report.iterations);
  double t_tv3 = seconds([&] { x = recon::solve_tv3d(p.phi, p.y, p.ny, p.nz, tv, &report); });
  std::printf("  3-D TV (300 iterations max)       %8.3f s   (%d iterations)\n", t_tv3,
              report.iterations);

  // Exact LP on a seeded sample of rows.
  std::mt19937 rng(1);
  std::uniform_int_distribution<Eigen::Index> pick(0, rows - 1);
  std::vector<int> columns;
  for (int i = 0; i < sample; ++i) columns.push_back(static_cast<int>(pick(rng)));
  std::vector<recon::ExactLpResult> exact;
  double t_lp_1;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    t_lp_1 = seconds([&] { exact = recon::solve_l1_lp_exact_rows(p.phi, p.y, columns); });
  }
  double t_lp_all = seconds([&] { exact = recon::solve_l1_lp_exact_rows(p.phi, p.y, columns); });
  double per_row_1 = t_lp_1 / sample, whole_lp = t_lp_all / sample * static_cast<double>(rows);
  double gap = 0.0, violation = 0.0;
  int optimal = 0;
  for (int i = 0; i < sample; ++i) {
    if (exact[i].status != recon::LpStatus::kOptimal) continue;
    ++optimal;
    const auto col = fast.col(columns[i]);
    gap = std::max(gap, std::abs(col.sum() - exact[i].objective) / exact[i].objective);
    violation = std::max(violation,
                         (p.phi * col - p.y.col(columns[i])).norm() / p.y.col(columns[i]).norm());
  }
  std::printf(
      "  exact LP (GLPK simplex) per row   %8.3f ms  (1 thread; %d of %d sampled rows optimal)\n",
      1e3 * per_row_1, optimal, sample);
  std::printf("  exact LP, whole volume (extrap.)  %8.3f s   (%d threads)\n", whole_lp, threads);
  std::printf("  fast L1 speed-up over exact LP    %8.1fx\n", whole_lp / t_l1);
  std::printf("  objective gap on the sample       %8.2e   (relative; constraint violation %.2e)\n",
              gap, violation);
  std::printf("  floors: L1 < 5 s: %s; >= 20x exact LP: %s; gap <= 1e-4: %s\n",
              t_l1 < 5.0 ? "yes" : "NO", whole_lp / t_l1 >= 20 ? "yes" : "NO",
              gap <= 1e-4 ? "yes" : "NO");

  // Growth: the same target at 256^3 from M = 128.
  scene::Scene big = s;
  for (auto& m : big.volume.materials) {
    scene::DenseGrid d({256, 256, 256});
    for (int k = 0; k < 256; ++k)
      for (int j = 0; j < 256; ++j)
        for (int i = 0; i < 256; ++i) d.at(i, j, k) = m.density.at(i / 2, j / 2, k / 2);
    m.density = std::move(d);
  }
  big.volume.voxels = {256, 256, 256};
  big.volume.voxel_size_mm /= 2;
  big.projector.stripes = 256;
  big.projector.pattern_sets[0].codes = optics::bernoulli_codes(128, 256, 0.5, 7);
  Problem q = make_problem(big);
  double t_big = seconds([&] { fast = recon::solve_nonneg_l1(q.phi, q.y, options, &report); });
  std::printf(
      "  256^3 from M = 128: fast L1       %8.3f s   (%.1fx the 128^3 time for 8x the "
      "voxels; %d/%ld certified)\n",
      t_big, t_big / t_l1, report.rows_certified_unique, static_cast<long>(q.y.cols()));
  std::printf("  memory: Y %.1f MiB and X %.1f MiB at 256^3; peak RSS %.0f MiB\n",
              8.0 * static_cast<double>(q.y.size()) / 1048576.0,
              8.0 * static_cast<double>(fast.size()) / 1048576.0, peak_rss_mib());
  demo_capture(s, repeats);
  snr_table(p, repeats, with_tv, l1_only);
  return 0;
}
