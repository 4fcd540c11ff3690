// hcsl tradeoff SCENE -o OUT: the measured speed/accuracy ladder of the twin's model choices
// (twin/tradeoff.hpp): OUT/tradeoff.csv, tradeoff.json and tradeoff.png.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/capture.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "tools/plot_tradeoff_script.hpp"
#include "tools/python_script.hpp"
#include "twin/tradeoff.hpp"

namespace hcsl::tools {

namespace {

struct TradeoffArgs {
  std::string scene, out;
  int monte_carlo_samples = 1024;
  int repeats = 3;
  bool no_monte_carlo = false;
  std::string reconstruction = "none";  // a recon solver name, or none
  bool overwrite = false, no_plots = false;
};

std::string optional_number(const std::optional<double>& v) {
  return v ? fmt::format("{:.6g}", *v) : std::string();
}

std::string to_csv(const twin::TradeoffReport& r) {
  std::string out =
      "scene,knob,value,finest,frame_error,reconstruction_error,seconds,reference_noise,pareto\n";
  for (const auto& row : r.rows)
    out += fmt::format("{},{},{},{},{:.6g},{},{:.6g},{},{}\n", r.scene, twin::to_string(row.knob),
                       row.value, row.finest ? 1 : 0, row.frame_error,
                       optional_number(row.reconstruction_error), row.seconds,
                       optional_number(row.reference_noise), row.pareto ? 1 : 0);
  return out;
}

nlohmann::json to_json(const twin::TradeoffReport& r, const TradeoffArgs& args) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows) {
    nlohmann::json j = {
        {"knob", twin::to_string(row.knob)}, {"value", row.value},     {"finest", row.finest},
        {"frame_error", row.frame_error},    {"seconds", row.seconds}, {"pareto", row.pareto}};
    if (row.reconstruction_error) j["reconstruction_error"] = *row.reconstruction_error;
    if (row.reference_noise) j["reference_noise"] = *row.reference_noise;
    rows.push_back(j);
  }
  return {{"scene", r.scene},
          {"scene_file", args.scene},
          {"reference", r.reference},
          {"monte_carlo_samples", args.monte_carlo_samples},
          {"repeats", args.repeats},
          {"reconstruction_solver", args.reconstruction},
          {"rows", rows},
          {"notes", r.notes},
          {"seconds", r.seconds}};
}

void run_tradeoff(const TradeoffArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  scene::SceneOverrides overrides;
  overrides.noise = false;
  const scene::Scene scene = scene::load_scene(args.scene, overrides);
  StagedDirectory out(args.out, args.overwrite);

  twin::TradeoffOptions options;
  options.monte_carlo_samples = args.monte_carlo_samples;
  options.repeats = args.repeats;
  options.include_monte_carlo = !args.no_monte_carlo;
  std::unique_ptr<Progress> bar;
  options.progress = [&](const std::string& knob, const std::string& value, int index, int total) {
    if (!bar) bar = std::make_unique<Progress>("tradeoff", total);
    if (index > 0) bar->step();
    log_info("tradeoff: " + knob + " = " + value);
  };
  if (args.reconstruction != "none") {
    recon::ReconstructOptions ro;
    ro.solver = recon::solver_from_string(args.reconstruction);
    ro.progress = [](double) {};
    const std::filesystem::path scratch = out.staging() / "scratch-capture";
    options.reconstruct = [ro, scratch](const scene::Scene& sc,
                                        const twin::SimulatedFrames& frames) {
      twin::write_simulated_capture(sc, frames, scratch, true);
      const recon::Reconstruction r = recon::reconstruct_capture(read_capture(scratch), ro);
      std::filesystem::remove_all(scratch);
      std::vector<float> volume;
      for (const auto& set : r.sets)
        volume.insert(volume.end(), set.scattering_depth.values.begin(),
                      set.scattering_depth.values.end());
      return volume;
    };
  }
  const twin::TradeoffReport report = twin::measure_tradeoff(scene, options);
  if (bar) bar->finish();
  write_text_file(out.staging() / "tradeoff.csv", to_csv(report));
  write_text_file(out.staging() / "tradeoff.json", to_json(report, args).dump(2) + "\n");
  std::string plot = "tradeoff.png";
  if (args.no_plots) {
    plot = "no plot (--no-plots)";
  } else {
    std::string why;
    if (!run_python_script(k_plot_tradeoff_py, {out.staging().string()}, &why)) {
      std::fprintf(stderr, "hcsl: warning: plot skipped: %s\n", why.c_str());
      plot = "no plot";
    }
  }
  out.commit();
  std::printf("%-20s %-16s %12s %12s %10s  %s\n", "knob", "value", "frame_error", "recon_error",
              "seconds", "pareto");
  for (const auto& row : report.rows)
    std::printf(
        "%-20s %-16s %12.3g %12s %10.3f  %s\n", twin::to_string(row.knob), row.value.c_str(),
        row.frame_error,
        row.reconstruction_error ? fmt::format("{:.3g}", *row.reconstruction_error).c_str() : "-",
        row.seconds, row.pareto ? "*" : "");
  for (const auto& note : report.notes) std::printf("note: %s\n", note.c_str());
  std::printf("%zu settings of %s in %.1f s -> %s (tradeoff.csv, tradeoff.json, %s)\n",
              report.rows.size(), report.scene.c_str(), report.seconds, args.out.c_str(),
              plot.c_str());
}

}  // namespace

void add_tradeoff_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<TradeoffArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tradeoff", "measure the error and cost of every model choice of the twin on a scene");
  cmd->footer(
      "For each knob in turn (integrator, attenuation, light-transmittance, subpixel-samples,\n"
      "accumulation, scattering-order, spectral-bins, surfaces, stripe-filter; each where it\n"
      "applies), the\n"
      "others at the reference, the relative error of the frames against the knob's finest\n"
      "value and the wall time (camera noise off).\n"
      "Writes OUT: tradeoff.csv, tradeoff.json, tradeoff.png (needs python3-matplotlib).\n"
      "docs/fidelity.md explains the knobs. Example:\n"
      "  hcsl tradeoff scenes/thesis/bw-two-planes-32.json -o out/tradeoff32");
  cmd->add_option("scene", args->scene, "scene file (JSON)")->required();
  cmd->add_option("-o,--output", args->out, "output directory")->required();
  with_range(cmd->add_option("--mc-samples", args->monte_carlo_samples,
                             "Monte Carlo paths per superpixel for the scattering-order knob"),
             integer_at_least<int>(1));
  with_range(cmd->add_option("--repeats", args->repeats,
                             "timed runs per setting, the median reported (default 3)"),
             integer_at_least<int>(1));
  cmd->add_flag("--no-monte-carlo", args->no_monte_carlo, "leave out the scattering-order knob");
  with_range(cmd->add_option("--reconstruction", args->reconstruction,
                             "also reconstruct every setting with this solver (l1, ls, nnls, tv, "
                             "tv3d) and report the volume's error; default none"),
             one_of({"none", "l1", "ls", "nnls", "tv", "tv3d"}));
  cmd->add_flag("--overwrite", args->overwrite, "replace OUT if it exists");
  cmd->add_flag("--no-plots", args->no_plots, "skip tradeoff.png");
  cmd->callback([args, &global] { run_tradeoff(*args, global); });
}

}  // namespace hcsl::tools
