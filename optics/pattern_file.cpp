#include "optics/pattern_file.hpp"

#include "core/config.hpp"

namespace hcsl::optics {

PatternFile load_pattern_file(const std::filesystem::path& path) {
  ConfigNode root = ConfigNode::load_file(path);
  const std::string base = path.parent_path().string();
  PatternFile file;
  file.projector_file = path.parent_path() / root.string("projector");
  file.bits = static_cast<int>(root.integer_in("bits", 1, 8, 1));
  if (file.bits != 1 && file.bits != 8) root.fail_key("bits", "expected 1 (binary frames) or 8");
  auto seed = static_cast<std::uint64_t>(root.integer_in("seed", 0, INT64_MAX, 1));
  WhiteProjector sets = parse_white_projector(root, base, seed);
  file.stripes = sets.stripes;
  auto elements = root.child("pattern_sets").elements();
  for (std::size_t i = 0; i < sets.pattern_sets.size(); ++i) {
    SpectralPatternSet s;
    s.set = std::move(sets.pattern_sets[i]);
    s.band = parse_spectral_selection(elements[i], "band", base);
    if (file.bits == 1 && !s.band.binary())
      elements[i].fail_key("band", "an arbitrary spectrum needs \"bits\": 8");
    file.sets.push_back(std::move(s));
  }
  root.reject_unknown_keys();
  file.design = load_projector_file(file.projector_file);
  return file;
}

}  // namespace hcsl::optics
