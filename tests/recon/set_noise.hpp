// Test support for the noisy unmixing tests: Gaussian noise added to simulated frames at a
// per-set SNR, and the joint noise radius that goes with it.
//   sigma_j = rms(frames of set j) 10^(-snr_db / 20)   (DN, one value per pattern set)
//   epsilon = sqrt(sum_j M_j d_j^2),  d_j = sigma_j / binning / dn_per_unit_scattering_depth_j
// (per voxel row, in scattering-depth units: recon/unmixing.hpp's noise bound).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "twin/simulate.hpp"

namespace hcsl::test {

// Adds N(0, sigma_j^2) to every pixel of set j's frames (Rng(seed, j)); returns sigma per set,
// all 0 (frames untouched) when snr_db is not finite.
inline std::vector<double> add_set_noise(twin::SimulatedFrames& frames, double snr_db,
                                         std::uint64_t seed) {
  std::vector<double> sigma(frames.capture.pattern_sets.size(), 0.0);
  if (!std::isfinite(snr_db)) return sigma;
  for (std::size_t j = 0; j < frames.capture.pattern_sets.size(); ++j) {
    const std::string& name = frames.capture.pattern_sets[j].name;
    double sum2 = 0.0, n = 0.0;
    for (std::size_t f = 0; f < frames.frames.size(); ++f)
      if (frames.capture.frames[f].set == name)
        for (float v : frames.frames[f].data) sum2 += double{v} * v, n += 1.0;
    sigma[j] = std::sqrt(sum2 / n) * std::pow(10.0, -snr_db / 20.0);
    Rng rng(seed, j);
    for (std::size_t f = 0; f < frames.frames.size(); ++f)
      if (frames.capture.frames[f].set == name)
        for (float& v : frames.frames[f].data) v += static_cast<float>(sigma[j] * rng.normal());
  }
  return sigma;
}

// The joint noise radius epsilon above, over every pattern set of the capture.
inline double unmixing_epsilon(const Capture& c, const std::vector<double>& sigma) {
  double variance = 0.0;
  for (std::size_t j = 0; j < c.pattern_sets.size(); ++j) {
    const double d = sigma[j] / c.geometry.binning / c.pattern_sets[j].dn_per_unit_scattering_depth;
    variance += static_cast<double>(c.pattern_sets[j].codes.size()) * d * d;
  }
  return std::sqrt(variance);
}

}  // namespace hcsl::test
