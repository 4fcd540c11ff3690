// Projector optics benchmark: the 60-design sweep (floor: < 1 s at 1 nm sampling), compiling 64
// DMD frames (floor: < 0.5 s), the forward model per frame, writing a frame PNG, and the
// accuracy/cost of the wavelength step (the sweep's knob) against a 0.1 nm reference.
// Usage: optics_bench [SWEEP.json] [repetitions]   (medians over the repetitions)
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "optics/design_sweep.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/stripe_codes.hpp"

using namespace hcsl::optics;

namespace {

double median_seconds(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string sweep_file =
      argc > 1 ? argv[1] : std::string(HCSL_SOURCE_DIR) + "/scenes/optics/grating-lens-sweep.json";
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 7;
  SweepSpec spec = load_sweep(sweep_file);

  std::printf("== design sweep: %s\n", sweep_file.c_str());
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    std::size_t designs = 0;
    double eval_s = 0.0;
    double total = median_seconds(reps, [&] {
      SweepResult r = run_sweep(spec);
      designs = r.reports.size();
      eval_s = r.seconds;
    });
    std::printf(
        "  %zu designs, %d thread(s): %.3f s total (parse + evaluate; floor 1 s), %.3f s "
        "evaluating, %.2f ms/design\n",
        designs, threads, total, eval_s, 1e3 * total / static_cast<double>(designs));
  }

  // Wavelength step: median resolution and throughput of every design vs a 0.1 nm reference.
  std::printf("== wavelength step (accuracy vs cost), 60 designs\n");
  auto run_with_step = [&](double step) {
    SweepSpec s = spec;
    s.projector_document["wavelengths"]["step_nm"] = step;
    return run_sweep(s);
  };
  SweepResult reference = run_with_step(0.1);
  for (double step : {0.25, 0.5, 1.0, 2.0, 5.0}) {
    SweepResult r;
    double t = median_seconds(std::max(1, reps / 2), [&] { r = run_with_step(step); });
    double worst_res = 0.0, worst_thr = 0.0, worst_ch = 0.0;
    for (std::size_t i = 0; i < r.reports.size(); ++i) {
      const auto& a = r.reports[i].summary;
      const auto& b = reference.reports[i].summary;
      worst_res =
          std::max(worst_res, std::abs(a.resolution_median_nm / b.resolution_median_nm - 1.0));
      if (b.throughput_mean > 0)
        worst_thr = std::max(worst_thr, std::abs(a.throughput_mean / b.throughput_mean - 1.0));
      if (b.spectral_channels > 0)
        worst_ch = std::max(worst_ch, std::abs(a.spectral_channels / b.spectral_channels - 1.0));
    }
    std::printf(
        "  step %4.2f nm: %.3f s; worst relative error vs 0.1 nm: median resolution %.2e, mean "
        "throughput %.2e, channels %.2e\n",
        step, t, worst_res, worst_thr, worst_ch);
  }

  std::printf("== DMD frames (thesis projector, 64 stripes)\n");
  ProjectorDesign design = load_projector_file(spec.projector_file);
  ProjectorModel model(design, 64);
  StripeCodes codes = bernoulli_codes(64, 64, 0.5, 1);
  double build_s =
      median_seconds(reps, [&] { PatternCompiler c(model, band_between(610.0, 1e9), 1); });
  PatternCompiler compiler(model, band_between(610.0, 1e9), 1);
  std::vector<DmdFrame> frames(64);
  double compile_s = median_seconds(reps, [&] {
    for (int m = 0; m < 64; ++m)
      compiler.compile_into(codes[static_cast<std::size_t>(m)],
                            frames[static_cast<std::size_t>(m)]);
  });
  std::printf(
      "  compiler set-up %.1f ms; 64 frames compiled in %.3f s (floor 0.5 s), %.2f ms/frame (%.0f "
      "Mmirror/s)\n",
      1e3 * build_s, compile_s, 1e3 * compile_s / 64, 64 * 912 * 1140 / compile_s * 1e-6);
  double project_s = median_seconds(reps, [&] { (void)model.project(frames[0]); });
  std::printf("  forward model L(s, lambda): %.1f ms/frame (%d stripes x %d wavelengths)\n",
              1e3 * project_s, 64, model.grid().count);
  hcsl::Image img(912, 1140);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = frames[0].value[i] * 255.0f;
  const auto path = std::filesystem::temp_directory_path() / "hcsl_optics_bench_frame.png";
  double png_s = median_seconds(reps, [&] { hcsl::write_png(path, img, 8); });
  std::printf("  writing one 912 x 1140 PNG: %.1f ms (%zu bytes)\n", 1e3 * png_s,
              static_cast<std::size_t>(std::filesystem::file_size(path)));
  std::filesystem::remove(path);
  return 0;
}
