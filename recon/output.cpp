#include "recon/output.hpp"

namespace hcsl::recon {

scene::DenseGrid to_grid(const Matrix& x, int nx, int ny, int nz) {
  scene::DenseGrid grid({nx, ny, nz});
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        grid.at(i, j, k) = static_cast<float>(x(i, static_cast<Eigen::Index>(k) * ny + j));
  return grid;
}

Matrix from_grid(const scene::DenseGrid& grid) {
  const int nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  Matrix x(nx, static_cast<Eigen::Index>(ny) * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) x(i, static_cast<Eigen::Index>(k) * ny + j) = grid.at(i, j, k);
  return x;
}

}  // namespace hcsl::recon
