#include "optics/pattern_file.hpp"

#include <fmt/format.h>

#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl::optics {

PatternFile load_pattern_file(const std::filesystem::path& path) {
  ConfigNode root = ConfigNode::load_file(path);
  const std::string base = path.parent_path().string();
  PatternFile file;
  file.path = path;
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

std::vector<std::unique_ptr<PatternCompiler>> make_pattern_compilers(const PatternFile& file,
                                                                     const ProjectorModel& model) {
  std::vector<std::unique_ptr<PatternCompiler>> compilers;
  for (std::size_t i = 0; i < file.sets.size(); ++i) {
    const SpectralPatternSet& s = file.sets[i];
    compilers.push_back(std::make_unique<PatternCompiler>(model, s.band, file.bits));
    if (!compilers.back()->passes_light()) {
      const auto [lo, hi] = dmd_first_order_span_nm(model);
      throw ValueError(fmt::format(
          "{}: pattern_sets[{}] '{}': band {} passes no mirror: the DMD receives {:.1f}-{:.1f} nm "
          "(first order), so every frame of the set would be black",
          file.path.string(), i, s.set.name, s.band.describe(), lo, hi));
    }
  }
  return compilers;
}

}  // namespace hcsl::optics
