// hcsl dataset (under construction in this session; replaced by the real command).
#include "tools/commands.hpp"

namespace hcsl::tools {

void add_dataset_command(CLI::App& app, const GlobalOptions&) {
  app.add_subcommand("dataset", "(under construction)");
}

}  // namespace hcsl::tools
