// Which instrument a scene file describes (its top-level "instrument" key):
//   camera-stack  (default) the structured-light projector and a camera: one frame per pattern,
//                 scene::load_scene (scene/scene_file.hpp) reads it, twin::simulate_frames
//                 simulates it;
//   single-pixel  a single-pixel camera: an image on a DMD, one photodiode reading per pattern,
//                 twin::load_spc_scene (twin/spc_scene.hpp) reads it, twin::simulate_spc
//                 simulates it (docs/twin.md, "Single-pixel camera").
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace hcsl::scene {

enum class Instrument { kCameraStack, kSinglePixel };
std::string_view to_string(Instrument instrument);  // "camera-stack", "single-pixel"
// ValueError naming the choices.
Instrument instrument_from_string(std::string_view text);

// The "instrument" of a scene file (camera-stack when the key is absent). Reads only that key;
// ConfigError (file:line, key) when it is not one of the choices, IoError when unreadable.
Instrument scene_instrument(const std::filesystem::path& scene_file);

}  // namespace hcsl::scene
