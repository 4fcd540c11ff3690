// The hcsl command line. Each subcommand lives in its own cmd_*.cpp and registers a callback;
// errors are caught once here and printed as one line.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "tools/commands.hpp"

namespace {

// CLI11 answers a mistyped subcommand with "A subcommand is required"; name the word instead:
// walk the arguments down the subcommand tree (skipping options and their values) and report
// the first word that is not a subcommand where one is required. Empty if there is none.
std::string unknown_subcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.size() > 1 && word[0] == '-') {
      const std::string name = word.substr(0, word.find('='));
      const CLI::Option* opt = current->get_option_no_throw(name);
      if (opt && word.find('=') == std::string::npos && opt->get_items_expected_min() > 0) ++i;
      continue;
    }
    CLI::App* sub = nullptr;
    for (CLI::App* s : current->get_subcommands([](CLI::App*) { return true; }))
      if (s->get_name() == word) sub = s;
    if (sub) {
      current = sub;
      continue;
    }
    auto subs = current->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return "";
    std::string names;
    for (CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
    const std::string where = current == &app ? std::string("hcsl") : "hcsl " + current->get_name();
    return "unknown command '" + word + "' for '" + where + "' (expected one of: " + names + ")";
  }
  return "";
}

}  // namespace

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
  } catch (const CLI::RequiredError& e) {
    const std::string unknown = unknown_subcommand(app, argc, argv);
    if (unknown.empty()) return app.exit(e);
    std::fprintf(stderr, "hcsl: error: %s\n", unknown.c_str());
    return 1;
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
