#include "twin/spc_simulate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <optional>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/random.hpp"
#include "core/version.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/npy_file.hpp"
#include "twin/dmd_footprint.hpp"

namespace hcsl::twin {

void spc_pattern_size(const SpcScene& scene, const Image& image, int& width, int& height) {
  width = scene.patterns.width_px > 0 ? scene.patterns.width_px : image.width;
  height = scene.patterns.height_px > 0 ? scene.patterns.height_px : image.height;
}

namespace {

[[noreturn]] void fail(const SpcScene& s, const std::string& key, const std::string& message) {
  throw ConfigError(s.file.string(), 0, key, message);
}

}  // namespace

SpcFootprints spc_footprints(const SpcScene& scene, int image_width, int image_height) {
  Image probe;
  probe.width = image_width;
  probe.height = image_height;
  int w = 0, h = 0;
  spc_pattern_size(scene, probe, w, h);
  DmdFootprintGeometry g;
  g.layout = scene.dmd.layout;
  g.pattern_width_px = w;
  g.pattern_height_px = h;
  g.image_width_px = image_width;
  g.image_height_px = image_height;
  g.lines_per_pixel = g.layout == DmdLayout::kDiamond ? scene.dmd.lines_per_pixel : 1;
  g.fill_factor = scene.dmd.dmd.fill_factor;
  SpcFootprints f;
  f.image_width_px = image_width;
  f.image_height_px = image_height;
  f.layout = dmd_footprint(g);
  g.layout = DmdLayout::kSquare;
  g.lines_per_pixel = 1;
  f.square = dmd_footprint(g);
  return f;
}

SpcSimulation simulate_spc(const SpcScene& scene, const Image& image, std::uint64_t sample_id,
                           const SpcFootprints* footprints) {
  if (image.width < 1 || image.height < 1) fail(scene, "image", "the image has no pixels");
  int w = 0, h = 0;
  spc_pattern_size(scene, image, w, h);
  const std::int64_t n = std::int64_t{w} * h;
  const SpcPatternSpec& ps = scene.patterns;
  const SpcDmdSpec& ds = scene.dmd;
  const int lines = ds.layout == DmdLayout::kDiamond ? ds.lines_per_pixel : 1;
  if (ds.layout == DmdLayout::kDiamond &&
      (w * lines > ds.dmd.dispersion_lines() || h * lines > ds.dmd.slit_lines()))
    fail(scene, "dmd.lines_per_pixel",
         fmt::format("a {} x {} pattern of {} lines per pixel needs {} x {} mirror lines, the DMD "
                     "has {} x {}",
                     w, h, lines, w * lines, h * lines, ds.dmd.dispersion_lines(),
                     ds.dmd.slit_lines()));

  SpcSimulation sim;
  // phi_j: photons image pixel j carries (F per logical pixel area at v = 1).
  const double f = scene.image ? scene.image->photons_per_pixel : SpcImageSpec{}.photons_per_pixel;
  const double per_image_pixel =
      f * static_cast<double>(n) / (static_cast<double>(image.width) * image.height);
  Eigen::VectorXd phi(static_cast<Eigen::Index>(image.data.size()));
  for (std::size_t j = 0; j < image.data.size(); ++j) {
    if (!std::isfinite(image.data[j])) fail(scene, "image", "the image holds a non-finite value");
    phi[static_cast<Eigen::Index>(j)] = per_image_pixel * image.data[j];
  }
  std::optional<SpcFootprints> own;
  if (!footprints || footprints->image_width_px != image.width ||
      footprints->image_height_px != image.height) {
    own = spc_footprints(scene, image.width, image.height);
    footprints = &*own;
  }
  const Eigen::VectorXd z = footprints->layout * phi;
  sim.effective_photons = Image(w, h);
  for (std::int64_t l = 0; l < n; ++l)
    sim.effective_photons.data[static_cast<std::size_t>(l)] = static_cast<float>(z[l]);
  // The ideal square-pixel image in reading units.
  {
    const Eigen::VectorXd zs = footprints->square * phi;
    const double to_dn = scene.detector.gain_dn_per_electron * scene.detector.quantum_efficiency *
                         scene.throughput();
    sim.truth = Image(w, h);
    for (std::int64_t l = 0; l < n; ++l)
      sim.truth.data[static_cast<std::size_t>(l)] = static_cast<float>(to_dn * zs[l]);
  }

  spc::SpcCapture& c = sim.capture;
  c.width_px = w;
  c.height_px = h;
  c.pixel_order = spc::PixelOrder::kRowMajor;
  std::vector<double> photons;
  if (ps.source == SpcPatternSource::kWalshHadamard) {
    if (!nn::is_power_of_two(static_cast<std::size_t>(n)))
      fail(scene, "patterns",
           fmt::format("Walsh-Hadamard patterns need N = width x height to be a power of two, "
                       "got {} x {} = {}",
                       w, h, n));
    const std::int64_t available = ps.exclude_dc ? n - 1 : n;
    std::int64_t m = ps.measurements;
    if (m == 0) {
      m = nn::measurements_from_fraction(ps.fraction, n);
      if (m > available) m = available;
    }
    if (m < 1 || m > available)
      fail(scene, "patterns.measurements",
           fmt::format("expected 1 .. {} rows of the N = {} Walsh-Hadamard matrix{}, got {}",
                       available, n, ps.exclude_dc ? " without its DC row" : "", m));
    nn::MeasurementSpec spec;
    spec.pixels = n;
    spec.measurements = m;
    spec.seed = ps.seed;
    spec.exclude_dc = ps.exclude_dc;
    nn::Measurement rows(spec);
    spc::HadamardPatternOperator op(rows.column_permutation(), rows.rows(),
                                    spc::HadamardWeights::kZeroOne);
    Eigen::VectorXd y;
    op.apply(z, y);
    const double all_on = z.sum();
    for (Eigen::Index k = 0; k < y.size(); ++k) {
      photons.push_back(y[k]);
      if (ps.complementary) photons.push_back(all_on - y[k]);
    }
    c.patterns.source = spc::PatternSource::kWalshHadamard;
    c.patterns.seed = ps.seed;
    c.patterns.measurements = m;
    c.patterns.exclude_dc = ps.exclude_dc;
    c.patterns.form =
        ps.complementary ? spc::HadamardForm::kComplementary : spc::HadamardForm::kZeroOne;
  } else {
    const Eigen::MatrixXd p = spc::read_npy(ps.file);
    if (p.cols() != n)
      fail(scene, "patterns.file",
           fmt::format("the pattern matrix '{}' has {} columns, the {} x {} pattern has N = {}",
                       ps.file.string(), p.cols(), w, h, n));
    for (Eigen::Index i = 0; i < p.size(); ++i)
      if (p.data()[i] != 0.0 && p.data()[i] != 1.0)
        fail(scene, "patterns.file",
             fmt::format("the pattern matrix '{}' holds {} at ({}, {}): DMD mirrors are 0 or 1",
                         ps.file.string(), p.data()[i], i % p.rows(), i / p.rows()));
    if (ps.complementary) {
      sim.patterns.resize(2 * p.rows(), n);
      for (Eigen::Index k = 0; k < p.rows(); ++k) {
        sim.patterns.row(2 * k) = p.row(k);
        sim.patterns.row(2 * k + 1) = 1.0 - p.row(k).array();
      }
    } else {
      sim.patterns = p;
    }
    const Eigen::VectorXd y = sim.patterns * z;
    photons.assign(y.data(), y.data() + y.size());
    c.patterns.source = spc::PatternSource::kMatrix;
    c.patterns.file = "patterns.npy";
    c.patterns.complementary_pairs = ps.complementary;
  }
  const double t = scene.throughput();
  for (double& v : photons) v *= t;
  const nn::DetectorModel& det = scene.detector;
  Rng rng(scene.seed, kSpcNoiseStream, sample_id);
  nn::expose_readings(det, photons.data(), photons.size(), rng);
  c.readings = photons;
  if (det.noise == nn::DetectorNoise::kPhysical && scene.dark_readings > 0) {
    c.dark_readings.assign(static_cast<std::size_t>(scene.dark_readings), 0.0);
    nn::expose_readings(det, c.dark_readings.data(), c.dark_readings.size(), rng);
  }
  c.detector.noise_stated = det.noise == nn::DetectorNoise::kPhysical;
  c.detector.gain_dn_per_electron = det.gain_dn_per_electron;
  c.detector.offset_dn = det.noise == nn::DetectorNoise::kPhysical ? det.offset_dn : 0.0;
  c.detector.read_noise_electrons =
      det.noise == nn::DetectorNoise::kPhysical ? det.read_noise_electrons : 0.0;
  c.detector.bits = det.noise == nn::DetectorNoise::kPhysical ? det.bits : 0;
  c.truth_file = "truth.exr";
  spc::SpcProvenance prov;
  prov.hcsl_version = kVersion;
  prov.source_file = scene.file.filename().string();
  prov.source_variables = "";
  prov.description = fmt::format(
      "hcsl twin single-pixel camera: scene {} (fnv1a64 {}), {} DMD ({} lines per pixel, fill "
      "{:g}), throughput {:.6g}, detector noise {}{}, seed {}, sample {}",
      scene.name, scene.file_fnv1a64, to_string(ds.layout), lines, ds.dmd.fill_factor, t,
      nn::to_string(det.noise),
      det.noise == nn::DetectorNoise::kSnr ? fmt::format(" at {:g} dB", det.snr_db) : "",
      scene.seed, sample_id);
  c.provenance = prov;
  spc::validate_spc_capture(c, scene.file.string(), sim.patterns.size() ? sim.patterns.rows() : -1,
                            sim.patterns.size() ? sim.patterns.cols() : -1);
  return sim;
}

void write_spc_files(const SpcSimulation& sim, const std::filesystem::path& dir) {
  const bool matrix = sim.capture.patterns.source == spc::PatternSource::kMatrix;
  if (matrix) spc::write_npy(dir / sim.capture.patterns.file, sim.patterns, true);
  write_exr(dir / "truth.exr", sim.truth);
  write_exr(dir / "effective_photons.exr", sim.effective_photons);
  spc::write_spc_capture_json(dir, sim.capture, matrix ? sim.patterns.rows() : -1,
                              matrix ? sim.patterns.cols() : -1);
}

void write_spc_simulation(const SpcSimulation& sim, const std::filesystem::path& out,
                          bool overwrite) {
  StagedDirectory staged(out, overwrite);
  write_spc_files(sim, staged.staging());
  staged.commit();
}

}  // namespace hcsl::twin
