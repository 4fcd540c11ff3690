// Single-pixel-camera reconstruction: times (Mug32 TV to a relative duality gap of 1e-4; a
// 256 x 256 Walsh-Hadamard capture at M/N = 0.25) and, with --study, the error table of TV and
// wavelet L1 on known images at M/N = 0.1, 0.25, 0.4 (docs/spc.md, docs/performance.md).
//   spc_bench [--study] [MUG32.mat]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "bench/median_seconds.hpp"
#include "core/random.hpp"
#include "nn/measurement.hpp"
#include "spc/dense_pattern_operator.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/mat_file.hpp"
#include "spc/noise_estimate.hpp"
#include "spc/spc_problem.hpp"
#include "spc/spc_reconstruct.hpp"

using namespace hcsl;
using namespace hcsl::spc;

namespace {

// Piecewise constant (the test image of tests/spc/test_spc_recon.cpp).
Eigen::VectorXd test_image(int n) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(Eigen::Index{n} * n, 0.1);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      if (r >= n / 8 && r < n / 2 && c >= n / 6 && c < (5 * n) / 8) x[r * n + c] = 1.0;
      const double dr = r + 0.5 - 0.68 * n, dc = c + 0.5 - 0.62 * n;
      if (dr * dr + dc * dc < 0.04 * n * n) x[r * n + c] = 0.6;
    }
  return x;
}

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

void study(const std::string& mug) {
  std::printf(
      "| image | patterns | M/N | LS error | TV error (iterations) | Haar L1 error | DCT L1 error "
      "|\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  SpcReconstructOptions o;
  for (int n : {32, 64}) {
    const Eigen::VectorXd truth = test_image(n);
    for (int kind = 0; kind < 2; ++kind) {
      if (kind == 1 && (n != 32 || mug.empty())) continue;
      for (double f : {0.1, 0.25, 0.4}) {
        SpcProblem p;
        if (kind == 0) {
          p = hadamard(truth, n, f);
        } else {
          const Eigen::MatrixXd a = mug_patterns_row_major(mug, nullptr);
          const auto m = nn::measurements_from_fraction(f, 1024);
          p.op = std::make_unique<DensePatternOperator>(a.topRows(m));
          p.op->apply(truth, p.y);
          p.width = p.height = 32;
        }
        const auto ls = solve_spc(p, SpcSolver::kLeastSquares, o, 0.0);
        const auto tv = solve_spc(p, SpcSolver::kTv, o, 0.0, &ls.image);
        o.basis = SparsityBasis::kHaar;
        const auto haar = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
        o.basis = SparsityBasis::kDct;
        const auto dct = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
        std::printf("| %dx%d | %s | %.2f | %.3f | %.4f (%d%s) | %.3f | %.3f |\n", n, n,
                    kind == 0 ? "WHT" : "Mug32 rows", f, rel(ls.image, truth), rel(tv.image, truth),
                    tv.pdhg.iterations, tv.pdhg.converged ? "" : ", not converged",
                    rel(haar.image, truth), rel(dct.image, truth));
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // one line at a time, also into a pipe
  bool do_study = false;
  std::string mug = HCSL_SOURCE_DIR "/../shared/data/spc/Mug32_singlepixcam.mat";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--study") == 0)
      do_study = true;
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
    std::printf(
        "Mug32 (410 x 1024 dense): LS (CGLS, %d iterations) %.3f s; TV to relative gap %.1e: "
        "%d iterations, %.3f s (median of 5, includes its LS start); TV / LS time %.1f\n",
        ls.cgls.iterations, t_ls, tv.pdhg.relative_gap, tv.pdhg.iterations, t_tv, t_tv / t_ls);
  }
  {
    // A realistic capture: readings with white noise at 40 dB (sigma = 1 % of the RMS reading,
    // seeded), lambda from the rule with that sigma.
    const Eigen::VectorXd truth = test_image(256);
    SpcProblem p = hadamard(truth, 256, 0.25);
    const double sigma = 0.01 * p.y.norm() / std::sqrt(static_cast<double>(p.y.size()));
    Rng rng(2026);
    for (Eigen::Index k = 0; k < p.y.size(); ++k) p.y[k] += sigma * rng.normal();
    SpcSolveResult tv, ls;
    const double t_ls =
        bench::median_seconds(3, [&] { ls = solve_spc(p, SpcSolver::kLeastSquares, o, sigma); });
    const double t_tv =
        bench::median_seconds(3, [&] { tv = solve_spc(p, SpcSolver::kTv, o, sigma); });
    std::printf(
        "256 x 256 WHT, M/N = 0.25 (M = %lld, FWHT operator), 40 dB noise: LS %.3f s; TV "
        "to relative gap %.1e: %d iterations%s, %.3f s (median of 3, %.2f ms per "
        "iteration), error vs truth %.4f (LS %.3f)\n",
        static_cast<long long>(p.y.size()), t_ls, tv.pdhg.relative_gap, tv.pdhg.iterations,
        tv.pdhg.converged ? "" : " (not converged)", t_tv,
        1e3 * t_tv / std::max(tv.pdhg.iterations, 1), rel(tv.image, truth), rel(ls.image, truth));
    std::fflush(stdout);
  }
  return 0;
}
