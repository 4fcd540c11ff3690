// A patterns file: what `hcsl patterns` compiles for the instrument.
//   { "projector": "../optics/thesis-projector.json", "stripes": 64, "bits": 1, "seed": 1,
//     "pattern_sets": [ { "name": "red", "patterns": 64, "probability": 0.5,
//                         "band": { "min_nm": 610 }, "exposure_s": 0.01 },
//                       { "name": "cyan", "codes_file": "codes.txt", "band": { "max_nm": 570 } } ]
//                       }
// Pattern sets are those of the scene files (optics/white_projector.hpp) plus a "band"
// (optics/spectral_selection.hpp).
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "optics/pattern_compiler.hpp"
#include "optics/projector_design.hpp"
#include "optics/spectral_selection.hpp"
#include "optics/white_projector.hpp"

namespace hcsl::optics {

struct SpectralPatternSet {
  PatternSetSpec set;
  SpectralSelection band;
};

struct PatternFile {
  std::filesystem::path path;  // the patterns file itself
  std::filesystem::path projector_file;
  ProjectorDesign design;
  int stripes = 0;
  int bits = 1;
  std::vector<SpectralPatternSet> sets;
};

PatternFile load_pattern_file(const std::filesystem::path& path);

// One compiler per pattern set of `file`, in order (`model` built from file.design and
// file.stripes, outliving the compilers). A set whose band passes none of the wavelengths the
// DMD receives would give all-black frames under a capture skeleton that claims lit stripes: a
// ValueError "FILE: pattern_sets[I] 'NAME': band B passes no mirror: the DMD receives A-B nm".
std::vector<std::unique_ptr<PatternCompiler>> make_pattern_compilers(const PatternFile& file,
                                                                     const ProjectorModel& model);

}  // namespace hcsl::optics
