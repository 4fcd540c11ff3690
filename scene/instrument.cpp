#include "scene/instrument.hpp"

#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl::scene {

std::string_view to_string(Instrument instrument) {
  return instrument == Instrument::kSinglePixel ? "single-pixel" : "camera-stack";
}

Instrument instrument_from_string(std::string_view text) {
  if (text == "camera-stack") return Instrument::kCameraStack;
  if (text == "single-pixel") return Instrument::kSinglePixel;
  throw ValueError("unknown instrument '" + std::string(text) +
                   "' (expected camera-stack or single-pixel)");
}

Instrument scene_instrument(const std::filesystem::path& scene_file) {
  ConfigNode root = ConfigNode::load_file(scene_file);
  if (!root.is_object()) root.fail("a scene file holds a JSON object");
  return instrument_from_string(
      root.choice("instrument", {"camera-stack", "single-pixel"}, "camera-stack"));
}

}  // namespace hcsl::scene
