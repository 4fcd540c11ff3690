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
// The path tracer uses forced collisions. Usage: fidelity_bench [samples_per_superpixel=1024]
// [n=16] [patterns=16]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "scene/scene_file.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/path_tracer.hpp"

using namespace hcsl;

namespace {

std::vector<std::vector<double>> random_codes(int patterns, int stripes) {
  Rng rng(2026);
  std::vector<std::vector<double>> codes(patterns, std::vector<double>(stripes));
  for (auto& c : codes)
    for (double& x : c) x = static_cast<double>(rng.below(2));
  return codes;
}

double frames_error(const twin::StripeBasis& a, const twin::StripeBasis& ref,
                    const std::vector<std::vector<double>>& codes) {
  double num = 0.0, den = 0.0;
  std::vector<double> fa, fr;
  for (const auto& c : codes) {
    a.render(c, fa);
    ref.render(c, fr);
    for (std::size_t p = 0; p < fa.size(); ++p) {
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

}  // namespace

int main(int argc, char** argv) {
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
