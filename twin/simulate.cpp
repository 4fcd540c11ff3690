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
#include "geometry/capture_rig.hpp"
#include "scene/vdb_io.hpp"
#include "twin/aligned_integrator.hpp"
#include "twin/ray_march.hpp"

namespace hcsl::twin {

namespace fs = std::filesystem;

namespace {
// A pixel records radiance times its etendue G (geometry/camera.hpp); single scattering with an
// isotropic phase function gives radiance E tau_s / (4 pi) per unit scattering depth tau_s.
// (The aligned rig's orthographic camera has G = (h / b)^2 Omega.)
double dn_per_depth(const scene::Scene& scene, double exposure_s,
                    double irradiance_photons_per_s_mm2) {
  const auto& cam = scene.camera;
  double photons =
      irradiance_photons_per_s_mm2 / (4.0 * M_PI) * scene.rig.camera.etendue_mm2_sr() * exposure_s;
  return cam.gain_dn_per_electron * cam.quantum_efficiency * photons;
}
}  // namespace

double dn_per_unit_scattering_depth(const scene::Scene& scene, double exposure_s) {
  return dn_per_depth(scene, exposure_s, scene.projector.stripe_irradiance_photons_per_s_mm2);
}

double dn_per_unit_scattering_depth(const scene::Scene& scene, const optics::PatternSetSpec& set) {
  const double e = set.stripe_irradiance_photons_per_s_mm2 > 0.0
                       ? set.stripe_irradiance_photons_per_s_mm2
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

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The capture's own spectral calibration (core/capture.hpp MaterialResponse): written for a
// spectral scene only (a material with a spectrum), whose sets see the materials differently.
std::vector<MaterialResponse> material_responses(const scene::Scene& scene,
                                                 const optics::PatternSetSpec& spec) {
  std::vector<MaterialResponse> out;
  const auto& materials = scene.volume.materials;
  if (spec.material_scattering_factors.size() != materials.size()) return out;
  for (std::size_t m = 0; m < materials.size(); ++m) {
    const auto& mat = materials[m].material;
    const double extinction = m < spec.material_extinction_per_mm.size()
                                  ? spec.material_extinction_per_mm[m]
                                  : mat.extinction_per_mm();
    out.push_back(
        {mat.name, mat.scattering_per_mm * spec.material_scattering_factors[m], extinction});
  }
  return out;
}

Capture capture_header(const scene::Scene& scene) {
  Capture c;
  auto& g = c.geometry;
  g.volume_voxels = scene.volume.voxels;
  g.voxel_size_mm = scene.volume.voxel_size_mm;
  g.binning = scene.camera.binning;
  g.frame_width_px = scene.volume.voxels[1] * g.binning;
  g.frame_height_px = scene.volume.voxels[2] * g.binning;
  // Version 2 (calibrated geometry) off the aligned layout, and whenever the projector model
  // gives per-stripe spectra.
  bool per_stripe = false;
  for (const auto& spec : scene.projector.pattern_sets)
    per_stripe = per_stripe || !spec.stripe_irradiance_relative.empty();
  if (!scene.aligned_layout || per_stripe) g = geometry::capture_geometry_from_rig(scene.rig);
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
    set.stripe_irradiance_relative = spec.stripe_irradiance_relative;
    set.stripe_scattering_factors = spec.stripe_material_factors;
    set.material_responses = material_responses(scene, spec);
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
  prov.integrator = scene.simulation.multiple_scattering
                        ? "path-tracer"
                        : scene::to_string(scene.simulation.integrator);
  prov.attenuation = scene.simulation.attenuation;
  if (!scene.simulation.multiple_scattering &&
      scene.simulation.integrator == scene::Integrator::ray_march && !scene.surfaces.empty())
    prov.stripe_filter = scene::to_string(scene.simulation.stripe_filter);
  c.provenance = prov;
  return c;
}

bool has_spectral_materials(const scene::Scene& scene) {
  for (const auto& m : scene.volume.materials)
    if (!m.material.scattering_spectrum.empty()) return true;
  return false;
}

bool has_albedo_spectra(const scene::Scene& scene) {
  for (const auto& s : scene.surfaces.list)
    if (!s.material.albedo_per_set.empty()) return true;
  return false;
}

// The surfaces' reflected light in a basis of its own (no scattering, every material at 0), the
// material bases without it: for spectral materials (the surfaces get no material factor), and
// for spectral albedos (the surfaces' basis is built per set, the medium's once).
bool has_surface_basis(const scene::Scene& scene) {
  return !scene.surfaces.empty() && (has_spectral_materials(scene) || has_albedo_spectra(scene));
}

// Per basis, the scattering scale per material: one grey basis (empty: every material at 1),
// or with spectral materials one basis per material (1 for it, 0 for the others), then the
// surfaces' basis (every material at 0) when there is one.
std::vector<std::vector<double>> basis_scattering_scales(const scene::Scene& scene) {
  const auto& materials = scene.volume.materials;
  const bool spectral = has_spectral_materials(scene);
  std::vector<std::vector<double>> scales;
  if (!spectral) scales.emplace_back();
  for (std::size_t m = 0; spectral && m < materials.size(); ++m) {
    scales.emplace_back(materials.size(), 0.0);
    scales.back()[m] = 1.0;
  }
  if (has_surface_basis(scene)) scales.emplace_back(materials.size(), 0.0);
  return scales;
}

// Whether every basis is built per pattern set: light decays per band (spectral extinction)
// or a glass wall's index follows the band. Else only the surfaces' basis may be (spectral
// albedo, basis_passes).
bool bases_per_set(const scene::Scene& scene) {
  return has_spectral_extinction(scene) || scene::has_per_set_glass(scene.surfaces);
}

// The passes over the volume: basis b (into basis_scattering_scales) for set j only, or for
// every set (set_only = -1).
struct Pass {
  std::size_t basis;
  int set_only;
};

std::vector<Pass> basis_passes(const scene::Scene& scene, std::size_t bases) {
  const bool all = bases_per_set(scene);
  const bool surface = has_surface_basis(scene) && has_albedo_spectra(scene);
  std::vector<Pass> passes;
  for (std::size_t b = 0; b < bases; ++b)
    if (all || (surface && b + 1 == bases))
      for (std::size_t j = 0; j < scene.projector.pattern_sets.size(); ++j)
        passes.push_back({b, static_cast<int>(j)});
    else
      passes.push_back({b, -1});
  return passes;
}

// One basis: scattering_scale per material, for pattern set `set_only` (its band-effective
// extinction per material with spectral extinction, its surfaces' band-effective albedo and
// index) or for every set (-1: grey extinction, the surfaces as parsed).
StripeBasis build_basis(const scene::Scene& scene, const std::vector<double>& scattering_scale,
                        bool surface_radiance, int set_only, RayMarchStats* totals) {
  const std::vector<double> no_extinction;
  const std::vector<double>& extinction_per_mm =
      set_only >= 0 ? scene.projector.pattern_sets[static_cast<std::size_t>(set_only)]
                          .material_extinction_per_mm
                    : no_extinction;
  if (scene.simulation.integrator == scene::Integrator::aligned) {
    AlignedOptions aligned{scene.simulation.attenuation, scattering_scale};
    aligned.extinction_per_mm = extinction_per_mm;
    return build_aligned_basis(scene.volume, scene.projector.stripes, aligned);
  }
  const scene::Surfaces set_surfaces =
      set_only >= 0 && scene::has_per_set_optics(scene.surfaces)
          ? scene::surfaces_for_set(scene.surfaces, static_cast<std::size_t>(set_only))
          : scene::Surfaces{};
  RayMarchOptions options;
  options.attenuation = scene.simulation.attenuation;
  options.subpixel_samples = scene.simulation.subpixel_samples;
  options.light = scene.simulation.light_transmittance;
  options.stripe_filter = scene.simulation.stripe_filter;
  options.scattering_scale = scattering_scale;
  options.extinction_per_mm = extinction_per_mm;
  options.surfaces = set_surfaces.empty() ? &scene.surfaces : &set_surfaces;
  options.surface_radiance = surface_radiance;
  RayMarchStats stats;
  StripeBasis basis = build_ray_march_basis(scene.volume, scene.rig, options, &stats);
  totals->camera_rays += stats.camera_rays;
  totals->voxel_steps += stats.voxel_steps;
  totals->shadow_rays += stats.shadow_rays;
  totals->shadow_steps += stats.shadow_steps;
  totals->surface_queries += stats.surface_queries;
  return basis;
}

}  // namespace

std::vector<StripeBasis> stripe_bases(const scene::Scene& scene) {
  std::vector<StripeBasis> bases;
  RayMarchStats stats;
  const std::vector<std::vector<double>> scales = basis_scattering_scales(scene);
  const bool surface_basis = has_surface_basis(scene);
  for (const Pass& pass : basis_passes(scene, scales.size()))
    bases.push_back(build_basis(scene, scales[pass.basis],
                                !surface_basis || pass.basis + 1 == scales.size(), pass.set_only,
                                &stats));
  return bases;
}

SimulatedFrames simulate_frames(const scene::Scene& scene) {
  SimulateExtras extras;
  // The scene file's "simulation.multiple_scattering": the path tracer with the scene's seed.
  if (const auto& m = scene.simulation.multiple_scattering) {
    PathTracerOptions p;
    p.samples_per_superpixel = m->paths_per_superpixel;
    p.max_scattering_order = m->max_scattering_order;
    p.phase = phase_function_from_string(m->phase);
    p.anisotropy_g = m->anisotropy_g;
    p.free_flight = free_flight_from_string(m->free_flight);
    p.shadow = shadow_transmittance_from_string(m->shadow);
    p.seed = scene.simulation.seed;
    extras.multiple_scattering = p;
  }
  return simulate_frames(scene, extras);
}

SimulatedFrames simulate_frames(const scene::Scene& scene, const SimulateExtras& extras) {
  SimulatedFrames out;
  out.capture = capture_header(scene);
  if (extras.multiple_scattering && out.capture.provenance)
    out.capture.provenance->integrator = "path-tracer";  // also when set up by hand
  const bool noise = scene.camera.noise;
  // Every pattern of every set in one pass over the volume; each pattern carries its set's
  // scale (electrons, or DN for the ideal camera, per unit scattering depth).
  optics::StripeCodes codes;
  std::vector<double> scale;
  std::vector<double> exposure;
  for (const auto& set : out.capture.pattern_sets)
    for (const auto& code : set.codes) {
      codes.push_back(code);
      scale.push_back(set.dn_per_unit_scattering_depth /
                      (noise ? scene.camera.gain_dn_per_electron : 1.0));
      exposure.push_back(set.exposure_s);
    }
  auto start = std::chrono::steady_clock::now();
  // The pattern-independent part once per basis, then every pattern in one pass over it. A
  // grey scene has one basis (all materials); with spectral materials each material gets its
  // own, and a pattern weights each stripe by its code, its relative irradiance and the
  // material's factor for that stripe and band (linearity of single scattering in sigma_s).
  const std::vector<std::vector<double>> basis_scales = basis_scattering_scales(scene);
  const bool spectral = !basis_scales[0].empty();
  const bool surface_basis = has_surface_basis(scene);
  // The path tracer's medium has one sigma_s and sigma_t per voxel for every band.
  if (has_spectral_extinction(scene) && extras.multiple_scattering)
    throw ValueError(scene.file.string() +
                     ": multiple scattering (the path tracer) needs grey extinction: this scene "
                     "has spectral extinction (absorption_per_mm_spectrum or "
                     "scattering_per_mm_spectrum); the aligned and ray-march integrators "
                     "simulate it");
  if (spectral && extras.multiple_scattering)
    throw ValueError(scene.file.string() +
                     ": multiple scattering (the path tracer) needs grey materials: this scene "
                     "has a spectral material (scattering_spectrum)");
  // Spectral extinction (a set with band-effective extinction coefficients): light decays per
  // band, so every set gets its own bases (likewise a glass index that follows the band, and
  // the surfaces' basis for spectral albedos). Otherwise one pass serves every set. The path
  // tracer renders medium and surfaces together (light bounces between them): one basis, or
  // one per set when the surfaces' albedo or index follows the band.
  std::vector<Pass> passes = basis_passes(scene, basis_scales.size());
  if (extras.multiple_scattering) {
    passes = {{0, -1}};
    if (scene::has_per_set_optics(scene.surfaces)) {
      passes.clear();
      for (std::size_t j = 0; j < scene.projector.pattern_sets.size(); ++j)
        passes.push_back({0, static_cast<int>(j)});
    }
  }
  std::vector<std::vector<float>> superpixels;
  for (std::size_t pass = 0; pass < passes.size(); ++pass) {
    const std::size_t b = passes[pass].basis;
    const int set_only = passes[pass].set_only;
    auto basis_start = std::chrono::steady_clock::now();
    StripeBasis basis;
    if (extras.multiple_scattering) {
      PathTracerOptions traced_options = *extras.multiple_scattering;
      const scene::Surfaces set_surfaces =
          set_only >= 0
              ? scene::surfaces_for_set(scene.surfaces, static_cast<std::size_t>(set_only))
              : scene::Surfaces{};
      traced_options.surfaces = set_only >= 0 ? &set_surfaces : &scene.surfaces;
      PathTracedBasis traced = build_path_traced_basis(scene.volume, scene.rig, traced_options);
      out.path_tracer += traced.stats;  // summed over the passes
      basis = std::move(traced.basis);
    } else {
      basis = build_basis(scene, basis_scales[b], !surface_basis || b + 1 == basis_scales.size(),
                          set_only, &out.ray_march);
    }
    out.basis_seconds += seconds_since(basis_start);
    out.basis_nonzeros = std::max(out.basis_nonzeros, basis.nonzeros());
    out.width = basis.width;
    out.height = basis.height;
    std::vector<std::vector<float>> weights;
    for (std::size_t j = 0; j < scene.projector.pattern_sets.size(); ++j) {
      const auto& set = scene.projector.pattern_sets[j];
      const bool in_pass = set_only < 0 || set_only == static_cast<int>(j);
      for (const auto& code : set.codes) {
        std::vector<float> w(code.size());
        for (std::size_t s = 0; s < code.size(); ++s) {
          double f = in_pass ? code[s] : 0.0;
          if (!set.stripe_irradiance_relative.empty()) f *= set.stripe_irradiance_relative[s];
          if (spectral && !(surface_basis && b + 1 == basis_scales.size()))
            f *= !set.stripe_material_factors.empty()       ? set.stripe_material_factors[b][s]
                 : !set.material_scattering_factors.empty() ? set.material_scattering_factors[b]
                                                            : 1.0;
          w[s] = static_cast<float>(f);
        }
        weights.push_back(std::move(w));
      }
    }
    if (extras.double_accumulation) {
      if (pass == 0) superpixels.assign(weights.size(), std::vector<float>(basis.pixels(), 0.0f));
      tbb::parallel_for(std::size_t{0}, weights.size(), [&](std::size_t m) {
        std::vector<double> w(weights[m].begin(), weights[m].end()), image;
        basis.render(w, image);
        for (std::size_t p = 0; p < image.size(); ++p)
          superpixels[m][p] = static_cast<float>(superpixels[m][p] + scale[m] * image[p]);
      });
    } else {
      basis.render_weighted(weights, scale, superpixels, pass > 0);
    }
  }
  out.frames = to_frames(superpixels, out.width, out.height, scene.camera.binning);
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
        Image zero(scene.rig.camera.width_px, scene.rig.camera.height_px);
        out.dark_frames.push_back(optics::expose(scene.camera, std::move(zero), set.exposure_s,
                                                 scene.simulation.seed, dark_id++));
        char name[128];
        std::snprintf(name, sizeof name, "dark/%s_%04d.exr", set.name.c_str(), d);
        set.dark_frames.push_back(name);
        out.dark_frame_files.push_back(name);
      }
  }
  out.camera_seconds = seconds_since(start);
  return out;
}

namespace {}  // namespace

bool has_spectral_extinction(const scene::Scene& scene) {
  for (const auto& set : scene.projector.pattern_sets)
    if (!set.material_extinction_per_mm.empty()) return true;
  return false;
}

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

namespace {

// The same for any rig: the ray-marched image with every stripe lit, no attenuation, in
// scattering depth times the projector's relative irradiance, one value per superpixel. A
// preview (an 8-bit PNG): one ray per superpixel, not the simulation's S x S.
Image all_lit_projection(const scene::Scene& scene) {
  RayMarchOptions options;
  options.attenuation = false;
  options.subpixel_samples = 1;
  const StripeBasis basis = build_ray_march_basis(scene.volume, scene.rig, options);
  Image image(basis.width, basis.height);
  for (std::size_t p = 0; p < basis.pixels(); ++p) {
    double sum = 0.0;
    for (std::uint32_t e = basis.row_start[p]; e < basis.row_start[p + 1]; ++e)
      sum += basis.weight[e];
    image.data[p] = static_cast<float>(sum);
  }
  return image;
}

// Side by side, with a 2-pixel gap, each frame scaled by the common maximum.
Image montage(const std::vector<Image>& frames, std::size_t count) {
  count = std::min(count, frames.size());
  const int gap = 2;
  int w = frames[0].width, h = frames[0].height;
  Image out(static_cast<int>(count) * (w + gap) - gap, h, 0.0f);
  for (std::size_t f = 0; f < count; ++f)
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        out.at(r, static_cast<int>(f) * (w + gap) + c) = frames[f].at(r, c);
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
  Image mip = scene.aligned_layout ? truth_projection(scene.volume) : all_lit_projection(scene);
  write_png_normalized(dir / "truth_projection.png", mip, 0.0f, std::max(max_value(mip), 1e-30f));
  write_capture_json(dir, sim.capture);
  staged.commit();
}

}  // namespace hcsl::twin
