#include "recon/problem.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "geometry/capture_rig.hpp"
#include "optics/stripe_codes.hpp"
#include "recon/pixel_mask.hpp"

namespace hcsl::recon {

Matrix measurement_matrix(const std::vector<std::vector<std::uint8_t>>& codes, int nx,
                          const std::vector<double>& stripe_weight) {
  if (codes.empty()) throw ValueError("no stripe codes");
  const int stripes = static_cast<int>(codes[0].size());
  if (!stripe_weight.empty() && static_cast<int>(stripe_weight.size()) != stripes)
    throw ValueError("one stripe weight per stripe expected");
  Matrix phi = Matrix::Zero(static_cast<Eigen::Index>(codes.size()), nx);
  for (int i = 0; i < nx; ++i)
    for (const auto& [s, f] : optics::stripe_coverage(i, nx, stripes)) {
      const double w = stripe_weight.empty() ? f : f * stripe_weight[static_cast<std::size_t>(s)];
      for (std::size_t m = 0; m < codes.size(); ++m)
        if (codes[m][s]) phi(static_cast<Eigen::Index>(m), i) += w;
    }
  return phi;
}

namespace {

void require_canonical_geometry(const Capture& c) {
  const auto& g = c.geometry;
  if (g.light_direction != "+z" || g.view_direction != "+x" || g.stripe_axis != "x" ||
      g.frame_rows_axis != "z" || g.frame_cols_axis != "y")
    throw ConfigError((c.directory / "capture.json").string(), 0, "geometry",
                      "this reconstruction supports the aligned geometry with light_direction "
                      "+z, view_direction +x, stripe_axis x, frame_rows_axis z and "
                      "frame_cols_axis y");
}

// Mean of frames over their valid pixels (recon/pixel_mask.hpp) per superpixel; `valid`: 0 where
// no frame had a valid pixel. Non-finite pixels are refused (naming the file) unless masked.
Image mean_of(const Capture& c, const std::vector<std::string>& files, int binning,
              const PixelPolicy& policy, std::vector<std::uint8_t>& valid) {
  Image sum;
  std::vector<int> count;
  for (const auto& file : files) {
    MaskedFrame binned =
        bin_masked(load_capture_image(c, file), binning, policy, (c.directory / file).string());
    if (sum.data.empty()) {
      sum = Image(binned.binned.width, binned.binned.height, 0.0f);
      count.assign(sum.data.size(), 0);
    }
    for (std::size_t p = 0; p < sum.data.size(); ++p)
      if (binned.valid[p]) sum.data[p] += binned.binned.data[p], ++count[p];
  }
  valid.assign(sum.data.size(), 0);
  for (std::size_t p = 0; p < sum.data.size(); ++p)
    if (count[p]) sum.data[p] /= static_cast<float>(count[p]), valid[p] = 1;
  return sum;
}

void warn(AlignedProblem& problem, const std::string& message) {
  problem.warnings.push_back(message);
  log_warning(message);
}

}  // namespace

namespace {

// The measurements of one set over `rows` superpixels (aligned: ny nz; calibrated: the camera's).
AlignedProblem load_problem(const Capture& c, const std::string& set_name,
                            const PreprocessOptions& options, bool aligned) {
  const PatternSet& set = c.pattern_set(set_name);
  const auto& g = c.geometry;
  AlignedProblem problem;
  problem.set_name = set_name;
  problem.nx = g.volume_voxels[0];
  problem.ny = g.volume_voxels[1];
  problem.nz = g.volume_voxels[2];
  problem.voxel_size_mm = g.voxel_size_mm;
  const int patterns = static_cast<int>(set.codes.size());
  // Each stripe at its own irradiance (per-stripe spectra of a v2 capture; empty = all equal).
  problem.phi = aligned ? measurement_matrix(set.codes, problem.nx, set.stripe_irradiance_relative)
                        : Matrix(patterns, 0);
  const int rows = aligned ? problem.ny * problem.nz
                           : (g.frame_width_px / g.binning) * (g.frame_height_px / g.binning);

  std::vector<int> frame_of(patterns, -1);
  for (std::size_t f = 0; f < c.frames.size(); ++f)
    if (c.frames[f].set == set_name) frame_of[c.frames[f].pattern] = static_cast<int>(f);

  // Dark level per superpixel: the set's dark frames, else the capture's, else the offset and
  // the mean dark current of the camera model.
  const auto& cam = c.camera;
  const std::vector<std::string>& dark_files =
      !set.dark_frames.empty() ? set.dark_frames : c.dark_frames;
  PixelPolicy policy;
  policy.mask_non_finite = options.mask_non_finite;
  policy.censor_saturated = options.censor_saturated;
  policy.saturation_dn = saturation_level_dn(cam);
  const std::vector<std::uint8_t> dead = load_dead_pixel_mask(c);
  if (!dead.empty()) policy.dead = &dead;
  for (std::uint8_t v : dead) problem.dead_pixels += v;
  Image dark;
  std::vector<std::uint8_t> dark_valid;
  double dark_count = 0.0;
  const double dark_level = cam.dark_offset_dn + cam.gain_dn_per_electron *
                                                     cam.dark_current_electrons_per_s *
                                                     set.exposure_s;
  if (options.subtract_dark && !dark_files.empty()) {
    dark = mean_of(c, dark_files, g.binning, policy, dark_valid);
    for (std::size_t p = 0; p < dark.data.size(); ++p)
      if (!dark_valid[p]) dark.data[p] = static_cast<float>(cam.noise ? dark_level : 0.0);
    dark_count = static_cast<double>(dark_files.size());
  }
  if (options.flat_field && c.flat_frames.empty())
    throw ValueError((c.directory / "capture.json").string() +
                     ": flat-field correction was requested but the capture lists no "
                     "flat_frames");
  Image flat;
  if (options.flat_field) {
    std::vector<std::uint8_t> flat_valid;
    flat = mean_of(c, c.flat_frames, g.binning, policy, flat_valid);
    double mean = 0.0;
    for (float v : flat.data) mean += v;
    mean /= static_cast<double>(flat.data.size());
    for (float& v : flat.data) v = mean > 0.0 && v > 0.0f ? static_cast<float>(v / mean) : 1.0f;
  }

  if (!(set.dn_per_unit_scattering_depth > 0.0))
    throw ConfigError((c.directory / "capture.json").string(), 0,
                      "pattern_sets[" + set_name + "].dn_per_unit_scattering_depth",
                      "must be positive to convert DN to scattering depth");
  const double to_depth = 1.0 / set.dn_per_unit_scattering_depth;
  problem.y = Matrix::Zero(patterns, rows);
  problem.valid.assign(static_cast<std::size_t>(patterns) * rows, 1);
  std::vector<char> all_zero(patterns, 0);
  std::vector<long> saturated(patterns, 0), non_finite(patterns, 0);
  std::vector<std::string> errors(patterns);
  tbb::parallel_for(0, patterns, [&](int m) {
    const std::string& file = c.frames[frame_of[m]].file;
    MaskedFrame frame;
    try {
      frame = bin_masked(load_capture_frame(c, frame_of[m]), g.binning, policy,
                         (c.directory / file).string());
    } catch (const std::exception& e) {
      errors[m] = e.what();  // rethrown below, the lowest pattern first (deterministic)
      return;
    }
    saturated[m] = frame.saturated;
    non_finite[m] = frame.non_finite;
    bool zero = true;
    for (int r = 0; r < rows; ++r) {
      double v = frame.binned.data[r];
      zero &= v == 0.0f;
      if (options.subtract_dark)
        v -= dark.data.empty() ? (cam.noise ? dark_level : 0.0) : dark.data[r];
      if (!flat.data.empty()) v /= flat.data[r];
      problem.y(m, r) = frame.valid[r] ? v * to_depth : 0.0;
      problem.valid[static_cast<std::size_t>(r) * patterns + m] = frame.valid[r];
    }
    all_zero[m] = zero;
  });
  for (const auto& e : errors)
    if (!e.empty()) throw ValueError(e);
  std::vector<std::string> saturated_frames;
  for (int m = 0; m < patterns; ++m) {
    problem.saturated_pixels += saturated[m];
    problem.non_finite_pixels += non_finite[m];
    if (saturated[m]) saturated_frames.push_back(c.frames[frame_of[m]].file);
  }
  for (std::uint8_t v : problem.valid) problem.missing_measurements += !v;
  if (std::all_of(problem.valid.begin(), problem.valid.end(), [](auto v) { return v != 0; }))
    problem.valid.clear();

  // Noise of one superpixel measurement (EMVA 1288 at the mean signal of the valid
  // measurements: the excluded ones are zeros that would lower it), in depth units.
  if (cam.noise) {
    const double k = cam.gain_dn_per_electron;
    double valid_sum = 0.0;
    std::size_t valid_count = 0;
    for (std::size_t i = 0; i < problem.valid.size(); ++i)
      if (problem.valid[i]) {
        valid_sum += problem.y.data()[i];
        ++valid_count;
      }
    const double mean_y = problem.valid.empty() ? problem.y.mean()
                          : valid_count > 0     ? valid_sum / static_cast<double>(valid_count)
                                                : 0.0;
    const double signal_dn = std::max(0.0, mean_y / to_depth);
    const double dark_e = cam.dark_current_electrons_per_s * set.exposure_s;
    double pixel_var = k * k * (cam.read_noise_electrons * cam.read_noise_electrons + dark_e) +
                       1.0 / 12.0 + k * signal_dn;
    double var = pixel_var / (static_cast<double>(g.binning) * g.binning);
    if (dark_count > 0) var += (pixel_var - k * signal_dn) / (dark_count * g.binning * g.binning);
    problem.noise_sigma = std::sqrt(var) * to_depth;
    problem.noise_variance_slope = k * to_depth / (static_cast<double>(g.binning) * g.binning);
  }

  if (problem.saturated_pixels) {
    std::string names;
    for (std::size_t f = 0; f < saturated_frames.size() && f < 5; ++f)
      names += (f ? ", " : "") + saturated_frames[f];
    if (saturated_frames.size() > 5) names += ", ...";
    char level[32];
    std::snprintf(level, sizeof level, "%g", policy.saturation_dn);
    warn(problem, "set '" + set_name + "': " + std::to_string(problem.saturated_pixels) +
                      " saturated pixel(s) (>= " + level + " DN) in " +
                      std::to_string(saturated_frames.size()) + " frame(s) (" + names +
                      ") excluded from the fit");
  }
  if (problem.dead_pixels)
    warn(problem, "set '" + set_name + "': " + std::to_string(problem.dead_pixels) +
                      " dead pixel(s) of the mask " + c.dead_pixel_mask + " excluded from the fit");
  if (problem.non_finite_pixels)
    warn(problem, "set '" + set_name + "': " + std::to_string(problem.non_finite_pixels) +
                      " non-finite pixel(s) masked");
  if (problem.missing_measurements)
    warn(problem, "set '" + set_name + "': " + std::to_string(problem.missing_measurements) +
                      " superpixel measurement(s) have no valid pixel and are excluded");

  // Degenerate inputs: valid, but say so.
  std::set<std::string> seen;
  int duplicates = 0, zero_codes = 0, zero_frames = 0;
  for (int m = 0; m < patterns; ++m) {
    duplicates += !seen.insert(code_to_string(set.codes[m])).second;
    zero_codes += std::all_of(set.codes[m].begin(), set.codes[m].end(), [](auto b) { return !b; });
    zero_frames += all_zero[m];
  }
  if (patterns == 1) warn(problem, "set '" + set_name + "' has a single pattern (M = 1)");
  if (duplicates)
    warn(problem, "set '" + set_name + "' has " + std::to_string(duplicates) +
                      " duplicate pattern(s): they add no information");
  if (zero_codes)
    warn(problem, "set '" + set_name + "' has " + std::to_string(zero_codes) +
                      " all-zero pattern(s): they add no information");
  if (zero_frames == patterns)
    warn(problem, "every frame of set '" + set_name + "' is all zero: the volume is empty");
  else if (zero_frames)
    warn(problem, std::to_string(zero_frames) + " frame(s) of set '" + set_name + "' are all zero");
  return problem;
}

}  // namespace

bool is_aligned_capture(const Capture& c) {
  if (!c.geometry.calibrated) return true;
  const int stripes = c.pattern_sets.empty() ? 1 : c.pattern_sets[0].stripes;
  return geometry::is_aligned_layout(geometry::rig_from_capture(c.geometry, stripes));
}

AlignedProblem load_aligned_problem(const Capture& c, const std::string& set_name,
                                    const PreprocessOptions& options) {
  // A calibrated (v2) capture whose rig is the aligned layout (e.g. one that carries per-stripe
  // spectra) is reconstructed as an aligned one.
  if (c.geometry.calibrated) {
    if (!is_aligned_capture(c))
      require_aligned_geometry(c, "the aligned reconstruction (recon::load_aligned_problem)");
  } else {
    require_canonical_geometry(c);
  }
  return load_problem(c, set_name, options, true);
}

AlignedProblem load_calibrated_measurements(const Capture& c, const std::string& set_name,
                                            const PreprocessOptions& options) {
  if (c.geometry.model != "calibrated" || !c.geometry.calibrated)
    throw ConfigError(
        (c.directory / "capture.json").string(), 0, "geometry.model",
        "recon::load_calibrated_measurements needs 'calibrated', got '" + c.geometry.model + "'");
  return load_problem(c, set_name, options, false);
}

}  // namespace hcsl::recon
