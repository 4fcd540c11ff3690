// hcsl demo: the thesis' black-and-white experiments end to end (thesis 4.1, Figs. 13-15) and
// Gu et al.'s EC/CV slabs: simulate each scene with the twin, reconstruct it with the default
// solver (non-negative L1 with attenuation correction), evaluate against the ground truth, and
// print a results table. The spectral scenes carry material responses and are unmixed jointly
// into one density per dye (attenuation corrected in the joint problem); the eight-band,
// four-dye scene adds the response matrix figure and the crosstalk table.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/capture.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "twin/simulate.hpp"

namespace hcsl::tools {

namespace {

struct DemoArgs {
  std::string out = "out/demo";
  std::string scenes = "scenes";
  bool no_noise = false;
};

void run(const DemoArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  namespace fs = std::filesystem;
  struct Case {
    std::string file;
  };
  const std::vector<Case> scenes = {
      {"thesis/bw-two-planes-32.json"}, {"thesis/bw-two-planes-128.json"},
      {"gu2008/ec-cv-slabs.json"},      {"thesis/red-cyan-planes-32.json"},
      {"thesis/red-c-cyan-v-32.json"},  {"spectral/eight-bands-four-dyes-32.json"}};
  struct Row {
    std::string name;
    std::string voxels;
    int patterns;
    double simulate_s, reconstruct_s;
    nlohmann::json metrics;
  };
  std::vector<Row> rows;
  std::string unmixing_notes;
  for (const auto& c : scenes) {
    scene::SceneOverrides overrides;
    if (args.no_noise) overrides.noise = false;
    auto t0 = std::chrono::steady_clock::now();
    scene::Scene s = scene::load_scene(fs::path(args.scenes) / c.file, overrides);
    twin::SimulatedFrames sim = twin::simulate_frames(s);
    fs::path capture_dir = fs::path(args.out) / s.name / "capture";
    twin::write_simulated_capture(s, sim, capture_dir, true);
    auto t1 = std::chrono::steady_clock::now();
    Capture capture = read_capture(capture_dir);
    recon::Reconstruction r = recon::reconstruct_capture(capture, recon::ReconstructOptions{});
    fs::path recon_dir = fs::path(args.out) / s.name / "reconstruction";
    recon::write_reconstruction(recon_dir, capture, r, true);
    auto t2 = std::chrono::steady_clock::now();
    nlohmann::json evaluation =
        nlohmann::json::parse(read_text_file(recon_dir / "evaluation.json"));
    const auto& v = s.volume.voxels;
    for (const auto& e : evaluation) {  // one row per pattern set, or per unmixed material
      const bool unmixed = e.contains("material");
      const std::string set = e[unmixed ? "material" : "set"].get<std::string>();
      int patterns = 0;  // an unmixed material is seen by every set
      for (const auto& ps : capture.pattern_sets)
        if (unmixed || ps.name == set) patterns += static_cast<int>(ps.codes.size());
      rows.push_back({evaluation.size() > 1 ? s.name + ":" + set : s.name,
                      std::to_string(v[0]) + "^3", patterns,
                      std::chrono::duration<double>(t1 - t0).count(),
                      std::chrono::duration<double>(t2 - t1).count(), e["metrics"]});
    }
    std::printf("%s: capture %s, reconstruction %s\n", s.name.c_str(), capture_dir.c_str(),
                recon_dir.c_str());
    if (r.unmixing) {
      const auto& u = r.unmixing->report;
      unmixing_notes += fmt::format(
          "{}: unmixed {} materials from {} sets, condition number {:.4g} "
          "(response_matrix.png); crosstalk.json:\n",
          s.name, u.materials.size(), u.sets.size(), u.condition_number);
      if (fs::exists(recon_dir / "crosstalk.json")) {
        const auto x = nlohmann::json::parse(read_text_file(recon_dir / "crosstalk.json"));
        unmixing_notes += fmt::format("  {:<10}", "recovered");
        for (const auto& m : u.materials) unmixing_notes += fmt::format(" {:>10}", "in " + m);
        unmixing_notes += "\n";
        for (const auto& k : u.materials) {
          unmixing_notes += fmt::format("  {:<10}", k);
          for (const auto& l : u.materials)
            unmixing_notes += x[k][l].is_null() ? fmt::format(" {:>10}", "-")
                                                : fmt::format(" {:>10.4f}", x[k][l].get<double>());
          unmixing_notes += "\n";
        }
      }
    }
  }
  std::printf("\n%-34s %7s %4s %9s %9s %9s %8s %6s  %s\n", "scene", "voxels", "M", "sim s",
              "recon s", "rel L2", "PSNR dB", "IoU", "recovered per structure (front to back)");
  for (const auto& row : rows) {
    std::string structures;
    for (const auto& st : row.metrics["structures"])
      structures += (structures.empty() ? "" : ", ") +
                    std::to_string(static_cast<int>(
                        std::lround(100.0 * st["fraction_recovered"].get<double>()))) +
                    " %";
    std::printf("%-34s %7s %4d %9.2f %9.2f %9.2e %8.1f %6.3f  %s\n", row.name.c_str(),
                row.voxels.c_str(), row.patterns, row.simulate_s, row.reconstruct_s,
                row.metrics["relative_l2"].get<double>(), row.metrics["psnr_db"].get<double>(),
                row.metrics["iou"].get<double>(), structures.c_str());
  }
  if (!unmixing_notes.empty()) std::printf("\n%s", unmixing_notes.c_str());
  std::printf("\nFigures: %s/<scene>/reconstruction/*.png; captures: %s/<scene>/capture/\n",
              args.out.c_str(), args.out.c_str());
}

}  // namespace

void add_demo_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd =
      app.add_subcommand("demo",
                         "the thesis' experiments end to end (black-and-white and "
                         "red/cyan, eight-band unmixing): simulate, reconstruct, evaluate");
  cmd->add_option("-o,--output", args->out, "output directory")->capture_default_str();
  cmd->add_option("--scenes", args->scenes, "folder holding thesis/ and gu2008/ scene files")
      ->capture_default_str();
  cmd->add_flag("--no-noise", args->no_noise, "ideal camera (noise-free captures)");
  cmd->callback([args, &global] { run(*args, global); });
}

}  // namespace hcsl::tools
