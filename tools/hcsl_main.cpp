// The hcsl command line. Each subcommand lives in its own cmd_*.cpp and registers a callback;
// errors are caught once here and printed as one line "hcsl: error: ...". Exit status: 0 ok,
// 1 runtime error, 2 usage error (tools/cli_options.hpp).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "hcsl: hyperspectral compressive structured light - digital twin, "
      "reconstruction and classification."};
  app.set_version_flag("--version", std::string("hcsl ") + hcsl::kVersion);
  app.require_subcommand(1);
  app.fallthrough();
  hcsl::tools::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "no progress display");
  app.add_flag("-v,--verbose", global.verbose, "print timings and details");
  hcsl::tools::with_range(
      app.add_option("--threads", global.threads, "worker threads (default: all cores)"),
      hcsl::tools::integer_at_least<int>(1));
  app.footer(
      "Exit status: 0 success; 1 runtime error (a bad or unreadable input file, a failed write);\n"
      "2 usage error (an unknown command or option, a value outside the range its help states).\n"
      "Every error is one line on stderr: 'hcsl: error: ...'.");
  hcsl::tools::add_simulate_command(app, global);
  hcsl::tools::add_reconstruct_command(app, global);
  hcsl::tools::add_evaluate_command(app, global);
  hcsl::tools::add_demo_command(app, global);
  hcsl::tools::add_patterns_command(app, global);
  hcsl::tools::add_optics_command(app, global);
  hcsl::tools::add_classify_command(app, global);
  hcsl::tools::add_dataset_command(app, global);
  hcsl::tools::add_tradeoff_command(app, global);
  hcsl::tools::add_study_command(app, global);
  hcsl::tools::add_import_command(app, global);
  hcsl::tools::add_calibrate_response_command(app, global);
  using hcsl::tools::kExitRuntimeError;
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string line = hcsl::tools::usage_error_line(e, app, argc, argv);
    std::fprintf(stderr, "hcsl: error: %s\n", line.c_str());
    return hcsl::tools::kExitUsageError;
  } catch (const hcsl::Error& e) {
    std::fprintf(stderr, "hcsl: error: %s\n", e.what());
    return kExitRuntimeError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "hcsl: error: out of memory\n");
    return kExitRuntimeError;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hcsl: error: %s\n", e.what());
    return kExitRuntimeError;
  }
  return 0;
}
