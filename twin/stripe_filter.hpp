// Footprint-filtered stripes: the exact share of each projector stripe over a square
// sub-footprint on which the stripe coordinate is linear.
//
// A sub-pixel sample stands for a square of the superpixel's footprint, parametrised by
// (x, y) in [-1/2, 1/2]^2 (uniform). Where the sample's ray meets an opaque surface the stripe
// coordinate is linearised over the square (twin/ray_march.hpp: the two offset rays meet the
// hit's tangent plane),
//   s(x, y) = s0 + a x + b y      (a, b: the change of s across the square's two sides, stripes),
// so s - s0 = X + Y with X ~ U[-A/2, A/2], Y ~ U[-B/2, B/2], A = max(|a|, |b|), B = min(|a|, |b|):
// its density is the trapezoid of the two uniforms' convolution, and its CDF F(z) is
//   0                                 z <= -(A + B)/2
//   (z + (A + B)/2)^2 / (2 A B)       -(A + B)/2 < z <= -(A - B)/2
//   (z + A/2) / A                     -(A - B)/2 < z <= (A - B)/2
//   1 - ((A + B)/2 - z)^2 / (2 A B)   (A - B)/2 < z < (A + B)/2
//   1                                 z >= (A + B)/2
// (B = 0: the uniform's ramp; A = B = 0: the step at 0, i.e. the point lookup floor(s0)).
// Stripe k covers [k, k + 1): its share of the square is w_k = F(k + 1 - s0) - F(k - s0), and
// the shares over all k sum to 1 (the square is covered once). Only stripes 0 <= k < N exist:
// the shares beyond them are unlit (dropped).
#pragma once

#include <string>
#include <vector>

namespace hcsl::twin {

// The CDF F(z) above of s - s0 (a, b in stripes, any sign).
double linear_stripe_cdf(double z, double a, double b);

struct StripeShare {
  int stripe;
  double weight;  // in (0, 1]
};

// Appends to `out` every stripe k in [0, stripes) with a positive share of the square, in
// increasing k: w_k = F(k + 1 - s0) - F(k - s0).
void box_filtered_stripes(double s0, double a, double b, int stripes,
                          std::vector<StripeShare>& out);

}  // namespace hcsl::twin
