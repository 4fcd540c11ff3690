// Study changes by key path: the sweep syntax of `hcsl optics sweep` (optics/projector_design.hpp:
// "grating.grooves_per_mm" is the JSON pointer /grating/grooves_per_mm), extended to every file a
// study point reads. A key path names its target by its first segments:
//   "scene"                     the scene file itself (a path relative to the study file)
//   "projector.design.K"        key K of the scene's projector design file (optics overrides)
//   "solver.K"                  reconstruction option K (study/solver_options.hpp)
//   anything else               a key of the scene document (volume, projector, camera,
//                               simulation; pattern keys are projector.pattern_sets.I.K)
// Inside the scene document a segment may be an array index ("pattern_sets.0.patterns") or "*",
// every element of that array or object ("projector.pattern_sets.*.exposure_s").
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "optics/projector_design.hpp"

namespace hcsl::study {

enum class KeyTarget { kSceneFile, kProjectorDesign, kSolver, kScene };

struct KeyPath {
  KeyTarget target = KeyTarget::kScene;
  std::string path;  // the full key path as written
  std::string rest;  // the path inside its target ("" for kSceneFile)
};

// Splits a key path by its target. Throws ValueError for an empty path or segment.
KeyPath parse_key_path(const std::string& path);

// Sets `value` at key path `path` of `document`. Intermediate objects are created when absent
// (the scene loader then rejects a key it does not know, naming it); "*" and array indices must
// name existing elements. Throws ValueError naming the path for an index out of range, a "*" or
// index into a value that is not an array/object, or a path through a non-object.
void set_key_path(nlohmann::json& document, const std::string& path, const nlohmann::json& value);

// The changes of one study point, by key path, in the order the study file lists them.
using Changes = std::vector<std::pair<std::string, nlohmann::json>>;

// "k=v, k=v" (strings unquoted), for messages and summaries.
std::string changes_label(const Changes& changes);
// A value as text: strings as they are, everything else as compact JSON.
std::string value_text(const nlohmann::json& value);

}  // namespace hcsl::study
