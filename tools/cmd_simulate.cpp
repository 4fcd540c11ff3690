// hcsl simulate SCENE -o CAPTURE_DIR: the digital twin.
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "scene/instrument.hpp"
#include "scene/scene_file.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "twin/fidelity_auto.hpp"
#include "twin/simulate.hpp"
#include "twin/spc_dataset.hpp"
#include "twin/spc_simulate.hpp"

namespace hcsl::tools {

namespace {

struct SimulateArgs {
  std::string scene;
  std::string out;
  bool no_noise = false;
  bool no_attenuation = false;
  std::optional<std::uint64_t> seed;  // absent: simulation.seed
  bool overwrite = false;
  std::string images;    // single-pixel scenes: an image folder to simulate image by image
  std::string fidelity;  // "auto" or "auto:TOL"; empty: the scene's settings
};

void run_simulate(const SimulateArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);

  if (scene::scene_instrument(args.scene) == scene::Instrument::kSinglePixel) {
    if (args.no_attenuation)  // a single-pixel image has no volume light paths to attenuate
      throw UsageError("--no-attenuation",
                       "applies to camera-stack scenes; this scene is single-pixel");
    if (!args.fidelity.empty())  // the single-pixel twin has no model choices to trade
      throw UsageError("--fidelity", "applies to camera-stack scenes; this scene is single-pixel");
    twin::SpcSceneOverrides o;
    if (args.no_noise) o.noise = false;
    if (args.seed) o.seed = *args.seed;
    if (!args.images.empty()) {
      const twin::SpcScene spc = twin::load_spc_scene(args.scene, o, false);
      const twin::SpcDatasetSummary sum =
          twin::simulate_spc_dataset(spc, args.images, args.out, args.overwrite);
      std::printf(
          "%s: %d images of %d classes through the single-pixel camera (%d x %d pattern "
          "pixels, %lld readings each, %s DMD, detector noise %s) -> %s\n",
          args.images.c_str(), sum.captures, sum.classes, sum.width_px, sum.height_px,
          static_cast<long long>(sum.readings_per_capture),
          std::string(twin::to_string(spc.dmd.layout)).c_str(),
          nn::to_string(spc.detector.noise).c_str(), args.out.c_str());
      return;
    }
    const twin::SpcScene spc = twin::load_spc_scene(args.scene, o);
    const twin::SpcSimulation sim = twin::simulate_spc(spc, twin::load_spc_image(spc));
    twin::write_spc_simulation(sim, args.out, args.overwrite);
    std::printf(
        "%s: single-pixel camera, %d x %d pattern pixels, %zu readings (%s DMD, detector "
        "noise %s) -> %s\n",
        spc.name.c_str(), sim.capture.width_px, sim.capture.height_px, sim.capture.readings.size(),
        std::string(twin::to_string(spc.dmd.layout)).c_str(),
        nn::to_string(spc.detector.noise).c_str(), args.out.c_str());
    return;
  }
  if (!args.images.empty())
    throw UsageError("--images", "needs a single-pixel scene (\"instrument\": \"single-pixel\")");
  if (!args.fidelity.empty()) {
    try {
      (void)twin::parse_fidelity(args.fidelity);  // before the scene is read
    } catch (const ValueError& e) {
      throw UsageError("--fidelity",
                       std::string(e.what()).substr(std::string("--fidelity: ").size()));
    }
  }
  auto start = std::chrono::steady_clock::now();
  scene::SceneOverrides overrides;
  if (args.no_noise) overrides.noise = false;
  if (args.no_attenuation) overrides.attenuation = false;
  if (args.seed) overrides.seed = *args.seed;
  scene::Scene scene = scene::load_scene(args.scene, overrides);
  double load_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  twin::FidelityChoice choice;
  twin::SimulatedFrames sim =
      args.fidelity.empty()
          ? twin::simulate_frames(scene)
          : twin::simulate_frames_auto(scene, twin::parse_fidelity(args.fidelity), &choice);
  if (!args.fidelity.empty() && !global.quiet)
    std::fprintf(stderr, "%s", twin::fidelity_summary(choice).c_str());
  start = std::chrono::steady_clock::now();
  twin::write_simulated_capture(scene, sim, args.out, args.overwrite);
  double write_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const auto& v = scene.volume.voxels;
  std::printf("%s: %d x %d x %d voxels, %zu frames (%s, %s) -> %s\n", scene.name.c_str(), v[0],
              v[1], v[2], sim.frames.size(), scene.camera.noise ? "noisy camera" : "no noise",
              scene.simulation.attenuation ? "attenuation" : "no attenuation", args.out.c_str());
  log_info("scene " + std::to_string(load_s) + " s, basis " + std::to_string(sim.basis_seconds) +
           " s (" + std::to_string(sim.basis_nonzeros) + " non-zeros), patterns " +
           std::to_string(sim.patterns_seconds) + " s, camera " +
           std::to_string(sim.camera_seconds) + " s, writing " + std::to_string(write_s) + " s");
}

}  // namespace

void add_simulate_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "simulate a capture of a scene with the digital twin");
  cmd->footer(
      "Writes CAPTURE_DIR: capture.json, frames/*.exr (one per pattern, camera DN), dark frames\n"
      "(noisy camera), truth.vdb (the ground-truth densities), preview.png and\n"
      "truth_projection.png. Nothing is left at CAPTURE_DIR if the run fails.\n"
      "A single-pixel scene (\"instrument\": \"single-pixel\") writes an SPC capture instead:\n"
      "capture.json (one reading per pattern), truth.exr, effective_photons.exr (docs/twin.md).\n"
      "Example: hcsl simulate scenes/thesis/bw-two-planes-32.json -o out/bw32 --no-noise");
  cmd->add_option("scene", args->scene,
                  "scene file (JSON), e.g. scenes/thesis/bw-two-planes-32.json")
      ->required();
  cmd->add_option("-o,--output", args->out, "capture directory to write")->required();
  cmd->add_flag("--no-noise", args->no_noise, "ideal linear camera (overrides camera.noise)");
  cmd->add_flag("--no-attenuation", args->no_attenuation,
                "dilute approximation, thesis eq. 8 (overrides simulation.attenuation)");
  with_range(cmd->add_option("--seed", args->seed, "random seed (overrides simulation.seed)"),
             integer_at_least<std::uint64_t>(0));
  cmd->add_flag("--overwrite", args->overwrite, "replace CAPTURE_DIR if it exists");
  cmd->add_option("--fidelity", args->fidelity,
                  "auto[:TOL]: the cheapest integrator, attenuation, light-transmittance, "
                  "sub-pixel and accumulation setting predicted to keep the frames within TOL "
                  "(default 1e-3) of the reference; prints each choice and its reason, records "
                  "it in capture.json provenance (docs/fidelity.md)");
  cmd->add_option("--images", args->images,
                  "single-pixel scenes: simulate every image of this folder (DIR/<class>/*.png) "
                  "instead of the scene's image; writes OUT/<class>/<image>/capture.json for "
                  "'hcsl classify'");
  cmd->callback([args, &global] { run_simulate(*args, global); });
}

}  // namespace hcsl::tools
