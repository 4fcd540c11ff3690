// Binary stripe codes: M patterns of N stripes, each entry 0 (stripe dark) or 1 (stripe lit).
// Generated as i.i.d. Bernoulli(p) from a seed (Gu et al. 2008: p = 0.5), or read from a file so
// that the codes a real acquisition used can be simulated and reconstructed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <utility>
#include <vector>

namespace hcsl::optics {

using StripeCodes = std::vector<std::vector<std::uint8_t>>;  // [pattern][stripe]

// Entry j of pattern i is u < p, u = Rng(seed).uniform() of draw i * stripes + j (one stream,
// row by row; core/random.hpp): reproducible for a given seed on every platform.
StripeCodes bernoulli_codes(int patterns, int stripes, double probability, std::uint64_t seed);

// A codes file is text: one pattern per line as a string of 0/1 characters (spaces ignored);
// blank lines and lines starting with '#' are skipped. Every line must have `stripes` entries.
// Throws ConfigError naming the file and line.
StripeCodes read_codes_file(const std::filesystem::path& path, int stripes);

// Stripe geometry: N equal stripes across the nx voxels of the stripe axis. Returns the
// (stripe, fraction) pairs of voxel `voxel`: the fraction of the voxel that each stripe covers
// (they sum to 1). Exact for any N, nx.
std::vector<std::pair<int, double>> stripe_coverage(int voxel, int voxels, int stripes);

}  // namespace hcsl::optics
