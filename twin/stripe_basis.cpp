#include "twin/stripe_basis.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/errors.hpp"
#include "scene/voxel_transmittance.hpp"
#include "twin/aligned_rows.hpp"

namespace hcsl::twin {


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

namespace {

// tile[p][m] = sum over the entries e of pixel p of weight[e] * codes[stripe[e]][m]. Compiled
// for AVX2 and baseline x86-64; the CPU picks at run time (results are identical: the sums run
// in the same order, and FMA contraction is off by default for both).
__attribute__((target_clones("avx2", "default"))) void accumulate_block(
    const std::uint32_t* row_start, std::size_t count, const std::uint32_t* stripe,
    const double* weight, const float* by_stripe, std::size_t patterns, float* tile) {
  for (std::size_t p = 0; p < count; ++p) {
    float* __restrict sum = tile + p * patterns;
    for (std::uint32_t e = row_start[p]; e < row_start[p + 1]; ++e) {
      const float w = static_cast<float>(weight[e]);
      const float* __restrict code = by_stripe + static_cast<std::size_t>(stripe[e]) * patterns;
      for (std::size_t m = 0; m < patterns; ++m) sum[m] += code[m] * w;
    }
  }
}

// Codes transposed to stripe-major floats, so one basis entry updates all patterns in a run.
std::vector<float> codes_by_stripe(const std::vector<std::vector<std::uint8_t>>& codes,
                                   int stripes) {
  const std::size_t patterns = codes.size();
  std::vector<float> by_stripe(static_cast<std::size_t>(stripes) * patterns);
  for (std::size_t m = 0; m < patterns; ++m) {
    if (static_cast<int>(codes[m].size()) != stripes)
      throw ValueError("pattern " + std::to_string(m) + " has " + std::to_string(codes[m].size()) +
                       " stripes, the projector " + std::to_string(stripes));
    for (int s = 0; s < stripes; ++s) by_stripe[s * patterns + m] = codes[m][s];
  }
  return by_stripe;
}

}  // namespace

void StripeBasis::render_patterns(const std::vector<std::vector<std::uint8_t>>& codes, double scale,
                                  std::vector<std::vector<float>>& out) const {
  render_patterns(codes, std::vector<double>(codes.size(), scale), out);
}

void StripeBasis::render_patterns(const std::vector<std::vector<std::uint8_t>>& codes,
                                  const std::vector<double>& scale,
                                  std::vector<std::vector<float>>& out) const {
  if (scale.size() != codes.size()) throw ValueError("one scale per pattern expected");
  const std::size_t patterns = codes.size();
  std::vector<float> by_stripe = codes_by_stripe(codes, stripes);
  out.assign(patterns, std::vector<float>(pixels()));
  constexpr std::size_t kBlock = 64;  // the tile (64 x M floats) stays in L1 for the transpose
  const std::size_t blocks = (pixels() + kBlock - 1) / kBlock;
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t block) {
    // Pixel-major sums for the block (one basis entry updates all patterns in a contiguous
    // run), then written out pattern by pattern. Single precision: a superpixel adds a handful
    // of positive terms (relative error ~1e-7, below the frames' own float precision).
    const std::size_t begin = block * kBlock, end = std::min(pixels(), begin + kBlock);
    std::vector<float> tile((end - begin) * patterns, 0.0f);
    accumulate_block(&row_start[begin], end - begin, stripe.data(), weight.data(),
                     by_stripe.data(), patterns, tile.data());
    for (std::size_t m = 0; m < patterns; ++m) {
      const float scale_f = static_cast<float>(scale[m]);
      float* target = out[m].data() + begin;
      for (std::size_t p = 0; p < end - begin; ++p) target[p] = scale_f * tile[p * patterns + m];
    }
  });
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
  if (!options.scattering_scale.empty() && options.scattering_scale.size() != volume.materials.size())
    throw ValueError("scattering_scale needs one factor per material");
  for (std::size_t i = 0; i < volume.materials.size(); ++i) {
    const auto& m = volume.materials[i];
    m_density.push_back(m.density.values.data());
    m_scattering.push_back(m.material.scattering_per_mm *
                           (options.scattering_scale.empty() ? 1.0 : options.scattering_scale[i]));
    m_extinction.push_back(m.material.extinction_per_mm());
  }
}

StripeBasis build_stripe_basis(const scene::Volume& volume, int stripes,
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
