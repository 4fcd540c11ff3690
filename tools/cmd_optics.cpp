// hcsl optics sweep SWEEP.json -o OUT: design-space studies of the projector optics;
// hcsl optics report PROJECTOR.json: the same figures for one design;
// hcsl optics bands --design PROJECTOR.json --materials SCENE_OR_SPECTRA --bands J -o OUT: the J
// bands that best condition the materials' response matrix (optics/band_design.hpp), written as
// a patterns file.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "optics/band_design.hpp"
#include "optics/design_sweep.hpp"
#include "recon/response_matrix.hpp"
#include "scene/scene_file.hpp"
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

struct BandsArgs {
  std::string design, materials, out;
  std::vector<std::string> only;
  int bands = 0;
  std::optional<double> min_nm, max_nm;
  double min_width_nm = 10.0;
  int lines_per_segment = 4;
  std::optional<int> stripes;
  int patterns = 32;
  double exposure_s = 0.1;
  std::int64_t seed = 1;
  bool overwrite = false;
};

// A scene file's materials (with "volume") or a spectra file's; `only` picks and orders them.
std::vector<optics::BandMaterial> band_materials(const BandsArgs& args, int& scene_stripes) {
  const ConfigNode root = ConfigNode::load_file(args.materials);
  std::vector<optics::BandMaterial> all;
  if (root.has("volume")) {
    const scene::Scene s = scene::load_scene(args.materials);
    scene_stripes = s.projector.stripes;
    for (const auto& m : s.volume.materials)
      all.push_back(
          {m.material.name, m.material.scattering_per_mm, m.material.scattering_spectrum});
  } else if (root.has("materials")) {
    all = optics::load_band_materials(args.materials);
  } else {
    throw ValueError(args.materials +
                     ": expected a scene file (with \"volume\") or a spectra file (with "
                     "\"materials\": [{\"name\", \"scattering_spectrum\"}, ...])");
  }
  if (args.only.empty()) return all;
  std::vector<optics::BandMaterial> picked;
  for (const auto& name : args.only) {
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const auto& m) { return m.name == name; });
    if (it == all.end()) {
      std::string known;
      for (const auto& m : all) known += (known.empty() ? "" : ", ") + m.name;
      throw ValueError(args.materials + ": --material '" + name +
                       "' is not a material of the file (" + known + ")");
    }
    picked.push_back(*it);
  }
  return picked;
}

double response_condition_number(const std::vector<std::string>& materials,
                                 const std::vector<double>& r, int bands, int k_count) {
  recon::ResponseMatrix m;
  m.materials = materials;
  m.scattering_per_mm.resize(bands, k_count);
  for (int j = 0; j < bands; ++j)
    for (int k = 0; k < k_count; ++k)
      m.scattering_per_mm(j, k) = r[static_cast<std::size_t>(j) * k_count + k];
  return recon::analyse_separability(m).condition_number;
}

void run_bands(const BandsArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  int scene_stripes = 0;
  const std::vector<optics::BandMaterial> materials = band_materials(args, scene_stripes);
  std::vector<std::string> names;
  for (const auto& m : materials) names.push_back(m.name);
  const optics::ProjectorDesign design = optics::load_projector_file(args.design);
  const int stripes = args.stripes.value_or(scene_stripes > 0 ? scene_stripes : 64);
  const optics::ProjectorModel model(design, stripes);
  optics::BandDesignOptions o;
  o.bands = args.bands;
  o.min_nm = args.min_nm;
  o.max_nm = args.max_nm;
  o.min_width_nm = args.min_width_nm;
  o.lines_per_segment = args.lines_per_segment;
  const optics::BandDesign d =
      optics::design_bands(model, materials, o, [&](const std::vector<double>& r, int j, int k) {
        return response_condition_number(names, r, j, k);
      });
  // The patterns file (hcsl patterns), its pattern sets as a scene fragment, and the design.
  StagedDirectory out(args.out, args.overwrite);
  const auto out_abs = std::filesystem::absolute(args.out);
  const std::string projector =
      std::filesystem::relative(std::filesystem::absolute(args.design), out_abs).generic_string();
  nlohmann::json sets = nlohmann::json::array(), bands = nlohmann::json::array();
  for (std::size_t j = 0; j < d.bands.size(); ++j) {
    const auto& b = d.bands[j];
    const std::string name = fmt::format("b{}_{:.0f}", j + 1, 0.5 * (b.min_nm + b.max_nm));
    nlohmann::json band = {{"min_nm", b.min_nm}, {"max_nm", b.max_nm}};
    sets.push_back({{"name", name},
                    {"patterns", args.patterns},
                    {"probability", 0.5},
                    {"seed", args.seed + static_cast<std::int64_t>(j)},
                    {"exposure_s", args.exposure_s},
                    {"band", band}});
    nlohmann::json responses = nlohmann::json::object();
    for (std::size_t k = 0; k < names.size(); ++k) responses[names[k]] = b.scattering_per_mm[k];
    bands.push_back({{"name", name},
                     {"min_nm", b.min_nm},
                     {"max_nm", b.max_nm},
                     {"dmd_dispersion_lines", {b.first_line, b.last_line}},
                     {"scattering_per_mm", responses},
                     {"photons_per_s_per_stripe", b.photons_per_s}});
  }
  write_text_file(out.staging() / "patterns.json", nlohmann::json{{"projector", projector},
                                                                  {"stripes", stripes},
                                                                  {"bits", 1},
                                                                  {"seed", args.seed},
                                                                  {"pattern_sets", sets}}
                                                           .dump(2) +
                                                       "\n");
  write_text_file(out.staging() / "pattern_sets.json",
                  nlohmann::json{{"pattern_sets", sets}}.dump(2) + "\n");
  write_text_file(out.staging() / "band_design.json",
                  nlohmann::json{{"design", args.design},
                                 {"materials_file", args.materials},
                                 {"materials", names},
                                 {"range_nm", {d.range_min_nm, d.range_max_nm}},
                                 {"min_width_nm", args.min_width_nm},
                                 {"segments", d.segments},
                                 {"lines_per_segment", args.lines_per_segment},
                                 {"coarse_cells", d.coarse_cells},
                                 {"coarse_candidates", d.coarse_candidates},
                                 {"coarse_condition_number", d.coarse_condition_number},
                                 {"evaluations", d.evaluations},
                                 {"sweeps", d.sweeps},
                                 {"condition_number", d.condition_number},
                                 {"bands", bands},
                                 {"seconds", d.seconds}}
                          .dump(2) +
                      "\n");
  out.commit();
  std::printf(
      "%zu bands for %zu materials over %.1f-%.1f nm: condition number %.4g (coarse %.4g; "
      "%ld partitions on %d cells, %ld evaluations, %d sweeps, %.2f s)\n",
      d.bands.size(), names.size(), d.range_min_nm, d.range_max_nm, d.condition_number,
      d.coarse_condition_number, d.coarse_candidates, d.coarse_cells, d.evaluations, d.sweeps,
      d.seconds);
  std::printf("%-10s %16s", "band", "nm");
  for (const auto& n : names) std::printf(" %12s", n.c_str());
  std::printf("\n");
  for (std::size_t j = 0; j < d.bands.size(); ++j) {
    std::printf("%-10s %7.1f-%-8.1f", sets[j]["name"].get<std::string>().c_str(), d.bands[j].min_nm,
                d.bands[j].max_nm);
    for (double r : d.bands[j].scattering_per_mm) std::printf(" %12.5g", r);
    std::printf("\n");
  }
  std::printf("-> %s (patterns.json, pattern_sets.json, band_design.json)\n", args.out.c_str());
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

  auto bands = std::make_shared<BandsArgs>();
  CLI::App* b = optics->add_subcommand(
      "bands", "propose J bands (DMD line ranges) that best separate the materials for unmixing");
  b->footer(
      "Minimises the condition number of the unit-column response matrix (docs/optics.md: an\n"
      "exhaustive search over coarse cut points, then coordinate refinement of every band edge).\n"
      "Writes OUT: patterns.json (for hcsl patterns), pattern_sets.json (a scene's\n"
      "projector.pattern_sets) and band_design.json (bands, responses, condition number).\n"
      "Example: hcsl optics bands --design scenes/optics/thesis-projector.json \\\n"
      "  --materials scenes/spectral/three-dyes-64.json --bands 4 -o out/bands");
  b->add_option("--design", bands->design,
                "projector file, e.g. scenes/optics/thesis-projector.json")
      ->required();
  b->add_option("--materials", bands->materials,
                "scene file (its materials) or spectra file ({\"materials\": [...]})")
      ->required();
  b->add_option("--material", bands->only, "material(s) to separate, in this order (default: all)");
  with_range(b->add_option("--bands", bands->bands, "number of bands J (>= materials)"),
             integer_in(1, 64))
      ->required();
  with_range(b->add_option("--min-nm", bands->min_nm,
                           "shortest wavelength a band may use (default: the design's band)"),
             finite_number());
  with_range(b->add_option("--max-nm", bands->max_nm,
                           "longest wavelength a band may use (default: the design's band)"),
             finite_number());
  with_range(b->add_option("--min-width-nm", bands->min_width_nm, "narrowest band, nm"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(b->add_option("--lines-per-segment", bands->lines_per_segment,
                           "refinement resolution in DMD dispersion lines"),
             integer_in(1, 1024))
      ->capture_default_str();
  with_range(b->add_option("--stripes", bands->stripes,
                           "projector stripes (default: the scene's, else 64)"),
             integer_in(1, 1 << 16));
  with_range(b->add_option("--patterns", bands->patterns, "patterns per set in patterns.json"),
             integer_in(1, 1 << 20))
      ->capture_default_str();
  with_range(b->add_option("--exposure-s", bands->exposure_s, "exposure per set in patterns.json"),
             number_above(0.0))
      ->capture_default_str();
  with_range(b->add_option("--seed", bands->seed, "first set's code seed (set j: seed + j)"),
             integer_in(0, INT32_MAX))
      ->capture_default_str();
  b->add_option("-o,--output", bands->out, "output directory")->required();
  b->add_flag("--overwrite", bands->overwrite, "replace OUT if it exists");
  b->callback([bands, &global] { run_bands(*bands, global); });
}

}  // namespace hcsl::tools
