// A capture written by hand, as a real acquisition would (16-bit PNG frames, a dark frame, a
// camera offset), from a known volume with a plain independent formula: the reconstruction
// reads it back and recovers the volume.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "core/capture.hpp"
#include "core/image.hpp"
#include "recon/problem.hpp"
#include "recon/solvers.hpp"
#include "tests/test_support.hpp"

using namespace hcsl;
namespace fs = std::filesystem;

TEST_CASE("recon: a hand-written 16-bit PNG capture with a dark frame reconstructs") {
  test::TempDir dir("hcsl-test-handmade");
  const int nx = 12, ny = 3, nz = 2, b = 2, patterns = 10;
  const double dn_per_depth = 20000.0, offset = 100.0;
  // Volume: per-voxel scattering depth, sparse, non-negative (two "planes" at x = 3 and 8).
  auto depth = [](int i, int j, int k) {
    if (i == 3) return 0.05 + 0.01 * j;
    if (i == 8) return 0.03 + 0.02 * k;
    return 0.0;
  };
  std::mt19937 rng(99);
  std::vector<std::string> codes;
  Capture c;
  c.geometry.volume_voxels = {nx, ny, nz};
  c.geometry.voxel_size_mm = 0.5;
  c.geometry.binning = b;
  c.geometry.frame_width_px = ny * b;
  c.geometry.frame_height_px = nz * b;
  c.camera.noise = true;
  c.camera.bits = 16;
  c.camera.gain_dn_per_electron = 1.0;
  c.camera.dark_offset_dn = offset;
  PatternSet set;
  set.name = "white";
  set.stripes = nx;
  set.exposure_s = 0.01;
  set.dn_per_unit_scattering_depth = dn_per_depth;
  fs::create_directories(dir.path / "frames");
  for (int m = 0; m < patterns; ++m) {
    std::string code;
    for (int s = 0; s < nx; ++s) code += (rng() % 2) ? '1' : '0';
    set.codes.push_back(code_from_string(code));
    // Independent formula: frame pixel (row, col) = offset + D * sum_i code_i depth(i, col/b, row/b),
    // rounded to integer DN (a real camera's 16-bit PNG).
    Image frame(ny * b, nz * b);
    for (int row = 0; row < nz * b; ++row)
      for (int col = 0; col < ny * b; ++col) {
        double sum = 0.0;
        for (int i = 0; i < nx; ++i) sum += (code[i] == '1') * depth(i, col / b, row / b);
        frame.at(row, col) = static_cast<float>(std::round(offset + dn_per_depth * sum));
      }
    std::string file = "frames/f" + std::to_string(m) + ".png";
    write_png(dir.path / file, frame, 16);
    c.frames.push_back({file, "white", m});
  }
  write_png(dir.path / "frames/dark.png", Image(ny * b, nz * b, static_cast<float>(offset)), 16);
  set.dark_frames = {"frames/dark.png"};
  c.pattern_sets.push_back(set);
  write_capture_json(dir.path, c);

  Capture back = read_capture(dir.path);
  recon::AlignedProblem p = recon::load_aligned_problem(back, "white");
  CHECK(p.patterns() == patterns);
  CHECK(p.rows() == ny * nz);
  recon::SolveOptions o;
  o.tolerance = 1e-4;  // integer DN rounding: 0.5 / 20000 relative
  recon::Matrix x = recon::solve_nonneg_l1(p.phi, p.y, o);
  double worst = 0.0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        worst = std::max(worst, std::abs(x(i, k * ny + j) - depth(i, j, k)));
  MESSAGE("largest voxel error " << worst);
  CHECK(worst < 1e-4);
}
