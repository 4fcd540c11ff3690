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
//  3. subsets: the four dyes of scenes/spectral/eight-bands-four-dyes-32.json through every
//     subset of J (default 4) of its eight bands, from one simulation per noise draw.
// overlap and subsets run both noise models (NoiseModel below) and print, per predictor (kappa,
// the noise-whitened kappa, the noise amplification), how well it separates the configurations
// whose error exceeds 10x the smallest (the warning's claim): "separation,..." lines.
// Noise: the noise-free, dilute twin's frames plus white Gaussian noise per pattern set at the
// given SNR over the set's camera pixels, SNR = 20 log10(||frames|| / ||noise||) (seeded; or, in
// the common_sigma model, one sigma over all sets' pixels); the
// unmixing's epsilon is the matching sqrt(sum_j M_j sigma_j^2) per voxel row (sigma_j: one
// superpixel's noise in scattering depth). Error: relative L2 of each material's density
// against its truth, the worst material reported (median over `seeds` noise draws).
// Usage: unmixing_band_study [bands|overlap|subsets|all] [THREE_DYE_SCENE] [seeds] [J]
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
  double condition = 0.0;           // kappa of the unit-column R (the capture's)
  double whitened_condition = 0.0;  // kappa_w: rows weighted by sqrt(M_j) / s_j, then unit columns
  double amplification = 0.0;       // max_k sqrt(VIF_k) of the whitened unit-column R
  // Unweighted least squares' worst relative error: max_k sqrt([R+ S R+^T]_kk) / rms_k with
  // S = diag(s_j^2 / M_j) (per-set noise in depth, R in depth per unit density) and rms_k the
  // truth's RMS density per voxel (0 noise-free).
  double predicted_error = 0.0;
  double worst_error = 0.0;
  bool separable = true;
  double seconds = 0.0;
};

// How the noise is added (both white Gaussian, per camera pixel, seeded):
//   equal_snr: each set at the SNR over its own frames (every band equally good, whatever its
//     light: the photon count does not matter);
//   common_sigma: one sigma in DN for every set, the SNR over all sets' frames together (a
//     read-noise-limited camera: a set with less light, or a shorter exposure, is noisier).
enum class NoiseModel { equal_snr, common_sigma };

const char* to_string(NoiseModel m) {
  return m == NoiseModel::equal_snr ? "equal_snr" : "common_sigma";
}

struct NoisyCapture {
  Capture capture;
  std::vector<double> sigma_depth;  // per set, one superpixel's noise in scattering depth
};

// The simulation plus noise at snr_db (none when snr_db = +inf), written and read back.
NoisyCapture noisy_capture(const Simulation& sim, double snr_db, std::uint64_t seed,
                           NoiseModel model, const fs::path& dir) {
  twin::SimulatedFrames noisy = sim.frames;
  const std::size_t sets = noisy.capture.pattern_sets.size();
  std::vector<double> sigma_dn(sets, 0.0), sum2(sets, 0.0), count(sets, 0.0);
  if (std::isfinite(snr_db)) {
    for (std::size_t j = 0; j < sets; ++j) {
      const std::string& name = noisy.capture.pattern_sets[j].name;
      for (std::size_t f = 0; f < noisy.frames.size(); ++f)
        if (noisy.capture.frames[f].set == name)
          for (float v : noisy.frames[f].data) {
            sum2[j] += static_cast<double>(v) * v;
            count[j] += 1.0;
          }
    }
    double all2 = 0.0, all = 0.0;
    for (std::size_t j = 0; j < sets; ++j) all2 += sum2[j], all += count[j];
    for (std::size_t j = 0; j < sets; ++j) {
      const std::string& name = noisy.capture.pattern_sets[j].name;
      const double rms =
          model == NoiseModel::equal_snr ? std::sqrt(sum2[j] / count[j]) : std::sqrt(all2 / all);
      sigma_dn[j] = rms * std::pow(10.0, -snr_db / 20.0);
      Rng rng(seed, j);
      for (std::size_t f = 0; f < noisy.frames.size(); ++f)
        if (noisy.capture.frames[f].set == name)
          for (float& v : noisy.frames[f].data) v += static_cast<float>(sigma_dn[j] * rng.normal());
    }
  }
  twin::write_simulated_capture(sim.scene, noisy, dir, true);
  NoisyCapture out{read_capture(dir), {}};
  const int b = out.capture.geometry.binning;
  for (std::size_t j = 0; j < sets; ++j)
    out.sigma_depth.push_back(sigma_dn[j] / b /
                              out.capture.pattern_sets[j].dn_per_unit_scattering_depth);
  return out;
}

// Unmixes `sets` of the capture (empty: all) with the matching epsilon; the worst material's
// relative L2 error against the scene's truth.
Outcome unmix_sets(const Simulation& sim, const NoisyCapture& nc,
                   const std::vector<std::string>& sets = {}) {
  recon::UnmixingOptions uo;
  uo.sets = sets;
  double variance = 0.0;
  std::vector<double> sigma, patterns;
  for (std::size_t j = 0; j < nc.capture.pattern_sets.size(); ++j) {
    const auto& set = nc.capture.pattern_sets[j];
    if (!sets.empty() && std::find(sets.begin(), sets.end(), set.name) == sets.end()) continue;
    variance += static_cast<double>(set.codes.size()) * nc.sigma_depth[j] * nc.sigma_depth[j];
    sigma.push_back(nc.sigma_depth[j]);
    patterns.push_back(static_cast<double>(set.codes.size()));
  }
  if (variance > 0.0) uo.epsilon = std::sqrt(variance);
  const recon::UnmixingResult u = recon::unmix_capture(nc.capture, uo);
  Outcome out;
  out.condition = u.report.condition_number;
  out.separable = u.report.separable;
  out.seconds = u.report.seconds;
  recon::ResponseMatrix r;
  r.materials = u.report.materials;
  r.scattering_per_mm = u.report.scattering_per_mm;
  const recon::Separability w =
      recon::analyse_separability(r, recon::kMaxSeparableCondition, sigma, patterns);
  out.whitened_condition = w.condition_number;
  out.amplification = w.noise_amplification;
  if (variance > 0.0) {
    const recon::Matrix rd = r.scattering_per_mm * nc.capture.geometry.voxel_size_mm;
    const recon::Matrix pinv = (rd.transpose() * rd).inverse() * rd.transpose();
    recon::Vector s2(static_cast<Eigen::Index>(sigma.size()));
    for (std::size_t j = 0; j < sigma.size(); ++j)
      s2[static_cast<Eigen::Index>(j)] = sigma[j] * sigma[j] / patterns[j];
    const recon::Matrix cov = pinv * s2.asDiagonal() * pinv.transpose();
    for (std::size_t k = 0; k < r.materials.size(); ++k)
      for (const auto& t : sim.scene.volume.materials)
        if (t.material.name == r.materials[k]) {
          const double rms = recon::from_grid(t.density).norm() /
                             std::sqrt(static_cast<double>(t.density.values.size()));
          out.predicted_error = std::max(
              out.predicted_error,
              std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k))) / rms);
        }
  }
  for (const auto& m : u.materials)
    for (const auto& t : sim.scene.volume.materials)
      if (t.material.name == m.name)
        out.worst_error = std::max(
            out.worst_error, (recon::from_grid(m.density) - recon::from_grid(t.density)).norm() /
                                 recon::from_grid(t.density).norm());
  return out;
}

Outcome unmix_at(const Simulation& sim, double snr_db, std::uint64_t seed, const fs::path& dir,
                 NoiseModel model = NoiseModel::equal_snr) {
  return unmix_sets(sim, noisy_capture(sim, snr_db, seed, model, dir));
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

// Where a predictor p separates the configurations whose error exceeds 10x the well-conditioned
// (smallest) error from the others: the misclassified count at threshold `at`, and the
// threshold interval [lo, hi) with the fewest misclassified (p <= T: not warned).
struct Separation {
  int misses_at = 0;
  int missed_at = 0;        // of those: above 10x, not warned (p <= at)
  int false_alarms_at = 0;  // of those: warned (p > at), within 10x
  double best_lo = 0.0, best_hi = 0.0;
  int best_misses = 0;
  int over = 0;  // configurations above 10x
};

Separation separation(const std::vector<double>& p, const std::vector<double>& error, double at) {
  const double limit = 10.0 * *std::min_element(error.begin(), error.end());
  auto misses = [&](double t) {
    int n = 0;
    for (std::size_t i = 0; i < p.size(); ++i) n += (error[i] > limit) != (p[i] > t);
    return n;
  };
  Separation s;
  for (double e : error) s.over += e > limit;
  s.misses_at = misses(at);
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.missed_at += error[i] > limit && !(p[i] > at);
    s.false_alarms_at += !(error[i] > limit) && p[i] > at;
  }
  std::vector<double> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  s.best_misses = misses(0.0);
  s.best_lo = 0.0;
  s.best_hi = sorted.front();
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const double hi =
        i + 1 < sorted.size() ? sorted[i + 1] : std::numeric_limits<double>::infinity();
    const int m = misses(sorted[i]);
    if (m < s.best_misses) {
      s.best_misses = m;
      s.best_lo = sorted[i];
      s.best_hi = hi;
    }
  }
  return s;
}

// Spearman rank correlation of a and b (no tie correction).
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> order(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto x, auto y) { return v[x] < v[y]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) r[order[i]] = static_cast<double>(i);
    return r;
  };
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  double d2 = 0.0;
  for (std::size_t i = 0; i < ra.size(); ++i) d2 += (ra[i] - rb[i]) * (ra[i] - rb[i]);
  return 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
}

void print_separation(const char* setup, NoiseModel model, const char* snr, const char* predictor,
                      const std::vector<double>& p, const std::vector<double>& error) {
  const Separation s = separation(p, error, recon::kMaxSeparableCondition);
  std::printf("rank,%s,%s,%s,%s,spearman_with_error,%.3f\n", setup, to_string(model), snr,
              predictor, spearman(p, error));
  std::printf(
      "separation,%s,%s,%s,%s,configs,%zu,over_10x,%d,at,%.3g,missed,%d,false_alarms,%d,"
      "best_threshold,%.4g,%.4g,best_misses,%d\n",
      setup, to_string(model), snr, predictor, p.size(), s.over, recon::kMaxSeparableCondition,
      s.missed_at, s.false_alarms_at, s.best_lo, s.best_hi, s.best_misses);
}

void overlap_study(int seeds, const fs::path& dir) {
  const fs::path file = fs::path(HCSL_SOURCE_DIR) / "scenes/thesis/red-c-cyan-v-32.json";
  const nlohmann::json doc = read_json_with_comments(file);
  std::printf(
      "study,noise,band2_nm,condition,whitened_condition,amplification,predicted_error_30db,"
      "warned,error_noise_free,"
      "error_30db,"
      "error_20db\n");
  std::vector<double> centres;
  for (double c = 660.0; c > 575.0; c -= 15.0) centres.push_back(c);
  for (double c = 570.0; c >= 540.0; c -= 2.0) centres.push_back(c);
  std::vector<Simulation> sims;
  std::vector<std::string> labels;
  std::vector<double> clean_error;
  for (double c : centres) {
    Simulation sim = simulate(file, doc, {{430.0, 470.0}, {c - 20.0, c + 20.0}}, 24);
    const Outcome clean = unmix_at(sim, std::numeric_limits<double>::infinity(), 0, dir);
    if (!std::isfinite(clean.condition)) continue;
    char t[32];
    std::snprintf(t, sizeof t, "%.0f-%.0f", c - 20.0, c + 20.0);
    labels.push_back(t);
    clean_error.push_back(clean.worst_error);
    sims.push_back(std::move(sim));
  }
  for (NoiseModel model : {NoiseModel::equal_snr, NoiseModel::common_sigma}) {
    std::vector<double> kappa, kappa_w, amp, pred, e30, e20;
    for (std::size_t i = 0; i < sims.size(); ++i) {
      std::vector<double> a, b;
      Outcome o;
      for (int s = 0; s < seeds; ++s) {
        o = unmix_at(sims[i], 30.0, 3000 + s, dir, model);
        a.push_back(o.worst_error);
        b.push_back(unmix_at(sims[i], 20.0, 4000 + s, dir, model).worst_error);
      }
      kappa.push_back(o.condition);
      kappa_w.push_back(o.whitened_condition);
      amp.push_back(o.amplification);
      pred.push_back(o.predicted_error);
      e30.push_back(median(a));
      e20.push_back(median(b));
      std::printf("overlap,%s,%s,%.4g,%.4g,%.4g,%.3g,%d,%.3g,%.3g,%.3g\n", to_string(model),
                  labels[i].c_str(), o.condition, o.whitened_condition, o.amplification,
                  o.predicted_error, o.separable ? 0 : 1, clean_error[i], e30.back(), e20.back());
      std::fflush(stdout);
    }
    for (auto [name, e] : {std::pair{"30db", &e30}, std::pair{"20db", &e20}}) {
      std::printf(
          "threshold,%s,%s,well_conditioned_error,%.3g,10x_at_condition,%.4g,"
          "10x_at_whitened_condition,%.4g\n",
          to_string(model), name, *std::min_element(e->begin(), e->end()),
          ten_fold_condition(kappa, *e), ten_fold_condition(kappa_w, *e));
      print_separation("red-cyan-overlap", model, name, "condition", kappa, *e);
      print_separation("red-cyan-overlap", model, name, "whitened_condition", kappa_w, *e);
      print_separation("red-cyan-overlap", model, name, "amplification", amp, *e);
      std::printf("rank,red-cyan-overlap,%s,%s,predicted_error_30db,spearman_with_error,%.3f\n",
                  to_string(model), name, spearman(pred, *e));
    }
    std::fflush(stdout);
  }
}

// The eight-band, four-dye scene: every subset of `bands` of its eight sets, unmixed from one
// simulation (the sets' noise draws are independent, so a subset is a capture of those bands).
void subset_study(int bands, int seeds, const fs::path& dir) {
  const fs::path file = fs::path(HCSL_SOURCE_DIR) / "scenes/spectral/eight-bands-four-dyes-32.json";
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  Simulation sim{scene::load_scene(file, o), {}};
  sim.frames = twin::simulate_frames(sim.scene);
  std::vector<std::string> all;
  for (const auto& s : sim.scene.projector.pattern_sets) all.push_back(s.name);
  const int n = static_cast<int>(all.size());
  std::vector<std::vector<std::string>> subsets;
  for (unsigned mask = 0; mask < (1u << n); ++mask)
    if (__builtin_popcount(mask) == bands) {
      std::vector<std::string> s;
      for (int i = 0; i < n; ++i)
        if (mask & (1u << i)) s.push_back(all[static_cast<std::size_t>(i)]);
      subsets.push_back(s);
    }
  std::printf(
      "study,noise,sets,condition,whitened_condition,amplification,warned,error_30db,"
      "error_20db\n");
  for (NoiseModel model : {NoiseModel::equal_snr, NoiseModel::common_sigma}) {
    std::vector<std::vector<double>> e30(subsets.size()), e20(subsets.size());
    std::vector<Outcome> first(subsets.size());
    for (int s = 0; s < seeds; ++s) {
      const NoisyCapture c30 = noisy_capture(sim, 30.0, 5000 + s, model, dir / "30");
      const NoisyCapture c20 = noisy_capture(sim, 20.0, 6000 + s, model, dir / "20");
      for (std::size_t i = 0; i < subsets.size(); ++i) {
        const Outcome a = unmix_sets(sim, c30, subsets[i]);
        if (s == 0) first[i] = a;
        e30[i].push_back(a.worst_error);
        e20[i].push_back(unmix_sets(sim, c20, subsets[i]).worst_error);
      }
    }
    std::vector<double> kappa, kappa_w, amp, pred, m30, m20;
    for (std::size_t i = 0; i < subsets.size(); ++i) {
      amp.push_back(first[i].amplification);
      pred.push_back(first[i].predicted_error);
      std::string names;
      for (const auto& x : subsets[i]) names += (names.empty() ? "" : " ") + x;
      kappa.push_back(first[i].condition);
      kappa_w.push_back(first[i].whitened_condition);
      m30.push_back(median(e30[i]));
      m20.push_back(median(e20[i]));
      std::printf("subsets,%s,%s,%.4g,%.4g,%.4g,%d,%.3g,%.3g\n", to_string(model), names.c_str(),
                  kappa.back(), kappa_w.back(), amp.back(), first[i].separable ? 0 : 1, m30.back(),
                  m20.back());
    }
    char setup[64];
    std::snprintf(setup, sizeof setup, "eight-bands-J%d", bands);
    for (auto [name, e] : {std::pair{"30db", &m30}, std::pair{"20db", &m20}}) {
      std::printf("threshold,%s,%s,well_conditioned_error,%.3g\n", to_string(model), name,
                  *std::min_element(e->begin(), e->end()));
      print_separation(setup, model, name, "condition", kappa, *e);
      print_separation(setup, model, name, "whitened_condition", kappa_w, *e);
      print_separation(setup, model, name, "amplification", amp, *e);
      std::printf("rank,%s,%s,%s,predicted_error_30db,spearman_with_error,%.3f\n", setup,
                  to_string(model), name, spearman(pred, *e));
    }
    std::fflush(stdout);
  }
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
  if (what == "subsets" || what == "all")
    subset_study(argc > 4 ? std::atoi(argv[4]) : 4, seeds, dir);
  fs::remove_all(dir);
  return 0;
}
