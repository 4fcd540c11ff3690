// fidelity_auto_bench: `--fidelity auto` on every shipped twin scene, against the reference
// setting R and a fixed "everything on" setting, in the same run.
//   For each scene (camera noise off): the frames of
//     auto  twin::simulate_frames_auto(scene, TOL) (twin/fidelity_auto.hpp),
//     R     twin::with_reference_fidelity (ray-march where it applies, attenuation as the scene
//           says, shadow rays, S = 8, double accumulation, single scattering),
//     on    R with float accumulation (what `hcsl simulate` runs with every knob on: the CLI
//           cannot ask for double accumulation),
//   the relative L2 error of auto's and on's frames against R's (over every pixel of every
//   frame), and each setting's simulate_frames wall time (median of `repeats` runs; scene
//   loading not included), with the ratios R / auto and on / auto, and the part of the last
//   run spent combining the basis with the patterns (float or double accumulation; the rest is
//   the basis, the same work for equal integrator settings).
//   --sweep adds, per ray-march scene, the evidence behind the sub-pixel and light rules: the
//   footprint statistics auto reads (a superpixel's footprint at the volume's centre in voxels
//   and in stripes, and J, the RMS optical-depth jump across a voxel) and the frame error
//   against R of S = 1, 2, 4 (shadow rays) and of the cached light grid at S = 1, 2, 4, 8,
//   with their times.
//   --skip-on leaves the "on" setting out (it differs from R by float accumulation only; for
//   the heavy scenes).
// Usage: fidelity_auto_bench [--tol TOL] [--repeats N] [--sweep] [--skip-on] [SCENE.json ...]
//   (default: every shipped camera-stack scene under scenes/thesis, gu2008, bench, spectral;
//   repeats 3, TOL 1e-3; perspective-two-planes-256 takes ~4 min (R 181 s) and milk-in-tank-128
//   ~20 min at R's S = 8 with shadow rays on the loaded 2-core machine)
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/median_seconds.hpp"
#include "scene/scene_file.hpp"
#include "twin/fidelity_auto.hpp"
#include "twin/simulate.hpp"
#include "twin/tradeoff.hpp"

using namespace hcsl;

namespace {

const char* const kScenes[] = {"thesis/bw-two-planes-32.json",
                               "thesis/bw-two-planes-128.json",
                               "thesis/red-cyan-planes-32.json",
                               "thesis/red-c-cyan-v-32.json",
                               "gu2008/ec-cv-slabs.json",
                               "bench/dove-45-32.json",
                               "bench/perspective-two-planes-32.json",
                               "bench/perspective-two-planes-128.json",
                               "bench/perspective-two-planes-256.json",
                               "bench/milk-in-tank-64.json",
                               "bench/milk-in-tank-128.json",
                               "spectral/eight-bands-four-dyes-32.json",
                               "spectral/three-dyes-64.json",
                               "spectral/red-c-cyan-v-perspective-32.json"};

std::string short_choice(const twin::FidelityChoice& c) {
  std::string out;
  for (const auto& d : c.decisions) {
    if (d.knob == twin::Knob::scattering_order) continue;
    if (!out.empty()) out += " ";
    out += d.value;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  double tol = twin::kDefaultFidelityTolerance;
  int repeats = 3;
  std::vector<std::string> files;
  bool sweep = false, skip_on = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: fidelity_auto_bench [--tol TOL] [--repeats N] [SCENE.json ...]\n");
      return 0;
    }
    if (a == "--tol" && i + 1 < argc) {
      tol = std::atof(argv[++i]);
    } else if (a == "--skip-on") {
      skip_on = true;
    } else if (a == "--sweep") {
      sweep = true;
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      files.push_back(a);
    }
  }
  if (files.empty())
    for (const char* f : kScenes) files.push_back(std::string(HCSL_SOURCE_DIR) + "/scenes/" + f);

  std::printf("fidelity auto:%g, medians of %d runs of simulate_frames (noise off)\n", tol,
              repeats);
  std::printf(
      "| scene | auto choice | auto error vs R | on error vs R | auto (s) | R (s) | on (s) | R / "
      "auto | on / auto | patterns auto / R (s) |\n|---|---|---|---|---|---|---|---|---|---|\n");
  int failures = 0;
  for (const std::string& file : files) {
    try {
      scene::SceneOverrides quiet;
      quiet.noise = false;
      const scene::Scene scene = scene::load_scene(file, quiet);
      twin::FidelityChoice choice;
      twin::SimulatedFrames fa, fr, fo;
      const double t_auto = bench::median_seconds(
          repeats, [&] { fa = twin::simulate_frames_auto(scene, tol, &choice); });
      twin::SimulateExtras ref_extras;
      const scene::Scene reference = twin::with_reference_fidelity(scene, &ref_extras);
      const double t_ref = bench::median_seconds(
          repeats, [&] { fr = twin::simulate_frames(reference, ref_extras); });
      const double t_on = skip_on ? NAN : bench::median_seconds(repeats, [&] {
        fo = twin::simulate_frames(reference, {});
      });
      const double e_auto = twin::relative_frame_error(fa.frames, fr.frames);
      const double e_on = skip_on ? NAN : twin::relative_frame_error(fo.frames, fr.frames);
      if (!(e_auto <= tol)) ++failures;
      std::printf("| %s | %s | %.2g | %.2g | %.3f | %.3f | %.3f | %.2f | %.2f | %.3f / %.3f |\n",
                  scene.name.c_str(), short_choice(choice).c_str(), e_auto, e_on, t_auto, t_ref,
                  t_on, t_ref / t_auto, t_on / t_auto, fa.patterns_seconds, fr.patterns_seconds);
      std::fflush(stdout);
      if (sweep && reference.simulation.integrator == scene::Integrator::ray_march) {
        std::string line = fmt::format(
            "|   sweep {}: footprint {:.3g} mm = {:.3g} voxels, {:.3g} stripes; tau bound {:.3g}; "
            "light jump rms {:.3g}",
            scene.name, choice.footprint_mm, choice.footprint_voxels, choice.footprint_stripes,
            choice.optical_depth_bound, choice.light_jump_rms);
        for (auto light :
             {scene::LightTransmittance::shadow_ray, scene::LightTransmittance::cached_grid})
          for (int S : {1, 2, 4, 8}) {
            if (light == scene::LightTransmittance::shadow_ray && S == 8) continue;
            scene::Scene v = reference;
            v.simulation.light_transmittance = light;
            v.simulation.subpixel_samples = S;
            twin::SimulatedFrames fv;
            const double t = bench::median_seconds(1, [&] { fv = twin::simulate_frames(v, {}); });
            line +=
                fmt::format("; {} S={}: {:.2g} ({:.3f} s)",
                            light == scene::LightTransmittance::shadow_ray ? "shadow" : "cached", S,
                            twin::relative_frame_error(fv.frames, fr.frames), t);
          }
        std::printf("%s |\n", line.c_str());
        std::fflush(stdout);
      }
    } catch (const std::exception& e) {
      std::printf("| %s | error: %s |\n", file.c_str(), e.what());
      ++failures;
    }
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak RSS %.1f MiB; %d scene(s) over TOL or failed\n",
              static_cast<double>(usage.ru_maxrss) / 1024.0, failures);
  return failures == 0 ? 0 : 1;
}
