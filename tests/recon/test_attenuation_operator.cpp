// Attenuation correction through the measurement operator (issues 11 and 13): the rig's per-voxel
// light and view transmittances against the aligned closed form, a calibrated (v2) perspective
// capture rendered by the ray-march twin with attenuation (exact per camera ray: recon uses one
// view transmittance per voxel, so no inverse crime), and a diverged fixed point over an operator
// that still reports converged false.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "geometry/rig.hpp"
#include "recon/attenuation.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;
namespace fs = std::filesystem;

namespace {

double relative_l2(const std::vector<float>& got, const std::vector<float>& truth) {
  double diff = 0.0, norm = 0.0;
  for (std::size_t v = 0; v < truth.size(); ++v) {
    const double d = static_cast<double>(got[v]) - truth[v];
    diff += d * d;
    norm += static_cast<double>(truth[v]) * truth[v];
  }
  return std::sqrt(diff / norm);
}

// The perspective 32^3 bench scene (pinhole camera at 300 mm, divergent projector at 45 deg,
// volume tilted 10 deg) with the paper `scale` times denser, rendered noise-free by the ray-march
// twin with attenuation at 2 x 2 rays per superpixel; recon builds its frustum operator (the
// default). The fidelity gap: the twin attenuates the view exactly along each camera ray, piece
// by piece, recon with one view transmittance per voxel (along the ray from its centre to the
// pinhole). The light side is the twin's default cached grid, which is recon's light model too
// (geometry/voxel_transmittance.hpp, the central chord's in-voxel decay).
struct DenseCapture {
  scene::Scene scene;
  Capture capture;
};

DenseCapture simulate_dense_perspective(
    const fs::path& dir, double scale,
    scene::LightTransmittance light = scene::LightTransmittance::cached_grid) {
  const fs::path file = fs::path(HCSL_SOURCE_DIR) / "scenes/bench/perspective-two-planes-32.json";
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = true;
  DenseCapture out{scene::load_scene(file, o), {}};
  for (auto& m : out.scene.volume.materials) {
    m.material.scattering_per_mm *= scale;
    m.material.absorption_per_mm *= scale;
  }
  out.scene.simulation.subpixel_samples = 2;
  out.scene.simulation.light_transmittance = light;
  twin::write_simulated_capture(out.scene, twin::simulate_frames(out.scene), dir, false);
  out.capture = read_capture(dir);
  return out;
}

// 5x the thesis paper: sigma_t 0.35 / mm, each 1 mm plane of optical depth 0.35 to 0.5 along
// the oblique light and view rays. Simulated once per test run.
const DenseCapture& dense_perspective() {
  static test::TempDir dir("hcsl-test-atten-v2");
  static const DenseCapture capture = simulate_dense_perspective(dir.path / "cap", 5.0);
  return capture;
}

}  // namespace

TEST_CASE(
    "attenuation: the rig's light and view transmittances on the aligned rig are the closed form") {
  const int nx = 12, ny = 7, nz = 9;
  Rng rng(2026, 11);
  Matrix x(nx, ny * nz);
  for (Eigen::Index i = 0; i < x.size(); ++i)
    x.data()[i] = rng.uniform() < 0.4 ? 0.3 * rng.uniform() : 0.0;
  const geometry::Rig rig = geometry::aligned_rig({nx, ny, nz}, 0.5, nx, 2, 1e-3);
  const double ratio = 1.3;
  // The aligned recurrence (T1 E(a) T2 E(a) along z and x) against the geometric walks.
  const Matrix closed = recon::attenuation_factors(x, nx, ny, nz, ratio);
  const Vector walked =
      recon::rig_attenuation_factors(rig, ratio * Eigen::Map<const Vector>(x.data(), x.size()));
  double worst = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    worst = std::max(worst, std::abs(walked[i] - closed.data()[i]));
  MESSAGE("largest difference " << worst << ", smallest t " << closed.minCoeff());
  CHECK(closed.minCoeff() < 0.5);  // the test sees real attenuation
  CHECK(worst < 1e-12);
  // Voxels not wanted get 1.
  std::vector<std::uint8_t> wanted(static_cast<std::size_t>(x.size()), 0);
  wanted[5] = 1;
  const Vector some = recon::rig_attenuation_factors(
      rig, ratio * Eigen::Map<const Vector>(x.data(), x.size()), &wanted);
  CHECK(some[5] == doctest::Approx(closed.data()[5]).epsilon(1e-12));
  CHECK(some[6] == 1.0);
}

TEST_CASE("attenuation: the rig's transmittances are bit-identical for 1 and 2 threads") {
  const int nx = 16, ny = 12, nz = 10;
  Rng rng(2026, 12);
  Vector depth(nx * ny * nz);
  for (Eigen::Index i = 0; i < depth.size(); ++i)
    depth[i] = rng.uniform() < 0.3 ? 0.5 * rng.uniform() : 0.0;
  geometry::Rig rig = geometry::aligned_rig({nx, ny, nz}, 1.0, nx, 1, 1e-3);
  rig.volume.pose.rotation = geometry::axis_angle_rotation(geometry::Vec3(0.0, 1.0, 0.0), 12.0);
  Vector one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = recon::rig_attenuation_factors(rig, depth);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = recon::rig_attenuation_factors(rig, depth);
  }
  CHECK(one.minCoeff() < 0.9);
  CHECK((one - two).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE(
    "attenuation: a dense perspective capture from the ray-march twin is corrected through the "
    "operator") {
  const DenseCapture& d = dense_perspective();
  recon::ReconstructOptions o;
  o.progress = [](double) {};
  const recon::Reconstruction corrected = recon::reconstruct_capture(d.capture, o);
  o.attenuation_correction = false;
  const recon::Reconstruction uncorrected = recon::reconstruct_capture(d.capture, o);
  const auto& truth = d.scene.volume.materials[0].density.values;
  const double e_on = relative_l2(corrected.sets.at(0).density.values, truth);
  const double e_off = relative_l2(uncorrected.sets.at(0).density.values, truth);
  const auto& r = corrected.report.sets.at(0);
  MESSAGE(r.attenuation_decision << "; " << r.attenuation.stop_reason << " after "
                                 << r.attenuation.iterations << " iterations, "
                                 << r.attenuation.solves << " re-solves; error corrected " << e_on
                                 << ", uncorrected " << e_off);
  CHECK(r.attenuation_decision.rfind("auto: on", 0) == 0);
  CHECK(r.attenuation.converged);
  CHECK_FALSE(r.attenuation.diverged);
  CHECK(r.attenuation.solves == 1);
  CHECK(r.extinction_per_scattering == doctest::Approx(0.35 / 0.3));
  CHECK(e_on < 0.5 * e_off);
  CHECK(uncorrected.report.sets.at(0).attenuation.stop_reason.empty());  // not run
}

TEST_CASE(
    "attenuation: a diverged fixed point over an operator keeps the uncorrected solution and "
    "reports converged false") {
  const DenseCapture& d = dense_perspective();
  recon::ReconstructOptions o;
  o.progress = [](double) {};
  o.attenuation_correction = false;
  const recon::Reconstruction off = recon::reconstruct_capture(d.capture, o);
  // The extinction ratio stated 60x too large: the implied optical depths leave the bound.
  o.attenuation_correction = true;
  o.extinction_per_scattering = 70.0;
  const recon::Reconstruction wrong = recon::reconstruct_capture(d.capture, o);
  const auto& w = wrong.report.sets.at(0);
  MESSAGE(w.attenuation.stop_reason);
  CHECK_FALSE(w.attenuation.converged);
  CHECK(w.attenuation.diverged);
  CHECK(w.attenuation.stop_reason.rfind("diverged: ", 0) == 0);
  CHECK(relative_l2(wrong.sets.at(0).scattering_depth.values,
                    off.sets.at(0).scattering_depth.values) == 0.0);
  bool warned = false;
  for (const auto& line : w.warnings)
    warned = warned || line.find("attenuation correction abandoned") != std::string::npos;
  CHECK(warned);
}

TEST_CASE(
    "attenuation: against the twin's shadow-ray light model the fixed point converges with the "
    "box-average in-voxel decay") {
  // The dense perspective capture with the twin's light transmittance traced per camera-ray
  // piece (a shadow ray from each piece's midpoint: exact there) instead of its cached grid
  // (recon's old model, the central chord). With the central chord's in-voxel decay recon's
  // fixed point diverged here after ~17 iterations (docs/reconstruction.md); with the voxel's
  // exact average (geometry::InVoxelDecay::box_average) it converges.
  test::TempDir dir("hcsl-test-atten-shadow");
  const DenseCapture d =
      simulate_dense_perspective(dir.path / "cap", 5.0, scene::LightTransmittance::shadow_ray);
  recon::ReconstructOptions o;
  o.progress = [](double) {};
  const recon::Reconstruction corrected = recon::reconstruct_capture(d.capture, o);
  o.attenuation_correction = false;
  const recon::Reconstruction uncorrected = recon::reconstruct_capture(d.capture, o);
  const auto& truth = d.scene.volume.materials[0].density.values;
  const double e_on = relative_l2(corrected.sets.at(0).density.values, truth);
  const double e_off = relative_l2(uncorrected.sets.at(0).density.values, truth);
  const auto& r = corrected.report.sets.at(0);
  MESSAGE(r.attenuation.stop_reason << " after " << r.attenuation.iterations << " iterations; "
                                    << "error corrected " << e_on << ", uncorrected " << e_off);
  CHECK(r.attenuation.converged);
  CHECK_FALSE(r.attenuation.diverged);
  CHECK(e_on < 0.6 * e_off);
}
