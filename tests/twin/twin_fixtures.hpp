// Small helpers the twin tests share: a one-material volume and the all-lit image of a basis.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "scene/volume.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::test {

// An n[0] x n[1] x n[2] volume of h mm voxels with one material ("medium", sigma_s, sigma_a
// per mm at unit density) and zero density everywhere.
inline scene::Volume make_volume(std::array<int, 3> n, double h, double sigma_s, double sigma_a) {
  scene::Volume v;
  v.voxels = n;
  v.voxel_size_mm = h;
  scene::MaterialGrid m;
  m.material = {"medium", sigma_s, sigma_a};
  m.density = scene::DenseGrid(n, 0.0f);
  v.materials.push_back(std::move(m));
  return v;
}

// Per-superpixel sums over all stripes (every stripe lit).
inline std::vector<double> all_lit(const twin::StripeBasis& b) {
  std::vector<double> out(b.pixels(), 0.0);
  for (std::size_t p = 0; p < b.pixels(); ++p)
    for (std::uint32_t e = b.row_start[p]; e < b.row_start[p + 1]; ++e) out[p] += b.weight[e];
  return out;
}

}  // namespace hcsl::test
