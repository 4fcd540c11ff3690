#include "twin/stripe_basis.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/errors.hpp"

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

// Weights transposed to stripe-major floats, so one basis entry updates all patterns in a run.
std::vector<float> weights_by_stripe(const std::vector<std::vector<float>>& weights, int stripes) {
  const std::size_t patterns = weights.size();
  std::vector<float> by_stripe(static_cast<std::size_t>(stripes) * patterns);
  for (std::size_t m = 0; m < patterns; ++m) {
    if (static_cast<int>(weights[m].size()) != stripes)
      throw ValueError("pattern " + std::to_string(m) + " has " +
                       std::to_string(weights[m].size()) + " stripes, the projector " +
                       std::to_string(stripes));
    for (int s = 0; s < stripes; ++s) by_stripe[s * patterns + m] = weights[m][s];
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
  std::vector<std::vector<float>> weights(codes.size());
  for (std::size_t m = 0; m < codes.size(); ++m)
    weights[m].assign(codes[m].begin(), codes[m].end());
  render_weighted(weights, scale, out);
}

void StripeBasis::render_weighted(const std::vector<std::vector<float>>& weights,
                                  const std::vector<double>& scale,
                                  std::vector<std::vector<float>>& out, bool accumulate) const {
  if (scale.size() != weights.size()) throw ValueError("one scale per pattern expected");
  const std::size_t patterns = weights.size();
  std::vector<float> by_stripe = weights_by_stripe(weights, stripes);
  if (!accumulate) out.assign(patterns, std::vector<float>(pixels()));
  if (out.size() != patterns)
    throw ValueError("render_weighted: one output image per pattern expected");
  constexpr std::size_t kBlock = 64;  // the tile (64 x M floats) stays in L1 for the transpose
  const std::size_t blocks = (pixels() + kBlock - 1) / kBlock;
  tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t block) {
    // Pixel-major sums for the block (one basis entry updates all patterns in a contiguous
    // run), then written out pattern by pattern. Single precision: a superpixel adds a handful
    // of positive terms (relative error ~1e-7, below the frames' own float precision).
    const std::size_t begin = block * kBlock, end = std::min(pixels(), begin + kBlock);
    std::vector<float> tile((end - begin) * patterns, 0.0f);
    accumulate_block(&row_start[begin], end - begin, stripe.data(), weight.data(), by_stripe.data(),
                     patterns, tile.data());
    for (std::size_t m = 0; m < patterns; ++m) {
      const float scale_f = static_cast<float>(scale[m]);
      float* target = out[m].data() + begin;
      if (accumulate)
        for (std::size_t p = 0; p < end - begin; ++p) target[p] += scale_f * tile[p * patterns + m];
      else
        for (std::size_t p = 0; p < end - begin; ++p) target[p] = scale_f * tile[p * patterns + m];
    }
  });
}

}  // namespace hcsl::twin
