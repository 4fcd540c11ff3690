#include "twin/stripe_basis.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/errors.hpp"

namespace hcsl::twin {

double decay_average(double a) {
  if (a < 1e-8) return 1.0 - 0.5 * a;  // series; exact to double precision here
  return -std::expm1(-a) / a;
}

std::vector<std::pair<int, double>> stripe_coverage(int voxel, int voxels, int stripes) {
  // Voxel `voxel` spans [voxel, voxel + 1] * (stripes / voxels) in stripe units.
  std::vector<std::pair<int, double>> out;
  const double scale = static_cast<double>(stripes) / voxels;
  const double lo = voxel * scale, hi = (voxel + 1) * scale;
  for (int s = static_cast<int>(std::floor(lo)); s < stripes && s < hi; ++s) {
    double overlap = std::min(hi, s + 1.0) - std::max(lo, static_cast<double>(s));
    if (overlap > 1e-12) out.emplace_back(s, overlap / scale);
  }
  return out;
}

void StripeBasis::render(const std::vector<double>& stripe_radiance,
                         std::vector<double>& out) const {
  if (static_cast<int>(stripe_radiance.size()) != stripes)
    throw ValueError("pattern has " + std::to_string(stripe_radiance.size()) +
                     " stripes, the basis " + std::to_string(stripes));
  out.assign(pixels(), 0.0);
  for (std::size_t p = 0; p < pixels(); ++p) {
    double sum = 0.0;
    for (std::uint32_t e = row_start[p]; e < row_start[p + 1]; ++e)
      sum += stripe_radiance[stripe[e]] * weight[e];
    out[p] = sum;
  }
}

StripeBasis build_stripe_basis(const scene::Volume& volume, int stripes,
                               const AlignedOptions& options) {
  const int nx = volume.voxels[0], ny = volume.voxels[1], nz = volume.voxels[2];
  const double h = volume.voxel_size_mm;
  if (stripes < 1) throw ValueError("the projector needs at least one stripe");

  std::vector<std::vector<std::pair<int, double>>> coverage(nx);
  for (int i = 0; i < nx; ++i) coverage[i] = stripe_coverage(i, nx, stripes);

  StripeBasis basis;
  basis.stripes = stripes;
  basis.width = ny;
  basis.height = nz;
  // Per-superpixel entries, filled by independent tasks over y (columns): each task walks its
  // slice down the light direction, so T1 accumulates in order; results do not depend on the
  // thread count.
  std::vector<std::vector<std::pair<std::uint32_t, double>>> entries(basis.pixels());
  tbb::parallel_for(0, ny, [&](int j) {
    std::vector<double> t1(nx, 1.0);       // transmittance from the light to the voxel's face
    std::vector<double> sigma_s(nx), sigma_t(nx);
    std::vector<double> per_stripe(stripes, 0.0);
    std::vector<int> touched;
    for (int k = 0; k < nz; ++k) {
      bool any = false;
      for (int i = 0; i < nx; ++i) {
        double s = 0.0, t = 0.0;
        for (const auto& m : volume.materials) {
          double rho = m.density.at(i, j, k);
          s += rho * m.material.scattering_per_mm;
          t += rho * m.material.extinction_per_mm();
        }
        sigma_s[i] = s;
        sigma_t[i] = t;
        any |= (t > 0.0 || s > 0.0);
      }
      if (!any) continue;  // empty row: no light lost, nothing scattered
      double t2 = 1.0;     // transmittance from the voxel's face to the camera
      for (int i = 0; i < nx; ++i) {
        double a = options.attenuation ? sigma_t[i] * h : 0.0;
        double e = decay_average(a);
        double w = sigma_s[i] * h * (options.attenuation ? t1[i] * e * t2 * e : 1.0);
        if (w > 0.0)
          for (const auto& [s, f] : coverage[i]) {
            if (per_stripe[s] == 0.0) touched.push_back(s);
            per_stripe[s] += f * w;
          }
        if (options.attenuation && a > 0.0) {
          double q = std::exp(-a);
          t2 *= q;
          t1[i] *= q;
          // Flush vanishing transmittances to zero: denormals are slow and carry no light.
          if (t2 < 1e-300) t2 = 0.0;
          if (t1[i] < 1e-300) t1[i] = 0.0;
        }
      }
      std::sort(touched.begin(), touched.end());
      auto& list = entries[static_cast<std::size_t>(k) * ny + j];
      for (int s : touched) {
        if (per_stripe[s] > 0.0) list.emplace_back(static_cast<std::uint32_t>(s), per_stripe[s]);
        per_stripe[s] = 0.0;
      }
      touched.clear();
    }
  });

  basis.row_start.resize(basis.pixels() + 1);
  std::size_t total = 0;
  for (std::size_t p = 0; p < basis.pixels(); ++p) {
    basis.row_start[p] = static_cast<std::uint32_t>(total);
    total += entries[p].size();
  }
  basis.row_start[basis.pixels()] = static_cast<std::uint32_t>(total);
  basis.stripe.reserve(total);
  basis.weight.reserve(total);
  for (auto& list : entries) {
    for (const auto& [s, w] : list) {
      basis.stripe.push_back(s);
      basis.weight.push_back(w);
    }
    std::vector<std::pair<std::uint32_t, double>>().swap(list);
  }
  return basis;
}

}  // namespace hcsl::twin
