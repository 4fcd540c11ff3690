// Joint spectral unmixing timings (recon/unmixing.hpp): the three-dye 64^3 scene
// (scenes/spectral/three-dyes-64.json, J = 4 bands x M = 32, noise-free, dilute), simulate and
// unmix, medians of 3 runs; then unmixing time against the number of bands J (the first J sets,
// J = K..4) with the per-set reconstruction of all four sets as the baseline in the same run.
// Usage: unmixing_bench [SCENE]
#include <cstdio>
#include <filesystem>
#include <string>

#include "bench/median_seconds.hpp"
#include "core/capture.hpp"
#include "recon/reconstruct.hpp"
#include "recon/unmixing.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

int main(int argc, char** argv) {
  const std::string file =
      argc > 1 ? argv[1] : std::string(HCSL_SOURCE_DIR) + "/scenes/spectral/three-dyes-64.json";
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  const scene::Scene s = scene::load_scene(file, o);
  const auto dir = std::filesystem::temp_directory_path() / "hcsl-unmixing-bench";
  twin::SimulatedFrames frames;
  const double simulate_s = bench::median_seconds(3, [&] { frames = twin::simulate_frames(s); });
  twin::write_simulated_capture(s, frames, dir, true);
  const Capture capture = read_capture(dir);
  recon::UnmixingResult u;
  const double unmix_s = bench::median_seconds(3, [&] { u = recon::unmix_capture(capture); });
  recon::ReconstructOptions per_set;
  per_set.unmix = false;
  const double per_set_s =
      bench::median_seconds(3, [&] { (void)recon::reconstruct_capture(capture, per_set); });
  std::printf("%s: %d^3, %zu materials, %zu sets\n", s.name.c_str(), s.volume.voxels[0],
              u.materials.size(), capture.pattern_sets.size());
  std::printf("simulate %.2f s, unmix %.2f s (%s, condition number %.3g), total %.2f s\n",
              simulate_s, unmix_s, u.report.solver.c_str(), u.report.condition_number,
              simulate_s + unmix_s);
  std::printf("per-set reconstruction of all sets (baseline) %.2f s; unmix / per-set %.2f\n",
              per_set_s, unmix_s / per_set_s);
  std::printf("\n%4s %10s %12s\n", "J", "unmix s", "condition");
  const std::size_t k = u.materials.size();
  for (std::size_t j = k; j <= capture.pattern_sets.size(); ++j) {
    recon::UnmixingOptions uo;
    for (std::size_t i = 0; i < j; ++i) uo.sets.push_back(capture.pattern_sets[i].name);
    recon::UnmixingResult r;
    const double t = bench::median_seconds(3, [&] { r = recon::unmix_capture(capture, uo); });
    std::printf("%4zu %10.2f %12.3g\n", j, t, r.report.condition_number);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
