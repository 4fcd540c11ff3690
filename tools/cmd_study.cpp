// hcsl study STUDY.json -o OUT: end-to-end design studies (simulate -> reconstruct -> evaluate
// per point and seed); hcsl study merge / baseline / check (study/).
#include <cstdio>
#include <memory>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "study/regression.hpp"
#include "study/shard_merge.hpp"
#include "study/study_run.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "tools/plot_study_script.hpp"
#include "tools/python_script.hpp"
#include "tools/shard_option.hpp"

namespace hcsl::tools {

namespace {

struct StudyArgs {
  std::string study, out, shard = "1/1";
  std::optional<std::size_t> max_rows;
  std::size_t top = 10;
  bool no_plots = false;
};

struct MergeArgs {
  std::vector<std::string> shards;
  std::string out;
  bool overwrite = false, no_plots = false;
  std::size_t top = 10;
};

struct BaselineArgs {
  std::string dir, out;
  std::optional<double> absolute, relative;
};

struct CheckArgs {
  std::string dir, baseline, junit;
};

std::string plots(const std::string& dir, bool no_plots) {
  if (no_plots) return "no plots (--no-plots)";
  std::string why;
  if (!run_python_script(k_plot_study_py, {dir}, &why)) {
    std::fprintf(stderr, "hcsl: warning: plots skipped: %s\n", why.c_str());
    return "no plots";
  }
  return "figure_vs_<key>.png, pareto.png";
}

void run_study_command(const StudyArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  const study::Shard shard = study::parse_shard(args.shard);  // before anything is read
  if (args.out.empty()) throw ValueError("hcsl study: -o OUT is required");
  study::StudySpec spec = study::load_study(args.study);
  study::StudyRunOptions options;
  options.shard = shard;
  options.max_new_rows = args.max_rows;
  study::StudyRunReport report = study::run_study(spec, args.out, options);
  const std::string figures = plots(args.out, args.no_plots);
  std::printf("%s",
              study::study_summary(study::study_layout(spec), report.results, args.top).c_str());
  std::printf(
      "shard %s: %zu rows, %zu computed, %zu reused, %s, %.1f s -> %s (results.csv, "
      "results.json, summary.txt, pareto.csv, %s)\n",
      study::to_string(shard).c_str(), report.rows, report.computed, report.reused,
      report.complete ? "complete" : "incomplete (run again to resume)", report.seconds,
      args.out.c_str(), figures.c_str());
}

void run_merge(const MergeArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  std::vector<std::filesystem::path> dirs(args.shards.begin(), args.shards.end());
  const study::ShardMergeReport report = study::merge_shard_outputs(dirs, args.out, args.overwrite);
  if (report.study) {
    const std::string figures = plots(args.out, args.no_plots);
    std::printf(
        "%s", study::study_summary(report.study->layout, report.study->results, args.top).c_str());
    std::printf("merged %zu study shard outputs, %zu rows -> %s (%s)\n", report.shards,
                report.items, args.out.c_str(), figures.c_str());
    return;
  }
  const bool dataset = report.kind == study::ShardOutputKind::kDataset;
  std::printf("merged %zu %s shard outputs, %zu %s -> %s\n", report.shards,
              std::string(study::to_string(report.kind)).c_str(), report.items,
              dataset ? "images" : "rows", args.out.c_str());
}

void run_baseline(const BaselineArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  study::StudyOutput output = study::read_study_output(args.dir);
  std::optional<study::Tolerance> tolerance;
  if (args.absolute || args.relative)
    tolerance = study::Tolerance{args.absolute.value_or(0.0), args.relative.value_or(0.0)};
  study::Baseline baseline = study::make_baseline(output, tolerance);
  write_text_file(args.out, study::to_json(baseline).dump(1) + "\n");
  std::size_t figures = 0;
  for (const auto& r : baseline.rows) figures += r.figures.size();
  std::printf("baseline of %s: %zu rows, %zu figures -> %s\n", args.dir.c_str(),
              baseline.rows.size(), figures, args.out.c_str());
}

void run_check(const CheckArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  study::StudyOutput output = study::read_study_output(args.dir);
  study::Baseline baseline = study::read_baseline(args.baseline);
  study::CheckResult result = study::check_against_baseline(output, baseline);
  if (!args.junit.empty())
    write_text_file(args.junit, study::junit_xml(baseline, result, "hcsl study check " + args.dir));
  for (const auto& r : result.regressions)
    std::printf("REGRESSION point %zu seed %llu (%s): %s\n", r.point,
                static_cast<unsigned long long>(r.seed), r.changes.c_str(), r.message.c_str());
  for (const auto& r : result.improvements)
    std::printf("improved   point %zu seed %llu (%s): %s\n", r.point,
                static_cast<unsigned long long>(r.seed), r.changes.c_str(), r.message.c_str());
  std::printf("%s against %s: %zu rows, %zu figures, %zu regressions, %zu improvements\n",
              args.dir.c_str(), args.baseline.c_str(), result.rows, result.figures,
              result.regressions.size(), result.improvements.size());
  if (!result.regressions.empty())
    throw Error(std::to_string(result.regressions.size()) + " regression(s) against " +
                args.baseline);
}

}  // namespace

void add_study_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study", "end-to-end design studies: simulate, reconstruct and evaluate every point");
  cmd->footer(
      "Writes OUT: manifest.json, points/*.json (one per point and seed, as each finishes),\n"
      "results.csv, results.json, summary.txt (ranked), pareto.csv and plots (needs\n"
      "python3-matplotlib). A run into an OUT of the same study resumes: finished rows are not\n"
      "recomputed. docs/studies.md documents study files.\n"
      "Example: hcsl study scenes/studies/grating-lens-recon.json -o out/glr");
  cmd->add_option("study", args->study, "study file (JSON), e.g. scenes/studies/regression.json");
  cmd->add_option("-o,--output", args->out, "output directory (resumed when it exists)");
  with_range(cmd->add_option("--shard", args->shard,
                             "K/N: run only the points i with i mod N = K - 1 (1 <= K <= N)"),
             shard_range())
      ->capture_default_str();
  with_range(cmd->add_option("--max-rows", args->max_rows,
                             "compute at most this many new rows, then stop (resume later)"),
             integer_at_least<std::size_t>(0));
  with_range(cmd->add_option("--top", args->top, "points to print (all are in summary.txt)"),
             integer_at_least<std::size_t>(1))
      ->capture_default_str();
  cmd->add_flag("--no-plots", args->no_plots, "write only the tables");
  cmd->require_subcommand(0, 1);
  cmd->callback([args, cmd, &global] {
    if (!cmd->get_subcommands().empty()) return;
    if (args->study.empty()) throw CLI::RequiredError("study");
    run_study_command(*args, global);
  });

  auto merge = std::make_shared<MergeArgs>();
  CLI::App* m = cmd->add_subcommand(
      "merge", "join shard outputs (of a study, dataset vehicles or classify sweep)");
  m->footer(
      "Joins the outputs of `--shard K/N` runs of one hcsl study, hcsl dataset vehicles or\n"
      "hcsl classify sweep (told by manifest.json, dataset.json or sweep.json) into the files\n"
      "one unsharded run writes, byte for byte. Every shard 1..N must be given once.\n"
      "Example: hcsl study merge out/s1 out/s2 out/s3 -o out/all");
  m->add_option("shards", merge->shards, "shard output directories")->required();
  m->add_option("-o,--output", merge->out, "output directory")->required();
  m->add_flag("--overwrite", merge->overwrite, "replace OUT if it exists");
  m->add_flag("--no-plots", merge->no_plots, "write only the tables");
  m->callback([merge, &global] { run_merge(*merge, global); });

  auto base = std::make_shared<BaselineArgs>();
  CLI::App* b = cmd->add_subcommand("baseline", "write a regression baseline from a study output");
  b->footer(
      "Example: hcsl study baseline out/regression -o scenes/studies/regression-baseline.json");
  b->add_option("dir", base->dir, "study output directory")->required();
  b->add_option("-o,--output", base->out, "baseline file (JSON) to write")->required();
  with_range(b->add_option("--absolute", base->absolute,
                           "absolute tolerance for every figure (default: per figure)"),
             number_at_least(0.0));
  with_range(b->add_option("--relative", base->relative,
                           "relative tolerance for every figure (default: per figure)"),
             number_at_least(0.0));
  b->callback([base, &global] { run_baseline(*base, global); });

  auto check = std::make_shared<CheckArgs>();
  CLI::App* c = cmd->add_subcommand(
      "check", "compare a study output with a baseline (exit 1 listing every regression)");
  c->footer(
      "Example: hcsl study check out/regression --baseline scenes/studies/regression-baseline.json "
      "--junit out/regression.xml");
  c->add_option("dir", check->dir, "study output directory")->required();
  c->add_option("--baseline", check->baseline, "baseline file (hcsl study baseline)")->required();
  c->add_option("--junit", check->junit, "also write JUnit XML here");
  c->callback([check, &global] { run_check(*check, global); });
}

}  // namespace hcsl::tools
