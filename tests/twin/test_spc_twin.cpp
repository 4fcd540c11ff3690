// The twin's single-pixel camera (twin/spc_simulate.hpp): noise-free readings against pattern-image
// inner products computed here (square pixels) and against a brute-force sum over every DMD mirror
// with its own overlap integral (diamond layout), the capture it writes read back and
// reconstructed, the detector noise's statistics, and one clear error per bad scene key.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/random.hpp"
#include "nn/detector_model.hpp"
#include "nn/measurement.hpp"
#include "scene/instrument.hpp"
#include "scene/scene_file.hpp"
#include "spc/npy_file.hpp"
#include "spc/spc_capture.hpp"
#include "spc/spc_dataset.hpp"
#include "spc/spc_problem.hpp"
#include "spc/spc_reconstruct.hpp"
#include "tests/test_support.hpp"
#include "twin/dmd_footprint.hpp"
#include "twin/spc_dataset.hpp"
#include "twin/spc_scene.hpp"
#include "twin/spc_simulate.hpp"

namespace fs = std::filesystem;
using namespace hcsl;

namespace {

// Photons per logical pixel at image value 1 in scenes without an image block (the default).
const double kF = twin::SpcImageSpec{}.photons_per_pixel;

// A single-pixel scene file with the given patterns / dmd / detector blocks (JSON text).
fs::path write_scene(const fs::path& dir, const std::string& patterns, const std::string& dmd,
                     const std::string& detector, const std::string& extra = "") {
  const fs::path p = dir / "scene.json";
  test::write_text(p,
                   "{\"version\": 1, \"instrument\": \"single-pixel\", \"name\": \"t\",\n"
                   " \"patterns\": " +
                       patterns + ",\n \"dmd\": " + dmd + ",\n \"detector\": " + detector + extra +
                       "}\n");
  return p;
}

Image random_image(int w, int h, std::uint64_t seed) {
  Image img(w, h);
  Rng rng(seed);
  for (float& v : img.data) v = static_cast<float>(rng.uniform());
  return img;
}

// Row k of the double-permuted 0/1 Walsh-Hadamard patterns in pixel space, from the definition:
// P_k[perm[i]] = (1 + (-1)^popcount(r_k & i)) / 2.
std::vector<double> wht_pattern(const nn::Measurement& m, std::size_t k) {
  const auto n = static_cast<std::size_t>(m.n());
  std::vector<double> p(n);
  const auto r = static_cast<std::uint64_t>(m.rows()[k]);
  for (std::size_t i = 0; i < n; ++i)
    p[static_cast<std::size_t>(m.column_permutation()[i])] =
        (std::popcount(r & i) % 2 == 0) ? 1.0 : 0.0;
  return p;
}

double relative_difference(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// Area of the diamond |x - cx| + |y - cy| <= a inside [x0, x1] x [y0, y1] by integrating, over x,
// the length of the diamond's vertical chord inside [y0, y1]: piecewise linear in x between the
// breakpoints collected here, so the trapezoid rule on each piece is exact. (The code under test
// clips polygons instead.)
double overlap_by_chords(double cx, double cy, double a, double x0, double y0, double x1,
                         double y1) {
  const double lo = std::max(x0, cx - a), hi = std::min(x1, cx + a);
  if (hi <= lo) return 0.0;
  std::vector<double> xs{lo, hi, cx};
  for (double y : {y0, y1}) {
    const double d = a - std::abs(y - cy);
    if (d >= 0.0) {
      xs.push_back(cx - d);
      xs.push_back(cx + d);
    }
  }
  std::sort(xs.begin(), xs.end());
  auto chord = [&](double x) {
    const double half = a - std::abs(x - cx);
    if (half <= 0.0) return 0.0;
    return std::max(0.0, std::min(y1, cy + half) - std::max(y0, cy - half));
  };
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double xa = std::clamp(xs[i], lo, hi), xb = std::clamp(xs[i + 1], lo, hi);
    if (xb > xa) total += 0.5 * (xb - xa) * (chord(xa) + chord(xb));
  }
  return total;
}

}  // namespace

TEST_CASE("twin.spc: square-pixel readings equal the pattern-image inner products") {
  test::TempDir dir("hcsl-spc-twin");
  for (bool complementary : {false, true}) {
    const fs::path scene_file = write_scene(
        dir.path,
        std::string("{\"source\": \"walsh-hadamard\", \"seed\": 3, \"measurements\": 64, "
                    "\"complementary\": ") +
            (complementary ? "true" : "false") + "}",
        "{\"layout\": \"square\", \"fill_factor\": 0.9}",
        "{\"noise\": \"none\", \"quantum_efficiency\": 0.7, \"gain_dn_per_electron\": 0.02}",
        ", \"collection\": {\"lens_transmission\": 0.8, \"collected_fraction\": 0.5}");
    twin::SpcScene scene = twin::load_spc_scene(scene_file, {}, false);
    const Image img = random_image(16, 16, 11);
    const twin::SpcSimulation sim = twin::simulate_spc(scene, img);
    nn::MeasurementSpec spec;
    spec.pixels = 256;
    spec.measurements = 64;
    spec.seed = 3;
    spec.exclude_dc = false;
    nn::Measurement m(spec);
    // reading = K eta T F fill sum_l P_kl v_l, T from the DMD defaults and the collection block.
    const optics::Dmd d;
    const double t = d.window_transmission * d.window_transmission * d.mirror_reflectivity *
                     d.diffraction_efficiency * 0.8 * 0.5;
    const double scale = 0.02 * 0.7 * t * kF * 0.9;
    REQUIRE(sim.capture.readings.size() == (complementary ? 128u : 64u));
    double worst = 0.0;
    for (std::size_t k = 0; k < 64; ++k) {
      const auto p = wht_pattern(m, k);
      double on = 0.0, off = 0.0;
      for (std::size_t l = 0; l < 256; ++l) {
        on += p[l] * img.data[l];
        off += (1.0 - p[l]) * img.data[l];
      }
      if (complementary) {
        worst = std::max(worst, relative_difference(sim.capture.readings[2 * k], scale * on));
        worst = std::max(worst, relative_difference(sim.capture.readings[2 * k + 1], scale * off));
      } else {
        worst = std::max(worst, relative_difference(sim.capture.readings[k], scale * on));
      }
    }
    CHECK(worst <= 1e-6);
    // The truth is the square-pixel image in reading units.
    for (std::size_t l = 0; l < 256; ++l)
      CHECK(sim.truth.data[l] == doctest::Approx(scale * img.data[l]).epsilon(1e-6));
  }
  // Matrix patterns of 0/1 mirror states from a .npy.
  Eigen::MatrixXd p(20, 64);
  Rng rng(5);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = rng.uniform() < 0.5 ? 0.0 : 1.0;
  spc::write_npy(dir.path / "p.npy", p);
  const fs::path scene_file = write_scene(
      dir.path, "{\"source\": \"matrix\", \"file\": \"p.npy\"}",
      "{\"layout\": \"square\", \"fill_factor\": 1.0}",
      "{\"noise\": \"none\", \"quantum_efficiency\": 1.0, \"gain_dn_per_electron\": 1.0}",
      ", \"collection\": {\"lens_transmission\": 1.0}");
  twin::SpcScene scene = twin::load_spc_scene(scene_file, {}, false);
  const Image img = random_image(8, 8, 12);
  const twin::SpcSimulation sim = twin::simulate_spc(scene, img);
  const double t = scene.throughput();
  for (Eigen::Index k = 0; k < 20; ++k) {
    double expected = 0.0;
    for (Eigen::Index l = 0; l < 64; ++l)
      expected += p(k, l) * img.data[static_cast<std::size_t>(l)];
    CHECK(relative_difference(sim.capture.readings[static_cast<std::size_t>(k)],
                              t * kF * expected) <= 1e-6);
  }
}

TEST_CASE("twin.spc: diamond readings equal a brute-force sum over every mirror") {
  test::TempDir dir("hcsl-spc-twin");
  // Pattern 8 x 8 logical pixels (N = 64), image 12 x 10 pixels stretched over it (pixel edges
  // not on pattern edges), 3 lines per pixel (odd: pixels own 4 or 5 mirrors), fill 0.92.
  for (int lines : {3, 4}) {
    const fs::path scene_file = write_scene(
        dir.path,
        "{\"source\": \"walsh-hadamard\", \"seed\": 7, \"measurements\": 24, \"width_px\": 8, "
        "\"height_px\": 8}",
        "{\"layout\": \"diamond\", \"lines_per_pixel\": " + std::to_string(lines) + "}",
        "{\"noise\": \"none\", \"quantum_efficiency\": 1.0, \"gain_dn_per_electron\": 1.0}");
    twin::SpcScene scene = twin::load_spc_scene(scene_file, {}, false);
    const Image img = random_image(12, 10, 21);
    const twin::SpcSimulation sim = twin::simulate_spc(scene, img);
    nn::MeasurementSpec spec;
    spec.pixels = 64;
    spec.measurements = 24;
    spec.seed = 7;
    spec.exclude_dc = false;
    nn::Measurement m(spec);
    const double a = std::sqrt(0.92);
    const double dx = 8.0 * lines / 12.0, dy = 8.0 * lines / 10.0;  // image pixel in lines
    // Photons per unit area (line units) at image value v: v F / L^2 (F per logical pixel).
    const double f_per_area = kF / (lines * lines);
    const double t = scene.throughput();
    double worst = 0.0;
    int mirrors = 0;
    for (std::size_t k = 0; k < 24; ++k) {
      const auto p = wht_pattern(m, k);
      double sum = 0.0;
      mirrors = 0;
      for (int j = 0; j < 8 * lines; ++j)
        for (int i = 0; i < 8 * lines; ++i) {
          if ((i + j) % 2 != 0) continue;
          ++mirrors;
          const int logical = (j / lines) * 8 + i / lines;
          if (p[static_cast<std::size_t>(logical)] == 0.0) continue;
          for (int r = 0; r < 10; ++r)
            for (int c = 0; c < 12; ++c)
              sum += img.at(r, c) * f_per_area *
                     overlap_by_chords(i + 0.5, j + 0.5, a, c * dx, r * dy, (c + 1) * dx,
                                       (r + 1) * dy);
        }
      worst = std::max(worst, relative_difference(sim.capture.readings[k], t * sum));
    }
    CHECK(mirrors == 32 * lines * lines);
    CHECK(worst <= 1e-6);
  }
}

TEST_CASE("twin.spc: a uniform image lights every interior logical pixel with fill x F") {
  // Conservation: with an even number of lines per pixel a logical pixel owns L^2 / 2 diamonds of
  // area 2 fill (line units), i.e. fill of its area, all inside a uniform image.
  twin::DmdFootprintGeometry g;
  g.layout = twin::DmdLayout::kDiamond;
  g.pattern_width_px = g.pattern_height_px = 6;
  g.image_width_px = g.image_height_px = 6;
  g.lines_per_pixel = 4;
  g.fill_factor = 0.92;
  const Eigen::VectorXd z = twin::dmd_footprint(g) * Eigen::VectorXd::Ones(36);
  for (int r = 1; r < 5; ++r)
    for (int c = 1; c < 5; ++c) CHECK(z[r * 6 + c] == doctest::Approx(0.92).epsilon(1e-12));
  // Edge pixels lose what their diamonds would reflect outside the image.
  CHECK(z[0] < 0.92);
  // The clipped overlap against the chord integral, on random placements.
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const double cx = rng.uniform(-1, 3), cy = rng.uniform(-1, 3), a = rng.uniform(0.2, 1.5);
    const double x0 = rng.uniform(-1, 1), y0 = rng.uniform(-1, 1);
    const double x1 = x0 + rng.uniform(0.1, 2), y1 = y0 + rng.uniform(0.1, 2);
    CHECK(twin::diamond_rectangle_overlap(cx, cy, a, x0, y0, x1, y1) ==
          doctest::Approx(overlap_by_chords(cx, cy, a, x0, y0, x1, y1)).epsilon(1e-12));
  }
}

namespace {

// z = E phi for an image of a straight edge on a 16 x 16 pattern, the image sampled 4 x 4 per
// mirror line (edges below run along image pixel corners), normalised so
// that a fully lit pixel is 1 (fill 1).
Eigen::VectorXd edge_response(twin::DmdLayout layout, int lines, bool diagonal,
                              double offset_lines) {
  // 4 image pixels per mirror line: finer than the diamonds, so the image is the edge itself.
  const int w = 16, sub = 4 * lines;
  twin::DmdFootprintGeometry g;
  g.layout = layout;
  g.lines_per_pixel = layout == twin::DmdLayout::kSquare ? 1 : lines;
  g.pattern_width_px = g.pattern_height_px = w;
  g.image_width_px = g.image_height_px = w * sub;
  g.fill_factor = 1.0;
  const double px = static_cast<double>(lines) / sub;  // image pixel side in lines
  Eigen::VectorXd phi(w * sub * w * sub);
  for (int r = 0; r < w * sub; ++r)
    for (int c = 0; c < w * sub; ++c) {
      // lit where (x - y) > offset (diagonal) or x > 8 L + offset (vertical), pixel centres
      const double x = (c + 0.5) * px, y = (r + 0.5) * px;
      // an image pixel the diagonal cuts through its corners is half lit
      const double diff = diagonal ? x - y - offset_lines : x - 8.0 * lines - offset_lines;
      const double lit = diff > 1e-9 ? 1.0 : (diff < -1e-9 ? 0.0 : 0.5);
      phi[r * w * sub + c] = lit / (sub * sub);
    }
  return twin::dmd_footprint(g) * phi;
}

}  // namespace

TEST_CASE("twin.spc: a 45 degree edge through the diamond layout") {
  // The diamonds' edges are parallel to a 45 degree edge, and over a diamond the coordinate
  // x - y is uniform on [e - a, e + a] (e = the centre's x - y): a mirror sees such an edge as a
  // linear ramp over 2 lines. For an edge through pixel corners (offset 0) every diagonal pixel
  // is then exactly half lit and the rest 1 or 0: the same as square pixels. Between, the
  // pixel values move in steps of whole mirror diagonals; the deviations are printed for
  // docs/twin.md. A vertical edge on a pixel boundary, by contrast, leaks: the diamonds of the
  // column next to the boundary (L / 2 per pixel) reach half a line across it, area 1/4 each
  // of 2, so each side moves by (L / 2)(1/4) / L^2 = 1 / (8 L).
  const int w = 16;
  for (int lines : {2, 4, 8}) {
    double worst_diag = 0.0;
    for (int step = 0; step <= 8; ++step) {
      const double d = lines * step / 8.0;
      const Eigen::VectorXd zs = edge_response(twin::DmdLayout::kSquare, lines, true, d);
      const Eigen::VectorXd zd = edge_response(twin::DmdLayout::kDiamond, lines, true, d);
      double dev = 0.0;
      for (int r = 2; r < w - 2; ++r)
        for (int c = 2; c < w - 2; ++c)
          dev = std::max(dev, std::abs(zd[r * w + c] - zs[r * w + c]));
      if (step == 0) CHECK(dev <= 1e-12);
      worst_diag = std::max(worst_diag, dev);
      if (lines == 4)
        MESSAGE("45 deg edge, L = 4, offset " << d << " lines: diagonal pixel square "
                                              << zs[8 * w + 8] << ", diamond " << zd[8 * w + 8]
                                              << "; max |diamond - square| " << dev);
    }
    const Eigen::VectorXd zs = edge_response(twin::DmdLayout::kSquare, lines, false, 0.0);
    const Eigen::VectorXd zd = edge_response(twin::DmdLayout::kDiamond, lines, false, 0.0);
    CHECK(zs[8 * w + 7] == doctest::Approx(0.0));
    CHECK(zs[8 * w + 8] == doctest::Approx(1.0));
    CHECK(zd[8 * w + 7] == doctest::Approx(1.0 / (8 * lines)).epsilon(1e-9));
    CHECK(zd[8 * w + 8] == doctest::Approx(1.0 - 1.0 / (8 * lines)).epsilon(1e-9));
    MESSAGE("L = " << lines << ": 45 deg edge max |diamond - square| over offsets " << worst_diag
                   << "; 0 deg edge on a pixel boundary leaks " << zd[8 * w + 7]);
  }
}

TEST_CASE("twin.spc: the capture it writes reads back and reconstructs") {
  test::TempDir dir("hcsl-spc-twin");
  // A 32 x 32 piecewise-constant image (background 0.1, a 1.0 rectangle), M/N = 0.4, square
  // pixels, noise off: TV recovers it (the recon's own test image class).
  Image img(32, 32, 0.1f);
  for (int r = 8; r < 20; ++r)
    for (int c = 6; c < 26; ++c) img.at(r, c) = 1.0f;
  write_png(
      dir.path / "img.png",
      [&] {
        Image s = img;
        for (float& v : s.data) v *= 65535.0f;
        return s;
      }(),
      16);
  for (const char* layout : {"square", "diamond"}) {
    const fs::path scene_file = write_scene(
        dir.path, "{\"source\": \"walsh-hadamard\", \"seed\": 2, \"fraction\": 0.4}",
        std::string("{\"layout\": \"") + layout + "\"}", "{\"noise\": \"none\"}",
        ", \"image\": {\"source\": \"png\", \"file\": \"img.png\", \"photons_per_pixel\": 1e6}");
    CHECK(scene::scene_instrument(scene_file) == scene::Instrument::kSinglePixel);
    const twin::SpcScene scene = twin::load_spc_scene(scene_file);
    const twin::SpcSimulation sim = twin::simulate_spc(scene, twin::load_spc_image(scene));
    const fs::path out = dir.path / (std::string("cap-") + layout);
    twin::write_spc_simulation(sim, out, false);
    const spc::SpcCapture c = spc::read_spc_capture(out);
    CHECK(c.readings == sim.capture.readings);
    CHECK(c.patterns.measurements == 410);
    spc::SpcReconstructOptions o;
    o.solver = spc::SpcSolver::kTv;
    o.all_solvers = false;
    // The capture states no noise (so the recon would estimate it); noise-free: the recon's
    // noise-free lambda rule, 1e-4 ||A^T y||_inf.
    const spc::SpcProblem pr = spc::build_spc_problem(c);
    Eigen::VectorXd aty;
    pr.op->adjoint(pr.y, aty);
    o.lambda = spc::kNoiseFreeLambda * aty.cwiseAbs().maxCoeff();
    const spc::SpcReconstruction rec = spc::reconstruct_spc(c, o);
    REQUIRE(rec.results.front().relative_error);
    const double err = *rec.results.front().relative_error;
    MESSAGE(std::string(layout) << ": TV relative error vs the square-pixel truth " << err);
    if (std::string(layout) == "square") CHECK(err < 0.05);
    if (std::string(layout) == "diamond") CHECK(err < 0.3);
  }
  // load_scene (camera stacks) refuses a single-pixel scene by its instrument key.
  const auto e = test::config_error_of([&] { scene::load_scene(dir.path / "scene.json"); });
  CHECK(std::string(e.what()).find("instrument") != std::string::npos);
}

TEST_CASE("twin.spc: physical detector noise has the EMVA 1288 mean and variance") {
  nn::DetectorModel m;
  m.noise = nn::DetectorNoise::kPhysical;
  m.quantum_efficiency = 0.5;
  m.gain_dn_per_electron = 0.1;
  m.offset_dn = 100.0;
  m.read_noise_electrons = 30.0;
  m.bits = 0;
  const std::size_t n = 40000;
  std::vector<double> v(n, 4000.0);  // 2000 electrons
  Rng rng(9, 1);
  nn::expose_readings(m, v.data(), n, rng);
  double mean = 0.0, var = 0.0;
  for (double x : v) mean += x;
  mean /= n;
  for (double x : v) var += (x - mean) * (x - mean);
  var /= n - 1;
  CHECK(mean == doctest::Approx(100.0 + 0.1 * 2000.0).epsilon(0.002));
  // K^2 (sigma_d^2 + mu_e) = 0.01 (900 + 2000) = 29 DN^2; the sample variance's relative
  // standard error is sqrt(2 / n) = 0.7 %.
  CHECK(var == doctest::Approx(29.0).epsilon(0.03));
  // SNR noise: sigma^2 = mean(s^2) / 10^(SNR / 10).
  m.noise = nn::DetectorNoise::kSnr;
  m.snr_db = 20.0;
  std::vector<double> s(n, 1000.0);
  Rng rng2(9, 2);
  nn::expose_readings(m, s.data(), n, rng2);
  double ms = 0.0;
  for (double x : s) ms += (x - 50.0) * (x - 50.0);  // ideal 0.1 x 0.5 x 1000 = 50 DN
  CHECK(ms / n == doctest::Approx(50.0 * 50.0 / 100.0).epsilon(0.03));
}

TEST_CASE("twin.spc: seeded noise is reproducible and differs per sample") {
  test::TempDir dir("hcsl-spc-twin");
  const fs::path f = write_scene(dir.path, "{\"source\": \"walsh-hadamard\", \"measurements\": 16}",
                                 "{}", "{\"seed\": 4}");
  const twin::SpcScene scene = twin::load_spc_scene(f, {}, false);
  const Image img = random_image(8, 8, 1);
  const auto a = twin::simulate_spc(scene, img, 0), b = twin::simulate_spc(scene, img, 0),
             c = twin::simulate_spc(scene, img, 1);
  CHECK(a.capture.readings == b.capture.readings);
  CHECK(a.capture.readings != c.capture.readings);
  CHECK(a.capture.dark_readings.size() == 8);
  CHECK(a.capture.detector.noise_stated);
}

TEST_CASE("twin.spc: each bad scene key is one clear error") {
  test::TempDir dir("hcsl-spc-twin");
  Eigen::MatrixXd half(4, 64);
  half.setConstant(0.5);
  spc::write_npy(dir.path / "half.npy", half);
  Eigen::MatrixXd narrow(4, 32);
  narrow.setZero();
  spc::write_npy(dir.path / "narrow.npy", narrow);
  const std::string wht = "{\"source\": \"walsh-hadamard\", \"measurements\": 16}";
  struct Case {
    std::string patterns, dmd, detector, extra, key;
  };
  const std::vector<Case> cases{
      {wht, "{}", "{}", ", \"colour\": 1", "colour"},
      {"{\"source\": \"walsh-hadamard\", \"measurements\": 16, \"sed\": 1}", "{}", "{}", "",
       "patterns.sed"},
      {"{\"source\": \"hadamard\", \"measurements\": 16}", "{}", "{}", "", "patterns.source"},
      {"{\"source\": \"walsh-hadamard\"}", "{}", "{}", "", "patterns.measurements"},
      {"{\"source\": \"walsh-hadamard\", \"measurements\": 4, \"fraction\": 0.1}", "{}", "{}", "",
       "patterns.fraction"},
      {"{\"source\": \"walsh-hadamard\", \"fraction\": 1.5}", "{}", "{}", "", "patterns.fraction"},
      {"{\"source\": \"matrix\", \"file\": \"missing.npy\"}", "{}", "{}", "", "patterns.file"},
      {wht, "{\"layout\": \"hexagonal\"}", "{}", "", "dmd.layout"},
      {wht, "{\"fill_factor\": 1.5}", "{}", "", "dmd.fill_factor"},
      {wht, "{}", "{\"noise\": \"loud\"}", "", "detector.noise"},
      {wht, "{}", "{\"bits\": 40}", "", "detector.bits"},
      {wht, "{}", "{\"gain_dn_per_electron\": -1}", "", "detector.gain_dn_per_electron"},
      {wht, "{}", "{}", ", \"image\": {\"source\": \"png\", \"file\": \"nope.png\"}", "image.file"},
      {wht, "{}", "{}", ", \"image\": {\"source\": \"vehicle-chip\", \"class\": \"tank\"}",
       "image.class"},
  };
  for (const Case& c : cases) {
    const fs::path f = write_scene(dir.path, c.patterns, c.dmd, c.detector, c.extra);
    const ConfigError e = test::config_error_of([&] { twin::load_spc_scene(f, {}, false); });
    INFO(c.key << ": " << e.what());
    CHECK(e.key_path() == c.key);
  }
  // Problems the image's size reveals: checked when simulating.
  struct Late {
    std::string patterns, dmd, key;
    int size;
  };
  const std::vector<Late> late{
      {"{\"source\": \"walsh-hadamard\", \"measurements\": 65}", "{}", "patterns.measurements", 8},
      {"{\"source\": \"walsh-hadamard\", \"measurements\": 4}", "{}", "patterns", 6},
      {"{\"source\": \"matrix\", \"file\": \"half.npy\"}", "{}", "patterns.file", 8},
      {"{\"source\": \"matrix\", \"file\": \"narrow.npy\"}", "{}", "patterns.file", 8},
      {wht, "{\"lines_per_pixel\": 64}", "dmd.lines_per_pixel", 64},
  };
  for (const Late& c : late) {
    const fs::path f = write_scene(dir.path, c.patterns, c.dmd, "{}");
    const twin::SpcScene s = twin::load_spc_scene(f, {}, false);
    const ConfigError e =
        test::config_error_of([&] { twin::simulate_spc(s, random_image(c.size, c.size, 1)); });
    INFO(c.key << ": " << e.what());
    CHECK(e.key_path() == c.key);
  }
  // A scene without an image where one is required.
  const fs::path f = write_scene(dir.path, wht, "{}", "{}");
  CHECK(test::config_error_of([&] { twin::load_spc_scene(f); }).key_path() == "image");
}

TEST_CASE("twin.spc: a folder of images through the twin gives nn's binary features as readings") {
  // Square pixels, ideal detector: the readings of image v are c sqrt(N) (Phi_binary v), c =
  // K eta T F fill, Phi_binary nn's 0/1 measurement of the same seed and rows; the SPC data set
  // reader returns them as features with nn's spec (fingerprint included).
  test::TempDir dir("hcsl-spc-twin");
  const fs::path images = dir.path / "images";
  std::vector<Image> written;
  for (const char* cls : {"a", "b"}) {
    fs::create_directories(images / cls);
    for (int i = 0; i < 3; ++i) {
      Image img = random_image(16, 16, 100 + written.size());
      for (float& v : img.data) v = std::round(v * 65535.0f);
      write_png(images / cls / ("img_" + std::to_string(i) + ".png"), img, 16);
      written.push_back(img);
    }
  }
  const fs::path scene_file = write_scene(
      dir.path,
      "{\"source\": \"walsh-hadamard\", \"seed\": 6, \"fraction\": 0.1, \"exclude_dc\": true}",
      "{\"layout\": \"square\", \"fill_factor\": 1.0}",
      "{\"noise\": \"none\", \"quantum_efficiency\": 1.0, \"gain_dn_per_electron\": 1.0}");
  const twin::SpcScene scene = twin::load_spc_scene(scene_file, {}, false);
  const auto summary = twin::simulate_spc_dataset(scene, images, dir.path / "spc", false);
  CHECK(summary.captures == 6);
  const nn::FeatureSet f = spc::read_spc_dataset(dir.path / "spc");
  REQUIRE(f.size() == 6);
  CHECK(f.class_names == std::vector<std::string>{"a", "b"});
  CHECK(f.labels == std::vector<int>{0, 0, 0, 1, 1, 1});
  CHECK(f.measurement.kind == nn::MeasurementKind::binary);
  CHECK(f.measurement.measurements == 26);
  nn::MeasurementSpec spec;
  spec.pixels = 256;
  spec.measurements = 26;
  spec.seed = 6;
  spec.exclude_dc = true;
  spec.kind = nn::MeasurementKind::binary;
  const nn::Measurement m(spec);
  CHECK(nn::Measurement(f.measurement).fingerprint() == m.fingerprint());
  const double c = scene.throughput() * kF * 16.0;  // K = eta = fill = 1, sqrt(N) = 16
  std::vector<double> y(26), work, v(256);
  for (int j = 0; j < 6; ++j) {
    for (std::size_t i = 0; i < 256; ++i)
      v[i] = written[static_cast<std::size_t>(j)].data[i] / 65535.0;
    m.apply(v.data(), y.data(), work);
    for (int k = 0; k < 26; ++k)
      CHECK(f.features(k, j) == doctest::Approx(c * y[static_cast<std::size_t>(k)]).epsilon(1e-6));
  }
  // Captures of other patterns in the same folder: one error naming the capture.
  const fs::path other = write_scene(
      dir.path,
      "{\"source\": \"walsh-hadamard\", \"seed\": 7, \"fraction\": 0.1, \"exclude_dc\": true}",
      "{}", "{\"noise\": \"none\"}");
  const twin::SpcSimulation sim =
      twin::simulate_spc(twin::load_spc_scene(other, {}, false), written[0]);
  twin::write_spc_simulation(sim, dir.path / "spc" / "b" / "zz_other", false);
  try {
    spc::read_spc_dataset(dir.path / "spc");
    FAIL("no error for mixed patterns");
  } catch (const ValueError& e) {
    CHECK(std::string(e.what()).find("zz_other") != std::string::npos);
    CHECK(std::string(e.what()).find("differ") != std::string::npos);
  }
}

TEST_CASE("twin.spc: a folder simulated on 1 and on 2 threads is bit-identical") {
  test::TempDir dir("hcsl-spc-twin");
  const fs::path images = dir.path / "images";
  for (const char* cls : {"a", "b"}) {
    fs::create_directories(images / cls);
    for (int i = 0; i < 4; ++i) {
      Image img = random_image(16, 16, 200 + static_cast<std::uint64_t>(i) + (cls[0] - 'a') * 10);
      for (float& v : img.data) v = std::round(v * 65535.0f);
      write_png(images / cls / ("img_" + std::to_string(i) + ".png"), img, 16);
    }
  }
  const fs::path scene_file =
      write_scene(dir.path, "{\"source\": \"walsh-hadamard\", \"seed\": 2, \"fraction\": 0.25}",
                  "{}", "{\"noise\": \"physical\", \"seed\": 5}");
  const twin::SpcScene scene = twin::load_spc_scene(scene_file, {}, false);
  for (int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    twin::simulate_spc_dataset(scene, images, dir.path / ("out" + std::to_string(threads)), false);
  }
  for (const char* cls : {"a", "b"})
    for (int i = 0; i < 4; ++i) {
      const fs::path rel = fs::path(cls) / ("img_" + std::to_string(i)) / "capture.json";
      const std::string one = read_text_file(dir.path / "out1" / rel);
      CHECK(!one.empty());
      CHECK(one == read_text_file(dir.path / "out2" / rel));
    }
}

TEST_CASE("twin.spc: a camera-stack scene's volume projection as the image") {
  test::TempDir dir("hcsl-spc-twin");
  const fs::path volume_scene =
      fs::path(HCSL_SOURCE_DIR) / "scenes" / "thesis" / "bw-two-planes-32.json";
  const fs::path f = write_scene(dir.path, "{\"source\": \"walsh-hadamard\", \"fraction\": 0.25}",
                                 "{}", "{\"noise\": \"none\"}",
                                 ", \"image\": {\"source\": \"volume-projection\", \"scene\": \"" +
                                     volume_scene.string() + "\"}");
  const twin::SpcScene scene = twin::load_spc_scene(f);
  const Image img = twin::load_spc_image(scene);
  const scene::Scene vol = scene::load_scene(volume_scene);
  CHECK(img.width == vol.volume.voxels[1]);
  CHECK(img.height == vol.volume.voxels[2]);
  CHECK(*std::max_element(img.data.begin(), img.data.end()) == doctest::Approx(1.0));
  CHECK(*std::min_element(img.data.begin(), img.data.end()) >= 0.0f);
  // Two planes seen edge-on along x: some lines of sight cross plane material, some only air.
  CHECK(std::count(img.data.begin(), img.data.end(), 0.0f) > 0);
  const twin::SpcSimulation sim = twin::simulate_spc(scene, img);
  CHECK(sim.capture.readings.size() == 256);
  CHECK(test::config_error_of([&] {
          twin::load_spc_scene(write_scene(
              dir.path, "{\"source\": \"walsh-hadamard\", \"fraction\": 0.25}", "{}", "{}",
              ", \"image\": {\"source\": \"volume-projection\", \"scene\": \"none.json\"}"));
        }).key_path() == "image.scene");
}
