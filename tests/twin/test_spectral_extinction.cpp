// Spectral extinction in the aligned and ray-march integrators (AlignedOptions and
// RayMarchOptions::extinction_per_mm; scene keys absorption_per_mm_spectrum and
// scattering_per_mm_spectrum): a grey scene is bit for bit what it was, and a slab that absorbs
// in one band only dims that band's frames behind it by Beer-Lambert, exp(-sigma_a d), and no
// other band's; through the ray march on a pinhole rig too, on the light's path and on the
// camera's (exp(-sigma_a d / |cos|)); the two integrators agree in the aligned layout.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/global_control.h>

#include "core/errors.hpp"
#include "geometry/pose.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

TEST_CASE("twin: explicit grey extinction per band leaves the aligned basis bit-identical") {
  scene::Volume v;
  v.voxels = {12, 10, 9};
  v.voxel_size_mm = 0.5;
  for (int m = 0; m < 2; ++m) {
    scene::MaterialGrid g;
    g.material = {m ? "b" : "a", 0.3 + 0.2 * m, 0.05 * m};
    g.density = scene::DenseGrid(v.voxels, 0.0f);
    for (std::size_t i = 0; i < g.density.values.size(); ++i)
      g.density.values[i] = static_cast<float>(static_cast<double>((i * (7 + m)) % 5) * 0.4);
    v.materials.push_back(std::move(g));
  }
  const twin::StripeBasis grey = twin::build_aligned_basis(v, 12, twin::AlignedOptions{true});
  twin::AlignedOptions explicit_grey{true};
  explicit_grey.extinction_per_mm = {v.materials[0].material.extinction_per_mm(),
                                     v.materials[1].material.extinction_per_mm()};
  const twin::StripeBasis same = twin::build_aligned_basis(v, 12, explicit_grey);
  CHECK(grey.weight == same.weight);
  CHECK(grey.stripe == same.stripe);
  // A different extinction changes it (the option is used).
  explicit_grey.extinction_per_mm[0] *= 2.0;
  CHECK(twin::build_aligned_basis(v, 12, explicit_grey).weight != grey.weight);
}

namespace {

// A grey scattering plane at x = 16 mm behind (along the light, +z) an absorbing slab at
// z in [3, 5] mm that absorbs above 600 nm only; sets > 610 nm and < 570 nm.
std::string slab_scene(bool with_slab, const std::string& integrator = "aligned") {
  const std::string slab = with_slab ? R"({ "type": "plane", "normal_axis": "z", "position_mm": 4.0,
                                      "thickness_mm": 2.0 })"
                                     : "";
  return R"({ "version": 1, "name": "slab",
    "volume": { "voxels": [32, 32, 32], "voxel_size_mm": 1.0, "supersampling": 2, "materials": [
      { "name": "target", "scattering_per_mm": 0.05,
        "density": { "shapes": [ { "type": "plane", "normal_axis": "x", "position_mm": 16.5,
                                   "thickness_mm": 1.0 } ] } },
      { "name": "filter", "scattering_per_mm": 0.0,
        "absorption_per_mm_spectrum": [[340, 0.0], [590, 0.0], [600, 0.2], [800, 0.2]],
        "density": { "shapes": [ )" +
         slab + R"( ] } } ] },
    "projector": { "stripes": 32, "design": ")" +
         std::string(HCSL_SOURCE_DIR) + R"(/scenes/optics/thesis-projector.json",
      "pattern_sets": [
        { "name": "red", "patterns": 4, "probability": 0.5, "seed": 3, "exposure_s": 0.05, "band": { "min_nm": 610 } },
        { "name": "cyan", "patterns": 4, "probability": 0.5, "seed": 4, "exposure_s": 0.15, "band": { "max_nm": 570 } } ] },
    "camera": { "binning": 1, "noise": false },
    "simulation": { "integrator": ")" +
         integrator + R"(", "attenuation": true, "seed": 1 } })";
}

}  // namespace

TEST_CASE("twin: a slab absorbing in one band dims only that band's frames, by Beer-Lambert") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  test::write_text(dir.path / "clear.json", slab_scene(false));
  const scene::Scene with = scene::load_scene(dir.path / "slab.json");
  const scene::Scene without = scene::load_scene(dir.path / "clear.json");
  const twin::SimulatedFrames a = twin::simulate_frames(with);
  const twin::SimulatedFrames b = twin::simulate_frames(without);
  // The capture carries the band-effective extinction of the filter: sigma_a = 0.2 / mm where
  // the band's light is (> 610 nm), ~0 in the < 570 nm band.
  const auto& red = a.capture.pattern_sets[0].material_responses;
  const auto& cyan = a.capture.pattern_sets[1].material_responses;
  REQUIRE(red.size() == 2);
  CHECK(red[1].material == "filter");
  CHECK(red[1].scattering_per_mm == 0.0);
  CHECK(red[1].extinction_per_mm == doctest::Approx(0.2).epsilon(0.02));
  CHECK(cyan[1].extinction_per_mm < 5e-3);  // stray light above 590 nm only
  const double d_mm = 2.0;
  std::size_t checked = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const bool in_red = a.capture.frames[f].set == "red";
    const double sigma = (in_red ? red : cyan)[1].extinction_per_mm;
    const double expected = std::exp(-sigma * d_mm);
    CAPTURE(f);
    float brightest = 0.0f;
    for (float v : b.frames[f].data) brightest = std::max(brightest, v);
    for (int r = 0; r < a.frames[f].height; ++r)
      for (int c = 0; c < a.frames[f].width; ++c) {
        const double lit = b.frames[f].at(r, c);
        if (!(lit > 1e-3 * brightest)) continue;  // stripes off: nothing to compare
        const double ratio = a.frames[f].at(r, c) / lit;
        if (r < 3) CHECK(ratio == doctest::Approx(1.0).epsilon(1e-6));  // before the slab
        if (r >= 5) {                                                   // behind it
          CHECK(ratio == doctest::Approx(expected).epsilon(1e-5));
          ++checked;
        }
      }
  }
  CHECK(checked > 100);
  // Behind the slab the red band is dimmed by exp(-0.4) = 0.670, the cyan band by < 1 %.
  CHECK(std::exp(-red[1].extinction_per_mm * d_mm) ==
        doctest::Approx(std::exp(-0.4)).epsilon(0.02));
}

TEST_CASE("twin: explicit grey extinction per band leaves the ray-march basis bit-identical") {
  scene::Volume v = test::make_volume({16, 14, 12}, 0.5, 0.3, 0.1);
  scene::MaterialGrid second = v.materials[0];
  second.material = {"b", 0.5, 0.05};
  v.materials.push_back(second);
  for (std::size_t m = 0; m < 2; ++m)
    for (std::size_t i = 0; i < v.materials[m].density.values.size(); ++i)
      v.materials[m].density.values[i] =
          static_cast<float>(static_cast<double>((i * (5 + 3 * m)) % 7) * 0.3);
  geometry::Rig rig = geometry::aligned_rig(v.voxels, 0.5, 16, 1, 1e-3);
  rig.camera.projection = geometry::CameraProjection::pinhole;
  rig.camera.width_px = 24;
  rig.camera.height_px = 20;
  rig.camera.focal_length_mm = 25.0;
  rig.camera.pixel_pitch_um = 400.0;
  rig.camera.pose =
      geometry::look_at(geometry::Vec3(-30, 3, 12), geometry::Vec3(4, 3.5, 3), {0, 0, 1});
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions grey;
    grey.light = light;
    twin::RayMarchOptions explicit_grey = grey;
    explicit_grey.extinction_per_mm = {v.materials[0].material.extinction_per_mm(),
                                       v.materials[1].material.extinction_per_mm()};
    const twin::StripeBasis a = twin::build_ray_march_basis(v, rig, grey);
    const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, explicit_grey);
    CHECK(a.row_start == b.row_start);
    CHECK(a.stripe == b.stripe);
    CHECK(a.weight == b.weight);
    explicit_grey.extinction_per_mm[1] *= 3.0;
    CHECK(twin::build_ray_march_basis(v, rig, explicit_grey).weight != a.weight);
  }
}

namespace {

double relative_l2(const std::vector<Image>& a, const std::vector<Image>& b) {
  double num = 0.0, den = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f)
    for (std::size_t i = 0; i < a[f].data.size(); ++i) {
      const double d = static_cast<double>(a[f].data[i]) - b[f].data[i];
      num += d * d;
      den += static_cast<double>(b[f].data[i]) * b[f].data[i];
    }
  return std::sqrt(num / std::max(den, 1e-300));
}

// The slab scene for the ray march, seen by a 25 mm pinhole camera from 56 mm before the
// target plane, above the slab (z = 24 mm), looking down at the plane's middle: some rays
// reach the target above the slab (the light crossed the slab), some below it (the camera's
// ray crossed the slab, the light did not).
scene::Scene pinhole_view(scene::Scene s, scene::LightTransmittance light) {
  s.simulation.integrator = scene::Integrator::ray_march;
  s.simulation.light_transmittance = light;
  s.aligned_layout = false;
  s.simulation.subpixel_samples = 1;  // one ray per superpixel: the one the test follows
  auto& cam = s.rig.camera;
  cam.projection = geometry::CameraProjection::pinhole;
  cam.width_px = 40;
  cam.height_px = 40;
  cam.focal_length_mm = 25.0;
  cam.pixel_pitch_um = 375.0;
  cam.pose = geometry::look_at(geometry::Vec3(-40, 16, 24), geometry::Vec3(16.5, 16, 12),
                               geometry::Vec3(0, 0, 1));
  return s;
}

}  // namespace

TEST_CASE(
    "twin: through the ray march a slab absorbing in one band dims that band's light and view "
    "paths by Beer-Lambert") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  test::write_text(dir.path / "clear.json", slab_scene(false));
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    CAPTURE(std::string(scene::to_string(light)));
    const scene::Scene with = pinhole_view(scene::load_scene(dir.path / "slab.json"), light);
    const scene::Scene without = pinhole_view(scene::load_scene(dir.path / "clear.json"), light);
    const twin::SimulatedFrames a = twin::simulate_frames(with);
    const twin::SimulatedFrames b = twin::simulate_frames(without);
    const auto& red = a.capture.pattern_sets[0].material_responses;
    const auto& cyan = a.capture.pattern_sets[1].material_responses;
    REQUIRE(red.size() == 2);
    CHECK(red[1].extinction_per_mm == doctest::Approx(0.2).epsilon(0.02));
    CHECK(cyan[1].extinction_per_mm < 5e-3);
    std::size_t light_checked = 0, view_checked = 0;
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
      const double sigma = (a.capture.frames[f].set == "red" ? red : cyan)[1].extinction_per_mm;
      float brightest = 0.0f;
      for (float v : b.frames[f].data) brightest = std::max(brightest, v);
      for (int r = 0; r < a.frames[f].height; ++r)
        for (int c = 0; c < a.frames[f].width; ++c) {
          const double lit = b.frames[f].at(r, c);
          if (!(lit > 1e-3 * brightest)) continue;
          // Where this superpixel's ray (one per superpixel) crosses the target voxels
          // x in [16, 17] mm, and the slab z in [3, 5] mm before them.
          const geometry::Ray ray = with.rig.camera.ray(c + 0.5, r + 0.5);
          const auto z_at = [&](double x) {
            return ray.origin.z + (x - ray.origin.x) / ray.direction.x * ray.direction.z;
          };
          const double z_in = z_at(16.0), z_out = z_at(17.0), z_entry = z_at(0.0);
          const double ratio = a.frames[f].at(r, c) / lit;
          CAPTURE(f);
          CAPTURE(r);
          CAPTURE(c);
          if (std::min(z_in, z_out) > 5.05) {  // the light crossed 2 mm of slab
            CHECK(ratio == doctest::Approx(std::exp(-sigma * 2.0)).epsilon(1e-5));
            ++light_checked;
          } else if (std::max(z_in, z_out) < 2.95 && z_entry > 5.05) {
            // The camera's ray crossed the whole slab (2 mm / |cos| of it); the light did not.
            const double path_mm = 2.0 / std::abs(ray.direction.z);
            CHECK(ratio == doctest::Approx(std::exp(-sigma * path_mm)).epsilon(1e-5));
            ++view_checked;
          }
        }
    }
    CHECK(light_checked > 100);
    CHECK(view_checked > 100);
  }
}

TEST_CASE("twin: the ray march reproduces the aligned integrator with spectral extinction") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  scene::Scene s = scene::load_scene(dir.path / "slab.json");
  REQUIRE(s.aligned_layout);
  REQUIRE(twin::has_spectral_extinction(s));
  const twin::SimulatedFrames aligned = twin::simulate_frames(s);
  s.simulation.integrator = scene::Integrator::ray_march;
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    s.simulation.light_transmittance = light;
    const twin::SimulatedFrames marched = twin::simulate_frames(s);
    REQUIRE(marched.frames.size() == aligned.frames.size());
    // Per set, as the grey scenes of test_ray_march.cpp (relative L2 <= 1e-4).
    for (const char* set : {"red", "cyan"}) {
      std::vector<Image> a, m;
      for (std::size_t f = 0; f < aligned.frames.size(); ++f)
        if (aligned.capture.frames[f].set == set) {
          a.push_back(aligned.frames[f]);
          m.push_back(marched.frames[f]);
        }
      const double err = relative_l2(m, a);
      MESSAGE(std::string(set) << " " << std::string(scene::to_string(light)) << ": relative L2 "
                               << err);
      CHECK(err <= 1e-4);
    }
  }
}

TEST_CASE("twin: spectral extinction through the ray march is bit-identical for 1 and 2 threads") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    const scene::Scene s = pinhole_view(scene::load_scene(dir.path / "slab.json"), light);
    twin::SimulatedFrames one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = twin::simulate_frames(s);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = twin::simulate_frames(s);
    }
    REQUIRE(one.frames.size() == two.frames.size());
    for (std::size_t f = 0; f < one.frames.size(); ++f)
      CHECK(one.frames[f].data == two.frames[f].data);
  }
}

TEST_CASE("twin: stripe_bases gives one basis per pattern set with spectral extinction") {
  test::TempDir dir;
  test::write_text(dir.path / "slab.json", slab_scene(true));
  const scene::Scene s = scene::load_scene(dir.path / "slab.json");
  const std::vector<twin::StripeBasis> bases = twin::stripe_bases(s);
  REQUIRE(bases.size() == 2);  // one grey material basis x two sets
  // Each is the set's own: rendered with the set's codes and scale it gives the set's frames.
  const twin::SimulatedFrames sim = twin::simulate_frames(s);
  std::size_t f = 0;
  for (std::size_t j = 0; j < 2; ++j) {
    const auto& set = s.projector.pattern_sets[j];
    const double scale = sim.capture.pattern_sets[j].dn_per_unit_scattering_depth;
    for (const auto& code : set.codes) {
      std::vector<double> w(code.size()), image;
      for (std::size_t st = 0; st < code.size(); ++st)
        w[st] = code[st] * set.stripe_irradiance_relative[st];
      bases[j].render(w, image);
      double num = 0.0, den = 0.0;
      for (std::size_t p = 0; p < image.size(); ++p) {
        const double d = scale * image[p] - sim.frames[f].data[p];
        num += d * d;
        den += static_cast<double>(sim.frames[f].data[p]) * sim.frames[f].data[p];
      }
      // Only the patterns that light stripe 16 (the target's voxel column) see anything.
      if (den > 0.0)
        CHECK(std::sqrt(num / den) < 1e-6);
      else
        CHECK(num == 0.0);
      ++f;
    }
  }
}

TEST_CASE("twin: the path tracer refuses spectral extinction naming the key") {
  test::TempDir dir;
  std::string text = slab_scene(true);
  const std::string sim = R"("simulation": { "integrator": "aligned",)";
  text.replace(text.find(sim), sim.size(),
               sim + R"( "multiple_scattering": { "paths_per_superpixel": 4 },)");
  test::write_text(dir.path / "traced.json", text);
  const ConfigError e =
      test::config_error_of([&] { (void)scene::load_scene(dir.path / "traced.json"); });
  CHECK(e.key_path() == "volume.materials[1].absorption_per_mm_spectrum");
  CHECK(e.message().find("needs grey materials") != std::string::npos);
  // The ladder's path-tracer setting (SimulateExtras) on such a scene: a clear ValueError.
  test::write_text(dir.path / "slab.json", slab_scene(true));
  twin::SimulateExtras extras;
  extras.multiple_scattering = twin::PathTracerOptions{};
  CHECK_THROWS_WITH_AS(twin::simulate_frames(scene::load_scene(dir.path / "slab.json"), extras),
                       doctest::Contains("needs grey extinction"), ValueError);
}
