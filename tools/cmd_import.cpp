// hcsl import spc FILE -o CAPTURE: foreign single-pixel-camera data (.mat or .npy) as an SPC
// capture (spc/spc_import.hpp, docs/capture-format.md "Single-pixel captures").
#include <cstdio>
#include <memory>

#include "spc/spc_import.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

struct ImportSpcArgs {
  std::string source;
  std::string patterns = "A";
  std::string readings = "y";
  std::string dark;
  std::string shape;
  std::string order = "row-major";
  bool pairs = false;
  std::string description;
  std::string out;
  bool overwrite = false;
};

void run_import_spc(const ImportSpcArgs& a, const GlobalOptions& global) {
  GlobalScope scope(global);
  spc::SpcImportOptions o;
  o.source = a.source;
  o.patterns = a.patterns;
  o.readings = a.readings;
  o.dark = a.dark;
  spc::parse_shape(a.shape, o.width_px, o.height_px);
  o.pixel_order = spc::pixel_order_from_string(a.order);
  o.complementary_pairs = a.pairs;
  o.description = a.description;
  const spc::SpcCapture c = spc::import_spc(o, a.out, a.overwrite);
  std::printf("%s: %zu readings of %d x %d patterns (%s) -> %s\n", a.source.c_str(),
              c.readings.size(), c.width_px, c.height_px, a.order.c_str(), a.out.c_str());
}

}  // namespace

void add_import_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* cmd = app.add_subcommand("import", "turn foreign data into hcsl captures");
  cmd->require_subcommand(1);
  auto a = std::make_shared<ImportSpcArgs>();
  CLI::App* spc_cmd =
      cmd->add_subcommand("spc", "single-pixel-camera patterns + readings (.mat or .npy)");
  spc_cmd->footer(
      "FILE.mat: --A and --y name the variables (patterns K x N, readings K). FILE.npy: the\n"
      "pattern matrix itself, --y the readings .npy. Example (the Rice single-pixel camera):\n"
      "  hcsl import spc Mug32_singlepixcam.mat --A A --y y --shape 32x32 --order column-major "
      "-o mug32");
  spc_cmd->add_option("file", a->source, "the .mat file, or the patterns .npy")->required();
  spc_cmd->add_option("--A", a->patterns, "pattern matrix variable (.mat)")->capture_default_str();
  spc_cmd->add_option("--y", a->readings, "readings variable (.mat) or readings .npy")
      ->capture_default_str();
  spc_cmd->add_option("--dark", a->dark, "dark readings variable (.mat) or .npy (optional)");
  spc_cmd->add_option("--shape", a->shape, "image WIDTHxHEIGHT in pixels, e.g. 32x32")->required();
  with_range(spc_cmd->add_option("--order", a->order,
                                 "how each pattern row maps to pixels: row-major (NumPy) or "
                                 "column-major (MATLAB A(:))"),
             one_of({"row-major", "column-major"}))
      ->capture_default_str();
  spc_cmd->add_flag("--complementary-pairs", a->pairs,
                    "rows 2k and 2k+1 are a pattern and its complement");
  spc_cmd->add_option("--description", a->description, "free text stored in the provenance");
  spc_cmd->add_option("-o,--output", a->out, "capture directory to write")->required();
  spc_cmd->add_flag("--overwrite", a->overwrite, "replace OUT if hcsl wrote it");
  spc_cmd->callback([a, &global] { run_import_spc(*a, global); });
}

}  // namespace hcsl::tools
