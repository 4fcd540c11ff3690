// hcsl evaluate VOLUME.vdb --truth TRUTH.vdb: error metrics of a reconstruction.
#include <cstdio>
#include <memory>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "recon/evaluate.hpp"
#include "scene/vdb_io.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

struct EvaluateArgs {
  std::string volume, truth, grid, truth_grid, json;
  double threshold = -1.0;
};

std::string pick_grid(const std::string& file, const std::string& wanted, bool prefer_density) {
  auto names = scene::vdb_grid_names(file);
  if (!wanted.empty()) return wanted;
  if (names.empty()) throw ValueError(file + ": the file has no grids");
  if (prefer_density)
    for (const auto& n : names)
      if (n.size() > 8 && n.compare(n.size() - 8, 8, "_density") == 0) return n;
  return names.front();
}

void run(const EvaluateArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  std::string grid = pick_grid(args.volume, args.grid, true);
  std::string truth_grid = pick_grid(args.truth, args.truth_grid, false);
  // The truth's own size and voxel size define the comparison; read both by index.
  auto info = scene::vdb_grid_info(args.truth, truth_grid);
  scene::DenseGrid truth = scene::read_vdb_grid(args.truth, truth_grid, info.voxels, info.voxel_size_mm);
  scene::DenseGrid volume = scene::read_vdb_grid(args.volume, grid, info.voxels, info.voxel_size_mm);
  recon::Metrics m = recon::evaluate(volume, truth, args.threshold);
  std::printf("%s (grid '%s') against %s (grid '%s'):\n%s", args.volume.c_str(), grid.c_str(),
              args.truth.c_str(), truth_grid.c_str(), recon::metrics_table(m).c_str());
  if (!args.json.empty()) write_text_file(args.json, recon::metrics_json(m) + "\n");
}

}  // namespace

void add_evaluate_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand("evaluate", "compare a reconstructed volume with the ground truth");
  cmd->add_option("volume", args->volume, "reconstructed .vdb (e.g. OUT/volume.vdb)")->required();
  cmd->add_option("--truth", args->truth, "ground-truth .vdb (e.g. CAPTURE/truth.vdb)")->required();
  cmd->add_option("--grid", args->grid, "grid of the volume (default: the first *_density grid)");
  cmd->add_option("--truth-grid", args->truth_grid, "grid of the truth (default: the first)");
  cmd->add_option("--threshold", args->threshold, "occupancy threshold (default 0.5 max(truth))");
  cmd->add_option("--json", args->json, "also write the metrics as JSON to this file");
  cmd->callback([args, &global] { run(*args, global); });
}

}  // namespace hcsl::tools
