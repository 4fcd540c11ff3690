#include "spc/spc_reconstruct.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/errors.hpp"
#include "core/image.hpp"
#include "spc/cdf97_wavelet.hpp"
#include "spc/dct_2d.hpp"
#include "spc/haar_wavelet.hpp"
#include "spc/image_gradient.hpp"
#include "spc/noise_estimate.hpp"

namespace hcsl::spc {

std::string_view to_string(SpcSolver solver) {
  switch (solver) {
    case SpcSolver::kLeastSquares:
      return "ls";
    case SpcSolver::kL1:
      return "l1";
    case SpcSolver::kTv:
      return "tv";
  }
  return "?";
}

SpcSolver spc_solver_from_string(std::string_view text) {
  if (text == "ls") return SpcSolver::kLeastSquares;
  if (text == "l1") return SpcSolver::kL1;
  if (text == "tv") return SpcSolver::kTv;
  throw ValueError("single-pixel captures: unknown solver '" + std::string(text) +
                   "' (expected ls, l1 or tv)");
}

std::string_view to_string(SparsityBasis basis) {
  switch (basis) {
    case SparsityBasis::kHaar:
      return "haar";
    case SparsityBasis::kCdf97:
      return "cdf97";
    case SparsityBasis::kDct:
      return "dct";
  }
  return "?";
}

SparsityBasis sparsity_basis_from_string(std::string_view text) {
  if (text == "haar") return SparsityBasis::kHaar;
  if (text == "cdf97") return SparsityBasis::kCdf97;
  if (text == "dct") return SparsityBasis::kDct;
  throw ValueError("single-pixel captures: unknown sparsity basis '" + std::string(text) +
                   "' (expected haar, cdf97 or dct)");
}

std::unique_ptr<ImageTransform> make_sparsity_transform(SparsityBasis basis, int width,
                                                        int height) {
  switch (basis) {
    case SparsityBasis::kHaar:
      return std::make_unique<HaarWavelet>(width, height);
    case SparsityBasis::kCdf97:
      return std::make_unique<Cdf97Wavelet>(width, height);
    case SparsityBasis::kDct:
      return std::make_unique<Dct2d>(width, height);
  }
  throw ValueError("make_sparsity_transform: unknown basis");
}

namespace {

double column_norm(const SpcProblem& p) {
  const Eigen::VectorXd d = p.op->gram_diagonal();
  return d.size() > 0 ? std::sqrt(d.mean()) : 0.0;
}

}  // namespace

SpcSolveResult solve_spc(const SpcProblem& problem, SpcSolver solver,
                         const SpcReconstructOptions& options, double noise_sigma,
                         const Eigen::VectorXd* least_squares) {
  SpcSolveResult r;
  r.solver = solver;
  const auto& a = *problem.op;
  Eigen::VectorXd ls;
  if (solver == SpcSolver::kLeastSquares || !least_squares) {
    CglsReport cg;
    ls = solve_least_squares_cgls(a, problem.y, 1e-10, 2000, &cg);
    if (solver == SpcSolver::kLeastSquares) {
      r.algorithm = "cgls";
      r.cgls = cg;
      r.image = ls;
    }
    least_squares = &ls;
  }
  if (solver != SpcSolver::kLeastSquares) {
    std::unique_ptr<ImageTransform> l;
    if (solver == SpcSolver::kTv) {
      l = std::make_unique<ImageGradient>(problem.width, problem.height);
      r.algorithm = "pdhg-tv";
    } else {
      l = make_sparsity_transform(options.basis, problem.width, problem.height);
      r.algorithm = "pdhg-l1-" + std::string(to_string(options.basis));
    }
    double lambda = 0.0;
    if (options.lambda) {
      lambda = *options.lambda;
    } else if (noise_sigma > 0.0) {
      lambda = (solver == SpcSolver::kTv ? kTvLambdaPerNoise : kL1LambdaPerNoise) * noise_sigma *
               column_norm(problem);
    } else {
      Eigen::VectorXd aty;
      a.adjoint(problem.y, aty);
      lambda = kNoiseFreeLambda * aty.cwiseAbs().maxCoeff();
    }
    if (!(lambda > 0.0)) lambda = 1e-12;  // y = 0: any positive lambda gives x = 0
    r.lambda = lambda;
    PdhgOptions po;
    po.lambda = lambda;
    po.tolerance = options.tolerance;
    po.max_iterations = options.max_iterations;
    r.image = solve_pdhg(a, problem.y, *l, po, *least_squares, &r.pdhg);
  }
  Eigen::VectorXd ax;
  a.apply(r.image, ax);
  r.data_residual = (ax - problem.y).norm();
  r.total_variation = total_variation(r.image, problem.width, problem.height);
  return r;
}

SpcReconstruction reconstruct_spc(const SpcCapture& capture, const SpcReconstructOptions& o) {
  if (o.lambda && !(*o.lambda > 0.0 && std::isfinite(*o.lambda)))
    throw ValueError("--tv-weight / lambda must be a finite number > 0");
  if (!(o.tolerance > 0.0)) throw ValueError("the tolerance must be > 0");
  SpcProblem p = build_spc_problem(capture);
  SpcReconstruction rec;
  rec.width = p.width;
  rec.height = p.height;
  rec.readings = static_cast<int>(p.y.size());
  rec.operator_name = p.operator_name;
  rec.offset_dn = p.offset_dn;
  rec.l1_basis = o.basis;
  rec.pattern_column_norm = column_norm(p);
  if (p.sigma.size() > 0) {
    rec.noise_sigma = std::sqrt(p.sigma.squaredNorm() / static_cast<double>(p.sigma.size()));
    rec.noise_source = "detector model";
  } else {
    const NoiseEstimate e = estimate_reading_noise(*p.op, p.y, p.width, p.height);
    rec.noise_sigma = e.sigma;
    rec.noise_source = fmt::format("estimated (low-frequency DCT fit, k = {})", e.basis_size);
  }
  CglsReport cg;
  const Eigen::VectorXd ls = solve_least_squares_cgls(*p.op, p.y, 1e-10, 2000, &cg);
  std::vector<SpcSolver> order{o.solver};
  if (o.all_solvers)
    for (SpcSolver s : {SpcSolver::kLeastSquares, SpcSolver::kL1, SpcSolver::kTv})
      if (s != o.solver) order.push_back(s);
  std::optional<Eigen::VectorXd> truth;
  if (!capture.truth_file.empty()) {
    const Image t = read_exr(capture.directory / capture.truth_file);
    if (t.width != p.width || t.height != p.height)
      throw IoError((capture.directory / capture.truth_file).string(),
                    "the truth image's size differs from the capture's image shape");
    truth =
        Eigen::Map<const Eigen::VectorXf>(t.data.data(), static_cast<Eigen::Index>(t.data.size()))
            .cast<double>();
  }
  for (SpcSolver s : order) {
    SpcSolveResult r = solve_spc(p, s, o, rec.noise_sigma, &ls);
    if (truth && truth->norm() > 0.0) r.relative_error = (r.image - *truth).norm() / truth->norm();
    rec.results.push_back(std::move(r));
  }
  return rec;
}

}  // namespace hcsl::spc
