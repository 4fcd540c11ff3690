// Joint spectral unmixing timings (recon/unmixing.hpp): the three-dye 64^3 scene
// (scenes/spectral/three-dyes-64.json, J = 4 bands x M = 32, noise-free, dilute), simulate and
// unmix (writing the capture's EXR frames and reading them back included), medians of `repeats`
// runs, with where the unmixing's rows went (NNLS with a uniqueness
// certificate, or the exact LP) and the error against the truth; then the unmixing's residual
// tolerance (the noise-free rows whose NNLS fit misses the tolerance go to GLPK's exact LP), time
// against the number of bands J (the first J sets) and against the number of materials K (the
// scene with its first K dyes, re-simulated), each with the default unmix of the same run as
// the baseline. Usage: unmixing_bench [SCENE] [repeats]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "bench/median_seconds.hpp"
#include "core/capture.hpp"
#include "recon/output.hpp"
#include "recon/unmixing.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

double worst_error(const recon::UnmixingResult& u, const scene::Scene& s) {
  double worst = 0.0;
  for (const auto& m : u.materials)
    for (const auto& t : s.volume.materials)
      if (t.material.name == m.name)
        worst = std::max(worst, (recon::from_grid(m.density) - recon::from_grid(t.density)).norm() /
                                    recon::from_grid(t.density).norm());
  return worst;
}

void print_row(const char* label, double seconds, double baseline, const recon::UnmixingResult& u,
               const scene::Scene& s) {
  std::printf("%-28s %9.2f %7.2f %7d %7d %10.3g %10.3g\n", label, seconds, seconds / baseline,
              u.report.solve.rows_certified_unique, u.report.solve.rows_exact_lp,
              u.report.condition_number, worst_error(u, s));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string file =
      argc > 1 && *argv[1] ? argv[1]
                           : std::string(HCSL_SOURCE_DIR) + "/scenes/spectral/three-dyes-64.json";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  const scene::Scene s = scene::load_scene(file, o);
  const auto dir = fs::temp_directory_path() / "hcsl-unmixing-bench";
  twin::SimulatedFrames frames;
  const double simulate_s =
      bench::median_seconds(repeats, [&] { frames = twin::simulate_frames(s); });
  const double write_s =
      bench::median_seconds(repeats, [&] { twin::write_simulated_capture(s, frames, dir, true); });
  const Capture capture = read_capture(dir);
  recon::UnmixingResult u;
  const double unmix_s = bench::median_seconds(repeats, [&] { u = recon::unmix_capture(capture); });
  std::printf("%s: %d^3, %zu materials, %zu sets x %zu patterns; medians of %d\n", s.name.c_str(),
              s.volume.voxels[0], u.materials.size(), capture.pattern_sets.size(),
              capture.pattern_sets.front().codes.size(), repeats);
  std::printf(
      "simulate %.2f s + write the capture %.2f s + unmix %.2f s (reads the frames; %s, row fit "
      "tolerance %g) = %.2f s\n",
      simulate_s, write_s, unmix_s, u.report.solver.c_str(),
      recon::UnmixingOptions{}.row_fit_tolerance, simulate_s + write_s + unmix_s);
  std::printf("\n%-28s %9s %7s %7s %7s %10s %10s\n", "unmix variant", "s", "ratio", "cert.",
              "LP rows", "condition", "worst err");
  print_row("default", unmix_s, unmix_s, u, s);
  for (double tol : {1e-6, 1e-5, 1e-3}) {
    recon::UnmixingOptions uo;
    uo.row_fit_tolerance = tol;
    recon::UnmixingResult r;
    const double t = bench::median_seconds(1, [&] { r = recon::unmix_capture(capture, uo); });
    char label[64];
    std::snprintf(label, sizeof label, "row fit tolerance %g", tol);
    print_row(label, t, unmix_s, r, s);
  }
  for (std::size_t j = u.materials.size(); j < capture.pattern_sets.size(); ++j) {
    recon::UnmixingOptions uo;
    for (std::size_t i = 0; i < j; ++i) uo.sets.push_back(capture.pattern_sets[i].name);
    recon::UnmixingResult r;
    const double t = bench::median_seconds(1, [&] { r = recon::unmix_capture(capture, uo); });
    char label[64];
    std::snprintf(label, sizeof label, "J = %zu (first sets)", j);
    print_row(label, t, unmix_s, r, s);
  }
  // K: the scene with its first K materials only (every set kept).
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, true, true);
  for (std::size_t k = 1; k < s.volume.materials.size(); ++k) {
    nlohmann::json d = doc;
    auto& materials = d["volume"]["materials"];
    materials.erase(materials.begin() + static_cast<std::ptrdiff_t>(k), materials.end());
    scene::SceneOverrides ok = o;
    ok.document = d;
    const scene::Scene sk = scene::load_scene(file, ok);
    twin::SimulatedFrames fk;
    const double sim_k = bench::median_seconds(1, [&] { fk = twin::simulate_frames(sk); });
    const auto dir_k = fs::temp_directory_path() / "hcsl-unmixing-bench-k";
    twin::write_simulated_capture(sk, fk, dir_k, true);
    const Capture ck = read_capture(dir_k);
    recon::UnmixingResult r;
    const double t = bench::median_seconds(1, [&] { r = recon::unmix_capture(ck); });
    char label[64];
    std::snprintf(label, sizeof label, "K = %zu (simulate %.2f s)", k, sim_k);
    print_row(label, t, unmix_s, r, sk);
    fs::remove_all(dir_k);
  }
  fs::remove_all(dir);
  return 0;
}
