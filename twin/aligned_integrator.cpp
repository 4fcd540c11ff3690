#include "twin/aligned_integrator.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "geometry/voxel_transmittance.hpp"

#include "core/errors.hpp"

namespace hcsl::twin {

namespace {

// Walks the voxel rows of a block of y columns plane by plane and hands each superpixel's
// per-stripe weights B(s, p) to a callback.
class AlignedRows {
 public:
  AlignedRows(const scene::Volume& volume, int stripes, const AlignedOptions& options);

  int columns() const { return m_ny; }
  int rows() const { return m_nz; }
  // Tasks take blocks of kColumns neighbouring y columns and walk them plane by plane (k outer,
  // j inner), so each task reads kColumns contiguous voxel rows per plane.
  static constexpr int kColumns = 16;
  int blocks() const { return (m_ny + kColumns - 1) / kColumns; }

  // Calls emit(j, k, stripe_ids, weights, count) for every superpixel of the block, in order of
  // increasing k then j; stripe_ids increase. Same operations in the same order for any
  // partition of the blocks over threads.
  template <typename Emit>
  void walk(int block, Emit&& emit) const;

 private:
  int m_nx, m_ny, m_nz, m_stripes;
  double m_h;
  bool m_attenuation;
  bool m_one_stripe_per_voxel;
  std::vector<std::vector<std::pair<int, double>>> m_coverage;
  std::vector<const float*> m_density;
  std::vector<double> m_scattering, m_extinction;
};

template <typename Emit>
void AlignedRows::walk(int block, Emit&& emit) const {
  const int j0 = block * kColumns, j1 = std::min(m_ny, j0 + kColumns);
  const std::size_t materials = m_density.size();
  // Transmittance from the light to each voxel's face, per column of the block.
  std::vector<double> t1_block(static_cast<std::size_t>(m_nx) * (j1 - j0), 1.0);
  std::vector<double> per_stripe(m_stripes, 0.0);
  std::vector<int> touched;
  std::vector<std::uint32_t> ids;
  std::vector<double> weights;
  double last_a = 0.0, last_e = 1.0, last_q = 1.0;
  for (int k = 0; k < m_nz; ++k)
    for (int j = j0; j < j1; ++j) {
      double* t1 = &t1_block[static_cast<std::size_t>(m_nx) * (j - j0)];
      const std::size_t row =
          static_cast<std::size_t>(m_nx) * (j + static_cast<std::size_t>(m_ny) * k);
      double t2 = 1.0;  // transmittance from the voxel's face to the camera
      ids.clear();
      weights.clear();
      // Blocks of 16 voxels: skip all-empty ones with a vectorisable OR of the raw bits, else
      // visit the non-empty voxels in increasing x. Empty voxels neither scatter nor attenuate.
      // The same row of the next plane is 64 KiB away for a 128^2 slice: ask for it early.
      if (k + 1 < m_nz)
        for (std::size_t m = 0; m < materials; ++m)
          for (int i = 0; i < m_nx; i += 16)
            __builtin_prefetch(m_density[m] + row + static_cast<std::size_t>(m_nx) * m_ny + i);
      for (int i0 = 0; i0 < m_nx; i0 += 16) {
        const int length = std::min(16, m_nx - i0);
        std::uint32_t bits = 0;
        for (std::size_t m = 0; m < materials; ++m) {
          const float* voxels = m_density[m] + row + i0;
          for (int b = 0; b < length; ++b) bits |= std::bit_cast<std::uint32_t>(voxels[b]);
        }
        if ((bits & 0x7fffffffu) == 0) continue;
        unsigned mask = 0;
        for (std::size_t m = 0; m < materials; ++m) {
          const float* voxels = m_density[m] + row + i0;
          for (int b = 0; b < length; ++b) mask |= static_cast<unsigned>(voxels[b] != 0.0f) << b;
        }
        while (mask) {
          const int i = i0 + std::countr_zero(mask);
          mask &= mask - 1;
          double sigma_s = 0.0, sigma_t = 0.0;
          for (std::size_t m = 0; m < materials; ++m) {
            const double rho = m_density[m][row + i];
            sigma_s += rho * m_scattering[m];
            sigma_t += rho * m_extinction[m];
          }
          const double a = m_attenuation ? sigma_t * m_h : 0.0;
          // Neighbouring voxels mostly share a density: reuse exp() when a repeats (exact).
          if (a != last_a) {
            last_a = a;
            last_e = geometry::decay_average(a);
            last_q = std::exp(-a);
          }
          const double e = last_e;
          // Exact weight of a piecewise-constant voxel: sigma_s h T1 E(a) T2 E(a).
          const double w = sigma_s * m_h * (m_attenuation ? t1[i] * e * t2 * e : 1.0);
          if (w > 0.0 && m_one_stripe_per_voxel) {
            ids.push_back(static_cast<std::uint32_t>(i));  // stripe i is voxel column i
            weights.push_back(w);
          } else if (w > 0.0) {
            for (const auto& [s, f] : m_coverage[i]) {
              if (per_stripe[s] == 0.0) touched.push_back(s);
              per_stripe[s] += f * w;
            }
          }
          if (a > 0.0) {
            t2 *= last_q;
            t1[i] *= last_q;
            // Flush vanishing transmittances to zero: denormals are slow and carry no light.
            if (t2 < 1e-300) t2 = 0.0;
            if (t1[i] < 1e-300) t1[i] = 0.0;
          }
        }
      }
      if (!touched.empty()) {
        std::sort(touched.begin(), touched.end());
        for (int s : touched) {
          if (per_stripe[s] > 0.0) {
            ids.push_back(static_cast<std::uint32_t>(s));
            weights.push_back(per_stripe[s]);
          }
          per_stripe[s] = 0.0;
        }
        touched.clear();
      }
      emit(j, k, ids.data(), weights.data(), ids.size());
    }
}

AlignedRows::AlignedRows(const scene::Volume& volume, int stripes, const AlignedOptions& options)
    : m_nx(volume.voxels[0]),
      m_ny(volume.voxels[1]),
      m_nz(volume.voxels[2]),
      m_stripes(stripes),
      m_h(volume.voxel_size_mm),
      m_attenuation(options.attenuation),
      m_one_stripe_per_voxel(stripes == volume.voxels[0]) {
  if (stripes < 1) throw ValueError("the projector needs at least one stripe");
  m_coverage.resize(m_nx);
  for (int i = 0; i < m_nx; ++i) m_coverage[i] = optics::stripe_coverage(i, m_nx, stripes);
  if (!options.scattering_scale.empty() &&
      options.scattering_scale.size() != volume.materials.size())
    throw ValueError("scattering_scale needs one factor per material");
  if (!options.extinction_per_mm.empty() &&
      options.extinction_per_mm.size() != volume.materials.size())
    throw ValueError("extinction_per_mm needs one coefficient per material");
  for (std::size_t i = 0; i < volume.materials.size(); ++i) {
    const auto& m = volume.materials[i];
    m_density.push_back(m.density.values.data());
    m_scattering.push_back(m.material.scattering_per_mm *
                           (options.scattering_scale.empty() ? 1.0 : options.scattering_scale[i]));
    m_extinction.push_back(options.extinction_per_mm.empty() ? m.material.extinction_per_mm()
                                                             : options.extinction_per_mm[i]);
  }
}

}  // namespace

StripeBasis build_aligned_basis(const scene::Volume& volume, int stripes,
                                const AlignedOptions& options) {
  const AlignedRows rows(volume, stripes, options);
  const int ny = rows.columns(), nz = rows.rows();
  StripeBasis basis;
  basis.stripes = stripes;
  basis.width = ny;
  basis.height = nz;
  // Each block keeps its superpixels' entries per column (k-major); they are then laid out in
  // superpixel order. Results do not depend on the thread count.
  struct Column {
    std::vector<std::uint32_t> count;  // entries per superpixel row k
    std::vector<std::uint32_t> stripe;
    std::vector<double> weight;
  };
  std::vector<Column> columns(ny);
  for (auto& c : columns) c.count.assign(nz, 0);
  tbb::parallel_for(0, rows.blocks(), [&](int block) {
    rows.walk(block, [&](int j, int k, const std::uint32_t* ids, const double* w, std::size_t n) {
      Column& column = columns[j];
      column.stripe.insert(column.stripe.end(), ids, ids + n);
      column.weight.insert(column.weight.end(), w, w + n);
      column.count[k] = static_cast<std::uint32_t>(n);
    });
  });

  basis.row_start.resize(basis.pixels() + 1);
  std::size_t total = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j) {
      basis.row_start[static_cast<std::size_t>(k) * ny + j] = static_cast<std::uint32_t>(total);
      total += columns[j].count[k];
    }
  if (total > UINT32_MAX) throw ValueError("stripe basis too large (more than 2^32 entries)");
  basis.row_start[basis.pixels()] = static_cast<std::uint32_t>(total);
  basis.stripe.resize(total);
  basis.weight.resize(total);
  tbb::parallel_for(0, ny, [&](int j) {
    std::size_t from = 0;
    for (int k = 0; k < nz; ++k) {
      std::size_t to = basis.row_start[static_cast<std::size_t>(k) * ny + j];
      for (std::uint32_t e = 0; e < columns[j].count[k]; ++e, ++from) {
        basis.stripe[to + e] = columns[j].stripe[from];
        basis.weight[to + e] = columns[j].weight[from];
      }
    }
  });
  return basis;
}

}  // namespace hcsl::twin
