#include "spc/noise_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include <Eigen/QR>

#include "spc/dct_2d.hpp"

namespace hcsl::spc {

NoiseEstimate estimate_reading_noise(const recon::MeasurementOperator& a, const Eigen::VectorXd& y,
                                     int width, int height) {
  NoiseEstimate e;
  const Eigen::Index m = y.size();
  const int k = static_cast<int>(
      std::min<Eigen::Index>({m / 4, Eigen::Index{256}, Eigen::Index{width} * height}));
  e.basis_size = k;
  if (k < 1 || m - k < 1) return e;
  std::vector<std::tuple<int, int, int>> freq;  // (u^2 + v^2, v, u)
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) freq.emplace_back(u * u + v * v, v, u);
  std::partial_sort(freq.begin(), freq.begin() + k, freq.end());
  const Eigen::MatrixXd dw = dct2_matrix(width), dh = dct2_matrix(height);
  Eigen::MatrixXd b(m, k);
  Eigen::VectorXd img(Eigen::Index{width} * height), col;
  for (int i = 0; i < k; ++i) {
    const auto [f, v, u] = freq[static_cast<std::size_t>(i)];
    (void)f;
    for (int r = 0; r < height; ++r)
      for (int q = 0; q < width; ++q) img[Eigen::Index{r} * width + q] = dh(v, r) * dw(u, q);
    a.apply(img, col);
    b.col(i) = col;
  }
  const Eigen::VectorXd coef = b.colPivHouseholderQr().solve(y);
  e.sigma = std::sqrt((y - b * coef).squaredNorm() / static_cast<double>(m - k));
  return e;
}

}  // namespace hcsl::spc
