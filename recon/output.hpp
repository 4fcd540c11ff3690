// The layout of a volume in the solvers' matrices: X is nx x R with column r = k * ny + j holding
// the voxel row (., j, k) along the line of sight (recon/problem.hpp); to_grid / from_grid convert
// between X and a dense voxel grid (scene/volume.hpp), values unchanged (scattering depth).
#pragma once

#include "recon/problem.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

// Column r = k * ny + j of x (nx x R) -> voxel (i, j, k).
scene::DenseGrid to_grid(const Matrix& x, int nx, int ny, int nz);
Matrix from_grid(const scene::DenseGrid& grid);

}  // namespace hcsl::recon
