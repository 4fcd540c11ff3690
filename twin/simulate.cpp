#include "twin/simulate.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "scene/vdb_io.hpp"

namespace hcsl::twin {

namespace fs = std::filesystem;

double dn_per_unit_scattering_depth(const scene::Scene& scene, double exposure_s) {
  const auto& cam = scene.camera;
  double pixel_mm = scene.volume.voxel_size_mm / cam.binning;
  double photons = scene.projector.stripe_irradiance_photons_per_s_mm2 / (4.0 * M_PI) *
                   cam.collection_solid_angle_sr * pixel_mm * pixel_mm * exposure_s;
  return cam.gain_dn_per_electron * cam.quantum_efficiency * photons;
}

std::vector<Image> mean_electrons_images(const scene::Scene& scene, const StripeBasis& basis,
                                         const optics::StripeCodes& codes, double exposure_s,
                                         bool in_dn) {
  const int b = scene.camera.binning;
  double electrons_per_depth = dn_per_unit_scattering_depth(scene, exposure_s) /
                               (in_dn ? 1.0 : scene.camera.gain_dn_per_electron);
  std::vector<std::vector<float>> superpixels;
  basis.render_patterns(codes, electrons_per_depth, superpixels);
  std::vector<Image> images(codes.size());
  tbb::parallel_for(std::size_t{0}, codes.size(), [&](std::size_t m) {
    if (b == 1) {
      images[m].width = basis.width;
      images[m].height = basis.height;
      images[m].data = std::move(superpixels[m]);
      return;
    }
    // Each superpixel's mean spread over its b x b camera pixels.
    Image& image = images[m];
    image = Image(basis.width * b, basis.height * b);
    for (int r = 0; r < image.height; ++r)
      for (int c = 0; c < image.width; ++c)
        image.at(r, c) = superpixels[m][static_cast<std::size_t>(r / b) * basis.width + c / b];
  });
  return images;
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Capture capture_header(const scene::Scene& scene) {
  Capture c;
  auto& g = c.geometry;
  g.volume_voxels = scene.volume.voxels;
  g.voxel_size_mm = scene.volume.voxel_size_mm;
  g.binning = scene.camera.binning;
  g.frame_width_px = scene.volume.voxels[1] * g.binning;
  g.frame_height_px = scene.volume.voxels[2] * g.binning;
  const auto& cam = scene.camera;
  c.camera.noise = cam.noise;
  c.camera.bits = cam.noise ? cam.bits : 32;
  c.camera.gain_dn_per_electron = cam.gain_dn_per_electron;
  c.camera.quantum_efficiency = cam.quantum_efficiency;
  c.camera.dark_offset_dn = cam.noise ? cam.dark_offset_dn : 0.0;
  c.camera.read_noise_electrons = cam.noise ? cam.read_noise_electrons : 0.0;
  c.camera.dark_current_electrons_per_s = cam.noise ? cam.dark_current_electrons_per_s : 0.0;
  for (const auto& spec : scene.projector.pattern_sets) {
    PatternSet set;
    set.name = spec.name;
    set.stripes = scene.projector.stripes;
    set.codes = spec.codes;
    set.exposure_s = spec.exposure_s;
    set.dn_per_unit_scattering_depth = dn_per_unit_scattering_depth(scene, spec.exposure_s);
    for (std::size_t m = 0; m < spec.codes.size(); ++m) {
      char name[128];
      std::snprintf(name, sizeof name, "frames/%s_%04zu.exr", spec.name.c_str(), m);
      c.frames.push_back({name, spec.name, static_cast<int>(m)});
    }
    c.pattern_sets.push_back(std::move(set));
  }
  CaptureGroundTruth truth{"truth.vdb", {}};
  for (const auto& m : scene.volume.materials) truth.grids.push_back(m.material.name);
  c.ground_truth = truth;
  CaptureProvenance prov;
  prov.hcsl_version = kVersion;
  prov.scene_file = scene.file.string();
  prov.scene_fnv1a64 = scene.file_fnv1a64;
  prov.seed = scene.simulation.seed;
  prov.integrator = scene.simulation.integrator;
  prov.attenuation = scene.simulation.attenuation;
  c.provenance = prov;
  return c;
}

}  // namespace

SimulatedFrames simulate_frames(const scene::Scene& scene) {
  SimulatedFrames out;
  out.capture = capture_header(scene);
  auto start = std::chrono::steady_clock::now();
  AlignedOptions options;
  options.attenuation = scene.simulation.attenuation;
  StripeBasis basis = build_stripe_basis(scene.volume, scene.projector.stripes, options);
  out.basis_seconds = seconds_since(start);
  out.basis_nonzeros = basis.nonzeros();

  start = std::chrono::steady_clock::now();
  out.frames.resize(out.capture.frames.size());
  Progress progress("simulating frames", static_cast<std::int64_t>(out.frames.size()));
  std::size_t first = 0;  // frames are listed set by set, pattern by pattern
  for (const auto& set : out.capture.pattern_sets) {
    std::vector<Image> electrons = mean_electrons_images(scene, basis, set.codes, set.exposure_s,
                                                         !scene.camera.noise);
    if (!scene.camera.noise) {
      // Ideal camera: the images are already in DN (K folded into the combination).
      for (std::size_t m = 0; m < electrons.size(); ++m) out.frames[first + m] = std::move(electrons[m]);
      progress.step(static_cast<std::int64_t>(electrons.size()));
    } else {
      // Noise streams are seeded by the frame's index in the capture.
      tbb::parallel_for(std::size_t{0}, electrons.size(), [&](std::size_t m) {
        std::size_t f = first + m;
        out.frames[f] = optics::expose(scene.camera, std::move(electrons[m]), set.exposure_s,
                                       scene.simulation.seed, static_cast<std::uint64_t>(f));
        progress.step();
      });
    }
    first += electrons.size();
  }
  if (scene.camera.noise) {
    const double exposure = scene.projector.pattern_sets.front().exposure_s;
    for (int d = 0; d < scene.simulation.dark_frames; ++d) {
      Image zero(out.capture.geometry.frame_width_px, out.capture.geometry.frame_height_px);
      out.dark_frames.push_back(optics::expose(scene.camera, zero, exposure,
                                               scene.simulation.seed, 1000000000ull + d));
      char name[64];
      std::snprintf(name, sizeof name, "frames/dark_%04d.exr", d);
      out.capture.dark_frames.push_back(name);
    }
  }
  progress.finish();
  out.patterns_seconds = seconds_since(start);
  return out;
}

namespace {

// The camera's view of the truth with every stripe lit and no attenuation: the line integral
// of sigma_s along x (dimensionless scattering depth), one value per superpixel.
Image truth_projection(const scene::Volume& volume) {
  const auto& n = volume.voxels;
  Image mip(n[1], n[2]);
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j) {
      double sum = 0.0;
      for (int i = 0; i < n[0]; ++i)
        for (const auto& m : volume.materials)
          sum += m.density.at(i, j, k) * m.material.scattering_per_mm * volume.voxel_size_mm;
      mip.at(k, j) = static_cast<float>(sum);
    }
  return mip;
}

// Side by side, with a 2-pixel gap, each frame scaled by the common maximum.
Image montage(const std::vector<Image>& frames, std::size_t count) {
  count = std::min(count, frames.size());
  const int gap = 2;
  int w = frames[0].width, h = frames[0].height;
  Image out(static_cast<int>(count) * (w + gap) - gap, h, 0.0f);
  for (std::size_t f = 0; f < count; ++f)
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) out.at(r, static_cast<int>(f) * (w + gap) + c) = frames[f].at(r, c);
  return out;
}

float max_value(const Image& image) {
  float m = 0.0f;
  for (float v : image.data) m = std::max(m, v);
  return m;
}

}  // namespace

void write_simulated_capture(const scene::Scene& scene, const SimulatedFrames& sim,
                             const fs::path& out_dir, bool overwrite) {
  StagedDirectory staged(out_dir, overwrite);
  const fs::path& dir = staged.staging();
  fs::create_directories(dir / "frames");
  Progress progress("writing frames", static_cast<std::int64_t>(sim.frames.size()));
  tbb::parallel_for(std::size_t{0}, sim.frames.size(), [&](std::size_t f) {
    write_exr(dir / sim.capture.frames[f].file, sim.frames[f]);
    progress.step();
  });
  progress.finish();
  for (std::size_t d = 0; d < sim.dark_frames.size(); ++d)
    write_exr(dir / sim.capture.dark_frames[d], sim.dark_frames[d]);
  std::vector<scene::NamedGrid> grids;
  for (const auto& m : scene.volume.materials) grids.push_back({m.material.name, &m.density});
  scene::write_vdb(dir / sim.capture.ground_truth->file, grids, scene.volume.voxel_size_mm);
  Image preview = montage(sim.frames, 4);
  write_png_normalized(dir / "preview.png", preview, 0.0f, std::max(max_value(preview), 1e-30f));
  Image mip = truth_projection(scene.volume);
  write_png_normalized(dir / "truth_projection.png", mip, 0.0f, std::max(max_value(mip), 1e-30f));
  write_capture_json(dir, sim.capture);
  staged.commit();
}

}  // namespace hcsl::twin
