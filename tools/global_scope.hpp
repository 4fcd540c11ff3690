// Applies the global --quiet/--verbose/--threads options for the duration of a command.
#pragma once

#include <tbb/global_control.h>

#include <memory>

#include "core/atomic_file.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "tools/commands.hpp"

namespace hcsl::tools {

class GlobalScope {
 public:
  explicit GlobalScope(const GlobalOptions& global) {
    Progress::set_enabled(!global.quiet);
    set_verbose(global.verbose);
    if (global.threads > 0)
      m_threads = std::make_unique<tbb::global_control>(
          tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(global.threads));
  }

 private:
  RunInputs m_inputs;  // outputs may not replace the files this run reads
  std::unique_ptr<tbb::global_control> m_threads;
};

}  // namespace hcsl::tools
