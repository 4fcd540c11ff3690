// A patterns file: what `hcsl patterns` compiles for the instrument.
//   { "projector": "../optics/thesis-projector.json", "stripes": 64, "bits": 1, "seed": 1,
//     "pattern_sets": [ { "name": "red", "patterns": 64, "probability": 0.5,
//                         "band": { "min_nm": 610 }, "exposure_s": 0.01 },
//                       { "name": "cyan", "codes_file": "codes.txt", "band": { "max_nm": 570 } } ] }
// Pattern sets are those of the scene files (optics/white_projector.hpp) plus a "band"
// (optics/spectral_selection.hpp).
#pragma once

#include <filesystem>
#include <vector>

#include "optics/projector_design.hpp"
#include "optics/spectral_selection.hpp"
#include "optics/white_projector.hpp"

namespace hcsl::optics {

struct SpectralPatternSet {
  PatternSetSpec set;
  SpectralSelection band;
};

struct PatternFile {
  std::filesystem::path projector_file;
  ProjectorDesign design;
  int stripes = 0;
  int bits = 1;
  std::vector<SpectralPatternSet> sets;
};

PatternFile load_pattern_file(const std::filesystem::path& path);

}  // namespace hcsl::optics
