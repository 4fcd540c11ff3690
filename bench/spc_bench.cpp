// Single-pixel-camera reconstruction: times (Mug32 TV to a relative duality gap of 1e-4; a
// 256 x 256 Walsh-Hadamard capture at M/N = 0.25), each against the path before the performance
// work (bench/spc_bench_baseline.hpp) in the same run, the per-apply cost of the FWHT operator
// (1 thread and all) and, with --study, the error table of TV and wavelet L1 on known images at
// M/N = 0.1, 0.25, 0.4 (docs/spc.md, docs/performance.md).
//   spc_bench [--study | --sweep] [--no-old] [MUG32.mat]
// --sweep: the 256 x 256 TV run stopped early: gap, error vs truth and vs the 1e-4 solution.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include "bench/median_seconds.hpp"
#include "bench/spc_bench_baseline.hpp"
#include "core/random.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"
#include "spc/dense_pattern_operator.hpp"
#include "spc/fwht_parallel.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/image_gradient.hpp"
#include "spc/mat_file.hpp"
#include "spc/noise_estimate.hpp"
#include "spc/phantom.hpp"
#include "spc/spc_problem.hpp"
#include "spc/spc_reconstruct.hpp"

using namespace hcsl;
using namespace hcsl::spc;

namespace {

SpcProblem hadamard(const Eigen::VectorXd& truth, int n, double fraction) {
  nn::MeasurementSpec spec;
  spec.pixels = Eigen::Index{n} * n;
  spec.measurements = nn::measurements_from_fraction(fraction, spec.pixels);
  spec.exclude_dc = false;
  nn::Measurement m(spec);
  SpcProblem p;
  p.op = std::make_unique<HadamardPatternOperator>(m.column_permutation(), m.rows(),
                                                   HadamardWeights::kPlusMinusOne);
  p.op->apply(truth, p.y);
  p.width = p.height = n;
  return p;
}

Eigen::MatrixXd mug_patterns_row_major(const std::string& file, Eigen::VectorXd* y) {
  const Eigen::MatrixXd a_cm = read_mat_variable(file, "A");
  if (y) *y = read_mat_variable(file, "y").col(0);
  Eigen::MatrixXd a(a_cm.rows(), 1024);
  for (int j = 0; j < 1024; ++j)
    a.col(row_major_index(j, PixelOrder::kColumnMajor, 32, 32)) = a_cm.col(j);
  return a;
}

double rel(const Eigen::VectorXd& x, const Eigen::VectorXd& t) {
  return (x - t).norm() / t.norm();
}

// Mug32's 32 x 32 patterns on a 64 x 64 image: each pattern pixel covers 2 x 2 image pixels
// (the same DMD pattern, a finer scene).
Eigen::MatrixXd mug_patterns_upsampled(const Eigen::MatrixXd& a32) {
  Eigen::MatrixXd a(a32.rows(), 4096);
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) a.col(r * 64 + c) = a32.col((r / 2) * 32 + c / 2);
  return a;
}

// Random +-1 patterns of the Rice kind (the Mug32 rows are iid +-1: their Gram matrix has
// off-diagonal RMS sqrt(N)), seeded.
Eigen::MatrixXd random_sign_patterns(Eigen::Index m, Eigen::Index n, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd a(m, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < m; ++i) a(i, j) = rng.uniform() < 0.5 ? -1.0 : 1.0;
  return a;
}

void study(const std::string& mug) {
  std::printf(
      "| image | patterns | M/N | LS error | TV error (iterations) | Haar L1 error (iterations) | "
      "CDF 9/7 L1 error (iterations) | DCT L1 error (iterations) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  SpcReconstructOptions o;
  const Eigen::MatrixXd mug_a =
      mug.empty() ? Eigen::MatrixXd() : mug_patterns_row_major(mug, nullptr);
  auto cell = [](const SpcSolveResult& r, const Eigen::VectorXd& truth) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f (%d%s)", rel(r.image, truth), r.pdhg.iterations,
                  r.pdhg.converged ? "" : ", not converged");
    return std::string(buf);
  };
  for (int n : {32, 64}) {
    const Eigen::VectorXd truth = piecewise_constant_phantom(n);
    const Eigen::Index pixels = Eigen::Index{n} * n;
    for (int kind = 0; kind < 3; ++kind) {
      if (kind == 1 && mug.empty()) continue;
      if (kind == 2 && n != 64) continue;
      for (double f : {0.1, 0.25, 0.4}) {
        const auto m = nn::measurements_from_fraction(f, pixels);
        SpcProblem p;
        std::string label;
        if (kind == 0) {
          p = hadamard(truth, n, f);
          label = "WHT";
        } else if (kind == 1) {
          const Eigen::MatrixXd a = n == 32 ? mug_a : mug_patterns_upsampled(mug_a);
          if (m > a.rows()) {
            std::printf(
                "| %dx%d | Mug32 rows%s | %.2f | Mug32 has %lld patterns, %lld needed | "
                "| | | |\n",
                n, n, n == 64 ? " (2x2 px each)" : "", f, static_cast<long long>(a.rows()),
                static_cast<long long>(m));
            continue;
          }
          p.op = std::make_unique<DensePatternOperator>(a.topRows(m));
          label = n == 32 ? "Mug32 rows" : "Mug32 rows (2x2 px each)";
        } else {
          p.op = std::make_unique<DensePatternOperator>(random_sign_patterns(m, pixels, 14));
          label = "random +-1 (Rice kind)";
        }
        if (kind != 0) {
          p.op->apply(truth, p.y);
          p.width = p.height = n;
        }
        const auto ls = solve_spc(p, SpcSolver::kLeastSquares, o, 0.0);
        const auto tv = solve_spc(p, SpcSolver::kTv, o, 0.0, &ls.image);
        o.basis = SparsityBasis::kHaar;
        const auto haar = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
        o.basis = SparsityBasis::kCdf97;
        const auto cdf = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
        o.basis = SparsityBasis::kDct;
        const auto dct = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
        std::printf("| %dx%d | %s | %.2f | %.3f | %s | %s | %s | %s |\n", n, n, label.c_str(), f,
                    rel(ls.image, truth), cell(tv, truth).c_str(), cell(haar, truth).c_str(),
                    cell(cdf, truth).c_str(), cell(dct, truth).c_str());
        std::fflush(stdout);
      }
    }
  }
}

// The 256 x 256 capture of the target: the piecewise-constant image, 16384 double-permuted
// +-1 Walsh-Hadamard rows (M/N = 0.25), white noise at 40 dB (sigma = 1 % of the RMS reading,
// seeded), lambda from the rule with that sigma.
SpcProblem large_capture(Eigen::VectorXd* truth_out, double* sigma_out) {
  const Eigen::VectorXd truth = piecewise_constant_phantom(256);
  SpcProblem p = hadamard(truth, 256, 0.25);
  const double sigma = 0.01 * p.y.norm() / std::sqrt(static_cast<double>(p.y.size()));
  Rng rng(2026);
  for (Eigen::Index k = 0; k < p.y.size(); ++k) p.y[k] += sigma * rng.normal();
  *truth_out = truth;
  *sigma_out = sigma;
  return p;
}

// Time per operator application pair (apply + adjoint) and per transform pair, median of runs.
void profile_parts(const SpcProblem& p, const recon::MeasurementOperator& old_op) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(p.op->voxels(), 0.5), y, back, c;
  const int reps = 200;
  const double t_new = bench::median_seconds(5, [&] {
    for (int i = 0; i < reps; ++i) {
      p.op->apply(x, y);
      p.op->adjoint(y, back);
    }
  });
  const double t_old = bench::median_seconds(5, [&] {
    for (int i = 0; i < reps; ++i) {
      old_op.apply(x, y);
      old_op.adjoint(y, back);
    }
  });
  double t_one = 0.0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    t_one = bench::median_seconds(5, [&] {
      for (int i = 0; i < reps; ++i) {
        p.op->apply(x, y);
        p.op->adjoint(y, back);
      }
    });
  }
  ImageGradient grad(p.width, p.height);
  const double t_grad = bench::median_seconds(5, [&] {
    for (int i = 0; i < reps; ++i) {
      grad.apply(x, c);
      grad.adjoint(c, back);
    }
  });
  for (std::size_t n : {kFwhtParallelMin, 4 * kFwhtParallelMin}) {
    std::vector<double> v(n, 0.25);
    const int k = static_cast<int>((std::size_t{1} << 23) / n);
    const double t_nn = bench::median_seconds(5, [&] {
      for (int i = 0; i < k; ++i) nn::fwht(v.data(), n);
    });
    const double t_par = bench::median_seconds(5, [&] {
      for (int i = 0; i < k; ++i) fwht_parallel(v.data(), n);
    });
    std::printf("  FWHT of 2^%d: nn::fwht %.3f ms, fwht_parallel %.3f ms (nn / parallel %.2f)\n",
                n == kFwhtParallelMin ? 20 : 22, 1e3 * t_nn / k, 1e3 * t_par / k, t_nn / t_par);
  }
  std::printf(
      "  per apply + adjoint: FWHT operator %.3f ms (1 thread %.3f ms; old path, a fresh vector "
      "and nn::fwht each: %.3f ms, old / new %.2f); gradient %.3f ms\n",
      1e3 * t_new / reps, 1e3 * t_one / reps, 1e3 * t_old / reps, t_old / t_new,
      1e3 * t_grad / reps);
}

// The 256 x 256 TV run stopped after a fixed number of iterations: its relative gap, its error
// against the truth and against the 1e-4-gap solution (how tight the stopping rule must be).
void sweep() {
  Eigen::VectorXd truth;
  double sigma = 0.0;
  SpcProblem p = large_capture(&truth, &sigma);
  SpcReconstructOptions o;
  const SpcSolveResult ref = solve_spc(p, SpcSolver::kTv, o, sigma);
  std::printf("256 x 256 TV, reference: gap %.1e after %d iterations, error vs truth %.5f\n",
              ref.pdhg.relative_gap, ref.pdhg.iterations, rel(ref.image, truth));
  std::printf(
      "| iterations | relative gap | error vs truth | difference from the 1e-4 solution |\n");
  std::printf("|---|---|---|---|\n");
  o.tolerance = 1e-12;
  for (int it : {100, 200, 400, 700, 1000, 1500, 2000, 3000}) {
    if (it >= ref.pdhg.iterations) break;
    o.max_iterations = it;
    const SpcSolveResult r = solve_spc(p, SpcSolver::kTv, o, sigma);
    std::printf("| %d | %.2e | %.5f | %.5f |\n", it, r.pdhg.relative_gap, rel(r.image, truth),
                rel(r.image, ref.image));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // one line at a time, also into a pipe
  bool do_study = false, skip_old = false, do_sweep = false;
  std::string mug = HCSL_SOURCE_DIR "/../shared/data/spc/Mug32_singlepixcam.mat";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--study") == 0)
      do_study = true;
    else if (std::strcmp(argv[i], "--no-old") == 0)
      skip_old = true;
    else if (std::strcmp(argv[i], "--sweep") == 0)
      do_sweep = true;
    else
      mug = argv[i];
  }
  std::error_code ec;
  if (!std::filesystem::exists(mug, ec)) {
    std::printf("Mug32 file %s absent: the Mug32 rows are skipped\n", mug.c_str());
    mug.clear();
  }
  if (do_study) {
    study(mug);
    return 0;
  }
  if (do_sweep) {
    sweep();
    return 0;
  }
  std::printf("threads available to TBB: %d\n",
              static_cast<int>(tbb::this_task_arena::max_concurrency()));
  SpcReconstructOptions o;
  if (!mug.empty()) {
    Eigen::VectorXd y;
    SpcProblem p;
    p.op = std::make_unique<DensePatternOperator>(mug_patterns_row_major(mug, &y));
    p.y = y;
    p.width = p.height = 32;
    const double sigma = estimate_reading_noise(*p.op, p.y, 32, 32).sigma;
    SpcSolveResult tv, ls;
    const double t_ls =
        bench::median_seconds(5, [&] { ls = solve_spc(p, SpcSolver::kLeastSquares, o, sigma); });
    const double t_tv =
        bench::median_seconds(5, [&] { tv = solve_spc(p, SpcSolver::kTv, o, sigma); });
    PdhgReport old_rep;
    ImageGradient grad(32, 32);
    PdhgOptions po;
    po.lambda = tv.lambda;
    const double t_old = bench::median_seconds(
        5, [&] { baseline::baseline_solve_pdhg(*p.op, p.y, grad, po, ls.image, &old_rep); });
    std::printf(
        "Mug32 (410 x 1024 dense): LS (CGLS, %d iterations) %.3f s; TV to relative gap %.1e: "
        "%d iterations, %.3f s (median of 5, includes its LS start); old path (without the LS "
        "start): %d iterations to gap %.1e, %.3f s; old / new %.2f\n",
        ls.cgls.iterations, t_ls, tv.pdhg.relative_gap, tv.pdhg.iterations, t_tv,
        old_rep.iterations, old_rep.relative_gap, t_old, (t_old + t_ls) / t_tv);
  }
  {
    Eigen::VectorXd truth;
    double sigma = 0.0;
    SpcProblem p = large_capture(&truth, &sigma);
    nn::MeasurementSpec spec;
    spec.pixels = 256 * 256;
    spec.measurements = nn::measurements_from_fraction(0.25, spec.pixels);
    spec.exclude_dc = false;
    nn::Measurement m(spec);
    baseline::BaselineHadamardOperator old_op(m.column_permutation(), m.rows());
    std::printf("256 x 256 WHT, M/N = 0.25 (M = %lld, FWHT operator), 40 dB noise:\n",
                static_cast<long long>(p.y.size()));
    profile_parts(p, old_op);
    SpcSolveResult tv, ls;
    const double t_ls =
        bench::median_seconds(3, [&] { ls = solve_spc(p, SpcSolver::kLeastSquares, o, sigma); });
    const double t_tv =
        bench::median_seconds(3, [&] { tv = solve_spc(p, SpcSolver::kTv, o, sigma); });
    std::printf(
        "  new: LS %.3f s; TV to relative gap %.1e: %d iterations%s, %.3f s (median of 3, incl. "
        "its LS start; %.3f ms per iteration), error vs truth %.4f (LS %.3f)\n",
        t_ls, tv.pdhg.relative_gap, tv.pdhg.iterations, tv.pdhg.converged ? "" : " (not converged)",
        t_tv, 1e3 * (t_tv - t_ls) / std::max(tv.pdhg.iterations, 1), rel(tv.image, truth),
        rel(ls.image, truth));
    if (!skip_old) {
      PdhgReport old_rep;
      Eigen::VectorXd old_x;
      ImageGradient grad(256, 256);
      PdhgOptions po;
      po.lambda = tv.lambda;
      const double t_old = bench::median_seconds(3, [&] {
        old_x = baseline::baseline_solve_pdhg(old_op, p.y, grad, po, ls.image, &old_rep);
      });
      std::printf(
          "  old path: TV to relative gap %.1e: %d iterations%s, %.3f s + LS (median of 3; %.3f "
          "ms per iteration), error vs truth %.4f; old / new time %.2f\n",
          old_rep.relative_gap, old_rep.iterations, old_rep.converged ? "" : " (not converged)",
          t_old, 1e3 * t_old / std::max(old_rep.iterations, 1), rel(old_x, truth),
          (t_old + t_ls) / t_tv);
    }
  }
  return 0;
}
