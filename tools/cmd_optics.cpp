// hcsl optics sweep SWEEP.json -o OUT: design-space studies of the projector optics;
// hcsl optics report PROJECTOR.json: the same figures for one design.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/log.hpp"
#include "optics/design_sweep.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "tools/plot_optics_sweep_script.hpp"
#include "tools/python_script.hpp"

namespace hcsl::tools {

namespace {

struct SweepArgs {
  std::string sweep, out;
  bool overwrite = false, no_plots = false;
  std::size_t top = 10;
};

void run_sweep(const SweepArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  optics::SweepSpec spec = optics::load_sweep(args.sweep);
  optics::SweepResult result = optics::run_sweep(spec);
  StagedDirectory out(args.out, args.overwrite);
  optics::write_sweep_tables(spec, result, out.staging());
  std::string plots = "dispersion.png, resolution.png, throughput.png";
  if (args.no_plots) {
    plots = "no plots (--no-plots)";
  } else {
    std::string why;
    if (!run_python_script(k_plot_optics_sweep_py, {out.staging().string()}, &why)) {
      std::fprintf(stderr, "hcsl: warning: plots skipped: %s\n", why.c_str());
      plots = "no plots";
    }
  }
  out.commit();
  std::printf("%s", optics::sweep_summary(spec, result, args.top).c_str());
  std::printf(
      "%zu designs evaluated in %.3f s -> %s (designs.csv, curves.csv, sweep.json, summary.txt, "
      "%s)\n",
      result.reports.size(), result.seconds, args.out.c_str(), plots.c_str());
}

struct ReportArgs {
  std::string projector;
};

void run_report(const ReportArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  optics::ProjectorDesign d = optics::load_projector_file(args.projector);
  optics::DesignSummary s = optics::evaluate_design(d).summary;
  std::printf(
      "%s (%s)\n"
      "  goal band %g-%g nm: %s on the DMD (span %.2f mm, dispersion axis %.2f mm)\n"
      "  band on the DMD: %.1f-%.1f nm; %.3f nm per column pitch, %.3f nm per row pitch\n"
      "  resolution (FWHM): median %.2f nm, worst %.2f nm; slit-limited %.2f nm, blur-limited up "
      "to %.2f nm\n"
      "  %.0f independent spectral channels, %d independent stripes\n"
      "  throughput %.3f mean, %.3f min; white-frame power in the band %.3g W\n"
      "  second order on the DMD: %s (%.2g of the first-order power)\n",
      d.name.c_str(), args.projector.c_str(), d.band_min_nm, d.band_max_nm,
      s.goal_fits ? "fits" : "does NOT fit", s.goal_span_mm, s.dmd_axis_mm, s.band_on_dmd_min_nm,
      s.band_on_dmd_max_nm, s.nm_per_column_pitch, s.nm_per_row_pitch, s.resolution_median_nm,
      s.resolution_max_nm, s.slit_limited_nm, s.blur_limited_max_nm, s.spectral_channels, s.stripes,
      s.throughput_mean, s.throughput_min, s.power_w,
      s.second_order_max_nm > 0
          ? fmt::format("{:g}-{:g} nm", s.second_order_min_nm, s.second_order_max_nm).c_str()
          : "none",
      s.second_order_fraction);
}

}  // namespace

void add_optics_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* optics =
      app.add_subcommand("optics", "projector optics: design-space sweeps and design reports");
  optics->require_subcommand(1);

  auto sweep = std::make_shared<SweepArgs>();
  CLI::App* s = optics->add_subcommand(
      "sweep", "evaluate every design of a sweep file and rank them for its goal");
  s->footer(
      "Writes OUT: designs.csv (one row per design, units in the column names), curves.csv\n"
      "(per design and wavelength), sweep.json, summary.txt (ranked) and dispersion.png,\n"
      "resolution.png, throughput.png (needs python3-matplotlib). docs/optics.md lists the "
      "columns.\n"
      "Example: hcsl optics sweep scenes/optics/grating-lens-sweep.json -o out/sweep");
  s->add_option("sweep", sweep->sweep,
                "sweep file (JSON), e.g. scenes/optics/grating-lens-sweep.json")
      ->required();
  s->add_option("-o,--output", sweep->out, "output directory")->required();
  with_range(s->add_option("--top", sweep->top, "designs to print (all are in summary.txt)"),
             integer_at_least<std::size_t>(1))
      ->capture_default_str();
  s->add_flag("--no-plots", sweep->no_plots, "write only the tables");
  s->add_flag("--overwrite", sweep->overwrite, "replace OUT if it exists");
  s->callback([sweep, &global] { run_sweep(*sweep, global); });

  auto report = std::make_shared<ReportArgs>();
  CLI::App* r = optics->add_subcommand("report", "print the design figures of one projector file");
  r->add_option("projector", report->projector,
                "projector file, e.g. scenes/optics/thesis-projector.json")
      ->required();
  r->callback([report, &global] { run_report(*report, global); });
}

}  // namespace hcsl::tools
