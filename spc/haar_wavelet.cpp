#include "spc/haar_wavelet.hpp"

#include <cmath>
#include <vector>

#include "core/errors.hpp"

namespace hcsl::spc {

namespace {

constexpr double kInvSqrt2 = 0.70710678118654752440;

// One forward (inverse = false) or inverse level on the top-left bh x bw block of a w-wide image.
void haar_level(Eigen::VectorXd& v, int w, int bw, int bh, bool inverse) {
  std::vector<double> tmp(static_cast<std::size_t>(std::max(bw, bh)));
  auto rows = [&] {
    for (int r = 0; r < bh; ++r) {
      double* row = v.data() + Eigen::Index{r} * w;
      const int half = bw / 2;
      if (!inverse) {
        for (int i = 0; i < half; ++i) {
          tmp[i] = (row[2 * i] + row[2 * i + 1]) * kInvSqrt2;
          tmp[half + i] = (row[2 * i] - row[2 * i + 1]) * kInvSqrt2;
        }
      } else {
        for (int i = 0; i < half; ++i) {
          tmp[2 * i] = (row[i] + row[half + i]) * kInvSqrt2;
          tmp[2 * i + 1] = (row[i] - row[half + i]) * kInvSqrt2;
        }
      }
      for (int i = 0; i < bw; ++i) row[i] = tmp[i];
    }
  };
  auto cols = [&] {
    const int half = bh / 2;
    for (int q = 0; q < bw; ++q) {
      auto at = [&](int r) -> double& { return v[Eigen::Index{r} * w + q]; };
      if (!inverse) {
        for (int i = 0; i < half; ++i) {
          tmp[i] = (at(2 * i) + at(2 * i + 1)) * kInvSqrt2;
          tmp[half + i] = (at(2 * i) - at(2 * i + 1)) * kInvSqrt2;
        }
      } else {
        for (int i = 0; i < half; ++i) {
          tmp[2 * i] = (at(i) + at(half + i)) * kInvSqrt2;
          tmp[2 * i + 1] = (at(i) - at(half + i)) * kInvSqrt2;
        }
      }
      for (int i = 0; i < bh; ++i) at(i) = tmp[i];
    }
  };
  if (!inverse) {
    rows();
    cols();
  } else {
    cols();
    rows();
  }
}

}  // namespace

HaarWavelet::HaarWavelet(int width, int height, int max_levels) : m_w(width), m_h(height) {
  if (width < 1 || height < 1) throw ValueError("HaarWavelet: empty image");
  int bw = width, bh = height;
  while (m_levels < max_levels && bw % 2 == 0 && bh % 2 == 0 && bw >= 2 && bh >= 2) {
    ++m_levels;
    bw /= 2;
    bh /= 2;
  }
}

void HaarWavelet::apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const {
  if (x.size() != pixels()) throw ValueError("HaarWavelet::apply: x has the wrong size");
  c = x;
  int bw = m_w, bh = m_h;
  for (int l = 0; l < m_levels; ++l) {
    haar_level(c, m_w, bw, bh, false);
    bw /= 2;
    bh /= 2;
  }
}

void HaarWavelet::adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  if (c.size() != pixels()) throw ValueError("HaarWavelet::adjoint: c has the wrong size");
  x = c;
  for (int l = m_levels - 1; l >= 0; --l) haar_level(x, m_w, m_w >> l, m_h >> l, true);
}

Eigen::VectorXd HaarWavelet::group_weights() const {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(pixels());
  const int bw = m_w >> m_levels, bh = m_h >> m_levels;
  for (int r = 0; r < bh; ++r)
    for (int q = 0; q < bw; ++q) w[Eigen::Index{r} * m_w + q] = 0.0;
  return w;
}

}  // namespace hcsl::spc
