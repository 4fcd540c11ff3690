// Registration of the hcsl subcommands (one cmd_*.cpp each).
#pragma once

#include <CLI/CLI.hpp>

namespace hcsl::tools {

struct GlobalOptions {
  bool quiet = false;
  bool verbose = false;
  int threads = 0;  // 0 = all cores
};

void add_simulate_command(CLI::App& app, const GlobalOptions& global);
void add_reconstruct_command(CLI::App& app, const GlobalOptions& global);
void add_evaluate_command(CLI::App& app, const GlobalOptions& global);
void add_demo_command(CLI::App& app, const GlobalOptions& global);
void add_patterns_command(CLI::App& app, const GlobalOptions& global);
void add_optics_command(CLI::App& app, const GlobalOptions& global);
void add_classify_command(CLI::App& app, const GlobalOptions& global);
void add_dataset_command(CLI::App& app, const GlobalOptions& global);
void add_tradeoff_command(CLI::App& app, const GlobalOptions& global);
void add_study_command(CLI::App& app, const GlobalOptions& global);
void add_import_command(CLI::App& app, const GlobalOptions& global);
void add_calibrate_response_command(CLI::App& app, const GlobalOptions& global);

}  // namespace hcsl::tools
