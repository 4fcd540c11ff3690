// Light in a homogeneous (piecewise-constant) voxel of optical depth a = sigma_t h: the average
// of exp(-sigma_t s) over the voxel's extent, E(a) = (1 - exp(-a)) / a. Shared by the twin's
// aligned integrator and the reconstruction's attenuation correction (docs/twin.md).
#pragma once

#include <cmath>

namespace hcsl::geometry {

// Stable for a -> 0 (E -> 1, series below 1e-8) and finite for any a >= 0.
inline double decay_average(double a) {
  if (a < 1e-8) return 1.0 - 0.5 * a;
  return -std::expm1(-a) / a;
}

}  // namespace hcsl::geometry
