// hcsl classify (under construction in this session; replaced by the real command).
#include "tools/commands.hpp"

namespace hcsl::tools {

void add_classify_command(CLI::App& app, const GlobalOptions&) {
  app.add_subcommand("classify", "(under construction)");
}

}  // namespace hcsl::tools
