// A calibrated (v2) capture simulated by the ray-march twin and reconstructed by recon/, for the
// perspective tests: the twin renders at `twin_samples` x `twin_samples` rays per superpixel
// (dilute, noise-free), recon builds its operator with its own footprint model: point samples at
// `recon_samples` (fewer) or the exact frustum overlaps - the fidelity gap that keeps the test
// free of the inverse crime. Also reconstructs the same frames
// under the orthographic (aligned) assumption, per-row nonneg L1 with I (x) Phi.
#pragma once

#include <cmath>
#include <string>

#include "core/capture.hpp"
#include "geometry/capture_rig.hpp"
#include "recon/nonneg_l1.hpp"
#include "recon/output.hpp"
#include "recon/problem.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

namespace hcsl::test {

struct PerspectiveResult {
  double error = 0.0;          // relative L2 against the true density, light-transport operator
  double aligned_error = 0.0;  // the same frames, orthographic (aligned) operator
  recon::SetReport report;
};

inline double relative_l2(const std::vector<float>& got, const std::vector<float>& truth) {
  double diff = 0.0, norm = 0.0;
  for (std::size_t v = 0; v < truth.size(); ++v) {
    const double d = static_cast<double>(got[v]) - truth[v];
    diff += d * d;
    norm += static_cast<double>(truth[v]) * truth[v];
  }
  return std::sqrt(diff / norm);
}

// `recon_samples`: S of the point-samples footprint model (unused by frustum).
inline PerspectiveResult reconstruct_perspective(
    const std::string& scene_file, int twin_samples, int recon_samples, recon::Solver solver,
    recon::FootprintModel footprint = recon::FootprintModel::point_samples) {
  scene::SceneOverrides overrides;
  overrides.noise = false;
  overrides.attenuation = false;
  scene::Scene s = scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/" + scene_file, overrides);
  s.simulation.subpixel_samples = twin_samples;
  TempDir dir("hcsl-perspective");
  twin::write_simulated_capture(s, twin::simulate_frames(s), dir.path / "capture", false);
  const Capture capture = read_capture(dir.path / "capture");
  recon::ReconstructOptions options;
  options.solver = solver;
  options.light_transport_samples = recon_samples;
  options.light_transport_footprint = footprint;
  options.attenuation_correction = false;
  options.progress = [](double) {};
  const recon::Reconstruction r = recon::reconstruct_capture(capture, options);
  const auto& truth = s.volume.materials[0].density.values;
  PerspectiveResult out;
  out.error = relative_l2(r.sets.at(0).density.values, truth);
  out.report = r.report.sets.at(0);
  // The orthographic assumption: superpixels binned onto the volume's ny x nz rows.
  const auto& g = capture.geometry;
  const auto n = g.volume_voxels;
  const auto& ps = capture.pattern_sets.at(0);
  Capture ortho = capture;
  ortho.geometry = geometry::capture_geometry_from_rig(
      geometry::aligned_rig(n, g.voxel_size_mm, ps.stripes, g.frame_width_px / n[1], 1e-3));
  const recon::AlignedProblem p = recon::load_calibrated_measurements(ortho, ps.name);
  recon::SolveOptions o;
  const recon::Matrix x = recon::solve_nonneg_l1(recon::measurement_matrix(ps.codes, n[0]), p.y, o);
  scene::DenseGrid grid = recon::to_grid(x, n[0], n[1], n[2]);
  const double to_density =
      1.0 / (s.volume.materials[0].material.scattering_per_mm * g.voxel_size_mm);
  for (float& v : grid.values) v = static_cast<float>(v * to_density);
  out.aligned_error = relative_l2(grid.values, truth);
  return out;
}

}  // namespace hcsl::test
