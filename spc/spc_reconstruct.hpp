// Image reconstruction of an SPC capture (`hcsl reconstruct` on a single-pixel capture):
//   ls   minimum-norm least squares (spc/image_least_squares.hpp, CGLS)
//   l1   non-negative L1 of the Haar, CDF 9/7 wavelet or DCT coefficients, penalised
//   (spc/image_pdhg) tv   non-negative isotropic 2-D total variation, penalised (spc/image_pdhg)
// lambda rule (when not given): lambda = c * sigma * g, sigma the RMS noise of one effective
// reading (stated by the detector model, else estimated: spc/noise_estimate.hpp), g =
// sqrt(mean_i (A^T A)_ii) the RMS pattern-column norm, so that lambda matches the size of the
// noise's back-projection A^T n per pixel; c = kTvLambdaPerNoise for TV, kL1LambdaPerNoise for
// L1 (measured in docs/spc.md). Noise-free data (stated sigma = 0): lambda = kNoiseFreeLambda *
// ||A^T y||_inf, small enough that the result is data-consistent to ~1e-3.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "spc/image_least_squares.hpp"
#include "spc/image_pdhg.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_problem.hpp"

namespace hcsl::spc {

enum class SpcSolver { kLeastSquares, kL1, kTv };
std::string_view to_string(SpcSolver solver);             // "ls", "l1", "tv"
SpcSolver spc_solver_from_string(std::string_view text);  // ValueError naming the choices

enum class SparsityBasis { kHaar, kCdf97, kDct };
std::string_view to_string(SparsityBasis basis);                  // "haar", "cdf97", "dct"
SparsityBasis sparsity_basis_from_string(std::string_view text);  // ValueError naming the choices
// The L1 transform of a basis: spc/haar_wavelet.hpp, spc/cdf97_wavelet.hpp, spc/dct_2d.hpp.
std::unique_ptr<ImageTransform> make_sparsity_transform(SparsityBasis basis, int width, int height);

inline constexpr double kTvLambdaPerNoise = 1.0;
inline constexpr double kL1LambdaPerNoise = 1.0;
inline constexpr double kNoiseFreeLambda = 1e-4;

struct SpcReconstructOptions {
  SpcSolver solver = SpcSolver::kTv;
  SparsityBasis basis = SparsityBasis::kHaar;
  std::optional<double> lambda;  // > 0; nullopt: the rule above
  double tolerance = 1e-4;       // relative duality gap (l1, tv)
  int max_iterations = 20000;
  bool all_solvers = true;  // also solve the other two (the side-by-side figure)
};

struct SpcSolveResult {
  SpcSolver solver = SpcSolver::kTv;
  std::string algorithm;  // "cgls", "pdhg-tv", "pdhg-l1-haar", ...
  Eigen::VectorXd image;  // row-major width x height
  double lambda = 0.0;
  PdhgReport pdhg;  // l1, tv
  CglsReport cgls;  // ls
  double total_variation = 0.0;
  double data_residual = 0.0;            // ||A x - y||
  std::optional<double> relative_error;  // ||x - truth|| / ||truth|| when truth is known
};

struct SpcReconstruction {
  int width = 0;
  int height = 0;
  int readings = 0;  // effective readings M
  std::string operator_name;
  double noise_sigma = 0.0;  // per effective reading (RMS)
  std::string noise_source;  // "detector model" or "estimated (low-frequency DCT fit, k = ..)"
  double pattern_column_norm = 0.0;  // g
  double offset_dn = 0.0;
  SparsityBasis l1_basis = SparsityBasis::kHaar;  // the transform of the l1 solver
  std::vector<SpcSolveResult> results;            // the chosen solver first
};

// Solves one problem with one solver (noise_sigma: RMS noise per effective reading).
SpcSolveResult solve_spc(const SpcProblem& problem, SpcSolver solver,
                         const SpcReconstructOptions& options, double noise_sigma,
                         const Eigen::VectorXd* least_squares = nullptr);

SpcReconstruction reconstruct_spc(const SpcCapture& capture, const SpcReconstructOptions& options);

}  // namespace hcsl::spc
