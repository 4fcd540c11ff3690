// The in-voxel decay of geometry/voxel_transmittance.hpp: the box average E_box of
// exp(-sigma_t s(p)) over a cube against the closed form along an axis, E(a) = (1 - e^-a) / a,
// and against a brute-force midpoint sum over the cube for oblique directions (an independent
// method: s(p) computed per point), with the mean depth sqrt(2) h / 3 at 45 deg in a face plane
// that the central chord (0.71 h) overstates.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "geometry/voxel_transmittance.hpp"

using namespace hcsl;
using geometry::Vec3;

namespace {

// (1 / N^3) sum over the cube's N^3 cell centres of exp(-sigma s(p)), s(p) the distance along
// the unit direction |d| (componentwise) from p to the faces x_i = h it leaves by.
double brute_force(double sigma, double h, Vec3 d, int n) {
  d = glm::normalize(Vec3(std::abs(d.x), std::abs(d.y), std::abs(d.z)));
  double sum = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        const double p[3] = {(a + 0.5) * h / n, (b + 0.5) * h / n, (c + 0.5) * h / n};
        const double u[3] = {d.x, d.y, d.z};
        double s = INFINITY;
        for (int i = 0; i < 3; ++i)
          if (u[i] > 0.0) s = std::min(s, (h - p[i]) / u[i]);
        sum += std::exp(-sigma * s);
      }
  return sum / (static_cast<double>(n) * n * n);
}

}  // namespace

TEST_CASE("geometry: the box-average in-voxel decay is E(a) along an axis") {
  for (const double a : {1e-9, 1e-3, 0.3, 2.0, 20.0})
    for (const Vec3 d : {Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, 3)}) {
      CAPTURE(a);
      CHECK(geometry::box_decay_average(a / 0.5, 0.5, d) ==
            doctest::Approx(geometry::decay_average(a)).epsilon(1e-12));
    }
  CHECK(geometry::box_decay_average(0.0, 1.0, Vec3(1, 1, 0)) == 1.0);
}

TEST_CASE("geometry: the box-average in-voxel decay of oblique light against a brute-force sum") {
  const double h = 1.0;
  for (const Vec3 d : {Vec3(1, 1, 0), Vec3(1, 1, 1), Vec3(0.3, -0.8, 0.52)})
    for (const double sigma : {0.35, 1.0, 4.0}) {
      const double fast = geometry::box_decay_average(sigma, h, d);
      const double slow = brute_force(sigma, h, d, 160);
      CAPTURE(sigma);
      CHECK(std::abs(fast - slow) <= 2e-4 * slow);
    }
  // 45 deg in a face plane: the mean depth is sqrt(2) h / 3 = 0.471 h (small sigma:
  // E = 1 - sigma mean + ...), where the central chord sqrt(2) h gives E(sigma sqrt(2) h) with
  // the mean sqrt(2) h / 2 = 0.707 h.
  const double sigma = 1e-4;
  const double mean_depth = (1.0 - geometry::box_decay_average(sigma, h, Vec3(1, 1, 0))) / sigma;
  MESSAGE("mean in-voxel depth at 45 deg: " << mean_depth << " h (central chord "
                                            << std::sqrt(2.0) / 2.0 << " h)");
  CHECK(mean_depth == doctest::Approx(std::sqrt(2.0) / 3.0).epsilon(1e-4));
  CHECK(geometry::box_decay_average(0.35, h, Vec3(1, 1, 0)) >
        geometry::decay_average(0.35 * std::sqrt(2.0)));
  // Extremes stay finite and inside [exp(-sigma s_max), 1].
  const double dense = geometry::box_decay_average(1e6, h, Vec3(1, 2, 3));
  CHECK(std::isfinite(dense));
  CHECK(dense > 0.0);
  CHECK(dense <= 1.0);
}
