// hcsl optics (under construction in this session; replaced by the real command).
#include "tools/commands.hpp"

namespace hcsl::tools {

void add_optics_command(CLI::App& app, const GlobalOptions&) {
  app.add_subcommand("optics", "(under construction)");
}

}  // namespace hcsl::tools
