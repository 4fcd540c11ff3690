// unmixing_band_study: joint unmixing error (recon/unmixing.hpp) against the number of bands and
// the camera noise, and against the response matrix's condition number (the threshold of the
// separability warning, recon/response_matrix.hpp kMaxSeparableCondition).
//
//  1. bands: the three-dye scene (default scenes/spectral/three-dyes-64.json) seen through
//     J = K .. 8 bands that `hcsl optics bands` designs for its dyes (optics/band_design.hpp,
//     420-700 nm, >= 10 nm each), M patterns per band (the scene's first set's count), noise
//     off / 30 dB / 20 dB.
//  2. overlap: the two-dye scene scenes/thesis/red-c-cyan-v-32.json with a fixed cyan band
//     430-470 nm and a 40 nm band whose centre moves from 660 nm (red) down to 500 nm (where
//     both dyes scatter in the same proportion), at 30 dB: error against condition number, and
//     the condition number at which the error first reaches 10x its well-conditioned value.
// Noise: the noise-free, dilute twin's frames plus white Gaussian noise per pattern set at the
// given SNR over the set's camera pixels, SNR = 20 log10(||frames|| / ||noise||) (seeded); the
// unmixing's epsilon is the matching sqrt(sum_j M_j sigma_j^2) per voxel row (sigma_j: one
// superpixel's noise in scattering depth). Error: relative L2 of each material's density
// against its truth, the worst material reported (median over `seeds` noise draws).
// Usage: unmixing_band_study [bands|overlap|all] [THREE_DYE_SCENE] [seeds]
// Prints CSV blocks (study,...) to stdout.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "optics/band_design.hpp"
#include "recon/output.hpp"
#include "recon/response_matrix.hpp"
#include "recon/unmixing.hpp"
#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

struct Band {
  double min_nm, max_nm;
};

nlohmann::json read_json_with_comments(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str(), nullptr, true, true);
}

struct Simulation {
  scene::Scene scene;
  twin::SimulatedFrames frames;
};

Simulation simulate(const fs::path& file, nlohmann::json doc, const std::vector<Band>& bands,
                    int patterns) {
  nlohmann::json sets = nlohmann::json::array();
  for (std::size_t j = 0; j < bands.size(); ++j)
    sets.push_back({{"name", "b" + std::to_string(j + 1)},
                    {"patterns", patterns},
                    {"probability", 0.5},
                    {"seed", 100 + j},
                    {"exposure_s", 0.1},
                    {"band", {{"min_nm", bands[j].min_nm}, {"max_nm", bands[j].max_nm}}}});
  doc["projector"]["pattern_sets"] = sets;
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  o.document = doc;
  o.document_label = " (band study)";
  Simulation s{scene::load_scene(file, o), {}};
  s.frames = twin::simulate_frames(s.scene);
  return s;
}

struct Outcome {
  double condition = 0.0;
  double worst_error = 0.0;
  bool separable = true;
  double seconds = 0.0;
};

// Adds noise at snr_db (none when <= 0... i.e. snr_db = +inf), writes the capture, unmixes.
Outcome unmix_at(const Simulation& sim, double snr_db, std::uint64_t seed, const fs::path& dir) {
  twin::SimulatedFrames noisy = sim.frames;
  std::vector<double> sigma_dn(noisy.capture.pattern_sets.size(), 0.0);
  if (std::isfinite(snr_db)) {
    for (std::size_t j = 0; j < noisy.capture.pattern_sets.size(); ++j) {
      const std::string& name = noisy.capture.pattern_sets[j].name;
      double sum2 = 0.0, count = 0.0;
      for (std::size_t f = 0; f < noisy.frames.size(); ++f)
        if (noisy.capture.frames[f].set == name)
          for (float v : noisy.frames[f].data) {
            sum2 += static_cast<double>(v) * v;
            count += 1.0;
          }
      sigma_dn[j] = std::sqrt(sum2 / count) * std::pow(10.0, -snr_db / 20.0);
      Rng rng(seed, j);
      for (std::size_t f = 0; f < noisy.frames.size(); ++f)
        if (noisy.capture.frames[f].set == name)
          for (float& v : noisy.frames[f].data) v += static_cast<float>(sigma_dn[j] * rng.normal());
    }
  }
  twin::write_simulated_capture(sim.scene, noisy, dir, true);
  const Capture capture = read_capture(dir);
  recon::UnmixingOptions uo;
  if (std::isfinite(snr_db)) {
    const int b = capture.geometry.binning;
    double variance = 0.0;
    for (std::size_t j = 0; j < capture.pattern_sets.size(); ++j) {
      const auto& set = capture.pattern_sets[j];
      const double s = sigma_dn[j] / b / set.dn_per_unit_scattering_depth;
      variance += static_cast<double>(set.codes.size()) * s * s;
    }
    uo.epsilon = std::sqrt(variance);
  }
  const recon::UnmixingResult u = recon::unmix_capture(capture, uo);
  Outcome out;
  out.condition = u.report.condition_number;
  out.separable = u.report.separable;
  out.seconds = u.report.seconds;
  for (const auto& m : u.materials)
    for (const auto& t : sim.scene.volume.materials)
      if (t.material.name == m.name)
        out.worst_error = std::max(
            out.worst_error, (recon::from_grid(m.density) - recon::from_grid(t.density)).norm() /
                                 recon::from_grid(t.density).norm());
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double kappa_of(const std::vector<std::string>& names, const std::vector<double>& r, int j, int k) {
  recon::ResponseMatrix m;
  m.materials = names;
  m.scattering_per_mm.resize(j, k);
  for (int a = 0; a < j; ++a)
    for (int c = 0; c < k; ++c) m.scattering_per_mm(a, c) = r[static_cast<std::size_t>(a * k + c)];
  return recon::analyse_separability(m).condition_number;
}

void band_count_study(const fs::path& file, int seeds, const fs::path& dir) {
  const nlohmann::json doc = read_json_with_comments(file);
  const scene::Scene base = scene::load_scene(file);
  std::vector<optics::BandMaterial> dyes;
  std::vector<std::string> names;
  for (const auto& m : base.volume.materials) {
    dyes.push_back({m.material.name, m.material.scattering_per_mm, m.material.scattering_spectrum});
    names.push_back(m.material.name);
  }
  const int M = static_cast<int>(base.projector.pattern_sets.front().codes.size());
  const optics::ProjectorModel model(
      optics::load_projector_file(file.parent_path() /
                                  doc["projector"]["design"].get<std::string>()),
      base.projector.stripes);
  optics::BandDesignOptions bo;
  bo.min_nm = 420.0;
  bo.max_nm = 700.0;
  bo.lines_per_segment = 8;
  const optics::SegmentResponses table(model, dyes, 420.0, 700.0, bo.lines_per_segment);
  const double inf = std::numeric_limits<double>::infinity();
  std::printf(
      "study,scene,J,M,bands_nm,condition,error_noise_free,error_30db,error_20db,"
      "unmix_s_noise_free\n");
  for (int J = static_cast<int>(dyes.size()); J <= 8; ++J) {
    bo.bands = J;
    const optics::BandDesign d = optics::design_bands(
        table, bo,
        [&](const std::vector<double>& r, int j, int k) { return kappa_of(names, r, j, k); });
    std::vector<Band> bands;
    std::string text;
    for (const auto& b : d.bands) {
      bands.push_back({b.min_nm, b.max_nm});
      char t[64];
      std::snprintf(t, sizeof t, "%s%.0f-%.0f", text.empty() ? "" : " ", b.min_nm, b.max_nm);
      text += t;
    }
    const Simulation sim = simulate(file, doc, bands, M);
    const Outcome clean = unmix_at(sim, inf, 0, dir);
    std::vector<double> e30, e20;
    for (int s = 0; s < seeds; ++s) {
      e30.push_back(unmix_at(sim, 30.0, 1000 + s, dir).worst_error);
      e20.push_back(unmix_at(sim, 20.0, 2000 + s, dir).worst_error);
    }
    std::printf("bands,%s,%d,%d,%s,%.4g,%.3g,%.3g,%.3g,%.2f\n", base.name.c_str(), J, M,
                text.c_str(), clean.condition, clean.worst_error, median(e30), median(e20),
                clean.seconds);
    std::fflush(stdout);
  }
}

// The condition number at which the error first reaches 10x its well-conditioned value (the
// error at the smallest condition number), log-log interpolated; NaN when it never does.
double ten_fold_condition(const std::vector<double>& kappa, const std::vector<double>& error) {
  std::vector<std::size_t> order(kappa.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return kappa[a] < kappa[b]; });
  const double limit = 10.0 * error[order.front()];
  for (std::size_t n = 1; n < order.size(); ++n) {
    const std::size_t lo = order[n - 1], hi = order[n];
    if (error[hi] >= limit && std::isfinite(kappa[hi])) {
      const double t =
          (std::log(limit) - std::log(error[lo])) / (std::log(error[hi]) - std::log(error[lo]));
      return std::exp(std::log(kappa[lo]) + t * (std::log(kappa[hi]) - std::log(kappa[lo])));
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

void overlap_study(int seeds, const fs::path& dir) {
  const fs::path file = fs::path(HCSL_SOURCE_DIR) / "scenes/thesis/red-c-cyan-v-32.json";
  const nlohmann::json doc = read_json_with_comments(file);
  std::printf("study,band2_nm,condition,warned,error_noise_free,error_30db,error_20db\n");
  std::vector<double> centres;
  for (double c = 660.0; c > 575.0; c -= 15.0) centres.push_back(c);
  for (double c = 570.0; c >= 540.0; c -= 2.0) centres.push_back(c);
  std::vector<double> kappa, e30, e20;
  for (double c : centres) {
    const Simulation sim = simulate(file, doc, {{430.0, 470.0}, {c - 20.0, c + 20.0}}, 24);
    const Outcome clean = unmix_at(sim, std::numeric_limits<double>::infinity(), 0, dir);
    std::vector<double> a, b;
    for (int s = 0; s < seeds; ++s) {
      a.push_back(unmix_at(sim, 30.0, 3000 + s, dir).worst_error);
      b.push_back(unmix_at(sim, 20.0, 4000 + s, dir).worst_error);
    }
    if (!std::isfinite(clean.condition)) continue;
    kappa.push_back(clean.condition);
    e30.push_back(median(a));
    e20.push_back(median(b));
    std::printf("overlap,%.0f-%.0f,%.4g,%d,%.3g,%.3g,%.3g\n", c - 20.0, c + 20.0, clean.condition,
                clean.separable ? 0 : 1, clean.worst_error, e30.back(), e20.back());
    std::fflush(stdout);
  }
  std::printf("threshold,30db,well_conditioned_error,%.3g,10x_at_condition,%.4g\n",
              *std::min_element(e30.begin(), e30.end()), ten_fold_condition(kappa, e30));
  std::printf("threshold,20db,well_conditioned_error,%.3g,10x_at_condition,%.4g\n",
              *std::min_element(e20.begin(), e20.end()), ten_fold_condition(kappa, e20));
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "all";
  const fs::path three = argc > 2
                             ? fs::path(argv[2])
                             : fs::path(HCSL_SOURCE_DIR) / "scenes/spectral/three-dyes-64.json";
  const int seeds = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
  const fs::path dir = fs::temp_directory_path() / "hcsl-unmixing-band-study";
  if (what == "overlap" || what == "all") overlap_study(seeds, dir);
  if (what == "bands" || what == "all") band_count_study(three, seeds, dir);
  fs::remove_all(dir);
  return 0;
}
