// hcsl patterns (under construction in this session; replaced by the real command).
#include "tools/commands.hpp"

namespace hcsl::tools {

void add_patterns_command(CLI::App& app, const GlobalOptions&) {
  app.add_subcommand("patterns", "(under construction)");
}

}  // namespace hcsl::tools
