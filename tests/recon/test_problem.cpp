// A capture written by hand, as a real acquisition would (16-bit PNG frames, a dark frame, a
// camera offset, optionally a flat field), from a known volume with a plain independent formula:
// the reconstruction reads it back and recovers the volume. Degenerate codes give warnings.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "core/capture.hpp"
#include "core/image.hpp"
#include "recon/least_squares.hpp"
#include "recon/nnls.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/problem.hpp"
#include "tests/test_support.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

namespace {

constexpr int kNx = 12, kNy = 3, kNz = 2, kBinning = 2, kPatterns = 10;
constexpr double kDnPerDepth = 20000.0, kOffset = 100.0;

// Per-voxel scattering depth: two "planes" at x = 3 and x = 8.
double depth(int i, int j, int k) {
  if (i == 3) return 0.05 + 0.01 * j;
  if (i == 8) return 0.03 + 0.02 * k;
  return 0.0;
}

// Pixel gain of the flat field (1 when flat is off): one value per superpixel, mean exactly 1,
// since the reconstruction normalises the flat frame to mean 1.
double gain(int row, int col, bool flat) {
  static const double per_superpixel[kNy * kNz] = {0.85, 1.15, 0.95, 1.05, 1.0, 1.0};
  return flat ? per_superpixel[(row / kBinning) * kNy + col / kBinning] : 1.0;
}

// Writes the capture into dir. `degenerate`: pattern 2 copies pattern 1, pattern 4 is all zero.
void write_handmade(const fs::path& dir, bool flat, bool degenerate) {
  std::mt19937 rng(99);
  Capture c;
  c.geometry.volume_voxels = {kNx, kNy, kNz};
  c.geometry.voxel_size_mm = 0.5;
  c.geometry.binning = kBinning;
  c.geometry.frame_width_px = kNy * kBinning;
  c.geometry.frame_height_px = kNz * kBinning;
  c.camera.noise = true;
  c.camera.bits = 16;
  c.camera.gain_dn_per_electron = 1.0;
  c.camera.dark_offset_dn = kOffset;
  PatternSet set;
  set.name = "white";
  set.stripes = kNx;
  set.exposure_s = 0.01;
  set.dn_per_unit_scattering_depth = kDnPerDepth;
  fs::create_directories(dir / "frames");
  for (int m = 0; m < kPatterns; ++m) {
    std::string code;
    for (int s = 0; s < kNx; ++s) code += (rng() % 2) ? '1' : '0';
    if (degenerate && m == 2) code = code_to_string(set.codes[1]);
    if (degenerate && m == 4) code = std::string(kNx, '0');
    set.codes.push_back(code_from_string(code));
    // frame(row, col) = offset + gain * D * sum_i code_i depth(i, col / b, row / b), integer DN.
    Image frame(kNy * kBinning, kNz * kBinning);
    for (int row = 0; row < frame.height; ++row)
      for (int col = 0; col < frame.width; ++col) {
        double sum = 0.0;
        for (int i = 0; i < kNx; ++i)
          sum += (code[i] == '1') * depth(i, col / kBinning, row / kBinning);
        frame.at(row, col) =
            static_cast<float>(std::round(kOffset + gain(row, col, flat) * kDnPerDepth * sum));
      }
    std::string file = "frames/f" + std::to_string(m) + ".png";
    write_png(dir / file, frame, 16);
    c.frames.push_back({file, "white", m});
  }
  write_png(dir / "frames/dark.png", Image(kNy * kBinning, kNz * kBinning, kOffset), 16);
  set.dark_frames = {"frames/dark.png"};
  if (flat) {
    // A flat frame of a uniform white target: offset-free gain pattern times 30000 DN.
    Image f(kNy * kBinning, kNz * kBinning);
    for (int row = 0; row < f.height; ++row)
      for (int col = 0; col < f.width; ++col)
        f.at(row, col) = static_cast<float>(30000.0 * gain(row, col, true));
    write_png(dir / "frames/flat.png", f, 16);
    c.flat_frames = {"frames/flat.png"};
  }
  c.pattern_sets.push_back(set);
  write_capture_json(dir, c);
}

double worst_voxel_error(const recon::Matrix& x) {
  double worst = 0.0;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i)
        worst = std::max(worst, std::abs(x(i, k * kNy + j) - depth(i, j, k)));
  return worst;
}

}  // namespace

TEST_CASE("recon: a hand-written 16-bit PNG capture with a dark frame reconstructs") {
  test::TempDir dir("hcsl-test-handmade");
  write_handmade(dir.path, false, false);
  recon::AlignedProblem p = recon::load_aligned_problem(read_capture(dir.path), "white");
  CHECK(p.patterns() == kPatterns);
  CHECK(p.rows() == kNy * kNz);
  CHECK(p.warnings.empty());
  recon::SolveOptions o;
  o.tolerance = 1e-4;  // integer DN rounding: 0.5 / 20000 relative
  double worst = worst_voxel_error(recon::solve_nonneg_l1(p.phi, p.y, o));
  MESSAGE("largest voxel error " << worst);
  CHECK(worst < 1e-4);
}

TEST_CASE("recon: the flat field is divided out when asked for") {
  test::TempDir dir("hcsl-test-handmade-flat");
  write_handmade(dir.path, true, false);
  Capture c = read_capture(dir.path);
  recon::PreprocessOptions with_flat;
  with_flat.flat_field = true;
  recon::SolveOptions o;
  o.tolerance = 1e-3;
  // The binned, normalised flat is exactly the per-superpixel gain.
  double corrected =
      worst_voxel_error(recon::solve_nnls(recon::load_aligned_problem(c, "white", with_flat).phi,
                                          recon::load_aligned_problem(c, "white", with_flat).y, o));
  double raw = worst_voxel_error(recon::solve_nnls(recon::load_aligned_problem(c, "white").phi,
                                                   recon::load_aligned_problem(c, "white").y, o));
  MESSAGE("with flat field " << corrected << ", without " << raw);
  CHECK(corrected < 2e-4);
  CHECK(raw > 10 * corrected);
}

TEST_CASE("recon: duplicate and all-zero patterns are reported, results stay finite") {
  test::TempDir dir("hcsl-test-handmade-degenerate");
  write_handmade(dir.path, false, true);
  recon::AlignedProblem p = recon::load_aligned_problem(read_capture(dir.path), "white");
  std::string all;
  for (const auto& w : p.warnings) all += w + "\n";
  CHECK(all.find("1 duplicate pattern(s)") != std::string::npos);
  CHECK(all.find("1 all-zero pattern(s)") != std::string::npos);
  CHECK(p.warnings.size() == 2);
  CHECK(recon::solve_nonneg_l1(p.phi, p.y, {}).allFinite());
}
