// Footprint-filtered stripes (twin/stripe_filter.hpp, the ray-marcher's "box" stripe filter):
// the shares against dense sampling of the square, conservation, the point limit, and on a
// board seen by a pinhole camera the filtered S = 1 basis against densely point-sampled ones;
// outlines at S = 8 bit for bit; bit identity where it must not change anything, thread-count
// determinism, the unbounded stripe coordinate and the filter in a capture's provenance.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "core/capture.hpp"
#include "scene/scene_file.hpp"
#include "scene/surfaces.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"
#include "twin/stripe_filter.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

namespace {

// The share of stripe k of the square (x, y) in [-1/2, 1/2]^2 with s = s0 + a x + b y, by
// dense sampling in y (`rows` midpoints) and, on each row, the exact length in x where
// k <= s < k + 1 (s is linear in x there). Independent of the closed-form CDF.
double sampled_share(double s0, double a, double b, int k, int rows) {
  double sum = 0.0;
  for (int r = 0; r < rows; ++r) {
    const double y = -0.5 + (r + 0.5) / rows;
    const double c = s0 + b * y;  // s at x = 0 on this row (|a| >= |b|: swapped by the caller)
    double length = 0.0;
    if (a == 0.0) {
      length = (c >= k && c < k + 1) ? 1.0 : 0.0;
    } else {
      double x0 = (k - c) / a, x1 = (k + 1 - c) / a;
      if (x0 > x1) std::swap(x0, x1);
      length = std::max(0.0, std::min(0.5, x1) - std::max(-0.5, x0));
    }
    sum += length;
  }
  return sum / rows;
}

std::map<int, double> shares(double s0, double a, double b, int stripes) {
  std::vector<twin::StripeShare> out;
  twin::box_filtered_stripes(s0, a, b, stripes, out);
  std::map<int, double> m;
  for (const auto& s : out) m[s.stripe] += s.weight;
  return m;
}

scene::Surface board_surface(const Vec3& centre, const Vec3& normal, double albedo,
                             double size_mm = 200.0) {
  scene::Surface s;
  s.name = "board";
  s.shape = "test";
  s.material.type = scene::SurfaceMaterialType::lambertian;
  s.material.albedo = albedo;
  const Vec3 helper = std::abs(normal.z) < 0.9 ? Vec3(0, 0, 1) : Vec3(1, 0, 0);
  s.mesh = scene::transformed(scene::rectangle_mesh(size_mm, size_mm),
                              g::look_at(centre, centre + normal, helper));
  return s;
}

// A board 330 mm from a 16 mm pinhole camera (24 x 24 superpixels of 2 x 12 um pixels: 0.5 mm
// on the board), turned 30 deg about z, lit by a divergent projector 45 deg above (128 stripes
// of 0.4 mm at 300 mm: ~1 stripe per footprint), behind an empty volume the camera must see.
struct BoardBench {
  scene::Volume volume = test::make_volume({4, 32, 32}, 0.5, 0.2, 0.0);
  g::Rig rig;
  scene::Surfaces surfaces;
  explicit BoardBench(double board_mm = 200.0) {
    rig = g::aligned_rig(volume.voxels, 0.5, 128, 2, 1e-3);
    rig.camera.projection = g::CameraProjection::pinhole;
    rig.camera.width_px = 48;
    rig.camera.height_px = 48;
    rig.camera.focal_length_mm = 16.0;
    rig.camera.pixel_pitch_um = 12.0;
    const Vec3 centre(30.0, 8.0, 8.0);
    rig.camera.pose = g::look_at(Vec3(-300.0, 8.0, 8.0), centre, Vec3(0, 0, -1));
    rig.projector.model = g::StripeModel::divergent;
    rig.projector.throw_distance_mm = 300.0;
    rig.projector.stripe_pitch_mm = 0.4;
    rig.projector.stripe_length_mm.reset();
    rig.projector.pose =
        g::look_at(centre + 300.0 * glm::normalize(Vec3(-1.0, 0.0, -1.0)), centre, Vec3(0, 1, 0));
    const double turn = 30.0 * M_PI / 180.0;
    surfaces = scene::make_surfaces(
        {board_surface(centre, Vec3(-std::cos(turn), std::sin(turn), 0.0), 0.8, board_mm)});
  }
  twin::StripeBasis basis(scene::StripeFilter filter, int S) const {
    twin::RayMarchOptions o;
    o.surfaces = &surfaces;
    o.subpixel_samples = S;
    o.stripe_filter = filter;
    return twin::build_ray_march_basis(volume, rig, o);
  }
};

// Relative L2 difference of two bases as dense (pixel x stripe) matrices, ||a - b|| / ||b||.
double basis_difference(const twin::StripeBasis& a, const twin::StripeBasis& b) {
  REQUIRE(a.pixels() == b.pixels());
  const auto dense = [](const twin::StripeBasis& x) {
    std::vector<double> m(x.pixels() * static_cast<std::size_t>(x.stripes), 0.0);
    for (std::size_t p = 0; p < x.pixels(); ++p)
      for (std::uint32_t e = x.row_start[p]; e < x.row_start[p + 1]; ++e)
        m[p * static_cast<std::size_t>(x.stripes) + x.stripe[e]] += x.weight[e];
    return m;
  };
  const auto da = dense(a), db = dense(b);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < da.size(); ++i) {
    num += (da[i] - db[i]) * (da[i] - db[i]);
    den += db[i] * db[i];
  }
  return std::sqrt(num / den);
}

}  // namespace

TEST_CASE("stripe filter: shares equal dense sampling of the square to 1e-6") {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> slope(-3.0, 3.0), centre(5.0, 15.0);
  std::vector<std::array<double, 3>> cases = {
      {10.3, 0.0, 0.0}, {10.3, 0.4, 0.0}, {10.3, 0.0, -0.7}, {10.5, 0.4, 0.4},
      {10.9, 2.5, 0.1}, {7.0, 1.0, 1.0},  {12.2, -0.3, 0.25}};
  for (int c = 0; c < 8; ++c) cases.push_back({centre(rng), slope(rng), slope(rng)});
  for (const auto& [s0, a, b] : cases) {
    CAPTURE(s0);
    CAPTURE(a);
    CAPTURE(b);
    const auto got = shares(s0, a, b, 32);
    double total = 0.0;
    for (int k = 0; k < 32; ++k) {
      // The square is symmetric in x and y: sample along the steeper direction exactly.
      const double expected = std::abs(a) >= std::abs(b) ? sampled_share(s0, a, b, k, 200000)
                                                         : sampled_share(s0, b, a, k, 200000);
      const auto it = got.find(k);
      const double w = it == got.end() ? 0.0 : it->second;
      CHECK(std::abs(w - expected) < 1e-6);
      total += w;
    }
    CHECK(total == doctest::Approx(1.0).epsilon(1e-12));  // conservation
  }
}

TEST_CASE("stripe filter: a square without slope is the point lookup, stripes beyond N unlit") {
  // a = b = 0: all of the square in stripe floor(s0), also on an edge (s0 integer).
  for (double s0 : {0.0, 3.0, 3.25, 31.999}) {
    const auto m = shares(s0, 0.0, 0.0, 32);
    REQUIRE(m.size() == 1);
    CHECK(m.begin()->first == static_cast<int>(std::floor(s0)));
    CHECK(m.begin()->second == 1.0);
  }
  // Half of the square beyond stripe N - 1: the shares inside sum to 1/2 (a = 1, b = 0: the
  // ramp), and none is reported outside [0, N).
  const auto edge = shares(32.0, 1.0, 0.0, 32);
  REQUIRE(edge.size() == 1);
  CHECK(edge.at(31) == doctest::Approx(0.5).epsilon(1e-15));
  // The triangle (a = b = 1): stripe 0 is z in [-0.1, 0.9], F(0.9) - F(-0.1) =
  // (1 - 0.1^2 / 2) - 0.9^2 / 2 = 0.59; stripe 1 the rest above (0.005); the 0.405 below is unlit.
  const auto low = shares(0.1, 1.0, 1.0, 32);
  REQUIRE(low.size() == 2);
  CHECK(low.at(0) == doctest::Approx(0.59).epsilon(1e-12));
  CHECK(low.at(1) == doctest::Approx(0.005).epsilon(1e-9));
  // A CDF value against the closed form: a = 2, b = 1, z = -1.2 (the quadratic part):
  // (z + 1.5)^2 / (2 a b) = 0.09 / 4.
  CHECK(twin::linear_stripe_cdf(-1.2, 2.0, -1.0) == doctest::Approx(0.0225).epsilon(1e-12));
  CHECK(twin::linear_stripe_cdf(0.25, 2.0, 1.0) == doctest::Approx(0.625).epsilon(1e-12));
}

TEST_CASE("stripe filter: a board seen by a pinhole camera, box S = 1 against point S = 64") {
  const BoardBench bench;
  const auto box1 = bench.basis(scene::StripeFilter::box, 1);
  const auto box8 = bench.basis(scene::StripeFilter::box, 8);
  const auto point8 = bench.basis(scene::StripeFilter::point, 8);
  const auto point64 = bench.basis(scene::StripeFilter::point, 64);
  const double box_8 = basis_difference(box1, box8);
  const double point_64 = basis_difference(point64, box8);
  const double point_8 = basis_difference(point8, box8);
  const double point_1 = basis_difference(bench.basis(scene::StripeFilter::point, 1), box8);
  MESSAGE("box S=1 vs box S=8: " << box_8 << ", point S=1, 8, 64 vs box S=8: " << point_1 << ", "
                                 << point_8 << ", " << point_64);
  // The filter at S = 1 is the dense point sampling's limit: the point samples converge to it
  // (as ~1/S^1.5: 0.48, 1.1e-2, 3.8e-4 at S = 1, 8, 64 against box S = 8, measured) and it
  // needs no sub-pixel rays itself: box S = 1 is 2.5e-4 from box S = 8 (the stripe
  // coordinate's curvature over a whole superpixel) and 4.7e-4 from
  // point S = 64, whose own error is of that order.
  CHECK(box_8 < 5e-4);
  CHECK(point_64 < 1e-3);
  CHECK(point_64 < point_8);
  CHECK(point_8 < point_1);
  CHECK(basis_difference(box1, point64) < 1e-3);
}

TEST_CASE("stripe filter: superpixels on a board's outline get the edge rays, bit for bit") {
  // A 6 mm board (the view is ~11 mm wide): its outline crosses superpixels, whose corners see
  // the board and the void. Box S = 1 gives those kEdgeSamples^2 rays: the same values as box
  // S = 8 there, bit for bit; elsewhere the filter's own 2.5e-4 (above).
  const BoardBench bench(6.0);
  const auto one = bench.basis(scene::StripeFilter::box, 1);
  const auto eight = bench.basis(scene::StripeFilter::box, twin::kEdgeSamples);
  int identical = 0, partial = 0;
  for (std::size_t p = 0; p < one.pixels(); ++p) {
    double a = 0.0, b = 0.0;
    for (std::uint32_t e = one.row_start[p]; e < one.row_start[p + 1]; ++e) a += one.weight[e];
    for (std::uint32_t e = eight.row_start[p]; e < eight.row_start[p + 1]; ++e)
      b += eight.weight[e];
    const bool outline = b > 0.0 && b < 0.99 * 4.0 * 0.8 * 0.5;  // part of it on the board
    partial += outline;
    if (a == b && b > 0.0 &&
        one.row_start[p + 1] - one.row_start[p] == eight.row_start[p + 1] - eight.row_start[p])
      identical += outline;
  }
  MESSAGE(partial << " superpixels on the outline, " << identical << " identical to S = 8");
  CHECK(partial > 20);
  CHECK(identical == partial);
  CHECK(basis_difference(one, eight) < 5e-4);
}

TEST_CASE("stripe filter: box equals point where a footprint holds no stripe edge") {
  BoardBench bench;
  bench.rig.projector.stripe_pitch_mm = 4.0;  // stripes 8x wider: most footprints in one stripe
  bench.rig.projector.stripes = 16;
  const auto box = bench.basis(scene::StripeFilter::box, 1);
  const auto point = bench.basis(scene::StripeFilter::point, 1);
  int inside = 0;
  for (std::size_t p = 0; p < box.pixels(); ++p) {
    if (box.row_start[p + 1] != box.row_start[p] + 1) continue;  // an edge in the footprint
    ++inside;
    REQUIRE(point.row_start[p + 1] == point.row_start[p] + 1);
    CHECK(point.stripe[point.row_start[p]] == box.stripe[box.row_start[p]]);
    CHECK(point.weight[point.row_start[p]] == box.weight[box.row_start[p]]);
  }
  CHECK(inside > static_cast<int>(box.pixels()) / 2);
}

TEST_CASE("stripe filter: box without surfaces is point bit for bit") {
  scene::Volume v = test::make_volume({12, 12, 12}, 0.5, 0.4, 0.1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& d : v.materials[0].density.values) d = u(rng) < 0.4f ? u(rng) : 0.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 12, 1, 1e-3);
  rig.camera.pose = g::look_at(Vec3(-30, 10, -8), Vec3(3, 3, 3), Vec3(0, 0, 1));
  rig.camera.width_px = 20;
  rig.camera.height_px = 16;
  rig.camera.pixel_pitch_at_object_um = 600.0;
  twin::RayMarchOptions o;
  o.subpixel_samples = 2;
  const twin::StripeBasis point = twin::build_ray_march_basis(v, rig, o);
  o.stripe_filter = scene::StripeFilter::box;
  const twin::StripeBasis box = twin::build_ray_march_basis(v, rig, o);
  CHECK(point.nonzeros() > 0);
  CHECK(box.row_start == point.row_start);
  CHECK(box.stripe == point.stripe);
  CHECK(box.weight == point.weight);
}

TEST_CASE("stripe filter: the box-filtered board basis is the same for 1 and 2 threads") {
  const BoardBench bench(6.0);  // with its outline in view: the refined superpixels too
  twin::StripeBasis one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = bench.basis(scene::StripeFilter::box, 2);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = bench.basis(scene::StripeFilter::box, 2);
  }
  CHECK(one.nonzeros() > 0);
  CHECK(one.row_start == two.row_start);
  CHECK(one.stripe == two.stripe);
  CHECK(one.weight == two.weight);
}

TEST_CASE("stripe filter: the unbounded stripe coordinate continues the stripes past the pattern") {
  // Collimated, 16 stripes of 1 mm along x: s = x + 8 inside [0, 16) and beyond it.
  g::ProjectorGeometry p;
  p.stripes = 16;
  p.stripe_pitch_mm = 1.0;
  for (double x : {-7.5, 0.0, 7.25}) {
    REQUIRE(p.stripe_coordinate(Vec3(x, 0.0, 5.0)));
    CHECK(*p.unbounded_stripe_coordinate(Vec3(x, 0.0, 5.0)) ==
          *p.stripe_coordinate(Vec3(x, 0.0, 5.0)));
  }
  CHECK_FALSE(p.stripe_coordinate(Vec3(9.0, 0.0, 5.0)));
  CHECK(*p.unbounded_stripe_coordinate(Vec3(9.0, 0.0, 5.0)) == doctest::Approx(17.0));
  CHECK(*p.unbounded_stripe_coordinate(Vec3(-10.5, 0.0, 5.0)) == doctest::Approx(-2.5));
}

TEST_CASE("stripe filter: a capture with surfaces records its filter in the provenance") {
  scene::SceneOverrides o;
  o.noise = false;
  scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-64.json", o);
  s.simulation.subpixel_samples = 1;
  const auto dir = std::filesystem::temp_directory_path() / "hcsl-test-stripe-filter-provenance";
  std::filesystem::remove_all(dir);
  for (auto filter : {scene::StripeFilter::point, scene::StripeFilter::box}) {
    s.simulation.stripe_filter = filter;
    const twin::SimulatedFrames sim = twin::simulate_frames(s);
    REQUIRE(sim.capture.provenance);
    CHECK(sim.capture.provenance->stripe_filter == scene::to_string(filter));
    twin::write_simulated_capture(s, sim, dir, true);
    CHECK(read_capture(dir).provenance->stripe_filter == scene::to_string(filter));
  }
  std::filesystem::remove_all(dir);
  // Without surfaces nothing is filtered and nothing is recorded.
  s.surfaces = scene::Surfaces{};
  CHECK(twin::simulate_frames(s).capture.provenance->stripe_filter.empty());
}
