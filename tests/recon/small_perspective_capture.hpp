// A small noisy calibrated (v2) capture from the ray-march twin: perspective-two-planes-32 at
// 16^3 voxels of 2 mm (the same 32 mm cube and rig), the camera binned 2 x 2 (32 x 32
// superpixels, M = 24), the projector's irradiance scaled by `irradiance_scale`, the EMVA camera
// noise on or off. The twin ray-marches `twin_samples` x `twin_samples` rays per superpixel;
// recon's default operator integrates the exact frustum footprints (the fidelity gap that keeps
// tests free of the inverse crime).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

namespace hcsl::test {

inline scene::Scene simulate_small_perspective(const std::filesystem::path& capture_dir,
                                               double irradiance_scale, bool noise,
                                               int twin_samples) {
  const std::string file =
      std::string(HCSL_SOURCE_DIR) + "/scenes/bench/perspective-two-planes-32.json";
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, true, true);
  doc["volume"]["voxels"] = {16, 16, 16};
  doc["volume"]["voxel_size_mm"] = 2.0;
  doc["camera"]["binning"] = 2;
  doc["projector"]["stripe_irradiance_photons_per_s_mm2"] =
      irradiance_scale * doc["projector"]["stripe_irradiance_photons_per_s_mm2"].get<double>();
  scene::SceneOverrides overrides;
  overrides.noise = noise;
  overrides.attenuation = false;
  overrides.document = doc;
  overrides.document_label = "16^3, binning 2";
  scene::Scene s = scene::load_scene(file, overrides);
  s.simulation.subpixel_samples = twin_samples;
  twin::write_simulated_capture(s, twin::simulate_frames(s), capture_dir, false);
  return s;
}

}  // namespace hcsl::test
