// fidelity_bench: where single scattering breaks down, and the path tracer's speed.
//   1. A homogeneous cube (n^3 voxels of 1 mm, default n = 16) in the aligned layout (light
//      along +z, camera along +x, n stripes), optical depth tau = sigma_t n mm across it and
//      single-scattering albedo w. For each (tau, w): the relative L2 error of the
//      single-scattering frames (aligned integrator, attenuation on) against the Monte Carlo
//      path tracer with every order (forced collisions), over `patterns` random 0/1 codes; the
//      path tracer's own noise in those frames from two seeds, ||F_7 - F_8|| / (sqrt 2 ||F_7||)
//      (each path puts its light into one stripe per vertex, so pattern frames are much noisier
//      than the all-lit image), and the error with the noise removed, sqrt(e^2 - n^2).
//   2. Samples/s of the path tracer (paths per second, real collisions per second) per cell and
//      on the 32^3 thesis scene (scenes/thesis/bw-two-planes-32.json) at order 1 and all orders.
//   3. `fidelity_bench tank [samples=4] [reference_samples=64] [patterns=16]`: instead of 1-2,
//      the tank scenes with surfaces (scenes/bench/milk-in-tank-64.json and -128.json, camera
//      noise off): the path tracer's samples/s at every order (`samples` paths per superpixel,
//      median of 3 runs), then on milk-in-tank-64 the relative L2 error of single scattering
//      against the path tracer with every order at `reference_samples` (all-lit image and
//      `patterns` random 0/1 codes): the ray-marcher at the ladder's reference (S = 8, shadow
//      rays) and at the scene's own setting, and the path tracer capped at order 1 (the model
//      error alone, free of the ray-marcher's sub-pixel error), each with the reference's own
//      noise from a second seed and the error with the noise removed.
// The path tracer uses forced collisions. Usage: fidelity_bench [samples_per_superpixel=1024]
// [n=16] [patterns=16], or fidelity_bench tank ...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/median_seconds.hpp"
#include "core/random.hpp"
#include "scene/scene_file.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/path_tracer.hpp"
#include "twin/ray_march.hpp"

using namespace hcsl;

namespace {

std::vector<std::vector<double>> random_codes(int patterns, int stripes) {
  Rng rng(2026);
  std::vector<std::vector<double>> codes(patterns, std::vector<double>(stripes));
  for (auto& c : codes)
    for (double& x : c) x = static_cast<double>(rng.below(2));
  return codes;
}

// Relative L2 difference of the frames over the superpixels in `mask` (null: all).
double frames_error(const twin::StripeBasis& a, const twin::StripeBasis& ref,
                    const std::vector<std::vector<double>>& codes,
                    const std::vector<char>* mask = nullptr) {
  double num = 0.0, den = 0.0;
  std::vector<double> fa, fr;
  for (const auto& c : codes) {
    a.render(c, fa);
    ref.render(c, fr);
    for (std::size_t p = 0; p < fa.size(); ++p) {
      if (mask && !(*mask)[p]) continue;
      num += (fa[p] - fr[p]) * (fa[p] - fr[p]);
      den += fr[p] * fr[p];
    }
  }
  return std::sqrt(num / den);
}

double relative_noise(const twin::PathTracedBasis& b) {
  double var = 0.0, norm = 0.0;
  for (std::size_t p = 0; p < b.basis.pixels(); ++p) {
    double lit = 0.0;
    for (std::uint32_t e = b.basis.row_start[p]; e < b.basis.row_start[p + 1]; ++e)
      lit += b.basis.weight[e];
    var += b.all_lit_variance[p];
    norm += lit * lit;
  }
  return std::sqrt(var / norm);
}

// The all-lit images' relative L2 difference ||a - ref|| / ||ref|| over `mask`.
double all_lit_error(const twin::StripeBasis& a, const twin::StripeBasis& ref,
                     const std::vector<char>* mask = nullptr) {
  return frames_error(a, ref, {std::vector<double>(static_cast<std::size_t>(ref.stripes), 1.0)},
                      mask);
}

double denoised(double e, double n) {
  return std::sqrt(std::max(0.0, e * e - n * n));
}

int tank(int samples, int reference_samples, int patterns) {
  scene::SceneOverrides ov;
  ov.noise = false;
  twin::PathTracerOptions o;
  o.free_flight = twin::FreeFlight::forced_collision;
  std::printf(
      "path tracer on the tank scenes (every order, forced collisions, %d paths per "
      "superpixel, median of 3)\n",
      samples);
  for (const char* name : {"milk-in-tank-64", "milk-in-tank-128"}) {
    const scene::Scene s =
        scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/bench/" + name + ".json", ov);
    o.samples_per_superpixel = samples;
    o.surfaces = &s.surfaces;
    twin::PathTracedBasis b;
    const double seconds =
        bench::median_seconds(3, [&] { b = twin::build_path_traced_basis(s.volume, s.rig, o); });
    const auto& st = b.stats;
    std::printf(
        "%s: %llu paths in %.2f s = %.3g paths/s; per path %.2f medium collisions, %.2f board "
        "vertices, %.2f glass crossings, %.2f Embree queries\n",
        name, static_cast<unsigned long long>(st.paths), seconds,
        static_cast<double>(st.paths) / seconds,
        static_cast<double>(st.real_collisions) / static_cast<double>(st.paths),
        static_cast<double>(st.surface_bounces) / static_cast<double>(st.paths),
        static_cast<double>(st.glass_crossings) / static_cast<double>(st.paths),
        static_cast<double>(st.surface_queries) / static_cast<double>(st.paths));
    std::fflush(stdout);
  }

  const scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-64.json", ov);
  const auto codes = random_codes(patterns, s.rig.projector.stripes);
  o.samples_per_superpixel = reference_samples;
  o.surfaces = &s.surfaces;
  o.seed = 7;
  const twin::PathTracedBasis all = twin::build_path_traced_basis(s.volume, s.rig, o);
  o.seed = 8;
  const twin::PathTracedBasis again = twin::build_path_traced_basis(s.volume, s.rig, o);
  o.seed = 9;
  o.max_scattering_order = 1;
  const twin::PathTracedBasis one = twin::build_path_traced_basis(s.volume, s.rig, o);
  o.seed = 10;
  const twin::PathTracedBasis one_again = twin::build_path_traced_basis(s.volume, s.rig, o);
  std::printf(
      "milk-in-tank-64, reference: every order at %d paths per superpixel (%.1f s per run); "
      "orders 0/1/2/3/4+ of its paths: ",
      reference_samples, all.seconds);
  std::uint64_t rest = 0;
  for (std::size_t k = 4; k < 16; ++k) rest += all.stats.scattering_orders[k];
  for (std::size_t k = 0; k < 4; ++k)
    std::printf("%.3f/", static_cast<double>(all.stats.scattering_orders[k]) /
                             static_cast<double>(all.stats.paths));
  std::printf("%.3f\n", static_cast<double>(rest) / static_cast<double>(all.stats.paths));
  // Superpixels whose camera rays see milk (the ray-marcher's medium-only basis, S = 2, is
  // non-zero) and those that see only the table, the backdrop and the tank's walls.
  twin::RayMarchOptions r;
  r.surfaces = &s.surfaces;
  r.surface_radiance = false;
  r.subpixel_samples = 2;
  const twin::StripeBasis medium_only = twin::build_ray_march_basis(s.volume, s.rig, r);
  std::vector<char> milk(medium_only.pixels()), boards(medium_only.pixels());
  for (std::size_t p = 0; p < milk.size(); ++p) {
    milk[p] = medium_only.row_start[p + 1] > medium_only.row_start[p];
    boards[p] = !milk[p];
  }
  std::printf(
      "relative L2 error against it, all-lit image and %d random codes: measured e (reference "
      "noise n, from a second seed) -> sqrt(e^2 - n^2); superpixels: all %zu, seeing milk %zu, "
      "boards only %zu\n",
      patterns, milk.size(), static_cast<std::size_t>(std::count(milk.begin(), milk.end(), 1)),
      static_cast<std::size_t>(std::count(boards.begin(), boards.end(), 1)));
  // own: the compared basis' second seed (null for the ray-marcher: no noise of its own).
  auto row = [&](const char* what, const twin::StripeBasis& b, const twin::StripeBasis* own) {
    std::printf("  %s\n", what);
    const std::pair<const char*, const std::vector<char>*> classes[] = {
        {"all", nullptr}, {"milk", &milk}, {"boards", &boards}};
    for (const auto& [name, mask] : classes) {
      const double el = all_lit_error(b, all.basis, mask);
      const double ef = frames_error(b, all.basis, codes, mask);
      double nl = all_lit_error(again.basis, all.basis, mask) / std::sqrt(2.0);
      double nf = frames_error(again.basis, all.basis, codes, mask) / std::sqrt(2.0);
      if (own) {
        nl = std::hypot(nl, all_lit_error(*own, b, mask) / std::sqrt(2.0));
        nf = std::hypot(nf, frames_error(*own, b, codes, mask) / std::sqrt(2.0));
      }
      std::printf("    %-7s all-lit %.3g (%.2g) -> %.3g   frames %.3g (%.2g) -> %.3g\n", name, el,
                  nl, denoised(el, nl), ef, nf, denoised(ef, nf));
    }
    std::fflush(stdout);
  };
  r.surface_radiance = true;
  r.light = scene::LightTransmittance::shadow_ray;
  r.subpixel_samples = 8;
  row("ray-march, S = 8, shadow rays (the ladder's R)",
      twin::build_ray_march_basis(s.volume, s.rig, r), nullptr);
  r.light = s.simulation.light_transmittance;
  r.subpixel_samples = s.simulation.subpixel_samples;
  row("ray-march, the scene's own setting (S = 2, cached grid)",
      twin::build_ray_march_basis(s.volume, s.rig, r), nullptr);
  // The order-1 path tracer: the model error alone (n in brackets: both seeds' noise).
  row("path tracer capped at order 1 (same paths per superpixel)", one.basis, &one_again.basis);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "tank")
    return tank(argc > 2 ? std::atoi(argv[2]) : 4, argc > 3 ? std::atoi(argv[3]) : 64,
                argc > 4 ? std::atoi(argv[4]) : 16);
  const int samples = argc > 1 ? std::atoi(argv[1]) : 1024;
  const int n = argc > 2 ? std::atoi(argv[2]) : 16;
  const int patterns = argc > 3 ? std::atoi(argv[3]) : 16;
  const auto codes = random_codes(patterns, n);
  const geometry::Rig rig = geometry::aligned_rig({n, n, n}, 1.0, n, 1, 1e-3);
  std::printf(
      "homogeneous %d^3 cube (1 mm voxels), aligned layout, %d stripes, %d random codes, "
      "%d paths per superpixel\n",
      n, n, patterns, samples);
  std::printf(
      "relative L2 error of single-scattering frames vs all orders: measured e (MC noise "
      "n of the frames, from two seeds) -> sqrt(e^2 - n^2)\n");
  const std::vector<double> taus = {0.1, 0.3, 1.0, 3.0, 10.0};
  const std::vector<double> albedos = {0.3, 0.7, 0.9, 0.99};
  std::printf("%8s", "tau\\w");
  for (double w : albedos) std::printf(" %28.2f", w);
  std::printf("\n");
  double paths = 0.0, collisions = 0.0, seconds = 0.0;
  for (double tau : taus) {
    std::printf("%8.2f", tau);
    for (double w : albedos) {
      scene::Volume v;
      v.voxels = {n, n, n};
      v.voxel_size_mm = 1.0;
      scene::MaterialGrid m;
      const double sigma_t = tau / n;
      m.material = {"medium", w * sigma_t, (1.0 - w) * sigma_t};
      m.density = scene::DenseGrid(v.voxels, 1.0f);
      v.materials.push_back(std::move(m));
      const twin::StripeBasis single = twin::build_aligned_basis(v, n, twin::AlignedOptions{true});
      twin::PathTracerOptions o;
      o.samples_per_superpixel = samples;
      o.free_flight = twin::FreeFlight::forced_collision;
      o.seed = 7;
      const twin::PathTracedBasis all = twin::build_path_traced_basis(v, rig, o);
      o.seed = 8;
      const twin::PathTracedBasis again = twin::build_path_traced_basis(v, rig, o);
      for (const auto* b : {&all, &again}) {
        paths += static_cast<double>(b->stats.paths);
        collisions += static_cast<double>(b->stats.real_collisions);
        seconds += b->seconds;
      }
      const double e = frames_error(single, all.basis, codes);
      const double noise = frames_error(again.basis, all.basis, codes) / std::sqrt(2.0);
      std::printf("  %7.3g (%7.2g) -> %7.3g", e, noise,
                  std::sqrt(std::max(0.0, e * e - noise * noise)));
      std::fflush(stdout);
    }
    std::printf("\n");
  }
  std::printf(
      "path tracer over the table (all orders): %.3g paths/s, %.3g real collisions/s "
      "(%.1f s)\n",
      paths / seconds, collisions / seconds, seconds);

  const std::string thesis = std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json";
  scene::SceneOverrides ov;
  ov.noise = false;
  const scene::Scene s = scene::load_scene(thesis, ov);
  for (int order : {1, 0}) {
    twin::PathTracerOptions o;
    o.samples_per_superpixel = samples;
    o.free_flight = twin::FreeFlight::forced_collision;
    if (order) o.max_scattering_order = order;
    const twin::PathTracedBasis b = twin::build_path_traced_basis(s.volume, s.rig, o);
    std::printf(
        "thesis 32^3, %s: %llu paths in %.2f s = %.3g paths/s, %.3g real collisions/s, "
        "all-lit relative noise %.3g\n",
        order ? "order 1" : "all orders", static_cast<unsigned long long>(b.stats.paths), b.seconds,
        static_cast<double>(b.stats.paths) / b.seconds,
        static_cast<double>(b.stats.real_collisions) / b.seconds, relative_noise(b));
  }
  return 0;
}
