// The hcsl command line. Each subcommand lives in its own cmd_*.cpp and registers a callback;
// errors are caught once here and printed as one line.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hcsl: hyperspectral compressive structured light - digital twin, "
               "reconstruction and classification."};
  app.set_version_flag("--version", std::string("hcsl ") + hcsl::kVersion);
  app.require_subcommand(1);
  app.fallthrough();
  hcsl::tools::GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "no progress display");
  app.add_flag("-v,--verbose", global.verbose, "print timings and details");
  app.add_option("--threads", global.threads, "worker threads (default: all cores)")
      ->check(CLI::PositiveNumber);
  hcsl::tools::add_simulate_command(app, global);
  hcsl::tools::add_reconstruct_command(app, global);
  hcsl::tools::add_evaluate_command(app, global);
  hcsl::tools::add_demo_command(app, global);
  hcsl::tools::add_patterns_command(app, global);
  hcsl::tools::add_optics_command(app, global);
  hcsl::tools::add_classify_command(app, global);
  hcsl::tools::add_dataset_command(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hcsl::Error& e) {
    std::fprintf(stderr, "hcsl: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "hcsl: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hcsl: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
