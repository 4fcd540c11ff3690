#include "spc/cdf97_wavelet.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.hpp"
#include "core/random.hpp"

namespace hcsl::spc {

namespace {

constexpr double kAlpha = -1.586134342059924;
constexpr double kBeta = -0.052980118572961;
constexpr double kGamma = 0.882911075530934;
constexpr double kDelta = 0.443506852043971;
constexpr double kZeta = 1.149604398860241;

enum class Direction { kAnalysis, kTranspose, kSynthesis };

// target_i += c (source_i + source_{i+1}) with source_m -> source_{m-1} (predict, "next"), or
// target_i += c (source_{i-1} + source_i) with source_{-1} -> source_0 (update, "previous").
void lift(std::vector<double>& target, const std::vector<double>& source, double c, bool next) {
  const std::size_t m = target.size();
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = next ? std::min(i + 1, m - 1) : (i == 0 ? 0 : i - 1);
    target[i] += c * (source[i] + source[j]);
  }
}

// The transpose of lift(target, source, c, next): source += c E^T target.
void lift_transposed(std::vector<double>& source, const std::vector<double>& target, double c,
                     bool next) {
  const std::size_t m = target.size();
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t j = next ? std::min(i + 1, m - 1) : (i == 0 ? 0 : i - 1);
    source[i] += c * target[i];
    source[j] += c * target[i];
  }
}

// One 1-D level on the line v[0], v[stride], .., v[(n - 1) stride], n even.
void line_level(double* v, std::ptrdiff_t stride, int n, Direction dir, std::vector<double>& s,
                std::vector<double>& d) {
  const int m = n / 2;
  s.resize(static_cast<std::size_t>(m));
  d.resize(static_cast<std::size_t>(m));
  auto at = [&](int k) -> double& { return v[k * stride]; };
  if (dir == Direction::kAnalysis) {
    for (int i = 0; i < m; ++i) {
      s[i] = at(2 * i);
      d[i] = at(2 * i + 1);
    }
    lift(d, s, kAlpha, true);
    lift(s, d, kBeta, false);
    lift(d, s, kGamma, true);
    lift(s, d, kDelta, false);
    for (int i = 0; i < m; ++i) {
      at(i) = s[i] * kZeta;
      at(m + i) = d[i] / kZeta;
    }
    return;
  }
  for (int i = 0; i < m; ++i) {
    s[i] = at(i);
    d[i] = at(m + i);
  }
  if (dir == Direction::kTranspose) {
    for (int i = 0; i < m; ++i) {
      s[i] *= kZeta;
      d[i] /= kZeta;
    }
    lift_transposed(d, s, kDelta, false);
    lift_transposed(s, d, kGamma, true);
    lift_transposed(d, s, kBeta, false);
    lift_transposed(s, d, kAlpha, true);
  } else {
    for (int i = 0; i < m; ++i) {
      s[i] /= kZeta;
      d[i] *= kZeta;
    }
    lift(s, d, -kDelta, false);
    lift(d, s, -kGamma, true);
    lift(s, d, -kBeta, false);
    lift(d, s, -kAlpha, true);
  }
  for (int i = 0; i < m; ++i) {
    at(2 * i) = s[i];
    at(2 * i + 1) = d[i];
  }
}

// One 2-D level on the top-left bh x bw block of a w-wide image: analysis rows then columns;
// its transpose and inverse columns then rows.
void block_level(Eigen::VectorXd& v, int w, int bw, int bh, Direction dir) {
  std::vector<double> s, d;
  auto rows = [&] {
    for (int r = 0; r < bh; ++r) line_level(v.data() + Eigen::Index{r} * w, 1, bw, dir, s, d);
  };
  auto cols = [&] {
    for (int q = 0; q < bw; ++q) line_level(v.data() + q, w, bh, dir, s, d);
  };
  if (dir == Direction::kAnalysis) {
    rows();
    cols();
  } else {
    cols();
    rows();
  }
}

}  // namespace

Cdf97Wavelet::Cdf97Wavelet(int width, int height, int max_levels) : m_w(width), m_h(height) {
  if (width < 1 || height < 1) throw ValueError("Cdf97Wavelet: empty image");
  int bw = width, bh = height;
  while (m_levels < max_levels && bw % 2 == 0 && bh % 2 == 0 &&
         (m_levels == 0 || (bw >= 8 && bh >= 8))) {
    ++m_levels;
    bw /= 2;
    bh /= 2;
  }
  // ||W||_2 by power iteration on W^T W (a lower estimate that converges from below; the 2 %
  // margin covers what 60 iterations leave)
  Rng rng(97);
  Eigen::VectorXd x(pixels()), c;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = rng.uniform(-1.0, 1.0);
  double sigma2 = 0.0;
  for (int it = 0; it < 60; ++it) {
    x /= x.norm();
    apply(x, c);
    adjoint(c, x);
    sigma2 = x.norm();
  }
  m_norm_bound = 1.02 * std::sqrt(std::max(sigma2, 1e-300));
}

void Cdf97Wavelet::apply(const Eigen::VectorXd& x, Eigen::VectorXd& c) const {
  if (x.size() != pixels()) throw ValueError("Cdf97Wavelet::apply: x has the wrong size");
  c = x;
  for (int l = 0; l < m_levels; ++l) block_level(c, m_w, m_w >> l, m_h >> l, Direction::kAnalysis);
}

void Cdf97Wavelet::adjoint(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  if (c.size() != pixels()) throw ValueError("Cdf97Wavelet::adjoint: c has the wrong size");
  x = c;
  for (int l = m_levels - 1; l >= 0; --l)
    block_level(x, m_w, m_w >> l, m_h >> l, Direction::kTranspose);
}

void Cdf97Wavelet::inverse(const Eigen::VectorXd& c, Eigen::VectorXd& x) const {
  if (c.size() != pixels()) throw ValueError("Cdf97Wavelet::inverse: c has the wrong size");
  x = c;
  for (int l = m_levels - 1; l >= 0; --l)
    block_level(x, m_w, m_w >> l, m_h >> l, Direction::kSynthesis);
}

Eigen::VectorXd Cdf97Wavelet::group_weights() const {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(pixels());
  const int bw = m_w >> m_levels, bh = m_h >> m_levels;
  for (int r = 0; r < bh; ++r)
    for (int q = 0; q < bw; ++q) w[Eigen::Index{r} * m_w + q] = 0.0;
  return w;
}

}  // namespace hcsl::spc
