// Masked measurements (dead pixels) on the whole-volume L1's working-set path: the operator
// restricted to a working set keeps the mask (MaskedOperator::restricted against the masked full
// operator's columns), the working-set solve equals the full-volume solve on a calibrated
// capture with a dead-pixel mask, the masked pixels' values do not enter the fit, and the
// discrepancy radius of a masked noisy capture counts its valid measurements only.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "core/capture.hpp"
#include "core/image.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/calibrated_reconstruction.hpp"
#include "recon/light_transport.hpp"
#include "recon/operator.hpp"
#include "recon/output.hpp"
#include "recon/pixel_mask.hpp"
#include "recon/volume_l1.hpp"
#include "tests/recon/small_perspective_capture.hpp"
#include "tests/recon/small_perspective_rig.hpp"
#include "tests/test_support.hpp"

using namespace hcsl;
using recon::Vector;

namespace {

// The capture with `mask` (nonzero: dead) as its dead-pixel mask dead.png, read back.
Capture with_dead_pixel_mask(Capture c, const Image& mask) {
  write_png(c.directory / "dead.png", mask, 8);
  c.dead_pixel_mask = "dead.png";
  write_capture_json(c.directory, c);
  return read_capture(c.directory);
}

// No attenuation correction, no progress line.
recon::ReconstructOptions quiet_options() {
  recon::ReconstructOptions options;
  options.attenuation_correction = false;
  options.progress = [](double) {};
  return options;
}

}  // namespace

TEST_CASE("volume solvers: the restricted masked operator keeps the mask") {
  std::mt19937 rng(61);
  std::bernoulli_distribution bit(0.5), dead(0.1), keep(0.3);
  std::vector<std::vector<std::uint8_t>> codes(9, std::vector<std::uint8_t>(16));
  for (auto& c : codes)
    for (auto& b : c) b = bit(rng);
  const recon::LightTransportOperator a(recon::LightTransport::build(test::small_perspective_rig()),
                                        codes);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(a.measurements()));
  for (auto& v : valid) v = !dead(rng);
  const recon::MaskedOperator masked(a, valid);
  std::vector<std::uint32_t> columns;
  for (Eigen::Index v = 0; v < a.voxels(); ++v)
    if (keep(rng)) columns.push_back(static_cast<std::uint32_t>(v));
  const auto r = masked.restricted(columns);
  std::normal_distribution<double> g;
  Vector xw(r->voxels()), full = Vector::Zero(a.voxels()), y(a.measurements());
  for (Eigen::Index k = 0; k < xw.size(); ++k) full[columns[k]] = xw[k] = g(rng);
  for (Eigen::Index i = 0; i < y.size(); ++i) y[i] = g(rng);
  Vector ar, af, atr, atf;
  r->apply(xw, ar);
  masked.apply(full, af);
  r->adjoint(y, atr);
  masked.adjoint(y, atf);
  CHECK((ar - af).norm() <= 1e-12 * af.norm());
  double worst = 0.0;
  for (Eigen::Index k = 0; k < xw.size(); ++k)
    worst = std::max(worst, std::abs(atr[k] - atf[columns[k]]));
  CHECK(worst <= 1e-12 * atf.cwiseAbs().maxCoeff());
  for (Eigen::Index i = 0; i < ar.size(); ++i)
    if (!valid[static_cast<std::size_t>(i)]) CHECK(ar[i] == 0.0);
}

TEST_CASE("volume solvers: on a masked capture the working-set L1 equals the full-volume L1") {
  // The 16^3 perspective capture (twin 16 x 16 rays per superpixel), noise-free and noisy, with
  // a dead-pixel mask: 4 % of the superpixels wholly dead (2 x 2 pixels) and 2 % of the other
  // pixels. Recon: the whole-volume L1 with working sets (the default) against the same solver
  // on the full volume (VolumeL1Options::working_set = false, the other options alike).
  for (const bool noisy : {false, true}) {
    CAPTURE(noisy);
    test::TempDir dir("hcsl-masked-volume");
    const scene::Scene s =
        test::simulate_small_perspective(dir.path / "capture", noisy ? 0.01 : 1.0, noisy, 16);
    Capture c = read_capture(dir.path / "capture");
    const int w = c.geometry.frame_width_px, h = c.geometry.frame_height_px;
    Image mask(w, h, 0.0f);
    std::mt19937 rng(62);
    std::bernoulli_distribution block(0.04), pixel(0.02);
    for (int sy = 0; sy < h / 2; ++sy)
      for (int sx = 0; sx < w / 2; ++sx) {
        const bool whole = block(rng);
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            if (whole || pixel(rng))
              mask.data[static_cast<std::size_t>((2 * sy + dy) * w + 2 * sx + dx)] = 1.0f;
      }
    c = with_dead_pixel_mask(c, mask);
    const std::string set = c.pattern_sets.at(0).name;
    const recon::ReconstructOptions options = quiet_options();
    recon::SolveOptions solve;
    solve.max_iterations = 20000;
    recon::CalibratedL1Options working, full;
    full.l1.working_set = false;
    const recon::CalibratedSetResult a =
        recon::reconstruct_calibrated_set(c, options, set, solve, {}, working);
    const recon::CalibratedSetResult b =
        recon::reconstruct_calibrated_set(c, options, set, solve, {}, full);
    const Vector xa = recon::from_grid(a.set.scattering_depth).reshaped();
    const Vector xb = recon::from_grid(b.set.scattering_depth).reshaped();
    const double diff = (xa - xb).norm() / xb.norm();
    MESSAGE(std::string(noisy ? "noisy" : "noise-free")
            << ": " << a.report.missing_measurements << " masked measurements; working sets "
            << a.report.solve.iterations << " iterations (" << a.report.solve.stop_reason
            << "), full volume " << b.report.solve.iterations << " iterations ("
            << b.report.solve.stop_reason << "), relative difference " << diff);
    CHECK(a.report.missing_measurements > 0);
    CHECK(a.report.solve.stop_reason.find("working sets") != std::string::npos);
    CHECK(b.report.solve.stop_reason.find("working sets") == std::string::npos);
    CHECK(diff <= 1e-4);
    // The masked pixels' values do not enter the fit: stuck at 90 % of the ceiling instead of
    // what the twin rendered, the reconstruction is the same to the bit.
    const float stuck = static_cast<float>(0.9 * recon::saturation_level_dn(c.camera));
    for (std::size_t f = 0; f < c.frames.size(); ++f) {
      Image frame = load_capture_frame(c, f);
      for (std::size_t p = 0; p < frame.data.size(); ++p)
        if (mask.data[p] != 0.0f) frame.data[p] = stuck;
      write_exr(c.directory / c.frames[f].file, frame);
    }
    const Capture changed = read_capture(c.directory);
    const recon::CalibratedSetResult a2 =
        recon::reconstruct_calibrated_set(changed, options, set, solve, {}, working);
    CHECK(a2.report.missing_measurements == a.report.missing_measurements);
    CHECK(recon::from_grid(a2.set.scattering_depth).reshaped() == xa);
    (void)s;
  }
}

TEST_CASE(
    "volume solvers: on a masked noisy capture the discrepancy radius counts the valid "
    "measurements only") {
  // Half the superpixels wholly dead (every other superpixel column): their measurements are
  // zero rows that carry no noise, so the penalised L1's residual must reach
  // rho = sigma sqrt(valid measurements), not sigma sqrt(all) (1.41x that here). Checked
  // independently: recon's operator rebuilt from the capture, the residual over the valid
  // measurements of the reconstruction.
  test::TempDir dir("hcsl-masked-radius");
  test::simulate_small_perspective(dir.path / "capture", 0.01, true, 16);
  Capture c = read_capture(dir.path / "capture");
  const int w = c.geometry.frame_width_px, h = c.geometry.frame_height_px;
  Image mask(w, h, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if ((x / 2) % 2 == 1) mask.data[static_cast<std::size_t>(y * w + x)] = 1.0f;
  c = with_dead_pixel_mask(c, mask);
  const std::string set = c.pattern_sets.at(0).name;
  const recon::ReconstructOptions options = quiet_options();
  recon::SolveOptions solve;
  solve.max_iterations = 20000;
  const recon::CalibratedSetResult r = recon::reconstruct_calibrated_set(c, options, set, solve);

  const recon::AlignedProblem p = recon::load_calibrated_measurements(c, set);
  REQUIRE(!p.valid.empty());
  const auto& ps = c.pattern_sets.at(0);
  const recon::LightTransportOperator a(
      recon::LightTransport::build(geometry::rig_from_capture(c.geometry, ps.stripes)), ps.codes,
      ps.stripe_irradiance_relative);
  const Vector x = recon::from_grid(r.set.scattering_depth).reshaped();
  Vector ax;
  a.apply(x, ax);
  const Eigen::Map<const Vector> y(p.y.data(), p.y.size());
  double residual2 = 0.0;
  std::size_t valid = 0;
  for (std::size_t i = 0; i < p.valid.size(); ++i)
    if (p.valid[i]) {
      const double e = ax[static_cast<Eigen::Index>(i)] - y[static_cast<Eigen::Index>(i)];
      residual2 += e * e;
      ++valid;
    }
  const double rho = p.noise_sigma * std::sqrt(static_cast<double>(valid));
  MESSAGE("valid " << valid << " of " << p.valid.size() << " measurements, residual "
                   << std::sqrt(residual2) << ", rho " << rho << " (" << r.report.solve.stop_reason
                   << ")");
  CHECK(valid < 0.6 * static_cast<double>(p.valid.size()));
  // The discrepancy principle ends in [0.9 rho, rho] (recon/volume_l1.hpp).
  CHECK(std::sqrt(residual2) <= 1.01 * rho);
  CHECK(std::sqrt(residual2) >= 0.85 * rho);
}
