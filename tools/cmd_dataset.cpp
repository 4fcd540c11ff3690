// hcsl dataset vehicles -o OUT_DIR: synthetic infrared vehicle data sets (thesis ch. 5).
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "study/shard.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "tools/shard_option.hpp"
#include "vehicles/dataset_writer.hpp"

namespace hcsl::tools {

namespace {

namespace veh = hcsl::vehicles;

struct DatasetArgs {
  std::string kind = "chips";
  std::string counts;
  int per_class = 0;
  std::string out;
  std::string preview;
  bool overwrite = false;
  double snr_db = 0.0;
  std::vector<double> band;
  std::string shard = "1/1";
  veh::DatasetOptions options;
};

std::vector<int> parse_counts(const std::string& text) {
  const std::string expected =
      "expected 3 comma-separated whole numbers from 0 to 1000000 like 196,86,82, got " +
      (text.empty() ? std::string("''") : text);
  std::vector<int> counts;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::string value = item;
    if (!integer_in(0, 1000000).test(value).empty()) throw UsageError("--counts", expected);
    counts.push_back(std::stoi(value));
  }
  if (counts.size() != static_cast<std::size_t>(veh::kVehicleClassCount))
    throw UsageError("--counts", expected);
  return counts;
}

void run_vehicles(DatasetArgs& args, const GlobalOptions& global, const CLI::App& cmd) {
  GlobalScope scope(global);
  veh::DatasetOptions o = args.options;
  o.kind = veh::parse_kind(args.kind);
  const bool per_class = cmd.count("--per-class") > 0;
  if (cmd.count("--counts") && per_class)
    throw UsageError("--counts", "give either --counts or --per-class, not both");
  if (cmd.count("--counts")) o.counts = parse_counts(args.counts);
  if (per_class) o.counts.assign(veh::kVehicleClassCount, args.per_class);
  if (cmd.count("--snr-db")) o.snr_db = args.snr_db;
  {
    const study::Shard shard = study::parse_shard(args.shard);
    o.shard_index = shard.index;
    o.shard_count = shard.count;
  }
  if (!args.band.empty()) {
    o.band_lo_um = args.band[0];
    o.band_hi_um = args.band[1];
  }
  // Every option is checked before anything is written; what the options alone rule out (a
  // band with LO >= HI, a chip too small for the vehicle) is a usage error.
  try {
    veh::validate(veh::resolve(o));
  } catch (const ValueError& e) {
    const std::string what = e.what();
    const auto space = what.find(' ');
    if (what.rfind("--", 0) == 0 && space != std::string::npos)
      throw UsageError(what.substr(0, space), what.substr(space + 1));
    throw UsageError(what);
  }
  const veh::DatasetSummary s =
      veh::write_vehicle_dataset(o, args.out, args.overwrite, args.preview);
  std::printf("%d %s images of %d x %d px (3 classes) -> %s (%.2f s, %.2f ms per image)\n",
              s.images, veh::kind_name(o.kind), s.height_px, s.width_px, args.out.c_str(),
              s.total_seconds, 1e3 * s.render_seconds / s.images);
}

}  // namespace

void add_dataset_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* dataset =
      app.add_subcommand("dataset", "generate synthetic data sets (infrared vehicles)");
  dataset->require_subcommand(1);
  auto args = std::make_shared<DatasetArgs>();
  veh::DatasetOptions& o = args->options;
  CLI::App* cmd = dataset->add_subcommand(
      "vehicles",
      "synthetic LWIR vehicle images: full-size pickup, compact sedan, mid-size pickup");
  cmd->footer(
      "Kinds:\n"
      "  chips      64 x 64 background-subtracted chips, one vehicle centred, all headings\n"
      "             (default counts 196,86,82 as in the thesis)\n"
      "  video      64 x 256 frames of a vehicle driving an elliptical route over a textured\n"
      "             ground, one vehicle and background per lap (default 2752,3598,2155)\n"
      "  composite  256 x 256 vehicles on a textured ground; --translate, --occlusion, --vehicles\n"
      "Writes OUT_DIR/<class>/<class>_NNNN.png (16-bit grayscale) and OUT_DIR/dataset.json\n"
      "(classes in index order, image_size, count_per_class, value_scale, every option and the\n"
      "seed). The same seed gives identical files for any --threads. Nothing is left at OUT_DIR\n"
      "if the run fails. See docs/vehicles.md.\n"
      "Examples:\n"
      "  hcsl dataset vehicles --kind chips -o out/chips\n"
      "  hcsl dataset vehicles --kind video --per-class 360 -o out/video\n"
      "  hcsl dataset vehicles --kind composite --translate 40 --occlusion 0.3 -o out/comp");
  with_range(cmd->add_option("--kind", args->kind, "chips, video or composite"),
             one_of({"chips", "video", "composite"}))
      ->capture_default_str();
  cmd->add_option(
      "--counts", args->counts,
      "images per class, in class order: full_size_pickup,compact_sedan,mid_size_pickup");
  with_range(
      cmd->add_option("--per-class", args->per_class, "the same number of images for every class"),
      integer_in(1, 1000000));
  with_range(
      cmd->add_option("--size", o.size,
                      "image side in px, a power of two (video: the height; width = 4 x height); "
                      "default 64 (chips, video), 256 (composite)"),
      power_of_two_in(8, 4096));
  with_range(cmd->add_option(
                 "--pixel-m", o.pixel_size_m,
                 "pixel size in metres (default: 7.04 m / size for chips, 9.6 m / size for video, "
                 "28.16 m / size for composites)"),
             number_above(0.0));
  with_range(cmd->add_option("--seed", o.seed, "random seed"), integer_at_least<std::uint64_t>(0))
      ->capture_default_str();
  with_range(
      cmd->add_option("--supersampling", o.supersampling, "s x s rays per pixel (anti-aliasing)"),
      integer_in(1, 16))
      ->capture_default_str();
  with_range(cmd->add_option("--elevation", o.elevation_deg,
                             "camera elevation above the horizon, degrees"),
             number_between(10.0, 90.0))
      ->capture_default_str();
  with_range(
      cmd->add_option("--elevation-jitter", o.elevation_jitter_deg, "uniform +- degrees per image"),
      number_between(0.0, 80.0))
      ->capture_default_str();
  with_range(cmd->add_option("--scale-jitter", o.scale_jitter, "pixel size x (1 +- this), uniform"),
             number_between(0.0, 0.2))
      ->capture_default_str();
  with_range(
      cmd->add_option("--dims-jitter", o.dims_jitter, "vehicle length/width/height x (1 +- this)"),
      number_between(0.0, 0.2))
      ->capture_default_str();
  with_range(cmd->add_option("--temp-jitter-k", o.thermal.part_sigma_k,
                             "per-part temperature sigma, K (hood and exhaust: --engine-jitter-k)"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--engine-jitter-k", o.thermal.engine_sigma_k,
                             "hood/exhaust temperature sigma, K"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--ambient-jitter-k", o.thermal.ambient_sigma_k,
                             "common temperature offset sigma per vehicle, K"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--ground-k", o.ground.temperature_k, "mean ground temperature, K"),
             number_above(0.0))
      ->capture_default_str();
  with_range(
      cmd->add_option("--ground-amplitude-k", o.ground.amplitude_k, "ground texture amplitude, K"),
      number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--sky-k", o.sky_temperature_k,
                             "sky temperature reflected by surfaces, K (0: none)"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(
      cmd->add_option("--band", args->band, "spectral band LO HI in micrometres (default 8 14)"),
      number_above(0.0))
      ->expected(2);
  with_range(cmd->add_option("--netd-mk", o.netd_mk,
                             "sensor NETD in mK (temporal Gaussian noise; 0: clean)"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(
      cmd->add_option("--snr-db", args->snr_db,
                      "Gaussian noise at this SNR in dB on the stored values (replaces --netd-mk)"),
      finite_number());
  with_range(
      cmd->add_option("--fpn-mk", o.fpn_mk, "fixed-pattern offset noise in mK (video, composite)"),
      number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--translate", o.translate_px,
                             "composites: random shift of the vehicle, +- px"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--occlusion", o.occlusion,
                             "composites: fraction of the vehicle hidden by an occluder (0..0.9)"),
             number_between(0.0, 0.9))
      ->capture_default_str();
  with_range(cmd->add_option("--vehicles", o.vehicles_per_image,
                             "composites: vehicles per image (same class)"),
             integer_in(1, 8))
      ->capture_default_str();
  with_range(
      cmd->add_option("--frames-per-lap", o.frames_per_lap, "video: frames per lap of the route"),
      integer_at_least<int>(8))
      ->capture_default_str();
  cmd->add_option("-o,--output", args->out, "data set directory to write")->required();
  cmd->add_flag("--overwrite", args->overwrite, "replace OUT_DIR if it exists");
  with_range(cmd->add_option("--shard", args->shard,
                             "K/N: render only images k with k mod N = K - 1 (same names and "
                             "bytes as in the whole set)"),
             shard_range())
      ->capture_default_str();
  cmd->add_option(
      "--preview", args->preview,
      "also write an 8-bit contact sheet PNG here (one row per class, 4-8 images each)");
  cmd->callback([args, &global, cmd] { run_vehicles(*args, global, *cmd); });
}

}  // namespace hcsl::tools
