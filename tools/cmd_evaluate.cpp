// hcsl evaluate VOLUME.vdb --truth TRUTH.vdb: error metrics of a reconstruction.
#include <cstdio>
#include <memory>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "recon/evaluate.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

struct EvaluateArgs {
  std::string volume, truth, grid, truth_grid, json;
  std::optional<double> threshold;  // absent: 0.5 max(truth)
};

void run(const EvaluateArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  const recon::FileEvaluation e = recon::evaluate_files(
      args.volume, args.grid, args.truth, args.truth_grid, args.threshold.value_or(-1.0));
  std::printf("%s (grid '%s') against %s (grid '%s'):\n%s", args.volume.c_str(),
              e.volume_grid.c_str(), args.truth.c_str(), e.truth_grid.c_str(),
              recon::metrics_table(e.metrics).c_str());
  if (!args.json.empty()) write_text_file(args.json, recon::metrics_json(e.metrics) + "\n");
}

}  // namespace

void add_evaluate_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd =
      app.add_subcommand("evaluate", "compare a reconstructed volume with the ground truth");
  cmd->add_option("volume", args->volume, "reconstructed .vdb (e.g. OUT/volume.vdb)")->required();
  cmd->add_option("--truth", args->truth, "ground-truth .vdb (e.g. CAPTURE/truth.vdb)")->required();
  cmd->add_option("--grid", args->grid, "grid of the volume (default: the first *_density grid)");
  cmd->add_option("--truth-grid", args->truth_grid, "grid of the truth (default: the first)");
  with_range(cmd->add_option("--threshold", args->threshold,
                             "occupancy threshold (default 0.5 max(truth))"),
             number_at_least(0.0));
  cmd->add_option("--json", args->json, "also write the metrics as JSON to this file");
  cmd->callback([args, &global] { run(*args, global); });
}

}  // namespace hcsl::tools
