#include "optics/white_projector.hpp"

#include <filesystem>
#include <set>

#include "core/capture.hpp"
#include "core/errors.hpp"

namespace hcsl::optics {

WhiteProjector parse_white_projector(const ConfigNode& node, const std::string& base_dir,
                                     std::uint64_t default_seed) {
  WhiteProjector projector;
  projector.stripes = static_cast<int>(node.integer_in("stripes", 1, 1 << 16));
  projector.stripe_irradiance_photons_per_s_mm2 =
      node.number_in("stripe_irradiance_photons_per_s_mm2", 0.0, 1e30, 1e11);
  std::set<std::string> names;
  auto sets = node.child("pattern_sets");
  std::size_t index = 0;
  for (const auto& s : sets.elements()) {
    PatternSetSpec spec;
    spec.name = s.string("name", "white");
    if (!is_valid_set_name(spec.name))
      s.fail_key("name", "'" + spec.name +
                             "' is not a valid set name (1-64 characters of A-Z a-z 0-9 _ - .)");
    if (!names.insert(spec.name).second) s.fail_key("name", "duplicate pattern set name");
    spec.exposure_s = s.number_in("exposure_s", 0.0, 1e6, 0.01);
    if (s.has("codes_file")) {
      std::filesystem::path path = std::filesystem::path(base_dir) / s.string("codes_file");
      spec.codes = read_codes_file(path, projector.stripes);
    } else {
      int patterns = static_cast<int>(s.integer_in("patterns", 1, 1 << 20));
      double p = s.number_in("probability", 0.0, 1.0, 0.5);
      auto seed = static_cast<std::uint64_t>(
          s.integer_in("seed", 0, INT64_MAX, static_cast<std::int64_t>(default_seed + index)));
      spec.codes = bernoulli_codes(patterns, projector.stripes, p, seed);
    }
    projector.pattern_sets.push_back(std::move(spec));
    ++index;
  }
  if (projector.pattern_sets.empty()) sets.fail("needs at least one pattern set");
  return projector;
}

}  // namespace hcsl::optics
