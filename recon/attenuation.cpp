#include "recon/attenuation.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "geometry/voxel_transmittance.hpp"

namespace hcsl::recon {

using geometry::decay_average;

Matrix attenuation_factors(const Matrix& x, int nx, int ny, int nz, double ratio) {
  Matrix t(nx, static_cast<Eigen::Index>(ny) * nz);
  // Columns j independent: walk z (the light direction) in order, x (towards the camera) inside.
  tbb::parallel_for(0, ny, [&](int j) {
    std::vector<double> t1(nx, 1.0);
    for (int k = 0; k < nz; ++k) {
      const Eigen::Index r = static_cast<Eigen::Index>(k) * ny + j;
      double t2 = 1.0;
      for (int i = 0; i < nx; ++i) {
        double a = std::max(0.0, x(i, r)) * ratio;
        double e = decay_average(a), q = std::exp(-a);
        t(i, r) = std::max(1e-12, t1[i] * e * t2 * e);
        t2 *= q;
        t1[i] *= q;
      }
    }
  });
  return t;
}

Matrix correct_attenuation(const AlignedProblem& problem, const Matrix& first,
                           const std::function<Matrix(const Matrix* weights)>& solve,
                           bool weights_matter, const AttenuationOptions& options,
                           AttenuationReport* report) {
  Matrix attenuated = first;  // x' of the first pass (t = 1)
  Matrix x = attenuated;
  AttenuationReport local;
  for (int it = 1; it <= options.max_iterations; ++it) {
    Matrix t = attenuation_factors(x, problem.nx, problem.ny, problem.nz,
                                   options.extinction_per_scattering);
    // Re-solve with weights 1/t for the first options.weighted_solves iterations, then reuse x'.
    if (weights_matter && local.solves < options.weighted_solves) {
      Matrix weights = t.cwiseInverse();
      attenuated = solve(&weights);
      ++local.solves;
    }
    Matrix next = attenuated.cwiseQuotient(t);
    double change = (next - x).norm() / std::max(next.norm(), 1e-300);
    x = std::move(next);
    local.iterations = it;
    local.relative_change.push_back(change);
    if (change <= options.tolerance) {
      local.converged = true;
      break;
    }
  }
  if (report) *report = local;
  return x;
}

}  // namespace hcsl::recon
