// The ladder (twin/tradeoff.hpp): the Pareto front of a hand-made table, the frame error's
// definition, and the measurement on a slice of the thesis scene against what each knob is
// known to do there (the aligned integrator and the ray-marcher agree, float and double
// accumulation differ by float rounding, attenuation matters at the scene's optical depth).
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "twin/tradeoff.hpp"

using namespace hcsl;

namespace {

// The thesis 32^3 scene cut to its central 32 x 8 x 8 voxel rows (the same 32 stripes along x,
// 8 x 8 superpixels), for speed.
scene::Scene thesis_slice() {
  scene::SceneOverrides o;
  o.noise = false;
  scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json", o);
  const std::array<int, 3> n{32, 8, 8};
  for (auto& m : s.volume.materials) {
    scene::DenseGrid g(n, 0.0f);
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) g.at(i, j, k) = m.density.at(i, j + 12, k + 12);
    m.density = std::move(g);
  }
  s.volume.voxels = n;
  s.rig = geometry::aligned_rig(n, s.volume.voxel_size_mm, s.projector.stripes, s.camera.binning,
                                s.camera.collection_solid_angle_sr);
  return s;
}

const twin::TradeoffRow& row(const twin::TradeoffReport& r, twin::Knob k, const std::string& v) {
  for (const auto& x : r.rows)
    if (x.knob == k && x.value == v) return x;
  FAIL("no row " << twin::to_string(k) << " = " << v);
  return r.rows.front();
}

}  // namespace

TEST_CASE("tradeoff: the Pareto front of a hand-made table") {
  std::vector<twin::TradeoffRow> rows(5);
  const double t[5] = {1.0, 2.0, 3.0, 0.5, 2.0}, e[5] = {0.1, 0.05, 0.2, 0.5, 0.05};
  for (int i = 0; i < 5; ++i) rows[i].seconds = t[i], rows[i].frame_error = e[i];
  twin::mark_pareto_front(rows);
  // (3, 0.2) is beaten by (1, 0.1); the two equal rows (2, 0.05) do not beat each other.
  CHECK(rows[0].pareto);
  CHECK(rows[1].pareto);
  CHECK_FALSE(rows[2].pareto);
  CHECK(rows[3].pareto);
  CHECK(rows[4].pareto);
}

TEST_CASE("tradeoff: the frame error is the relative L2 over every frame's pixels") {
  std::vector<Image> a(2, Image(2, 1)), b(2, Image(2, 1));
  b[0].data = {3.0f, 0.0f};
  b[1].data = {0.0f, 4.0f};
  a[0].data = {3.0f, 1.0f};
  a[1].data = {0.0f, 4.0f};
  CHECK(twin::relative_frame_error(a, b) == doctest::Approx(1.0 / 5.0));
  CHECK(twin::relative_frame_error(b, b) == 0.0);
  CHECK_THROWS_AS(twin::relative_frame_error(a, {b[0]}), ValueError);
  CHECK(twin::knob_from_string("scattering-order") == twin::Knob::scattering_order);
  CHECK_THROWS_AS(twin::knob_from_string("voxels"), ValueError);
}

TEST_CASE("tradeoff: every knob of a thesis-scene slice is measured against its finest value") {
  const scene::Scene s = thesis_slice();
  twin::TradeoffOptions o;
  o.monte_carlo_samples = 256;
  o.repeats = 1;
  int calls = 0, total = 0;
  o.progress = [&](const std::string&, const std::string&, int index, int of) {
    CHECK(index == calls);
    ++calls;
    total = of;
  };
  const twin::TradeoffReport r = twin::measure_tradeoff(s, o);
  CHECK(calls == total);
  CHECK(r.rows.size() == static_cast<std::size_t>(total));
  CHECK(r.rows.size() == 14);  // 2 + 2 + 2 + 4 + 2 + 2 values
  for (const auto& x : r.rows) {
    const std::string line = std::string(twin::to_string(x.knob)) + " " + x.value + ": error " +
                             std::to_string(x.frame_error) + ", " + std::to_string(x.seconds) +
                             " s" + (x.pareto ? " (Pareto)" : "");
    MESSAGE(line);
    CHECK(std::isfinite(x.frame_error));
    CHECK(x.seconds > 0.0);
    if (x.finest) CHECK(x.frame_error == 0.0);
  }
  // The aligned integrator is exact for this layout and the ray-marcher agrees with it (1e-4:
  // tests/twin/test_ray_march.cpp); for an orthographic camera along voxel rows sub-pixel rays
  // only change where the shadow rays sample the light's decay across a voxel (sigma_t h =
  // 0.07: a second-order effect, < 1e-3); float accumulation differs by float rounding only.
  CHECK(row(r, twin::Knob::integrator, "aligned").frame_error < 1e-4);
  CHECK(row(r, twin::Knob::subpixel_samples, "1").frame_error < 1e-3);
  CHECK(row(r, twin::Knob::accumulation, "float").frame_error < 1e-5);
  // The light crosses up to 28 mm of paper (sigma_t 0.07 / mm: optical depth ~ 2): switching
  // attenuation off is a large error.
  CHECK(row(r, twin::Knob::attenuation, "off").frame_error > 0.1);
  // Multiple scattering is measured with its noise estimate attached.
  const auto& single = row(r, twin::Knob::scattering_order, "1");
  REQUIRE(single.reference_noise);
  CHECK(*single.reference_noise > 0.0);
  CHECK(*single.reference_noise < 0.3);
  CHECK(single.frame_error > 0.0);
  bool any_pareto = false;
  for (const auto& x : r.rows) any_pareto = any_pareto || x.pareto;
  CHECK(any_pareto);
}

TEST_CASE("tradeoff: spectral bins converge to the design's step on a full-projector scene") {
  scene::SceneOverrides o;
  o.noise = false;
  const scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/red-cyan-planes-32.json", o);
  twin::TradeoffOptions opt;
  opt.repeats = 1;
  const twin::TradeoffReport r = twin::measure_tradeoff(s, opt);
  // The band-effective values integrated on 20 nm and on 2 nm instead of the design's 1 nm: the
  // trapezoid rule's error falls with the step (measured 2.2e-3 at 20 nm, 2.9e-4 at 2 nm).
  const auto& coarse = row(r, twin::Knob::spectral_bins, "20nm");
  const auto& fine = row(r, twin::Knob::spectral_bins, "2nm");
  CHECK(row(r, twin::Knob::spectral_bins, "design").frame_error == 0.0);
  CHECK(fine.frame_error < coarse.frame_error);
  CHECK(fine.frame_error < 1e-3);
  CHECK(coarse.frame_error > 0.0);
  CHECK(coarse.frame_error < 0.05);
  for (const auto& x : r.rows) CHECK(x.knob != twin::Knob::surfaces);
}

TEST_CASE("tradeoff: the surfaces knob on a small crop of the milk-in-tank bench") {
  scene::SceneOverrides o;
  o.noise = false;
  scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-64.json", o);
  // 32 x 32 pixels of 8x the pitch (16 x 16 superpixels): the same 58 mm field (the tank, the
  // table and the backdrop).
  s.rig.camera.width_px = 32;
  s.rig.camera.height_px = 32;
  s.rig.camera.pixel_pitch_um *= 8.0;
  twin::TradeoffOptions opt;
  opt.repeats = 1;
  const twin::TradeoffReport r = twin::measure_tradeoff(s, opt);
  CHECK(row(r, twin::Knob::surfaces, "on").frame_error == 0.0);
  // The table and the backdrop show the stripes: without them most of the light is gone.
  CHECK(row(r, twin::Knob::surfaces, "off").frame_error > 0.3);
  // The aligned integrator does not model surfaces; the path tracer does, and the light the
  // boards throw onto each other and onto the milk is what single scattering misses (about 47 %
  // of the full-size scene's light, docs/twin.md; its Monte Carlo noise here is a few per cent).
  for (const auto& x : r.rows) {
    CHECK(x.value != "aligned");
    CHECK(x.knob != twin::Knob::spectral_bins);
  }
  CHECK(row(r, twin::Knob::scattering_order, "1").frame_error > 0.1);
}
