// Attenuation correction through the operator (recon/attenuation.hpp): time and iterations of
// the fixed point on attenuated captures, against the same reconstruction without it in the
// same run (the baseline). Cases: per set on calibrated (v2) captures (the perspective 32^3 bench
// scene with 5x the paper, and dove-45-32, ray-march twin, noise-free) and joint unmixing on
// aligned spectral captures (red-c-cyan-v-32 and eight-bands-four-dyes-32 with the scene's noisy
// camera, three-dyes-64 noise-free). Medians of `repeats` runs; error = the worst material's
// relative L2 against the truth density. Usage: attenuation_bench [repeats]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/median_seconds.hpp"
#include "core/capture.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

struct Case {
  const char* label;
  const char* scene;
  double density_scale;
  bool noise;
};

double worst_error(const recon::Reconstruction& r, const scene::Scene& s) {
  double worst = 0.0;
  auto error = [](const scene::DenseGrid& got, const scene::DenseGrid& truth) {
    return (recon::from_grid(got) - recon::from_grid(truth)).norm() /
           recon::from_grid(truth).norm();
  };
  if (r.unmixing) {
    for (const auto& m : r.unmixing->materials)
      for (const auto& t : s.volume.materials)
        if (t.material.name == m.name) worst = std::max(worst, error(m.density, t.density));
  } else {
    worst = error(r.sets.at(0).density, s.volume.materials.at(0).density);
  }
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const Case cases[] = {
      {"perspective-32, 5x paper (v2)", "bench/perspective-two-planes-32.json", 5.0, false},
      {"dove-45-32 (v2)", "bench/dove-45-32.json", 1.0, false},
      {"red-c-cyan-v-32 unmixed", "thesis/red-c-cyan-v-32.json", 1.0, true},
      {"eight-bands-four-dyes unmixed", "spectral/eight-bands-four-dyes-32.json", 1.0, true},
      {"three-dyes-64 unmixed", "spectral/three-dyes-64.json", 1.0, false},
  };
  const fs::path dir = fs::temp_directory_path() / "hcsl-attenuation-bench";
  std::printf("%-32s %9s %9s %7s %6s %7s %10s %10s\n", "case", "off s", "on s", "ratio", "iters",
              "solves", "error off", "error on");
  for (const Case& c : cases) {
    scene::SceneOverrides o;
    o.noise = c.noise;
    o.attenuation = true;
    scene::Scene s = scene::load_scene(fs::path(HCSL_SOURCE_DIR) / "scenes" / c.scene, o);
    for (auto& m : s.volume.materials) {
      m.material.scattering_per_mm *= c.density_scale;
      m.material.absorption_per_mm *= c.density_scale;
    }
    twin::write_simulated_capture(s, twin::simulate_frames(s), dir, true);
    const Capture capture = read_capture(dir);
    recon::ReconstructOptions options;
    options.progress = [](double) {};
    recon::Reconstruction on, off;
    options.attenuation_correction = false;
    const double off_s =
        bench::median_seconds(repeats, [&] { off = recon::reconstruct_capture(capture, options); });
    options.attenuation_correction = true;
    const double on_s =
        bench::median_seconds(repeats, [&] { on = recon::reconstruct_capture(capture, options); });
    const recon::AttenuationReport& a =
        on.unmixing ? on.unmixing->report.attenuation : on.report.sets.at(0).attenuation;
    std::printf("%-32s %9.2f %9.2f %7.2f %6d %7d %10.3g %10.3g  %s\n", c.label, off_s, on_s,
                on_s / off_s, a.iterations, a.solves, worst_error(off, s), worst_error(on, s),
                a.stop_reason.c_str());
  }
  fs::remove_all(dir);
  return 0;
}
