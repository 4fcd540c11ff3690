// SPC image reconstruction: least squares, wavelet L1 and isotropic TV on simulated readings of
// known images (the truth is the pixel image itself: a single-pixel camera measures exactly
// P x for a pixelated scene) and on the real Rice Mug32 readings, checked against properties
// computed here (noise estimate, TV ratio, object/background contrast, orientation).
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>

#include "core/image.hpp"
#include "core/random.hpp"
#include "nn/measurement.hpp"
#include "spc/dense_pattern_operator.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/image_gradient.hpp"
#include "spc/mat_file.hpp"
#include "spc/noise_estimate.hpp"
#include "spc/phantom.hpp"
#include "spc/spc_import.hpp"
#include "spc/spc_output.hpp"
#include "spc/spc_reconstruct.hpp"
#include "tests/spc/spc_test_util.hpp"

using namespace hcsl;
using namespace hcsl::spc;

namespace {

SpcProblem hadamard_problem(const Eigen::VectorXd& truth, int n, double fraction) {
  nn::MeasurementSpec spec;
  spec.pixels = n * n;
  spec.measurements = nn::measurements_from_fraction(fraction, n * n);
  spec.seed = 1;
  spec.exclude_dc = false;
  nn::Measurement m(spec);
  SpcProblem p;
  p.op = std::make_unique<HadamardPatternOperator>(m.column_permutation(), m.rows(),
                                                   HadamardWeights::kPlusMinusOne);
  p.op->apply(truth, p.y);
  p.width = p.height = n;
  return p;
}

double relative_error(const Eigen::VectorXd& x, const Eigen::VectorXd& t) {
  return (x - t).norm() / t.norm();
}

}  // namespace

TEST_CASE("spc: TV at M/N 0.4 recovers a piecewise-constant 32 x 32 image within 5 percent") {
  const Eigen::VectorXd truth = piecewise_constant_phantom(32);
  SpcProblem p = hadamard_problem(truth, 32, 0.4);
  SpcReconstructOptions o;
  const SpcSolveResult tv = solve_spc(p, SpcSolver::kTv, o, 0.0);
  const SpcSolveResult ls = solve_spc(p, SpcSolver::kLeastSquares, o, 0.0);
  MESSAGE("TV error " << relative_error(tv.image, truth) << " in " << tv.pdhg.iterations
                      << " iterations, LS error " << relative_error(ls.image, truth));
  CHECK(tv.pdhg.converged);
  CHECK(tv.pdhg.relative_gap <= 1e-4);
  CHECK(!tv.pdhg.box_active);
  CHECK(relative_error(tv.image, truth) < 0.05);
  CHECK(relative_error(ls.image, truth) > 0.3);  // the prior is what recovers the image
  CHECK((tv.image.array() >= 0.0).all());
}

TEST_CASE("spc: noise-free Haar L1 converges to the 1e-4 gap and recovers the image at M/N 0.4") {
  const Eigen::VectorXd truth = piecewise_constant_phantom(32);
  SpcProblem p = hadamard_problem(truth, 32, 0.4);
  SpcReconstructOptions o;
  o.basis = SparsityBasis::kHaar;
  const SpcSolveResult l1 = solve_spc(p, SpcSolver::kL1, o, 0.0);
  const SpcSolveResult ls = solve_spc(p, SpcSolver::kLeastSquares, o, 0.0);
  MESSAGE("Haar L1 error " << relative_error(l1.image, truth) << ", LS "
                           << relative_error(ls.image, truth) << ", relative gap "
                           << l1.pdhg.relative_gap << " after " << l1.pdhg.iterations);
  // Noise-free (lambda = 1e-4 ||A^T y||_inf): converged since the box follows the image and the
  // iteration is over-relaxed (docs/spc.md: 20000 iterations and a gap of ~1 before)
  CHECK(l1.pdhg.converged);
  CHECK(l1.pdhg.relative_gap <= 1e-4);
  CHECK(!l1.pdhg.box_active);
  CHECK(relative_error(l1.image, truth) < 0.01);
  // CDF 9/7 and DCT L1 improve on least squares (not to a 1e-4 gap noise-free: docs/spc.md)
  o.basis = SparsityBasis::kCdf97;
  const SpcSolveResult cdf = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
  MESSAGE("CDF 9/7 L1 error " << relative_error(cdf.image, truth) << ", relative gap "
                              << cdf.pdhg.relative_gap << " after " << cdf.pdhg.iterations);
  CHECK(cdf.algorithm == "pdhg-l1-cdf97");
  CHECK(std::isfinite(cdf.pdhg.relative_gap));
  CHECK(relative_error(cdf.image, truth) < 0.5 * relative_error(ls.image, truth));
  o.basis = SparsityBasis::kDct;
  const SpcSolveResult dct = solve_spc(p, SpcSolver::kL1, o, 0.0, &ls.image);
  MESSAGE("DCT L1 error " << relative_error(dct.image, truth) << ", relative gap "
                          << dct.pdhg.relative_gap);
  CHECK(std::isfinite(dct.pdhg.relative_gap));
  CHECK(relative_error(dct.image, truth) < relative_error(ls.image, truth));
}

TEST_CASE("spc: least squares returns the minimum-norm data-consistent image") {
  // Dense random patterns: pinv(A) y from a complete orthogonal decomposition as the reference.
  Rng rng(21);
  Eigen::MatrixXd a(40, 64);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = rng.uniform(-1.0, 1.0);
  const Eigen::VectorXd truth = piecewise_constant_phantom(8);
  SpcProblem p;
  p.op = std::make_unique<DensePatternOperator>(a);
  p.y = a * truth;
  p.width = p.height = 8;
  const SpcSolveResult ls = solve_spc(p, SpcSolver::kLeastSquares, SpcReconstructOptions{}, 0.0);
  const Eigen::VectorXd ref = a.completeOrthogonalDecomposition().solve(p.y);
  CHECK((ls.image - ref).norm() <= 1e-8 * ref.norm());
}

TEST_CASE("spc: Mug32 TV reconstruction is an upright mug on a dark background") {
  if (!test::have_mug32()) {
    MESSAGE("Mug32_singlepixcam.mat is absent (../shared/data/spc): skipped");
    return;
  }
  auto d = test::fresh_dir("mug");
  SpcImportOptions io;
  io.source = test::mug32_file();
  io.width_px = 32;
  io.height_px = 32;
  io.pixel_order = PixelOrder::kColumnMajor;
  import_spc(io, d / "cap", false);
  const SpcCapture cap = read_spc_capture(d / "cap");
  SpcReconstructOptions o;
  o.solver = SpcSolver::kTv;
  const SpcReconstruction rec = reconstruct_spc(cap, o);
  REQUIRE(rec.results.size() == 3);
  const SpcSolveResult& tv = rec.results[0];
  const SpcSolveResult* ls = nullptr;
  for (const auto& r : rec.results)
    if (r.solver == SpcSolver::kLeastSquares) ls = &r;
  REQUIRE(ls != nullptr);
  for (const auto& r : rec.results)
    if (r.solver == SpcSolver::kL1) {
      MESSAGE("Mug32 Haar L1: gap " << r.pdhg.relative_gap << " after " << r.pdhg.iterations);
      CHECK(r.pdhg.converged);
    }
  // the noise estimate computed here, independently of the capture path
  const Eigen::MatrixXd a_cm = read_mat_variable(test::mug32_file(), "A");
  const Eigen::MatrixXd y = read_mat_variable(test::mug32_file(), "y");
  Eigen::MatrixXd a(410, 1024);
  for (int j = 0; j < 1024; ++j) a.col((j % 32) * 32 + j / 32) = a_cm.col(j);
  const DensePatternOperator op(a);
  const NoiseEstimate noise = estimate_reading_noise(op, y.col(0), 32, 32);
  const double noise_radius = noise.sigma * std::sqrt(410.0);
  Eigen::VectorXd ax;
  op.apply(tv.image, ax);
  const double residual = (ax - y.col(0)).norm();
  MESSAGE("residual " << residual << ", noise radius " << noise_radius << ", TV "
                      << tv.total_variation << " vs LS " << ls->total_variation << ", gap "
                      << tv.pdhg.relative_gap << " after " << tv.pdhg.iterations << " iterations");
  CHECK(tv.pdhg.converged);
  CHECK(residual <= noise_radius);
  CHECK(5.0 * total_variation(tv.image, 32, 32) <= total_variation(ls->image, 32, 32));
  // object (above half the maximum) vs background
  const double t = 0.5 * tv.image.maxCoeff();
  double obj = 0, bg = 0;
  int n_obj = 0, n_bg = 0;
  for (Eigen::Index i = 0; i < 1024; ++i)
    if (tv.image[i] > t) {
      obj += tv.image[i];
      ++n_obj;
    } else {
      bg += tv.image[i];
      ++n_bg;
    }
  obj /= std::max(n_obj, 1);
  bg /= std::max(n_bg, 1);
  MESSAGE("object mean " << obj << " (" << n_obj << " px), background mean " << bg);
  CHECK(n_obj > 50);
  CHECK(obj >= 3.0 * bg);
  // Orientation: reading the same data row-major gives exactly the transpose (the pixel order is
  // applied, not ignored), and the column-major image is the upright one: a mug standing up with
  // its handle to one side differs more between left and right than between top and bottom.
  double left = 0, right = 0, top = 0, bottom = 0;
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) {
      const double v = tv.image[r * 32 + c];
      (c < 16 ? left : right) += v;
      (r < 16 ? top : bottom) += v;
    }
  MESSAGE("left " << left << " right " << right << " top " << top << " bottom " << bottom);
  CHECK(std::abs(left - right) > 2.0 * std::abs(top - bottom));
  io.pixel_order = PixelOrder::kRowMajor;
  import_spc(io, d / "cap_rm", false);
  SpcReconstructOptions only_tv = o;
  only_tv.all_solvers = false;
  const SpcReconstruction transposed = reconstruct_spc(read_spc_capture(d / "cap_rm"), only_tv);
  double diff_t = 0.0, diff_same = 0.0;
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) {
      const double v = tv.image[r * 32 + c];
      diff_t = std::max(diff_t, std::abs(transposed.results[0].image[c * 32 + r] - v));
      diff_same = std::max(diff_same, std::abs(transposed.results[0].image[r * 32 + c] - v));
    }
  MESSAGE("row-major reading vs transpose: " << diff_t << ", vs as is: " << diff_same);
  CHECK(diff_t <= 0.02 * tv.image.maxCoeff());  // the same solution to the solver's tolerance
  CHECK(diff_same >= 0.3 * tv.image.maxCoeff());
  // the output directory: 16-bit PNG, EXR, report, figure
  write_spc_reconstruction(d / "out", cap, rec, false);
  int bits = 0;
  const Image png = read_png(d / "out" / "image.png", &bits);
  CHECK(bits == 16);
  CHECK(png.width == 32);
  const Image exr = read_exr(d / "out" / "image.exr");
  CHECK(exr.at(5, 7) == doctest::Approx(tv.image[5 * 32 + 7]).epsilon(1e-6));
  CHECK(std::filesystem::exists(d / "out" / "figure.png"));
  CHECK(std::filesystem::exists(d / "out" / "spc_reconstruction.json"));
  std::filesystem::remove_all(d);
}
