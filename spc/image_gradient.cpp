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
  for (int r = 0; r < m_h; ++r)
    for (int q = 0; q < m_w; ++q) {
      const Eigen::Index i = Eigen::Index{r} * m_w + q;
      c[i] = q + 1 < m_w ? x[i + 1] - x[i] : 0.0;
      c[n + i] = r + 1 < m_h ? x[i + m_w] - x[i] : 0.0;
    }
}

void ImageGradient::adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  const Eigen::Index n = pixels();
  x.setZero(n);
  for (int r = 0; r < m_h; ++r)
    for (int q = 0; q < m_w; ++q) {
      const Eigen::Index i = Eigen::Index{r} * m_w + q;
      if (q + 1 < m_w) {
        x[i + 1] += c[i];
        x[i] -= c[i];
      }
      if (r + 1 < m_h) {
        x[i + m_w] += c[n + i];
        x[i] -= c[n + i];
      }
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
