#include "spc/image_gradient.hpp"

#include <cmath>

#include "core/errors.hpp"

namespace hcsl::spc {

ImageGradient::ImageGradient(int width, int height) : m_w(width), m_h(height) {
  if (width < 1 || height < 1) throw ValueError("ImageGradient: empty image");
}

void ImageGradient::apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const {
  const Eigen::Index n = pixels();
  c.resize(2 * n);
  const double* __restrict xs = x.data();
  double* __restrict dx = c.data();
  double* __restrict dy = c.data() + n;
  // branch-free inner loops (they vectorise): the last column's dx and the last row's dy are 0
  for (int r = 0; r < m_h; ++r) {
    const Eigen::Index o = Eigen::Index{r} * m_w;
    for (int q = 0; q + 1 < m_w; ++q) dx[o + q] = xs[o + q + 1] - xs[o + q];
    dx[o + m_w - 1] = 0.0;
    if (r + 1 < m_h)
      for (int q = 0; q < m_w; ++q) dy[o + q] = xs[o + m_w + q] - xs[o + q];
    else
      for (int q = 0; q < m_w; ++q) dy[o + q] = 0.0;
  }
}

void ImageGradient::adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  const Eigen::Index n = pixels();
  x.resize(n);
  const double* __restrict dx = c.data();
  const double* __restrict dy = c.data() + n;
  double* __restrict xs = x.data();
  // x_i = dx_{i-1} - dx_i + dy_{i-w} - dy_i, each term present where its difference exists
  for (int r = 0; r < m_h; ++r) {
    const Eigen::Index o = Eigen::Index{r} * m_w;
    if (m_w == 1) {
      xs[o] = 0.0;
    } else {
      xs[o] = -dx[o];
      for (int q = 1; q + 1 < m_w; ++q) xs[o + q] = dx[o + q - 1] - dx[o + q];
      xs[o + m_w - 1] = dx[o + m_w - 2];
    }
    if (r + 1 < m_h)
      for (int q = 0; q < m_w; ++q) xs[o + q] -= dy[o + q];
    if (r > 0)
      for (int q = 0; q < m_w; ++q) xs[o + q] += dy[o - m_w + q];
  }
}

double total_variation(const Eigen::VectorXd& x, int width, int height) {
  ImageGradient d(width, height);
  Eigen::VectorXd c;
  d.apply(x, c);
  const Eigen::Index n = d.pixels();
  double tv = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) tv += std::hypot(c[i], c[n + i]);
  return tv;
}

}  // namespace hcsl::spc
