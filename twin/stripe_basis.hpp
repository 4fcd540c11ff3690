// The per-stripe basis of a simulation: B(s, p), the scattering depth superpixel p sees per
// unit irradiance of stripe s (weighted by the light's and the view's transmittance). Every
// integrator produces one; a pattern's image is then sum_s code_s B(s, p).
// B is stored sparse per superpixel (rows of thesis scenes hold a few non-zeros), so a pattern
// costs O(non-zeros), not O(N x pixels).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "optics/stripe_codes.hpp"

namespace hcsl::twin {

class StripeBasis {
 public:
  int stripes = 0;
  int width = 0;   // superpixel columns (aligned: ny)
  int height = 0;  // superpixel rows (aligned: nz)
  // CSR over superpixels p = row * width + col.
  std::vector<std::uint32_t> row_start;  // size pixels + 1
  std::vector<std::uint32_t> stripe;
  std::vector<double> weight;  // scattering depth seen per unit stripe irradiance

  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
  std::size_t nonzeros() const { return weight.size(); }
  // out[p] = sum_s radiance[s] * B(s, p), for any per-stripe relative radiance (codes as 0/1).
  void render(const std::vector<double>& stripe_radiance, std::vector<double>& out) const;
  // Every pattern at once: out[m][p] = scale * sum_s codes[m][s] B(s, p). Vectorised across
  // patterns, parallel over fixed blocks of superpixels (deterministic for any thread count).
  void render_patterns(const std::vector<std::vector<std::uint8_t>>& codes, double scale,
                       std::vector<std::vector<float>>& out) const;
  // The same with one scale per pattern (out[m] is multiplied by scale[m]).
  void render_patterns(const std::vector<std::vector<std::uint8_t>>& codes,
                       const std::vector<double>& scale,
                       std::vector<std::vector<float>>& out) const;
  // Any per-stripe weights: out[m][p] (+)= scale[m] * sum_s weights[m][s] B(s, p) (a code times
  // each stripe's relative irradiance and material factor). With accumulate, out must already
  // hold weights.size() images of pixels() values and the result is added to them.
  void render_weighted(const std::vector<std::vector<float>>& weights,
                       const std::vector<double>& scale, std::vector<std::vector<float>>& out,
                       bool accumulate = false) const;
};

}  // namespace hcsl::twin
