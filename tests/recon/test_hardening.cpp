// Bad and damaged captures (issues 9 and 11): non-finite pixels refused naming the file and the
// pixel (or masked on request), flat-fielding without flat frames, impossible option values, a
// volume too large for memory refused up front, and saturated pixels censored.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "core/capture.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/pixel_mask.hpp"
#include "recon/problem.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
namespace fs = std::filesystem;

namespace {

const fs::path kScenes = fs::path(HCSL_SOURCE_DIR) / "scenes";

// A noisy (EMVA camera) or ideal twin capture of the thesis 32^3 target, without attenuation.
Matrix simulate_capture(const fs::path& dir, bool noise) {
  scene::SceneOverrides o;
  o.noise = noise;
  o.attenuation = false;
  scene::Scene sc = scene::load_scene(kScenes / "thesis/bw-two-planes-32.json", o);
  twin::write_simulated_capture(sc, twin::simulate_frames(sc), dir, false);
  const auto& m = sc.volume.materials[0];
  return recon::from_grid(m.density) * (m.material.scattering_per_mm * sc.volume.voxel_size_mm);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

double relative_error(const Matrix& x, const Matrix& truth) {
  return (x - truth).norm() / truth.norm();
}

}  // namespace

TEST_CASE("recon hardening: a NaN or Inf pixel is refused naming the file and the pixel") {
  test::TempDir dir("hcsl-test-nan");
  simulate_capture(dir.path / "cap", true);
  Capture c = read_capture(dir.path / "cap");
  const std::vector<std::string>& darks = c.pattern_set("white").dark_frames.empty()
                                              ? c.dark_frames
                                              : c.pattern_set("white").dark_frames;
  REQUIRE(!darks.empty());
  const std::string frame_file = c.frames[3].file;
  Image frame = load_capture_frame(c, 3);
  frame.at(5, 7) = std::nanf("");
  write_exr(c.directory / frame_file, frame);
  std::string message = message_of([&] { recon::load_aligned_problem(c, "white"); });
  MESSAGE(message);
  CHECK(message.find(frame_file) != std::string::npos);
  CHECK(message.find("pixel (row 5, column 7) is nan") != std::string::npos);

  // Masked on request: one pixel excluded, the reconstruction stays close to the clean one.
  recon::PreprocessOptions masked;
  masked.mask_non_finite = true;
  recon::AlignedProblem p = recon::load_aligned_problem(c, "white", masked);
  CHECK(p.non_finite_pixels == 1);
  CHECK(p.y.allFinite());

  // A dark frame with +Inf.
  Image dark = load_capture_image(c, darks[0]);
  dark.at(0, 2) = INFINITY;
  write_exr(c.directory / darks[0], dark);
  message = message_of([&] { recon::load_aligned_problem(c, "white", masked = {}); });
  CHECK(message.find(darks[0]) != std::string::npos);
  CHECK(message.find("pixel (row 0, column 2) is inf") != std::string::npos);
}

TEST_CASE("recon hardening: a masked NaN pixel changes only its own row, barely") {
  test::TempDir dir("hcsl-test-nan-mask");
  const Matrix truth = simulate_capture(dir.path / "cap", false);
  Capture c = read_capture(dir.path / "cap");
  recon::ReconstructOptions o;
  o.attenuation_correction = false;
  recon::Reconstruction clean = recon::reconstruct_capture(c, o);
  for (int f : {0, 5, 11}) {
    Image frame = load_capture_frame(c, f);
    frame.at(10 + f, 20) = std::nanf("");
    write_exr(c.directory / c.frames[f].file, frame);
  }
  CHECK_THROWS_AS(recon::reconstruct_capture(c, o), ValueError);
  o.preprocess.mask_non_finite = true;
  recon::Reconstruction masked = recon::reconstruct_capture(c, o);
  const auto& r = masked.report.sets[0];
  CHECK(r.non_finite_pixels == 3);
  // With binning 1 each NaN pixel is one missing measurement; with b x b binning the superpixel
  // keeps its other pixels.
  CHECK(r.missing_measurements == (c.geometry.binning == 1 ? 3 : 0));
  const Matrix a = recon::from_grid(clean.sets[0].scattering_depth);
  const Matrix b = recon::from_grid(masked.sets[0].scattering_depth);
  MESSAGE("clean error " << relative_error(a, truth) << ", masked " << relative_error(b, truth));
  CHECK(b.allFinite());
  CHECK(relative_error(b, truth) <= relative_error(a, truth) + 1e-3);
}

TEST_CASE("recon hardening: flat-field without flat frames and impossible options are refused") {
  test::TempDir dir("hcsl-test-options");
  simulate_capture(dir.path / "cap", false);
  Capture c = read_capture(dir.path / "cap");
  REQUIRE(c.flat_frames.empty());
  recon::PreprocessOptions flat;
  flat.flat_field = true;
  std::string message = message_of([&] { recon::load_aligned_problem(c, "white", flat); });
  CHECK(message.find("capture.json") != std::string::npos);
  CHECK(message.find("flat_frames") != std::string::npos);

  auto refused = [&](const recon::ReconstructOptions& o, const std::string& what) {
    std::string m = message_of([&] { recon::validate(o); });
    CAPTURE(m);
    CHECK(m.find(what) != std::string::npos);
  };
  recon::ReconstructOptions o;
  o.extinction_per_scattering = std::nan("");
  refused(o, "extinction ratio");
  o.extinction_per_scattering = 0.5;  // sigma_a < 0: impossible
  refused(o, "got 0.5");
  o.extinction_per_scattering = 1.2;
  CHECK_NOTHROW(recon::validate(o));
  o.tolerance = std::nan("");
  refused(o, "tolerance: expected a number in (0, 1), got nan");
  o.tolerance = 1e-5;
  o.epsilon = -1.0;
  refused(o, "epsilon");
  o.epsilon = 0.0;
  CHECK_NOTHROW(recon::validate(o));
  CHECK_THROWS_AS(recon::solver_from_string("l2"), ValueError);
  CHECK(recon::solver_from_string(recon::to_string(recon::Solver::kTv3d)) == recon::Solver::kTv3d);
  CHECK(!recon::attenuation_mode_from_string("auto").has_value());
  CHECK(recon::attenuation_mode_from_string("off") == std::optional<bool>(false));
  CHECK_THROWS_AS(recon::attenuation_mode_from_string("maybe"), ValueError);
}

TEST_CASE("recon hardening: a volume too large for memory is refused up front with the estimate") {
  Capture c;
  c.directory = "/nonexistent/huge";
  c.geometry.volume_voxels = {4096, 4096, 4096};
  c.geometry.frame_width_px = c.geometry.frame_height_px = 4096;
  PatternSet set;
  set.name = "white";
  set.stripes = 64;
  set.dn_per_unit_scattering_depth = 1.0;
  for (int m = 0; m < 64; ++m)
    set.codes.push_back(std::vector<std::uint8_t>(64, static_cast<std::uint8_t>(m % 2)));
  c.pattern_sets.push_back(set);
  const double need = recon::estimate_memory_bytes(c, {}, "white");
  CHECK(need > 8.0 * 4096.0 * 4096.0 * 4096.0);  // at least X in doubles: 512 GiB
  std::string message = message_of([&] { recon::reconstruct_capture(c, {}); });
  MESSAGE(message);
  CHECK(message.find("needs about") != std::string::npos);
  CHECK(message.find("available") != std::string::npos);
  CHECK(message.find("/nonexistent/huge/capture.json") != std::string::npos);
}

TEST_CASE(
    "recon hardening: 5 % saturated pixels are censored: within 2x the clean error, ignoring them "
    "is worse") {
  test::TempDir dir("hcsl-test-saturated");
  const Matrix truth = simulate_capture(dir.path / "cap", true);
  Capture c = read_capture(dir.path / "cap");
  const double ceiling = recon::saturation_level_dn(c.camera);
  // The ADC ceiling, or the full well when it is lower (the twin's camera states it).
  REQUIRE(ceiling > 0.0);
  REQUIRE(ceiling <= std::ldexp(1.0, c.camera.bits) - 1.0);
  recon::ReconstructOptions o;
  o.attenuation_correction = false;
  recon::Reconstruction before = recon::reconstruct_capture(c, o);
  const double clean = relative_error(recon::from_grid(before.sets[0].scattering_depth), truth);
  // The twin's camera clips at the full well: the capture has some saturated pixels already.
  const long already = before.report.sets[0].saturated_pixels;
  // 5 % of the pixels of every frame (seeded) at the ADC ceiling, e.g. a specular glint.
  std::mt19937 rng(31);
  std::bernoulli_distribution hit(0.05);
  long saturated = 0;
  for (std::size_t f = 0; f < c.frames.size(); ++f) {
    Image frame = load_capture_frame(c, f);
    for (float& v : frame.data)
      if (hit(rng)) v = static_cast<float>(ceiling), ++saturated;
    write_exr(c.directory / c.frames[f].file, frame);
  }
  recon::Reconstruction censored = recon::reconstruct_capture(c, o);
  const auto& r = censored.report.sets[0];
  const double e_censored =
      relative_error(recon::from_grid(censored.sets[0].scattering_depth), truth);
  o.preprocess.censor_saturated = false;
  const double e_ignored = relative_error(
      recon::from_grid(recon::reconstruct_capture(c, o).sets[0].scattering_depth), truth);
  MESSAGE("clean " << clean << ", censored " << e_censored << ", saturation ignored " << e_ignored
                   << "; " << r.saturated_pixels << " saturated pixels (" << already << " before)");
  CHECK(r.saturated_pixels >= saturated);
  CHECK(r.saturated_pixels <= saturated + already);
  bool named = false;
  for (const auto& w : r.warnings) named |= w.find(c.frames[0].file) != std::string::npos;
  CHECK(named);
  CHECK(e_censored <= 2.0 * clean);
  CHECK(e_ignored > 3.0 * e_censored);
}

TEST_CASE(
    "recon hardening: dead pixels of the capture's mask are excluded, counted and reported, the "
    "unmasked capture is worse") {
  test::TempDir dir("hcsl-test-dead");
  const Matrix truth = simulate_capture(dir.path / "cap", true);
  Capture c = read_capture(dir.path / "cap");
  recon::ReconstructOptions o;
  o.attenuation_correction = false;
  const double clean = relative_error(
      recon::from_grid(recon::reconstruct_capture(c, o).sets[0].scattering_depth), truth);
  // 2 % of the pixels (seeded) are stuck at half the ceiling in every frame.
  const int w = c.geometry.frame_width_px, h = c.geometry.frame_height_px;
  Image mask(w, h, 0.0f);
  std::mt19937 rng(5);
  std::bernoulli_distribution hit(0.02);
  long marked = 0;
  for (float& v : mask.data)
    if (hit(rng)) v = 1.0f, ++marked;
  const float stuck = static_cast<float>(0.5 * recon::saturation_level_dn(c.camera));
  for (std::size_t f = 0; f < c.frames.size(); ++f) {
    Image frame = load_capture_frame(c, f);
    for (std::size_t p = 0; p < frame.data.size(); ++p)
      if (mask.data[p] != 0.0f) frame.data[p] = stuck;
    write_exr(c.directory / c.frames[f].file, frame);
  }
  const double ignored = relative_error(
      recon::from_grid(recon::reconstruct_capture(c, o).sets[0].scattering_depth), truth);
  write_png(c.directory / "dead.png", mask, 8);
  c.dead_pixel_mask = "dead.png";
  write_capture_json(c.directory, c);
  c = read_capture(c.directory);
  REQUIRE(c.dead_pixel_mask == "dead.png");
  recon::Reconstruction masked = recon::reconstruct_capture(c, o);
  const auto& r = masked.report.sets[0];
  const double e_masked = relative_error(recon::from_grid(masked.sets[0].scattering_depth), truth);
  MESSAGE("clean " << clean << ", dead pixels masked " << e_masked << ", not masked " << ignored
                   << "; " << marked << " dead pixels");
  CHECK(r.dead_pixels == marked);
  CHECK(recon::to_json(masked.report)["sets"][0]["dead_pixels"] == marked);
  bool warned = false;
  for (const auto& line : r.warnings)
    warned |= line.find(std::to_string(marked) + " dead pixel(s) of the mask dead.png") !=
              std::string::npos;
  CHECK(warned);
  CHECK(e_masked <= 1.5 * clean);
  CHECK(ignored > 2.0 * e_masked);

  // A mask of the wrong size: one error naming capture.json, the key and the mask file.
  write_png(c.directory / "dead.png", Image(w / 2, h, 0.0f), 8);
  const std::string wrong = message_of([&] { recon::reconstruct_capture(c, o); });
  MESSAGE(wrong);
  CHECK(wrong.find("capture.json") != std::string::npos);
  CHECK(wrong.find("dead_pixel_mask") != std::string::npos);
  CHECK(wrong.find("dead.png' is " + std::to_string(w / 2) + " x " + std::to_string(h) +
                   " px, the frames are " + std::to_string(w) + " x " + std::to_string(h)) !=
        std::string::npos);
  // A missing mask file: refused when the capture is read, naming the key and the file.
  fs::remove(c.directory / "dead.png");
  const std::string missing = message_of([&] { (void)read_capture(c.directory); });
  MESSAGE(missing);
  CHECK(missing.find("dead_pixel_mask") != std::string::npos);
  CHECK(missing.find("dead.png' not found") != std::string::npos);
}
