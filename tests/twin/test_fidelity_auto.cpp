// --fidelity auto (twin/fidelity_auto.hpp): on the shipped 32^3 scenes (camera noise off; the
// 64^3 and larger ones in the ctest entry twin.fidelity_auto_scenes, bench/fidelity_auto_bench) the
// auto choice's frames are within TOL of the reference setting's, measured here; the rules' choices
// follow the scene statistics (a dilute copy drops attenuation, a grey aligned scene takes the
// aligned integrator); bad tolerances are refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "twin/fidelity_auto.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;

namespace {

scene::Scene load(const std::string& relative) {
  scene::SceneOverrides o;
  o.noise = false;
  return scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/" + relative, o);
}

// ||F_auto - F_ref|| / ||F_ref|| over every pixel of every frame.
double frame_error(const scene::Scene& scene, double tolerance, twin::FidelityChoice* choice) {
  const twin::SimulatedFrames a = twin::simulate_frames_auto(scene, tolerance, choice);
  twin::SimulateExtras extras;
  const scene::Scene reference = twin::with_reference_fidelity(scene, &extras);
  const twin::SimulatedFrames r = twin::simulate_frames(reference, extras);
  REQUIRE(a.frames.size() == r.frames.size());
  double diff = 0.0, norm = 0.0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    REQUIRE(a.frames[f].data.size() == r.frames[f].data.size());
    for (std::size_t i = 0; i < a.frames[f].data.size(); ++i) {
      const double d = static_cast<double>(a.frames[f].data[i]) - r.frames[f].data[i];
      diff += d * d;
      norm += static_cast<double>(r.frames[f].data[i]) * r.frames[f].data[i];
    }
  }
  return std::sqrt(diff / norm);
}

std::string value_of(const twin::FidelityChoice& c, twin::Knob knob) {
  for (const auto& d : c.decisions)
    if (d.knob == knob) return d.value;
  return "";
}

}  // namespace

TEST_CASE("fidelity auto: on shipped scenes the frames stay within TOL of the reference") {
  for (const char* file :
       {"thesis/bw-two-planes-32.json", "gu2008/ec-cv-slabs.json", "bench/dove-45-32.json",
        "bench/perspective-two-planes-32.json", "thesis/red-cyan-planes-32.json",
        "thesis/red-c-cyan-v-32.json", "spectral/eight-bands-four-dyes-32.json",
        "spectral/red-c-cyan-v-perspective-32.json"}) {
    CAPTURE(file);
    const scene::Scene scene = load(file);
    twin::FidelityChoice choice;
    const double error = frame_error(scene, 1e-3, &choice);
    CAPTURE(twin::fidelity_summary(choice));
    MESSAGE(std::string(file) << ": auto frames within " << error << " of the reference");
    CHECK(error <= 1e-3);
    if (scene.aligned_layout) CHECK(value_of(choice, twin::Knob::integrator) == "aligned");
  }
}

TEST_CASE("fidelity auto: one voxel column per superpixel takes S = 1 and the cached light grid") {
  // dove-45-32: an orthographic camera along y with 1 mm superpixels on the 1 mm voxel grid,
  // collimated light along z, the stripes turned to vary along the view: every sub-pixel ray
  // sees the same voxels, stripes and light.
  const scene::Scene dove = load("bench/dove-45-32.json");
  twin::FidelityChoice choice;
  const double error = frame_error(dove, 1e-3, &choice);
  CHECK(value_of(choice, twin::Knob::subpixel_samples) == "1");
  CHECK(value_of(choice, twin::Knob::light_transmittance) == "cached-grid");
  CHECK(choice.footprint_voxels == doctest::Approx(1.0).epsilon(1e-9));
  CHECK(choice.footprint_stripes < 1e-9);
  CHECK(error <= 1e-3);
  // The perspective bench: a pinhole camera (no voxel grid), light at 45 deg: the reference's
  // S = 8 and shadow rays. Footprint at the centre = distance x pixel pitch x binning / focal
  // length.
  const scene::Scene p = load("bench/perspective-two-planes-32.json");
  const twin::FidelityChoice pc = twin::choose_fidelity(p, 1e-3);
  CHECK(value_of(pc, twin::Knob::subpixel_samples) == "8");
  CHECK(value_of(pc, twin::Knob::light_transmittance) == "shadow-ray");
  const auto& cam = p.rig.camera;
  const auto box = p.rig.volume.local_box_mm();
  const double distance =
      glm::length(p.rig.volume.to_world(0.5 * (box.lo + box.hi)) - cam.pose.point(glm::dvec3(0.0)));
  CHECK(pc.footprint_mm ==
        doctest::Approx(distance * cam.pixel_pitch_um * 1e-3 * cam.binning / cam.focal_length_mm)
            .epsilon(0.02));
}

TEST_CASE(
    "fidelity auto: a dilute scene drops attenuation, within TOL of the attenuated reference") {
  scene::Scene scene = load("thesis/bw-two-planes-32.json");
  for (auto& m : scene.volume.materials) {  // 1e-5 of the thesis' extinction
    m.material.scattering_per_mm *= 1e-5;
    m.material.absorption_per_mm *= 1e-5;
  }
  twin::FidelityChoice choice;
  const double error = frame_error(scene, 1e-3, &choice);
  CHECK(value_of(choice, twin::Knob::attenuation) == "off");
  CHECK(choice.optical_depth_bound < 5e-4);
  CHECK(error <= 1e-3);
  // The bound holds: the measured change is below 2 tau.
  CHECK(error <= 2.0 * choice.optical_depth_bound);
  // A tighter tolerance than 2 tau keeps attenuation on.
  const auto tight = twin::choose_fidelity(scene, choice.optical_depth_bound);
  CHECK(value_of(tight, twin::Knob::attenuation) == "on");
}

TEST_CASE("fidelity auto: parsing and refusals") {
  CHECK(twin::parse_fidelity("auto") == 1e-3);
  CHECK(twin::parse_fidelity("auto:1e-4") == 1e-4);
  for (const char* bad : {"", "automatic", "auto:", "auto:0", "auto:1", "auto:-1", "auto:x"})
    CHECK_THROWS_AS(twin::parse_fidelity(bad), ValueError);
  scene::Scene mc = load("thesis/bw-two-planes-32.json");
  mc.simulation.multiple_scattering = scene::MultipleScatteringOptions{};
  CHECK_THROWS_WITH_AS(twin::simulate_frames_auto(mc, 1e-3),
                       doctest::Contains("multiple_scattering"), ValueError);
  // TOL below 1e-5: double accumulation.
  CHECK(
      twin::choose_fidelity(load("thesis/bw-two-planes-32.json"), 1e-6).extras.double_accumulation);
}

TEST_CASE("fidelity auto: the cached grid's statistic is the optical-depth jump across a voxel") {
  // perspective-two-planes-32 with one full plane one voxel thick (density 1 at i = 16): every
  // scattering voxel has an empty face neighbour, so the RMS jump is sigma_t h = 0.07 exactly,
  // predicted error 0.2 x 0.07 = 1.4e-2 > 1e-3: shadow rays. The measured cached-grid error of
  // the shipped two planes is 7.2e-3 at jump 0.069 (docs/fidelity.md).
  scene::Scene p = load("bench/perspective-two-planes-32.json");
  auto& d = p.volume.materials[0].density;
  std::fill(d.values.begin(), d.values.end(), 0.0f);
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j) d.at(16, j, k) = 1.0f;
  const twin::FidelityChoice thin = twin::choose_fidelity(p, 1e-3);
  const double sigma_t = p.volume.materials[0].material.extinction_per_mm();
  CHECK(thin.light_jump_rms == doctest::Approx(sigma_t * p.volume.voxel_size_mm).epsilon(1e-6));
  CHECK(value_of(thin, twin::Knob::light_transmittance) == "shadow-ray");
  // 100x more dilute: jump 7e-4, predicted 1.4e-4 <= TOL: the cached grid, and TOL - 1.4e-4
  // left to the sub-pixel rays (still S = 8 for this footprint).
  for (auto& m : p.volume.materials) {
    m.material.scattering_per_mm *= 1e-2;
    m.material.absorption_per_mm *= 1e-2;
  }
  const twin::FidelityChoice dilute = twin::choose_fidelity(p, 1e-3);
  CHECK(dilute.light_jump_rms == doctest::Approx(1e-2 * sigma_t).epsilon(1e-5));
  CHECK(value_of(dilute, twin::Knob::light_transmittance) == "cached-grid");
  CHECK(value_of(dilute, twin::Knob::subpixel_samples) == "8");
  // A looser TOL lets the predicted k (voxels + stripes) / S pick fewer sub-pixel rays: at 0.05
  // tau = 0.039 <= TOL leaves 0.011 (S = 8 still); at 0.1 attenuation goes (2 tau = 0.078),
  // all of TOL is left and 0.1 x (0.576 + 0.255) / 1 = 0.083 fits: S = 1.
  CHECK(value_of(twin::choose_fidelity(p, 0.05), twin::Knob::subpixel_samples) == "8");
  const twin::FidelityChoice loose = twin::choose_fidelity(p, 0.1);
  CHECK(value_of(loose, twin::Knob::attenuation) == "off");
  CHECK(value_of(loose, twin::Knob::subpixel_samples) == "1");
}

TEST_CASE("fidelity auto: scenes with surfaces take the box stripe filter") {
  const twin::FidelityChoice c = twin::choose_fidelity(load("bench/milk-in-tank-64.json"), 1e-3);
  CHECK(value_of(c, twin::Knob::stripe_filter) == "box");
  CHECK(c.simulation.stripe_filter == scene::StripeFilter::box);
  CHECK(value_of(c, twin::Knob::light_transmittance) == "shadow-ray");  // predicted 3.1e-3
}
