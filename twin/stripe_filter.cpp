#include "twin/stripe_filter.hpp"

#include <algorithm>
#include <cmath>

namespace hcsl::twin {

double linear_stripe_cdf(double z, double a, double b) {
  const double A = std::max(std::abs(a), std::abs(b)), B = std::min(std::abs(a), std::abs(b));
  const double outer = 0.5 * (A + B), inner = 0.5 * (A - B);
  if (z <= -outer) return 0.0;
  if (z >= outer) return 1.0;
  // Here A > 0 (else outer = 0 and one of the returns above was taken).
  if (z <= -inner) {
    const double d = z + outer;
    return d * d / (2.0 * A * B);  // B > 0 here: -inner < -outer otherwise
  }
  if (z < inner) return (z + 0.5 * A) / A;
  const double d = outer - z;
  return 1.0 - d * d / (2.0 * A * B);
}

void box_filtered_stripes(double s0, double a, double b, int stripes,
                          std::vector<StripeShare>& out) {
  const double half = 0.5 * (std::abs(a) + std::abs(b));
  const double lo = std::floor(s0 - half), hi = std::floor(s0 + half);
  const int first = static_cast<int>(std::max(0.0, lo));
  const int last = static_cast<int>(std::min(static_cast<double>(stripes) - 1.0, hi));
  double below = linear_stripe_cdf(first - s0, a, b);
  for (int k = first; k <= last; ++k) {
    const double above = linear_stripe_cdf(k + 1.0 - s0, a, b);
    const double w = above - below;
    below = above;
    if (w > 0.0) out.push_back({k, w});
  }
}

}  // namespace hcsl::twin
