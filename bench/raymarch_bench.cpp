// raymarch_bench: the ray-march integrator's speed and its accuracy knobs.
//   1. The perspective scene (default scenes/bench/perspective-two-planes-128.json: 256 x 256
//      superpixels, 64 patterns, attenuation on): whole simulate_frames (noise off), camera rays
//      per second, voxel steps per second, for cached-grid and shadow-ray light transmittance.
//   2. The aligned scene (default scenes/thesis/bw-two-planes-128.json) by both integrators in
//      the same run: the ratio ray-march / aligned, and their frames' relative difference.
//   3. Sub-pixel samples S = 1, 2, 4, 8 on the perspective scene: time, and the relative L2
//      difference of the basis' all-lit image from S = 8 (the reference).
//   4. Shadow-ray against cached-grid (the reference at S = 4 with shadow rays).
// Medians over `repeats` runs; peak RSS at the end.
// Usage: raymarch_bench [PERSPECTIVE.json] [ALIGNED.json] [repeats]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "bench/median_seconds.hpp"
#include "scene/scene_file.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

namespace {

using hcsl::bench::median_seconds;

using Clock = std::chrono::steady_clock;

std::vector<double> all_lit(const hcsl::twin::StripeBasis& b) {
  std::vector<double> out(b.pixels(), 0.0);
  for (std::size_t p = 0; p < b.pixels(); ++p)
    for (std::uint32_t e = b.row_start[p]; e < b.row_start[p + 1]; ++e) out[p] += b.weight[e];
  return out;
}

double relative_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-300));
}

double frames_l2(const std::vector<hcsl::Image>& a, const std::vector<hcsl::Image>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f)
    for (std::size_t i = 0; i < a[f].data.size(); ++i) {
      const double d = static_cast<double>(a[f].data[i]) - b[f].data[i];
      num += d * d;
      den += static_cast<double>(b[f].data[i]) * b[f].data[i];
    }
  return std::sqrt(num / std::max(den, 1e-300));
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf("usage: raymarch_bench [PERSPECTIVE.json] [ALIGNED.json] [repeats]\n");
      return 0;
    }
  const std::string perspective =
      argc > 1 ? argv[1] : "scenes/bench/perspective-two-planes-128.json";
  const std::string aligned = argc > 2 ? argv[2] : "scenes/thesis/bw-two-planes-128.json";
  const int repeats = argc > 3 ? std::max(1, std::atoi(argv[3])) : 5;
  using namespace hcsl;
  scene::SceneOverrides quiet;
  quiet.noise = false;
  try {
    scene::Scene s = scene::load_scene(perspective, quiet);
    int patterns = 0;
    for (const auto& set : s.projector.pattern_sets) patterns += static_cast<int>(set.codes.size());
    std::printf(
        "perspective scene %s: %d x %d x %d voxels, %d x %d superpixels, %d patterns, attenuation "
        "on\n",
        perspective.c_str(), s.volume.voxels[0], s.volume.voxels[1], s.volume.voxels[2],
        s.rig.camera.superpixel_columns(), s.rig.camera.superpixel_rows(), patterns);
    for (auto light :
         {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
      s.simulation.light_transmittance = light;
      twin::SimulatedFrames f;
      const double t = median_seconds(repeats, [&] { f = twin::simulate_frames(s); });
      std::printf(
          "  %-11s simulate_frames %.3f s median (basis %.3f s, patterns %.3f s); %.3g camera "
          "rays/s, "
          "%.3g voxel steps/s (%.3g shadow steps), %zu basis entries\n",
          scene::to_string(light), t, f.basis_seconds, f.patterns_seconds,
          static_cast<double>(f.ray_march.camera_rays) / f.basis_seconds,
          static_cast<double>(f.ray_march.voxel_steps + f.ray_march.shadow_steps) / f.basis_seconds,
          static_cast<double>(f.ray_march.shadow_steps), f.basis_nonzeros);
    }

    scene::Scene a = scene::load_scene(aligned, quiet);
    twin::SimulatedFrames fa, fr;
    const double t_aligned = median_seconds(repeats, [&] { fa = twin::simulate_frames(a); });
    a.simulation.integrator = scene::Integrator::ray_march;
    const double t_march = median_seconds(repeats, [&] { fr = twin::simulate_frames(a); });
    std::printf(
        "aligned scene %s: aligned integrator %.3f s, ray-march %.3f s (ratio %.2f); frames differ "
        "by %.2e (relative L2)\n",
        aligned.c_str(), t_aligned, t_march, t_march / t_aligned, frames_l2(fr.frames, fa.frames));

    std::printf("sub-pixel samples on the perspective scene (cached-grid; reference S = 8):\n");
    twin::RayMarchOptions o;
    o.light = scene::LightTransmittance::cached_grid;
    o.subpixel_samples = 8;
    const auto reference = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o));
    for (int S : {1, 2, 4}) {
      o.subpixel_samples = S;
      std::vector<double> lit;
      const double t = median_seconds(
          repeats, [&] { lit = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o)); });
      std::printf("  S = %d: basis %.3f s, all-lit image differs from S = 8 by %.3e\n", S, t,
                  relative_l2(lit, reference));
    }
    std::printf("light transmittance on the perspective scene (reference: shadow rays, S = 4):\n");
    o.subpixel_samples = 4;
    o.light = scene::LightTransmittance::shadow_ray;
    const auto shadow_reference = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o));
    for (auto light :
         {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
      o.light = light;
      o.subpixel_samples = 1;
      std::vector<double> lit;
      const double t = median_seconds(
          repeats, [&] { lit = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o)); });
      o.subpixel_samples = 4;
      const auto lit4 = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o));
      std::printf("  %-11s S = 1: basis %.3f s, differs by %.3e; S = 4 differs by %.3e\n",
                  scene::to_string(light), t, relative_l2(lit, shadow_reference),
                  relative_l2(lit4, shadow_reference));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raymarch_bench: %s\n", e.what());
    return 1;
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak RSS %.1f MiB\n", static_cast<double>(usage.ru_maxrss) / 1024.0);
  return 0;
}
