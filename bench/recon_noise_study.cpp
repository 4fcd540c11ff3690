// recon_noise_study: reconstruction error against camera SNR for LS, NNLS, L1 and 3-D TV on a
// thesis plane scene. The SNR is set physically: the stripe irradiance is scaled and the twin's
// EMVA 1288 camera adds shot, read, dark and quantisation noise; the SNR reported is
// 20 log10(rms(Y_clean) / rms(Y - Y_clean)) of the reconstruction's own measurements.
// Prints CSV: snr_db,irradiance_scale,solver,relative_l2,seconds
// Usage: recon_noise_study [SCENE.json (default scenes/thesis/bw-two-planes-32.json)]
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>

#include "core/capture.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/problem.hpp"
#include "recon/tv.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
namespace fs = std::filesystem;

namespace {

recon::AlignedProblem capture_problem(const scene::Scene& s, const fs::path& dir) {
  twin::SimulatedFrames frames = twin::simulate_frames(s);
  twin::write_simulated_capture(s, frames, dir, true);
  return recon::load_aligned_problem(read_capture(dir), "white");
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = argc > 1 ? argv[1] : "scenes/thesis/bw-two-planes-32.json";
  fs::path tmp = fs::temp_directory_path() / ("hcsl-noise-study-" + std::to_string(::getpid()));
  scene::SceneOverrides o;
  o.attenuation = false;
  scene::Scene base = scene::load_scene(path, o);
  const auto& m = base.volume.materials[0];
  const Matrix truth =
      recon::from_grid(m.density) * (m.material.scattering_per_mm * base.volume.voxel_size_mm);
  scene::Scene clean = base;
  clean.camera.noise = false;
  const Matrix y_clean = capture_problem(clean, tmp / "clean").y;
  std::printf("snr_db,irradiance_scale,solver,relative_l2,seconds\n");
  for (double scale : {1.0, 0.1, 0.02, 0.005, 0.002, 0.001, 0.0005}) {
    scene::Scene noisy = base;
    noisy.camera.noise = true;
    noisy.projector.stripe_irradiance_photons_per_s_mm2 *= scale;
    recon::AlignedProblem p = capture_problem(noisy, tmp / "noisy");
    // Measurements in depth units scale with 1 / dn_per_unit: compare against the clean Y.
    double snr = 20.0 * std::log10(y_clean.norm() / (p.y - y_clean).norm());
    recon::SolveOptions options;
    options.epsilon = p.noise_sigma * std::sqrt(static_cast<double>(p.patterns()));
    struct Run {
      const char* name;
      std::function<Matrix()> solve;
    };
    std::vector<Run> runs = {
        {"ls", [&] { return recon::solve_least_squares(p.phi, p.y); }},
        {"nnls", [&] { return recon::solve_nnls(p.phi, p.y, options); }},
        {"l1", [&] { return recon::solve_nonneg_l1(p.phi, p.y, options); }},
        {"tv3d", [&] { return recon::solve_tv3d(p.phi, p.y, p.ny, p.nz, options); }},
    };
    for (const auto& run : runs) {
      auto t = std::chrono::steady_clock::now();
      Matrix x = run.solve();
      double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
      std::printf("%.2f,%g,%s,%.5g,%.3f\n", snr, scale, run.name, (x - truth).norm() / truth.norm(),
                  sec);
      std::fflush(stdout);
    }
  }
  fs::remove_all(tmp);
  return 0;
}
