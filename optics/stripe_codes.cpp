#include "optics/stripe_codes.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "core/errors.hpp"
#include "core/random.hpp"

namespace hcsl::optics {

StripeCodes bernoulli_codes(int patterns, int stripes, double probability, std::uint64_t seed) {
  if (patterns < 1 || stripes < 1)
    throw ValueError("stripe codes need at least one pattern and one stripe");
  if (!(probability >= 0.0 && probability <= 1.0))
    throw ValueError("stripe probability must be in [0, 1]");
  Rng rng(seed);
  StripeCodes codes(patterns, std::vector<std::uint8_t>(stripes));
  for (auto& code : codes)
    for (auto& bit : code) bit = rng.uniform() < probability;
  return codes;
}

StripeCodes read_codes_file(const std::filesystem::path& path, int stripes) {
  std::ifstream in(path);
  if (!in) throw IoError(path.string(), "cannot open codes file");
  StripeCodes codes;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    std::vector<std::uint8_t> code;
    bool comment = false;
    for (char c : line) {
      if (c == ' ' || c == '\t' || c == '\r') continue;
      if (c == '#' && code.empty()) {
        comment = true;
        break;
      }
      if (c != '0' && c != '1')
        throw ConfigError(path.string(), line_number, "",
                          std::string("unexpected character '") + c + "' (expected 0 or 1)");
      code.push_back(c == '1');
    }
    if (comment || code.empty()) continue;
    if (static_cast<int>(code.size()) != stripes)
      throw ConfigError(path.string(), line_number, "",
                        "code has " + std::to_string(code.size()) + " entries, expected " +
                            std::to_string(stripes) + " (one per stripe)");
    codes.push_back(std::move(code));
  }
  if (codes.empty()) throw ConfigError(path.string(), 0, "", "no codes in file");
  return codes;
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

}  // namespace hcsl::optics
