// twin_bench: the aligned integrator on a scene (default: the thesis 128^3 scene, 64 patterns,
// attenuation on). Prints medians over repeated runs of
//   - the pattern-independent part (the sparse per-stripe basis),
//   - the per-pattern part (combination of basis rows), and the camera model,
//   - a dense per-pattern baseline (sum over all N stripes of a dense basis), same run,
//   - the whole simulate_frames (basis + all patterns + camera), noise off and on, with 1
//     thread and all threads,
// and a memory-bandwidth estimate: the bytes the simulation must at least move (read the density
// grids once, write the frames once) over a memcpy bandwidth measured in the same run.
// Usage: twin_bench [SCENE.json] [repeats]
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <vector>

#include "bench/median_seconds.hpp"
#include "scene/scene_file.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/simulate.hpp"

namespace {

using hcsl::bench::median_seconds;

using Clock = std::chrono::steady_clock;

double memcpy_bandwidth_bytes_per_s() {
  const std::size_t bytes = std::size_t{256} << 20;
  std::vector<char> a(bytes, 1), b(bytes, 0);
  double s = median_seconds(5, [&] { std::memcpy(b.data(), a.data(), bytes); });
  return 2.0 * static_cast<double>(bytes) / s;  // read + write
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = argc > 1 ? argv[1] : "scenes/thesis/bw-two-planes-128.json";
  int repeats = argc > 2 ? std::atoi(argv[2]) : 7;
  auto load_start = Clock::now();
  hcsl::scene::Scene scene = hcsl::scene::load_scene(path);
  double load_s = std::chrono::duration<double>(Clock::now() - load_start).count();
  scene.simulation.attenuation = true;
  const auto& v = scene.volume.voxels;
  const double voxels = static_cast<double>(scene.volume.voxel_count());
  int patterns = 0;
  for (const auto& s : scene.projector.pattern_sets) patterns += static_cast<int>(s.codes.size());
  const int stripes = scene.projector.stripes;
  const int threads = tbb::info::default_concurrency();

  std::printf("twin_bench: %s\n", path.c_str());
  std::printf(
      "  volume %d x %d x %d, %d materials, N = %d stripes, M = %d patterns, binning %d, "
      "%d threads, median of %d runs\n",
      v[0], v[1], v[2], static_cast<int>(scene.volume.materials.size()), stripes, patterns,
      scene.camera.binning, threads, repeats);
  std::printf("  scene load + voxelisation (once)       %9.4f s\n", load_s);

  hcsl::twin::AlignedOptions options{true};
  hcsl::twin::StripeBasis basis;
  double basis_s = median_seconds(
      repeats, [&] { basis = hcsl::twin::build_aligned_basis(scene.volume, stripes, options); });
  double basis_1_s;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    basis_1_s = median_seconds(
        repeats, [&] { basis = hcsl::twin::build_aligned_basis(scene.volume, stripes, options); });
  }
  const auto& codes = scene.projector.pattern_sets[0].codes;
  std::vector<double> image;
  std::vector<std::vector<float>> all;
  double combine_s = median_seconds(repeats, [&] { basis.render_patterns(codes, 1.0, all); });
  basis.render(std::vector<double>(codes[0].begin(), codes[0].end()), image);
  // Dense baseline: the basis as a full N x pixels matrix, every stripe summed for every pixel.
  std::vector<double> dense(basis.pixels() * static_cast<std::size_t>(stripes), 0.0);
  for (std::size_t p = 0; p < basis.pixels(); ++p)
    for (std::uint32_t e = basis.row_start[p]; e < basis.row_start[p + 1]; ++e)
      dense[p * stripes + basis.stripe[e]] = basis.weight[e];
  double dense_s = median_seconds(repeats, [&] {
    for (int m = 0; m < patterns; ++m) {
      const auto& code = codes[static_cast<std::size_t>(m) % codes.size()];
      for (std::size_t p = 0; p < basis.pixels(); ++p) {
        double sum = 0.0;
        const double* row = &dense[p * stripes];
        for (int s = 0; s < stripes; ++s) sum += code[s] * row[s];
        image[p] = sum;
      }
    }
  });

  auto whole = [&](bool noise, int n_threads) {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, n_threads);
    hcsl::scene::Scene s = scene;
    s.camera.noise = noise;
    return median_seconds(repeats, [&] { (void)hcsl::twin::simulate_frames(s); });
  };
  double whole_clean = whole(false, threads), whole_noisy = whole(true, threads);
  double whole_clean_1 = whole(false, 1);
  // Steady state of a study that simulates again and again in one process: the heap keeps its
  // pages (glibc otherwise returns them to the kernel after each run, and every run pays the
  // page faults of its frames again).
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  (void)whole(false, threads);
  double whole_clean_warm = whole(false, threads);

  double bandwidth = memcpy_bandwidth_bytes_per_s();
  double pixels = static_cast<double>(basis.pixels()) * scene.camera.binning * scene.camera.binning;
  double min_bytes =
      voxels * 4.0 * static_cast<double>(scene.volume.materials.size()) + pixels * 4.0 * patterns;
  double estimate_s = min_bytes / bandwidth;

  std::printf("  basis (pattern-independent)            %9.4f s   (%zu non-zeros, %.1f per row)\n",
              basis_s, basis.nonzeros(),
              static_cast<double>(basis.nonzeros()) / static_cast<double>(basis.pixels()));
  std::printf("  basis, 1 thread                        %9.4f s\n", basis_1_s);
  std::printf("  patterns, sparse (all M at once)       %9.4f s   (%.3f ms per pattern)\n",
              combine_s, 1e3 * combine_s / patterns);
  std::printf("  patterns, dense baseline               %9.4f s   (sparse is %.1fx faster)\n",
              dense_s, dense_s / combine_s);
  std::printf("  simulate_frames, noise off, %2d thr     %9.4f s   (%.3g voxel-patterns/s)\n",
              threads, whole_clean, voxels * patterns / whole_clean);
  std::printf("  simulate_frames, noise off,  1 thr     %9.4f s   (%.2fx speed-up with %d)\n",
              whole_clean_1, whole_clean_1 / whole_clean, threads);
  std::printf("  simulate_frames, noise on (EMVA 1288)  %9.4f s   (camera noise costs %.4f s)\n",
              whole_noisy, whole_noisy - whole_clean);
  std::printf("  memcpy bandwidth                       %9.2f GB/s\n", bandwidth / 1e9);
  std::printf("  minimum traffic (grids in, frames out) %9.2f MB -> bandwidth bound %.4f s\n",
              min_bytes / 1e6, estimate_s);
  std::printf("  simulate_frames (noise off) / bound    %9.2fx\n", whole_clean / estimate_s);
  std::printf("  simulate_frames, noise off, heap kept  %9.4f s   (%.2fx the bound)\n",
              whole_clean_warm, whole_clean_warm / estimate_s);
  std::printf("  floor: whole simulation < 2 s: %s (%.3f s incl. camera noise)\n",
              whole_noisy < 2.0 ? "yes" : "NO", whole_noisy);
  return 0;
}
