// hcsl patterns PATTERNS.json -o OUT: DMD frames (912 x 1140 PNG) for the LightCrafter 4500,
// the frame list and the capture.json skeleton an acquisition fills in;
// hcsl patterns PATTERNS.json --decode FRAME.png: what a frame passes, stripe by stripe.
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <tuple>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/capture.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "optics/bit_planes.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/pattern_file.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"

namespace hcsl::tools {

namespace {

namespace fs = std::filesystem;

struct PatternsArgs {
  std::string file, out, decode;
  bool overwrite = false, pack_24bit = false;
};

// The display list packed 24 patterns per 24-bit RGB video frame (pattern sequence mode).
std::string write_packed(const fs::path& dir, const std::vector<optics::DmdFrame>& frames,
                         const std::vector<std::string>& labels) {
  fs::create_directories(dir / "dmd-24bit");
  std::string list =
      "# 24-bit video frames for LightCrafter pattern sequence mode: file bit_plane dmd_frame\n"
      "# bit planes in DLPC350 order: 0-7 = G0-G7, 8-15 = R0-R7, 16-23 = B0-B7\n";
  const std::size_t per = static_cast<std::size_t>(optics::kPatternsPerVideoFrame);
  const std::size_t groups = (frames.size() + per - 1) / per;
  tbb::parallel_for(std::size_t{0}, groups, [&](std::size_t g) {
    std::vector<const optics::DmdFrame*> group;
    for (std::size_t k = g * per; k < std::min(frames.size(), (g + 1) * per); ++k)
      group.push_back(&frames[k]);
    write_png_rgb8(dir / "dmd-24bit" / fmt::format("video_{:04d}.png", g), frames[0].columns,
                   frames[0].rows, optics::pack_bit_planes(group));
  });
  for (std::size_t k = 0; k < frames.size(); ++k)
    list += fmt::format("dmd-24bit/video_{:04d}.png {} {}\n", k / per, k % per, labels[k]);
  return list;
}

Image to_image(const optics::DmdFrame& f) {
  Image img(f.columns, f.rows);
  for (std::size_t i = 0; i < f.value.size(); ++i) img.data[i] = std::round(f.value[i] * 255.0f);
  return img;
}

optics::DmdFrame from_image(const Image& img) {
  optics::DmdFrame f;
  f.rows = img.height;
  f.columns = img.width;
  f.value.resize(img.data.size());
  for (std::size_t i = 0; i < img.data.size(); ++i) f.value[i] = img.data[i] / 255.0f;
  return f;
}

void run_decode(const PatternsArgs& args, const optics::PatternFile& pf) {
  optics::ProjectorModel model(pf.design, pf.stripes);
  int bits = 8;
  Image img = read_png(args.decode, &bits);
  if (bits != 8)
    throw ValueError(args.decode + ": expected an 8-bit DMD frame (as hcsl patterns writes)");
  optics::DecodedFrame d;
  try {
    d = optics::decode_frame(model, from_image(img));
  } catch (const ValueError& e) {  // a frame of the wrong size: name the file
    throw ValueError(args.decode + ": " + e.what());
  }
  std::string code;
  for (auto c : d.code) code += c ? '1' : '0';
  std::printf("%s: code %s\n", args.decode.c_str(), code.c_str());
  for (int s = 0; s < pf.stripes; ++s) {
    const auto& bands = d.passbands_nm[static_cast<std::size_t>(s)];
    if (bands.empty()) continue;
    std::string text;
    for (const auto& [a, b] : bands)
      text += fmt::format("{}{:.1f}-{:.1f}", text.empty() ? "" : ", ", a, b);
    std::printf("  stripe %3d: %s nm\n", s, text.c_str());
  }
}

void run_patterns(const PatternsArgs& args, const GlobalOptions& global) {
  GlobalScope scope(global);
  optics::PatternFile pf = optics::load_pattern_file(args.file);
  if (!args.decode.empty()) return run_decode(args, pf);
  optics::ProjectorModel model(pf.design, pf.stripes);
  // Compilers per set (the per-mirror lookup is built once), then every frame in parallel:
  // PNG encoding, not compiling, is most of the time.
  const std::vector<std::unique_ptr<optics::PatternCompiler>> compilers =
      optics::make_pattern_compilers(pf, model);
  StagedDirectory out(args.out, args.overwrite);
  fs::create_directories(out.staging() / "dmd");

  Capture skeleton;
  skeleton.geometry.volume_voxels = {pf.stripes, pf.stripes, pf.stripes};
  skeleton.geometry.frame_width_px = pf.stripes;
  skeleton.geometry.frame_height_px = pf.stripes;
  std::string list = "# DMD frames in display order: file set pattern bits (hcsl patterns " +
                     std::string(kVersion) + ", " + args.file + ")\n";
  struct Job {
    std::size_t set, pattern;
    std::string name;
  };
  std::vector<Job> jobs;
  for (std::size_t i = 0; i < pf.sets.size(); ++i) {
    const auto& s = pf.sets[i];
    PatternSet ps;
    ps.name = s.set.name;
    ps.stripes = pf.stripes;
    ps.codes = s.set.codes;
    std::tie(ps.band_min_nm, ps.band_max_nm) = s.band.envelope_nm();
    ps.exposure_s = s.set.exposure_s;
    skeleton.pattern_sets.push_back(ps);
    for (std::size_t m = 0; m < s.set.codes.size(); ++m) {
      jobs.push_back({i, m, fmt::format("{}_{:04d}.png", s.set.name, m)});
      list += fmt::format("dmd/{} {} {} {}\n", jobs.back().name, s.set.name, m, pf.bits);
      skeleton.frames.push_back({"frames/" + jobs.back().name, s.set.name, static_cast<int>(m)});
    }
  }
  Progress progress("dmd frames", static_cast<std::int64_t>(jobs.size()));
  const auto start = std::chrono::steady_clock::now();
  if (args.pack_24bit && pf.bits != 1)
    throw ValueError(args.file + ": --pack-24bit packs binary frames; this file has \"bits\": 8");
  std::vector<optics::DmdFrame> kept(args.pack_24bit ? jobs.size() : 0);
  tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t j) {
    const Job& job = jobs[j];
    optics::DmdFrame frame = compilers[job.set]->compile(pf.sets[job.set].set.codes[job.pattern]);
    write_png(out.staging() / "dmd" / job.name, to_image(frame), 8);
    if (args.pack_24bit) kept[j] = std::move(frame);
    progress.step();
  });
  progress.finish();
  if (args.pack_24bit) {
    std::vector<std::string> labels;
    for (const auto& j : jobs) labels.push_back("dmd/" + j.name);
    write_text_file(out.staging() / "video_frames.txt", write_packed(out.staging(), kept, labels));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t total = jobs.size();
  write_text_file(out.staging() / "frames.txt", list);
  write_capture_json(out.staging(), skeleton);
  out.commit();
  std::printf(
      "%zu DMD frames (%d stripes, %d-bit, %d mirror lines per stripe) -> %s/dmd; frames.txt; "
      "capture.json "
      "skeleton (camera frames go to frames/, fill in geometry and camera)\n",
      total, pf.stripes, pf.bits, model.lines_per_stripe(), args.out.c_str());
  log_info(fmt::format("compiling and writing {:.3f} s ({:.2f} ms per frame)", seconds,
                       1e3 * seconds / static_cast<double>(std::max<std::size_t>(total, 1))));
}

}  // namespace

void add_patterns_command(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<PatternsArgs>();
  CLI::App* cmd =
      app.add_subcommand("patterns", "compile stripe codes and spectral bands into DMD frames");
  cmd->footer(
      "Writes OUT: dmd/<set>_<mmmm>.png (912 x 1140, 8-bit gray, 0/255 for binary frames, the\n"
      "DLP4500's diamond layout), frames.txt (display order) and capture.json, the skeleton of "
      "the\n"
      "capture an acquisition fills in (camera frames listed as frames/<set>_<mmmm>.png).\n"
      "Example: hcsl patterns scenes/optics/red-cyan-patterns.json -o out/patterns\n"
      "         hcsl patterns scenes/optics/red-cyan-patterns.json --decode "
      "out/patterns/dmd/red_0000.png");
  cmd->add_option("patterns", args->file,
                  "patterns file (JSON), e.g. scenes/optics/red-cyan-patterns.json")
      ->required();
  cmd->add_option("-o,--output", args->out, "output directory");
  cmd->add_option("--decode", args->decode,
                  "print which stripes and wavelengths this DMD frame passes");
  cmd->add_flag(
      "--pack-24bit", args->pack_24bit,
      "also pack the binary frames 24 per 24-bit RGB video frame (dmd-24bit/, video_frames.txt) "
      "for the LightCrafter's pattern sequence mode over HDMI");
  cmd->add_flag("--overwrite", args->overwrite, "replace OUT if it exists");
  cmd->callback([args, &global] {
    if (args->out.empty() && args->decode.empty())
      throw UsageError("--output", "required (or --decode FRAME.png)");
    run_patterns(*args, global);
  });
}

}  // namespace hcsl::tools
