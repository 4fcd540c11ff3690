// Scene files (JSON, version 1): the volume (materials and their density grids), the projector,
// the camera, the surfaces (scene/surfaces.hpp) and the simulation options. docs/scene-format.md
// documents every key; unknown keys and wrong types are errors naming file:line and the key path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "geometry/rig.hpp"
#include "optics/camera.hpp"
#include "optics/projector_design.hpp"
#include "optics/white_projector.hpp"
#include "scene/simulation_options.hpp"
#include "scene/surfaces.hpp"
#include "scene/volume.hpp"

namespace hcsl::scene {

inline constexpr int kSceneFormatVersion = 1;

struct Scene {
  std::string name;
  std::string description;
  std::filesystem::path file;
  std::string file_fnv1a64;
  Volume volume;
  optics::WhiteProjector projector;
  optics::CameraModel camera;
  // Where the volume, camera and projector are (the aligned layout unless the scene says
  // otherwise); aligned_layout tells whether the rig is the aligned one (capture format v1).
  geometry::Rig rig;
  bool aligned_layout = true;
  SimulationOptions simulation;
  // Boards, holders and glass walls (ray-march only; empty: none).
  Surfaces surfaces;
};

// Command-line overrides applied while loading (the seed also seeds the default stripe codes).
struct SceneOverrides {
  std::optional<bool> noise;
  std::optional<bool> attenuation;
  std::optional<std::uint64_t> seed;
  // A design study's point (study/): the scene document after its key-path changes, read in
  // place of the file's text (relative paths still resolve against the file's directory;
  // `document_label` names the changes in messages), and key-path changes of the projector
  // design file (projector.design), as optics::load_projector_file takes them.
  std::optional<nlohmann::json> document;
  std::string document_label;
  optics::DesignOverrides projector_design;
};

// Loads and validates a scene, builds its density grids. Before allocating anything it
// estimates the memory the simulation needs and refuses (ConfigError at volume.voxels) when it
// exceeds what the machine has available.
Scene load_scene(const std::filesystem::path& path, const SceneOverrides& overrides = {});

// Bytes a simulation of this size needs at its peak (grids, the ray-marcher's coefficient and
// light grids, the per-stripe basis at its densest, all frames), used for the up-front refusal.
// `superpixels` = camera superpixel columns x rows.
double estimate_simulation_bytes(const std::array<int, 3>& voxels, int materials, int stripes,
                                 std::array<int, 2> superpixels, int binning, int patterns,
                                 Integrator integrator);

}  // namespace hcsl::scene
