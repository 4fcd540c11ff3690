#include "scene/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

#include "optics/glass.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/projector_design.hpp"

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "scene/rig_file.hpp"
#include "scene/shapes.hpp"
#include "scene/surfaces.hpp"
#include "scene/vdb_io.hpp"

namespace hcsl::scene {

namespace fs = std::filesystem;

double estimate_simulation_bytes(const std::array<int, 3>& voxels, int materials, int stripes,
                                 std::array<int, 2> superpixel_size, int binning, int patterns,
                                 Integrator integrator) {
  double v = static_cast<double>(voxels[0]) * voxels[1] * voxels[2];
  double superpixels = static_cast<double>(superpixel_size[0]) * superpixel_size[1];
  double pixels = superpixels * binning * binning;
  // Density grids (float) + the sparse per-stripe basis at its worst (dense rows: index +
  // weight, 12 B, held twice while it is laid out) + the stripe codes (one byte per stripe and a
  // vector header per pattern) + all frames at once (float superpixels while combining, then the
  // camera's pixels) + one noisy frame per thread in flight. The ray-marcher adds scattering,
  // extinction and light-transmittance floats per voxel; a pixel's rays may meet every stripe.
  const double per_voxel = integrator == Integrator::ray_march ? 12.0 : 0.0;
  const double entries =
      integrator == Integrator::ray_march ? stripes : std::min<double>(stripes, voxels[0]);
  double basis = superpixels * entries * 12.0 * 2.0;
  double codes = static_cast<double>(patterns) * (stripes + 24.0);
  return v * (4.0 * materials + per_voxel) + basis + codes + superpixels * 4.0 * patterns +
         pixels * 4.0 * patterns + pixels * 4.0 * 16.0;
}

namespace {

// "projector": {"design": "../optics/thesis-projector.json", ...} puts the full projector model
// behind the white projector: each set's "band" is compiled to DMD frames and projected; the
// set's stripe irradiance comes from the physics instead of stripe_irradiance_photons_per_s_mm2,
// and materials with a scattering spectrum get the set's effective scattering factor.
// The design's Dove prism angle (nothing without a design or with the prism disabled) and, per
// pattern set, its mean lit-stripe photon spectrum on the model's wavelength grid (empty
// without a design): the weight of every band-effective quantity (materials here, surfaces in
// apply_band_surface_optics).
struct ProjectorBands {
  std::optional<double> dove_angle_deg;
  optics::WavelengthGrid grid;
  std::vector<std::vector<double>> photons;  // per set
};

// The photon-weighted mean of f(lambda) clamped to [0, 1] over a spectrum N(lambda):
// int N f / int N (1 when f is empty or N carries no photons).
double photon_weighted_factor(const optics::WavelengthGrid& grid, const optics::SampledSpectrum& f,
                              const std::vector<double>& spectrum) {
  const double total = optics::integrate(grid, spectrum);
  if (f.empty() || !(total > 0.0)) return 1.0;
  std::vector<double> weighted(spectrum.size());
  for (int k = 0; k < grid.count; ++k)
    weighted[static_cast<std::size_t>(k)] =
        spectrum[static_cast<std::size_t>(k)] * std::clamp(f.at(grid.at(k)), 0.0, 1.0);
  return optics::integrate(grid, weighted) / total;
}

ProjectorBands apply_projector_design(const ConfigNode& node, const fs::path& base, Scene& scene,
                                      const std::vector<ConfigNode>& material_nodes,
                                      const optics::DesignOverrides& design_overrides) {
  ProjectorBands bands;
  auto sets = node.child("pattern_sets").elements();
  if (!node.has("design")) {
    if (!design_overrides.empty())
      node.fail("projector.design." + design_overrides.front().first +
                ": the scene has no projector.design file to change");
    for (const auto& s : sets)
      if (s.has("band"))
        s.fail_key("band",
                   "a spectral band needs the full projector model: set projector.design to a "
                   "projector file (e.g. ../optics/thesis-projector.json)");
    for (std::size_t i = 0; i < material_nodes.size(); ++i)
      if (scene.volume.materials[i].material.spectral_extinction)
        material_nodes[i].fail_key(material_nodes[i].has("absorption_per_mm_spectrum")
                                       ? "absorption_per_mm_spectrum"
                                       : "scattering_per_mm_spectrum",
                                   "spectral extinction needs the full projector model: set "
                                   "projector.design");
    for (std::size_t i = 0; i < material_nodes.size(); ++i)
      if (!scene.volume.materials[i].material.scattering_spectrum.empty())
        material_nodes[i].fail_key(
            material_nodes[i].has("scattering_spectrum") ? "scattering_spectrum"
                                                         : "scattering_spectrum_csv",
            "a spectral material needs the full projector model: set projector.design");
    return bands;
  }
  optics::ProjectorDesign design =
      optics::load_projector_file(base / node.string("design"), design_overrides);
  optics::ProjectorModel model(design, scene.projector.stripes);
  const optics::WavelengthGrid& grid = model.grid();
  bands.grid = grid;
  bool spectral = false, spectral_extinction = false;
  for (const auto& m : scene.volume.materials) {
    spectral =
        spectral || !m.material.scattering_spectrum.empty() || m.material.spectral_extinction;
    spectral_extinction = spectral_extinction || m.material.spectral_extinction;
  }
  for (std::size_t i = 0; i < sets.size(); ++i) {
    optics::SpectralSelection band =
        optics::parse_spectral_selection(sets[i], "band", base.string());
    auto& set = scene.projector.pattern_sets[i];
    // Per stripe: the lit stripe's photon spectrum L(s, lambda) (crosstalk and band edges
    // included), its irradiance relative to the set's mean, and each material's factor.
    const std::vector<std::vector<double>> per_stripe =
        optics::lit_stripe_photon_spectra(model, band);
    std::vector<double> photons(static_cast<std::size_t>(grid.count), 0.0);
    for (const auto& stripe : per_stripe)
      for (int k = 0; k < grid.count; ++k)
        photons[static_cast<std::size_t>(k)] +=
            stripe[static_cast<std::size_t>(k)] / static_cast<double>(per_stripe.size());
    set.stripe_irradiance_photons_per_s_mm2 =
        optics::stripe_photon_irradiance_per_s_mm2(model, photons);
    std::tie(set.band_min_nm, set.band_max_nm) = band.envelope_nm();
    const double mean = optics::integrate(grid, photons);
    set.stripe_irradiance_relative.clear();
    for (const auto& stripe : per_stripe)
      set.stripe_irradiance_relative.push_back(mean > 0.0 ? optics::integrate(grid, stripe) / mean
                                                          : 0.0);
    bands.photons.push_back(photons);
    if (!spectral) continue;
    // A material's factor: its scattering spectrum weighted by the photon spectrum.
    auto factor = [&](const optics::SampledSpectrum& f, const std::vector<double>& spectrum) {
      return photon_weighted_factor(grid, f, spectrum);
    };
    set.stripe_material_factors.clear();
    for (const auto& m : scene.volume.materials) {
      set.material_scattering_factors.push_back(factor(m.material.scattering_spectrum, photons));
      std::vector<double> f;
      for (const auto& stripe : per_stripe)
        f.push_back(factor(m.material.scattering_spectrum, stripe));
      set.stripe_material_factors.push_back(std::move(f));
    }
    // Spectral extinction: each material's band-effective sigma_t, photon-weighted.
    set.material_extinction_per_mm.clear();
    const double total = optics::integrate(grid, photons);
    for (const auto& m : scene.volume.materials) {
      if (!spectral_extinction) break;
      const auto& mat = m.material;
      if (!mat.spectral_extinction || !(total > 0.0)) {
        set.material_extinction_per_mm.push_back(mat.extinction_per_mm());
        continue;
      }
      std::vector<double> weighted(photons.size());
      for (int k = 0; k < grid.count; ++k) {
        const double nm = grid.at(k);
        const double f = mat.scattering_spectrum.empty()
                             ? 1.0
                             : std::clamp(mat.scattering_spectrum.at(nm), 0.0, 1.0);
        const double sa = mat.absorption_per_mm_spectrum.empty()
                              ? mat.absorption_per_mm
                              : mat.absorption_per_mm_spectrum.at(nm);
        weighted[static_cast<std::size_t>(k)] =
            photons[static_cast<std::size_t>(k)] * (mat.scattering_per_mm * f + sa);
      }
      set.material_extinction_per_mm.push_back(optics::integrate(grid, weighted) / total);
    }
  }
  if (design.dove_prism.enabled) bands.dove_angle_deg = design.dove_prism.rotation_deg;
  return bands;
}

// Surfaces under a projector design (scene/surfaces.hpp): per pattern set, a spectral albedo's
// band-effective value (photon-weighted, as the materials') and a named glass's index at the
// band's effective wavelength. Without a design an albedo spectrum is refused naming its key.
void apply_band_surface_optics(const ProjectorBands& bands, Surfaces& surfaces,
                               const std::vector<ConfigNode>& nodes) {
  for (std::size_t i = 0; i < surfaces.list.size(); ++i) {
    SurfaceMaterial& m = surfaces.list[i].material;
    if (bands.photons.empty()) {
      if (!m.albedo_spectrum.empty())
        nodes[i]
            .child("material")
            .fail_key("albedo_spectrum",
                      "an albedo spectrum needs the full projector model (each set sees its band's "
                      "albedo): set projector.design, or give a grey \"albedo\"");
      continue;
    }
    if (!m.albedo_spectrum.empty())
      for (const auto& photons : bands.photons)
        m.albedo_per_set.push_back(photon_weighted_factor(bands.grid, m.albedo_spectrum, photons));
    if (!m.glass.empty()) {
      const optics::Glass& glass = optics::glass_by_name(m.glass);
      for (const auto& photons : bands.photons) {
        const double total = optics::integrate(bands.grid, photons);
        std::vector<double> weighted(photons.size());
        for (int k = 0; k < bands.grid.count; ++k)
          weighted[static_cast<std::size_t>(k)] =
              photons[static_cast<std::size_t>(k)] * bands.grid.at(k);
        // No photons in the band: the d line, as without a design.
        const double nm = total > 0.0 ? optics::integrate(bands.grid, weighted) / total : 587.6;
        m.refractive_index_per_set.push_back(glass.index(nm));
      }
    }
  }
}

// The patterns the projector block asks to generate (sets with "patterns"; sets read from a
// codes file are counted once read), read before any code is generated so that the up-front
// memory refusal covers the codes too (2^20 patterns of 2^16 stripes would be 64 GiB).
int requested_patterns(const ConfigNode& projector) {
  if (!projector.is_object() || !projector.has("pattern_sets")) return 0;
  auto sets = projector.child("pattern_sets");
  if (!sets.is_array()) return 0;  // parse_white_projector names the error
  std::int64_t patterns = 0;
  for (const auto& s : sets.elements())
    if (s.is_object() && !s.has("codes_file") && s.has("patterns"))
      patterns += s.integer_in("patterns", 1, 1 << 20);
  return static_cast<int>(std::min<std::int64_t>(patterns, INT32_MAX));
}

MaterialGrid load_material(const ConfigNode& node, const Volume& volume, const fs::path& base,
                           int supersampling) {
  MaterialGrid m;
  m.material.name = node.string("name");
  if (m.material.name.empty()) node.fail_key("name", "must not be empty");
  // Spectral extinction tables: [[nm, coefficient in 1/mm], ...], coefficients >= 0.
  auto coefficient_table = [&](const char* key) {
    std::vector<double> nm, value;
    for (const auto& e : node.child(key).elements()) {
      auto v = e.as_numbers(2);
      if (!(std::isfinite(v[1]) && v[1] >= 0.0 && v[1] <= 1e9))
        e.fail("expected [wavelength_nm, coefficient per mm] with a coefficient in [0, 1e9]");
      nm.push_back(v[0]);
      value.push_back(v[1]);
    }
    try {
      return optics::make_spectrum(nm, value, key);
    } catch (const ValueError& e) {
      node.fail_key(key, e.what());
    }
  };
  if (node.has("scattering_per_mm_spectrum")) {
    for (const char* other :
         {"scattering_per_mm", "scattering_spectrum", "scattering_spectrum_csv"})
      if (node.has(other))
        node.fail_key(other,
                      "give either scattering_per_mm_spectrum (sigma_s(lambda)) or "
                      "scattering_per_mm with an optional scattering_spectrum, not both");
    optics::SampledSpectrum table = coefficient_table("scattering_per_mm_spectrum");
    const double peak = *std::max_element(table.value.begin(), table.value.end());
    m.material.scattering_per_mm = peak;
    for (double& v : table.value) v = peak > 0.0 ? v / peak : 0.0;
    m.material.scattering_spectrum = table;  // f(lambda) = sigma_s(lambda) / max sigma_s
    m.material.spectral_extinction = true;
  } else {
    m.material.scattering_per_mm = node.number_in("scattering_per_mm", 0.0, 1e9);
  }
  m.material.absorption_per_mm = node.number_in("absorption_per_mm", 0.0, 1e9, 0.0);
  if (node.has("absorption_per_mm_spectrum")) {
    m.material.absorption_per_mm_spectrum = coefficient_table("absorption_per_mm_spectrum");
    m.material.spectral_extinction = true;
  }
  if (!node.has("scattering_per_mm_spectrum") &&
      (node.has("scattering_spectrum") || node.has("scattering_spectrum_csv"))) {
    if (node.has("scattering_spectrum")) {
      std::vector<double> nm, f;
      for (const auto& e : node.child("scattering_spectrum").elements()) {
        auto v = e.as_numbers(2);
        nm.push_back(v[0]);
        f.push_back(v[1]);
      }
      try {
        m.material.scattering_spectrum = optics::make_spectrum(nm, f, "scattering_spectrum");
      } catch (const ValueError& e) {
        node.fail_key("scattering_spectrum", e.what());
      }
    } else {
      m.material.scattering_spectrum =
          optics::read_spectrum_csv(base / node.string("scattering_spectrum_csv"));
    }
    for (double f : m.material.scattering_spectrum.value)
      if (f < 0.0 || f > 1.0)
        node.fail_key(
            node.has("scattering_spectrum") ? "scattering_spectrum" : "scattering_spectrum_csv",
            "factors must lie in [0, 1] (1 = scatters like the grey material)");
  }
  auto density = node.child("density");
  if (!density.is_object()) density.fail("expected an object with \"shapes\" or \"vdb\"");
  bool has_vdb = density.has("vdb"), has_shapes = density.has("shapes");
  if (has_vdb == has_shapes)
    density.fail("expected exactly one of \"shapes\" (procedural) or \"vdb\" (a grid file)");
  if (has_vdb) {
    fs::path file = base / density.string("vdb");
    std::string grid = density.string("grid", m.material.name);
    try {
      m.density = read_vdb_grid(file, grid, volume.voxels, volume.voxel_size_mm);
    } catch (const ValueError& e) {
      density.fail_key("grid", e.what());
    } catch (const IoError& e) {
      density.fail_key("vdb", e.what());
    }
    for (float& v : m.density.values)
      if (!(v >= 0.0f) || !std::isfinite(v))
        density.fail_key("vdb", "grid has a negative or non-finite density");
    return m;
  }
  m.density = DenseGrid(volume.voxels);
  std::array<double, 3> size_mm{volume.voxels[0] * volume.voxel_size_mm,
                                volume.voxels[1] * volume.voxel_size_mm,
                                volume.voxels[2] * volume.voxel_size_mm};
  for (const auto& shape : density.child("shapes").elements()) {
    std::string type = shape.choice("type", {"plane", "box"});
    if (type == "plane")
      add_plane(m.density, volume.voxel_size_mm, parse_plane(shape, size_mm), supersampling);
    else
      add_box(m.density, volume.voxel_size_mm, parse_box(shape), supersampling);
  }
  return m;
}

}  // namespace

Scene load_scene(const fs::path& path, const SceneOverrides& overrides) {
  const std::string document = overrides.document ? overrides.document->dump(2) : "";
  auto root = overrides.document
                  ? ConfigNode::parse(document, path.string() + overrides.document_label)
                  : ConfigNode::load_file(path);
  const std::string text = overrides.document ? document : read_text_file(path);
  Scene scene;
  scene.file = path;
  scene.file_fnv1a64 = hex64(fnv1a64(text));
  auto version = root.integer("version");
  if (version != kSceneFormatVersion)
    root.fail_key("version", "this hcsl reads scene format version " +
                                 std::to_string(kSceneFormatVersion) + ", got " +
                                 std::to_string(version));
  if (root.choice("instrument", {"camera-stack", "single-pixel"}, "camera-stack") != "camera-stack")
    root.fail_key("instrument",
                  "a single-pixel scene is read by twin::load_spc_scene (hcsl simulate handles "
                  "both); this command needs a camera-stack scene");
  scene.name = root.string("name", path.stem().string());
  scene.description = root.string("description", "");

  auto sim = root.optional_child("simulation");
  if (sim) {
    scene.simulation.integrator =
        integrator_from_string(sim->choice("integrator", {"aligned", "ray-march"}, "aligned"));
    scene.simulation.subpixel_samples = static_cast<int>(
        sim->integer_in("subpixel_samples", 1, 64, scene.simulation.subpixel_samples));
    scene.simulation.light_transmittance = light_transmittance_from_string(
        sim->choice("light_transmittance", {"cached-grid", "shadow-ray"}, "cached-grid"));
    scene.simulation.stripe_filter =
        stripe_filter_from_string(sim->choice("stripe_filter", {"point", "box"}, "point"));
    scene.simulation.attenuation = sim->boolean("attenuation", true);
    scene.simulation.seed = static_cast<std::uint64_t>(sim->integer_in("seed", 0, INT64_MAX, 1));
    scene.simulation.dark_frames = static_cast<int>(sim->integer_in("dark_frames", 0, 1000, 1));
    if (auto ms = sim->optional_child("multiple_scattering")) {
      MultipleScatteringOptions m;
      m.paths_per_superpixel = static_cast<int>(
          ms->integer_in("paths_per_superpixel", 1, 1 << 24, m.paths_per_superpixel));
      if (ms->has("max_scattering_order"))
        m.max_scattering_order = static_cast<int>(ms->integer_in("max_scattering_order", 1, 1000));
      m.phase = ms->choice("phase", {"isotropic", "henyey-greenstein"}, m.phase);
      m.anisotropy_g = ms->number_in("anisotropy_g", -0.999, 0.999, 0.0);
      if (m.phase == "isotropic" && ms->has("anisotropy_g"))
        ms->fail_key("anisotropy_g", "applies to the henyey-greenstein phase function only");
      m.free_flight =
          ms->choice("free_flight", {"forced-collision", "delta-tracking"}, m.free_flight);
      m.shadow = ms->choice("shadow", {"voxel-walk", "ratio-tracking"}, m.shadow);
      scene.simulation.multiple_scattering = m;
    }
  }
  if (overrides.attenuation) scene.simulation.attenuation = *overrides.attenuation;
  if (overrides.seed) scene.simulation.seed = *overrides.seed;

  auto vol = root.child("volume");
  auto voxels = vol.child("voxels").as_integers(3);
  for (int a = 0; a < 3; ++a) {
    if (voxels[a] < 1 || voxels[a] > (1 << 16))
      vol.fail_key("voxels", "expected three integers in [1, 65536]");
    scene.volume.voxels[a] = static_cast<int>(voxels[a]);
  }
  scene.volume.voxel_size_mm = vol.number_in("voxel_size_mm", 1e-9, 1e9);
  int supersampling = static_cast<int>(vol.integer_in("supersampling", 1, 16, 4));
  auto materials = vol.child("materials").elements();
  if (materials.empty()) vol.fail_key("materials", "needs at least one material");

  fs::path base = path.parent_path();
  auto projector = root.child("projector");
  // Refuse up front what cannot fit, before allocating anything: once with the patterns the
  // projector block asks for (before the codes are generated), once with the codes read.
  auto refuse_if_too_large = [&](int stripes, int patterns, int binning,
                                 std::array<int, 2> superpixels) {
    double need =
        estimate_simulation_bytes(scene.volume.voxels, static_cast<int>(materials.size()), stripes,
                                  superpixels, binning, patterns, scene.simulation.integrator);
    double have = static_cast<double>(available_memory_bytes());
    if (have > 0 && need > have)
      vol.fail_key("voxels", "a " + std::to_string(voxels[0]) + " x " + std::to_string(voxels[1]) +
                                 " x " + std::to_string(voxels[2]) + " volume with " +
                                 std::to_string(patterns) + " patterns needs about " +
                                 format_bytes(need) + " of memory; this machine has " +
                                 format_bytes(have) + " available");
  };
  const int requested_stripes = projector.is_object() && projector.has("stripes")
                                    ? static_cast<int>(projector.integer_in("stripes", 1, 1 << 16))
                                    : 1;
  const int requested = requested_patterns(projector);
  scene.camera =
      root.has("camera") ? optics::parse_camera(root.child("camera")) : optics::CameraModel{};
  if (overrides.noise) scene.camera.noise = *overrides.noise;
  refuse_if_too_large(requested_stripes, requested, scene.camera.binning,
                      {scene.volume.voxels[1], scene.volume.voxels[2]});
  scene.projector = optics::parse_white_projector(projector, base.string(), scene.simulation.seed);
  // The rig's geometry (a projector design's Dove angle is set below).
  const RigInput rig_input{scene.volume.voxels, scene.volume.voxel_size_mm, scene.projector.stripes,
                           &scene.camera, projector.has("design")};
  scene.rig = parse_rig(root, rig_input);
  int patterns = 0;
  for (const auto& set : scene.projector.pattern_sets)
    patterns += static_cast<int>(set.codes.size());
  refuse_if_too_large(scene.projector.stripes, patterns, scene.camera.binning,
                      {scene.rig.camera.superpixel_columns(), scene.rig.camera.superpixel_rows()});

  for (const auto& m : materials) {
    scene.volume.materials.push_back(load_material(m, scene.volume, base, supersampling));
    for (std::size_t a = 0; a + 1 < scene.volume.materials.size(); ++a)
      if (scene.volume.materials[a].material.name == scene.volume.materials.back().material.name)
        m.fail_key("name", "duplicate material name");
  }
  const ProjectorBands bands = apply_projector_design(root.child("projector"), base, scene,
                                                      materials, overrides.projector_design);
  if (bands.dove_angle_deg) scene.rig.projector.dove_angle_deg = *bands.dove_angle_deg;
  // The path tracer's medium has one sigma_s and one sigma_t per voxel for every band: it
  // refuses spectral materials here, naming the key (twin/simulate.cpp refuses them too).
  if (scene.simulation.multiple_scattering)
    for (std::size_t i = 0; i < materials.size(); ++i) {
      const Material& mat = scene.volume.materials[i].material;
      if (!mat.spectral_extinction && mat.scattering_spectrum.empty()) continue;
      std::string key = "scattering_spectrum_csv";
      for (const char* k :
           {"absorption_per_mm_spectrum", "scattering_per_mm_spectrum", "scattering_spectrum"})
        if (materials[i].has(k)) {
          key = k;
          break;
        }
      materials[i].fail_key(
          key,
          "the path tracer (simulation.multiple_scattering) needs grey "
          "materials: its medium has one sigma_s and one sigma_t per voxel for "
          "every band. Drop simulation.multiple_scattering (the single-scattering "
          "integrators simulate spectral materials and spectral extinction) or "
          "make the material grey");
    }
  scene.aligned_layout = geometry::is_aligned_layout(scene.rig);
  if (scene.simulation.integrator == Integrator::aligned && !scene.aligned_layout) {
    const std::string why =
        std::cos(2.0 * scene.rig.projector.dove_angle_deg * M_PI / 180.0) < 1.0 - 1e-12
            ? "a Dove prism angle (projector.design's dove_prism.rotation_deg or dove_angle_deg) "
              "of " +
                  std::to_string(scene.rig.projector.dove_angle_deg) +
                  " deg turns or reverses the stripes"
            : "the scene places the volume, camera or projector off the aligned layout";
    if (sim)
      sim->fail_key("integrator", "the aligned integrator needs the aligned layout, and " + why +
                                      ": use \"ray-march\"");
    root.fail("the aligned integrator (the default) needs the aligned layout, and " + why +
              ": set simulation.integrator to \"ray-march\"");
  }
  if (auto surfaces = root.optional_child("surfaces")) {
    scene.surfaces = parse_surfaces(*surfaces, base);
    apply_band_surface_optics(bands, scene.surfaces, surfaces->elements());
    if (!scene.surfaces.empty() && scene.simulation.integrator != Integrator::ray_march)
      root.fail_key("surfaces",
                    "surfaces need the ray-march integrator: set "
                    "simulation.integrator to \"ray-march\"");
    const int enclosing = enclosing_surface(scene.surfaces, scene.rig.camera.pose.translation);
    if (enclosing >= 0)
      surfaces->elements()[static_cast<std::size_t>(enclosing)].fail(
          "the surface '" + scene.surfaces.list[static_cast<std::size_t>(enclosing)].name +
          "' encloses the camera (camera.pose.position_mm): the camera would see only its inside; "
          "open a face (\"open_faces\") or move the camera out");
  }
  root.reject_unknown_keys();
  return scene;
}

}  // namespace hcsl::scene
