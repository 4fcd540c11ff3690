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

namespace {
double dn_per_depth(const scene::Scene& scene, double exposure_s, double irradiance_photons_per_s_mm2) {
  const auto& cam = scene.camera;
  double pixel_mm = scene.volume.voxel_size_mm / cam.binning;
  double photons = irradiance_photons_per_s_mm2 / (4.0 * M_PI) * cam.collection_solid_angle_sr *
                   pixel_mm * pixel_mm * exposure_s;
  return cam.gain_dn_per_electron * cam.quantum_efficiency * photons;
}
}  // namespace

double dn_per_unit_scattering_depth(const scene::Scene& scene, double exposure_s) {
  return dn_per_depth(scene, exposure_s, scene.projector.stripe_irradiance_photons_per_s_mm2);
}

double dn_per_unit_scattering_depth(const scene::Scene& scene, const optics::PatternSetSpec& set) {
  const double e = set.stripe_irradiance_photons_per_s_mm2 > 0.0 ? set.stripe_irradiance_photons_per_s_mm2
                                                                 : scene.projector.stripe_irradiance_photons_per_s_mm2;
  return dn_per_depth(scene, set.exposure_s, e);
}

namespace {

// Superpixel images (row-major, width x height) to camera frames: each superpixel's value over
// its b x b pixels.
std::vector<Image> to_frames(std::vector<std::vector<float>>& superpixels, int width, int height,
                             int b) {
  std::vector<Image> images(superpixels.size());
  tbb::parallel_for(std::size_t{0}, superpixels.size(), [&](std::size_t m) {
    Image& image = images[m];
    if (b == 1) {
      image.width = width;
      image.height = height;
      image.data = std::move(superpixels[m]);
      return;
    }
    image = Image(width * b, height * b);
    for (int r = 0; r < image.height; ++r)
      for (int c = 0; c < image.width; ++c)
        image.at(r, c) = superpixels[m][static_cast<std::size_t>(r / b) * width + c / b];
    std::vector<float>().swap(superpixels[m]);
  });
  return images;
}

}  // namespace

std::vector<Image> mean_electrons_images(const scene::Scene& scene, const StripeBasis& basis,
                                         const optics::StripeCodes& codes, double exposure_s,
                                         bool in_dn) {
  double electrons_per_depth = dn_per_unit_scattering_depth(scene, exposure_s) /
                               (in_dn ? 1.0 : scene.camera.gain_dn_per_electron);
  std::vector<std::vector<float>> superpixels;
  basis.render_patterns(codes, electrons_per_depth, superpixels);
  return to_frames(superpixels, basis.width, basis.height, scene.camera.binning);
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
  c.camera.full_well_electrons = cam.noise ? cam.full_well_electrons : 0.0;
  for (const auto& spec : scene.projector.pattern_sets) {
    PatternSet set;
    set.name = spec.name;
    set.stripes = scene.projector.stripes;
    set.codes = spec.codes;
    set.exposure_s = spec.exposure_s;
    set.band_min_nm = spec.band_min_nm;
    set.band_max_nm = spec.band_max_nm;
    set.scattering_factors = spec.material_scattering_factors;
    set.dn_per_unit_scattering_depth = dn_per_unit_scattering_depth(scene, spec);
    for (std::size_t m = 0; m < spec.codes.size(); ++m) {
      char name[128];
      std::snprintf(name, sizeof name, "frames/%s_%04zu.exr", spec.name.c_str(), m);
      c.frames.push_back({name, spec.name, static_cast<int>(m)});
    }
    c.pattern_sets.push_back(std::move(set));
  }
  CaptureGroundTruth truth;
  truth.file = "truth.vdb";
  for (const auto& m : scene.volume.materials) {
    truth.grids.push_back(m.material.name);
    truth.scattering_per_mm.push_back(m.material.scattering_per_mm);
    truth.absorption_per_mm.push_back(m.material.absorption_per_mm);
  }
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
  const bool noise = scene.camera.noise;
  // Every pattern of every set in one pass over the volume; each pattern carries its set's
  // scale (electrons, or DN for the ideal camera, per unit scattering depth).
  optics::StripeCodes codes;
  std::vector<double> scale;
  std::vector<double> exposure;
  for (const auto& set : out.capture.pattern_sets)
    for (const auto& code : set.codes) {
      codes.push_back(code);
      scale.push_back(set.dn_per_unit_scattering_depth / (noise ? scene.camera.gain_dn_per_electron : 1.0));
      exposure.push_back(set.exposure_s);
    }
  auto start = std::chrono::steady_clock::now();
  // The pattern-independent part once, then all patterns in one pass over the basis. Sets that
  // see spectral materials differently (their bands) get a basis each.
  std::vector<std::vector<float>> superpixels;
  std::vector<std::vector<double>> factors;  // distinct per-material factor vectors
  std::vector<std::size_t> set_basis;        // per set, its index in factors
  for (const auto& spec : scene.projector.pattern_sets) {
    auto it = std::find(factors.begin(), factors.end(), spec.material_scattering_factors);
    set_basis.push_back(static_cast<std::size_t>(it - factors.begin()));
    if (it == factors.end()) factors.push_back(spec.material_scattering_factors);
  }
  for (std::size_t b = 0; b < factors.size(); ++b) {
    AlignedOptions options{scene.simulation.attenuation, factors[b]};
    auto basis_start = std::chrono::steady_clock::now();
    StripeBasis basis = build_stripe_basis(scene.volume, scene.projector.stripes, options);
    out.basis_seconds += seconds_since(basis_start);
    out.basis_nonzeros = std::max(out.basis_nonzeros, basis.nonzeros());
    if (factors.size() == 1) {
      basis.render_patterns(codes, scale, superpixels);
      break;
    }
    // Only this basis' sets: render their patterns and put them in capture order.
    optics::StripeCodes sub_codes;
    std::vector<double> sub_scale;
    std::vector<std::size_t> where;
    std::size_t f = 0;
    for (std::size_t s = 0; s < scene.projector.pattern_sets.size(); ++s)
      for (std::size_t m = 0; m < scene.projector.pattern_sets[s].codes.size(); ++m, ++f)
        if (set_basis[s] == b) {
          sub_codes.push_back(codes[f]);
          sub_scale.push_back(scale[f]);
          where.push_back(f);
        }
    std::vector<std::vector<float>> sub;
    basis.render_patterns(sub_codes, sub_scale, sub);
    superpixels.resize(codes.size());
    for (std::size_t i = 0; i < where.size(); ++i) superpixels[where[i]] = std::move(sub[i]);
  }
  out.frames = to_frames(superpixels, scene.volume.voxels[1], scene.volume.voxels[2],
                         scene.camera.binning);
  out.integrator_seconds = seconds_since(start);
  out.patterns_seconds = out.integrator_seconds - out.basis_seconds;

  start = std::chrono::steady_clock::now();
  if (noise) {
    Progress progress("camera noise", static_cast<std::int64_t>(out.frames.size()));
    // Noise streams are seeded by the frame's index in the capture (frames are listed set by
    // set, pattern by pattern, as codes above).
    tbb::parallel_for(std::size_t{0}, out.frames.size(), [&](std::size_t f) {
      out.frames[f] = optics::expose(scene.camera, std::move(out.frames[f]), exposure[f],
                                     scene.simulation.seed, static_cast<std::uint64_t>(f));
      progress.step();
    });
    // Dark frames at each set's exposure.
    std::uint64_t dark_id = 1000000000ull;
    for (auto& set : out.capture.pattern_sets)
      for (int d = 0; d < scene.simulation.dark_frames; ++d) {
        Image zero(out.capture.geometry.frame_width_px, out.capture.geometry.frame_height_px);
        out.dark_frames.push_back(
            optics::expose(scene.camera, std::move(zero), set.exposure_s, scene.simulation.seed,
                           dark_id++));
        char name[128];
        std::snprintf(name, sizeof name, "dark/%s_%04d.exr", set.name.c_str(), d);
        set.dark_frames.push_back(name);
        out.dark_frame_files.push_back(name);
      }
  }
  out.camera_seconds = seconds_since(start);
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
  if (!sim.dark_frames.empty()) fs::create_directories(dir / "dark");
  Progress progress("writing frames", static_cast<std::int64_t>(sim.frames.size()));
  tbb::parallel_for(std::size_t{0}, sim.frames.size(), [&](std::size_t f) {
    write_exr(dir / sim.capture.frames[f].file, sim.frames[f]);
    progress.step();
  });
  progress.finish();
  for (std::size_t d = 0; d < sim.dark_frames.size(); ++d)
    write_exr(dir / sim.dark_frame_files[d], sim.dark_frames[d]);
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
