#include "twin/stripe_basis.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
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

}  // namespace

void StripeBasis::render_patterns(const std::vector<std::vector<std::uint8_t>>& codes, double scale,
                                  std::vector<std::vector<float>>& out) const {
  const std::size_t patterns = codes.size();
  // Codes transposed to stripe-major doubles, so one basis entry updates all patterns in a run.
  std::vector<float> by_stripe(static_cast<std::size_t>(stripes) * patterns);
  for (std::size_t m = 0; m < patterns; ++m) {
    if (static_cast<int>(codes[m].size()) != stripes)
      throw ValueError("pattern " + std::to_string(m) + " has " + std::to_string(codes[m].size()) +
                       " stripes, the basis " + std::to_string(stripes));
    for (int s = 0; s < stripes; ++s) by_stripe[s * patterns + m] = codes[m][s];
  }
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
    const float scale_f = static_cast<float>(scale);
    for (std::size_t m = 0; m < patterns; ++m) {
      float* target = out[m].data() + begin;
      for (std::size_t p = 0; p < end - begin; ++p) target[p] = scale_f * tile[p * patterns + m];
    }
  });
}

StripeBasis build_stripe_basis(const scene::Volume& volume, int stripes,
                               const AlignedOptions& options) {
  const int nx = volume.voxels[0], ny = volume.voxels[1], nz = volume.voxels[2];
  const double h = volume.voxel_size_mm;
  if (stripes < 1) throw ValueError("the projector needs at least one stripe");

  const bool one_stripe_per_voxel = stripes == nx;
  std::vector<std::vector<std::pair<int, double>>> coverage(nx);
  for (int i = 0; i < nx; ++i) coverage[i] = stripe_coverage(i, nx, stripes);

  StripeBasis basis;
  basis.stripes = stripes;
  basis.width = ny;
  basis.height = nz;
  // Independent tasks over y (frame columns): each walks its slice down the light direction so
  // that T1 accumulates in order, and keeps its superpixels' entries locally (k-major); they are
  // then laid out in superpixel order. Results do not depend on the thread count.
  struct Column {
    std::vector<std::uint32_t> count;  // entries per superpixel row k
    std::vector<std::uint32_t> stripe;
    std::vector<double> weight;
  };
  std::vector<Column> columns(ny);
  const std::size_t materials = volume.materials.size();
  std::vector<const float*> density(materials);
  std::vector<double> scattering(materials), extinction(materials);
  for (std::size_t m = 0; m < materials; ++m) {
    density[m] = volume.materials[m].density.values.data();
    scattering[m] = volume.materials[m].material.scattering_per_mm;
    extinction[m] = volume.materials[m].material.extinction_per_mm();
  }
  // Tasks take blocks of kColumns neighbouring y, and walk them plane by plane (k outer, j
  // inner), so each task reads kColumns contiguous rows per plane instead of one row per page.
  constexpr int kColumns = 16;
  const int blocks = (ny + kColumns - 1) / kColumns;
  tbb::parallel_for(0, blocks, [&](int block) {
    const int j0 = block * kColumns, j1 = std::min(ny, j0 + kColumns);
    // Transmittance from the light to each voxel's face, per column of the block.
    std::vector<double> t1_block(static_cast<std::size_t>(nx) * (j1 - j0), 1.0);
    std::vector<double> per_stripe(stripes, 0.0);
    std::vector<int> touched;
    double last_a = 0.0, last_e = 1.0, last_q = 1.0;
    for (int j = j0; j < j1; ++j) columns[j].count.assign(nz, 0);
    for (int k = 0; k < nz; ++k)
      for (int j = j0; j < j1; ++j) {
        Column& column = columns[j];
        double* t1 = &t1_block[static_cast<std::size_t>(nx) * (j - j0)];
        const std::size_t row =
            static_cast<std::size_t>(nx) * (j + static_cast<std::size_t>(ny) * k);
        double t2 = 1.0;  // transmittance from the voxel's face to the camera
        // Blocks of 16 voxels: a bit mask of the non-empty ones (a cheap, branch-free test), then
        // only those, in increasing x. Empty voxels neither scatter nor attenuate: they change
        // neither T1, T2 nor B, and most of a thesis volume is empty space.
        for (int i0 = 0; i0 < nx; i0 += 16) {
          const int length = std::min(16, nx - i0);
          // First a vectorisable OR of the raw bits (all-zero blocks are the common case).
          std::uint32_t bits = 0;
          for (std::size_t m = 0; m < materials; ++m) {
            const float* voxels = density[m] + row + i0;
            for (int b = 0; b < length; ++b) bits |= std::bit_cast<std::uint32_t>(voxels[b]);
          }
          if ((bits & 0x7fffffffu) == 0) continue;
          unsigned mask = 0;
          for (std::size_t m = 0; m < materials; ++m) {
            const float* voxels = density[m] + row + i0;
            for (int b = 0; b < length; ++b) mask |= static_cast<unsigned>(voxels[b] != 0.0f) << b;
          }
          while (mask) {
            const int i = i0 + __builtin_ctz(mask);
            mask &= mask - 1;
            double sigma_s = 0.0, sigma_t = 0.0;
            for (std::size_t m = 0; m < materials; ++m) {
              const double rho = density[m][row + i];
              sigma_s += rho * scattering[m];
              sigma_t += rho * extinction[m];
            }
            const double a = options.attenuation ? sigma_t * h : 0.0;
            // Neighbouring voxels mostly share a density: reuse exp() when a repeats (exact).
            if (a != last_a) {
              last_a = a;
              last_e = decay_average(a);
              last_q = std::exp(-a);
            }
            const double e = last_e;
            const double w = sigma_s * h * (options.attenuation ? t1[i] * e * t2 * e : 1.0);
            if (w > 0.0 && one_stripe_per_voxel) {
              // Stripe i is voxel column i: entries arrive in increasing stripe order already.
              column.stripe.push_back(static_cast<std::uint32_t>(i));
              column.weight.push_back(w);
              ++column.count[k];
            } else if (w > 0.0)
              for (const auto& [s, f] : coverage[i]) {
                if (per_stripe[s] == 0.0) touched.push_back(s);
                per_stripe[s] += f * w;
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
        std::sort(touched.begin(), touched.end());
        for (int s : touched) {
          if (per_stripe[s] > 0.0) {
            column.stripe.push_back(static_cast<std::uint32_t>(s));
            column.weight.push_back(per_stripe[s]);
            ++column.count[k];
          }
          per_stripe[s] = 0.0;
        }
        touched.clear();
      }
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
