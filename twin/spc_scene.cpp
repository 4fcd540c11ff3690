#include "twin/spc_scene.hpp"

#include "twin/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "scene/scene_file.hpp"
#include "vehicles/dataset_options.hpp"
#include "vehicles/samples.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace fs = std::filesystem;

namespace hcsl::twin {

std::string_view to_string(SpcImageSource source) {
  switch (source) {
    case SpcImageSource::kPng:
      return "png";
    case SpcImageSource::kVehicleChip:
      return "vehicle-chip";
    case SpcImageSource::kVolumeProjection:
      return "volume-projection";
  }
  return "?";
}

std::string_view to_string(SpcPatternSource source) {
  return source == SpcPatternSource::kWalshHadamard ? "walsh-hadamard" : "matrix";
}

std::string_view to_string(DmdLayout layout) {
  return layout == DmdLayout::kSquare ? "square" : "diamond";
}

DmdLayout dmd_layout_from_string(std::string_view text) {
  if (text == "square") return DmdLayout::kSquare;
  if (text == "diamond") return DmdLayout::kDiamond;
  throw ValueError("unknown DMD layout '" + std::string(text) + "' (expected square or diamond)");
}

double SpcScene::throughput() const {
  const optics::Dmd& d = dmd.dmd;
  return d.window_transmission * d.window_transmission * d.mirror_reflectivity *
         d.diffraction_efficiency * collection.lens_transmission * collection.collected_fraction;
}

namespace {

std::vector<std::string> vehicle_class_names() {
  std::vector<std::string> names;
  for (int i = 0; i < vehicles::kVehicleClassCount; ++i)
    names.emplace_back(vehicles::class_name(vehicles::vehicle_class(i)));
  return names;
}

SpcImageSpec parse_image(const ConfigNode& node, const fs::path& base) {
  SpcImageSpec s;
  const std::string source = node.choice("source", {"png", "vehicle-chip", "volume-projection"});
  if (source == "png" || source == "volume-projection") {
    s.source = source == "png" ? SpcImageSource::kPng : SpcImageSource::kVolumeProjection;
    const std::string key = source == "png" ? "file" : "scene";
    s.file = base / node.string(key);
    std::error_code ec;
    if (!fs::is_regular_file(s.file, ec))
      node.fail_key(key, (source == "png" ? "image file '" : "scene file '") + s.file.string() +
                             "' does not exist");
  } else {
    s.source = SpcImageSource::kVehicleChip;
    const auto names = vehicle_class_names();
    const std::string cls = node.choice("class", names);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == cls) s.vehicle_class = static_cast<int>(i);
    s.index = static_cast<int>(node.integer_in("index", 0, 1000000, 0));
    s.seed = static_cast<std::uint64_t>(node.integer_in("seed", 0, INT64_MAX, 1));
    s.size_px = static_cast<int>(node.integer_in("size_px", 8, 1024, 64));
    if ((s.size_px & (s.size_px - 1)) != 0)
      node.fail_key("size_px", fmt::format("expected a power of two, got {}", s.size_px));
  }
  s.photons_per_pixel = node.number_in("photons_per_pixel", 0.0, 1e15, s.photons_per_pixel);
  return s;
}

SpcPatternSpec parse_patterns(const ConfigNode& node, const fs::path& base) {
  SpcPatternSpec p;
  const std::string source = node.choice("source", {"walsh-hadamard", "matrix"});
  p.width_px = static_cast<int>(node.integer_in("width_px", 1, 4096, 0));
  p.height_px = static_cast<int>(node.integer_in("height_px", 1, 4096, 0));
  p.complementary = node.boolean("complementary", false);
  if (source == "walsh-hadamard") {
    p.source = SpcPatternSource::kWalshHadamard;
    p.seed = static_cast<std::uint64_t>(node.integer_in("seed", 0, INT64_MAX, 1));
    p.exclude_dc = node.boolean("exclude_dc", false);
    const bool has_m = node.has("measurements"), has_f = node.has("fraction");
    if (has_m == has_f)
      node.fail_key(has_m ? "fraction" : "measurements",
                    "give exactly one of measurements (M) and fraction (M/N)");
    if (has_m) p.measurements = node.integer_in("measurements", 1, INT64_MAX);
    if (has_f) {
      p.fraction = node.number("fraction");
      if (!(p.fraction > 0.0 && p.fraction <= 1.0))
        node.fail_key("fraction", fmt::format("expected 0 < M/N <= 1, got {:g}", p.fraction));
    }
  } else {
    p.source = SpcPatternSource::kMatrix;
    p.file = base / node.string("file");
    std::error_code ec;
    if (!fs::is_regular_file(p.file, ec))
      node.fail_key("file", "pattern matrix '" + p.file.string() + "' does not exist");
  }
  return p;
}

SpcDmdSpec parse_dmd(const ConfigNode& node) {
  SpcDmdSpec d;
  d.layout = dmd_layout_from_string(node.choice("layout", {"square", "diamond"}, "diamond"));
  d.lines_per_pixel = static_cast<int>(node.integer_in("lines_per_pixel", 2, 64, 4));
  optics::Dmd& m = d.dmd;
  m.pitch_um = node.number_in("pitch_um", 0.1, 1000.0, m.pitch_um);
  m.fill_factor = node.number_in("fill_factor", 0.01, 1.0, m.fill_factor);
  m.window_transmission = node.number_in("window_transmission", 0.0, 1.0, m.window_transmission);
  m.mirror_reflectivity = node.number_in("mirror_reflectivity", 0.0, 1.0, m.mirror_reflectivity);
  m.diffraction_efficiency =
      node.number_in("diffraction_efficiency", 0.0, 1.0, m.diffraction_efficiency);
  return d;
}

nn::DetectorModel parse_detector(const ConfigNode& node, std::uint64_t& seed, int& dark) {
  nn::DetectorModel m;
  m.noise =
      nn::detector_noise_from_string(node.choice("noise", {"none", "physical", "snr"}, "physical"));
  m.quantum_efficiency = node.number_in("quantum_efficiency", 1e-6, 1.0, m.quantum_efficiency);
  m.gain_dn_per_electron =
      node.number_in("gain_dn_per_electron", 1e-12, 1e6, m.gain_dn_per_electron);
  m.offset_dn = node.number_in("offset_dn", 0.0, 1e12, m.offset_dn);
  m.read_noise_electrons =
      node.number_in("read_noise_electrons", 0.0, 1e12, m.read_noise_electrons);
  m.full_well_electrons = node.number_in("full_well_electrons", 0.0, 1e15, m.full_well_electrons);
  m.bits = static_cast<int>(node.integer_in("bits", 0, 32, m.bits));
  m.snr_db = node.number_in("snr_db", -100.0, 300.0, m.snr_db);
  seed = static_cast<std::uint64_t>(node.integer_in("seed", 0, INT64_MAX, seed));
  dark = static_cast<int>(node.integer_in("dark_readings", 0, 100000, dark));
  return m;
}

}  // namespace

SpcScene load_spc_scene(const fs::path& path, const SpcSceneOverrides& overrides,
                        bool require_image) {
  ConfigNode root = ConfigNode::load_file(path);
  if (!root.is_object()) root.fail("a scene file holds a JSON object");
  SpcScene s;
  s.file = path;
  s.file_fnv1a64 = hex64(fnv1a64(read_text_file(path)));
  const std::int64_t version = root.integer("version");
  if (version != 1)
    root.fail_key("version",
                  fmt::format("this hcsl reads scene format version 1, got {}", version));
  if (root.choice("instrument", {"camera-stack", "single-pixel"}) != "single-pixel")
    root.fail_key("instrument", "expected \"single-pixel\" for a single-pixel-camera scene");
  s.name = root.string("name", path.stem().string());
  s.description = root.string("description", "");
  const fs::path base = path.parent_path();
  if (auto image = root.optional_child("image"))
    s.image = parse_image(*image, base);
  else if (require_image)
    root.fail_key("image", "a single-pixel scene needs an image block (png or vehicle-chip)");
  s.patterns = parse_patterns(root.child("patterns"), base);
  if (auto dmd = root.optional_child("dmd")) s.dmd = parse_dmd(*dmd);
  if (auto c = root.optional_child("collection")) {
    s.collection.lens_transmission = c->number_in("lens_transmission", 0.0, 1.0, 0.9);
    s.collection.collected_fraction = c->number_in("collected_fraction", 0.0, 1.0, 1.0);
  }
  if (auto d = root.optional_child("detector"))
    s.detector = parse_detector(*d, s.seed, s.dark_readings);
  root.reject_unknown_keys();
  if (overrides.noise && !*overrides.noise) s.detector.noise = nn::DetectorNoise::kNone;
  if (overrides.seed) s.seed = *overrides.seed;
  try {
    nn::validate(s.detector);
  } catch (const ValueError& e) {
    throw ConfigError(path.string(), root.line_of("detector"), "detector", e.what());
  }
  return s;
}

Image load_spc_image(const SpcScene& scene) {
  if (!scene.image) throw ValueError(scene.file.string() + ": the scene has no image");
  const SpcImageSpec& s = *scene.image;
  if (s.source == SpcImageSource::kPng) {
    int bits = 8;
    Image img = read_png(s.file, &bits);
    const float scale = 1.0f / static_cast<float>((1u << bits) - 1u);
    for (float& v : img.data) v *= scale;
    return img;
  }
  if (s.source == SpcImageSource::kVolumeProjection) {
    const scene::Scene vol_scene = scene::load_scene(s.file);
    Image img = truth_projection(vol_scene.volume);
    double max_value = 0.0;
    for (float v : img.data) max_value = std::max(max_value, static_cast<double>(v));
    if (max_value > 0.0)
      for (float& v : img.data) v = static_cast<float>(v / max_value);
    return img;
  }
  vehicles::DatasetOptions o;
  o.kind = vehicles::DatasetKind::Chips;
  o.size = s.size_px;
  o.seed = s.seed;
  o = vehicles::resolve(o);
  vehicles::validate(o);
  vehicles::SampleRenderer renderer(o);
  return renderer.chip(s.vehicle_class, s.index).value;
}

}  // namespace hcsl::twin
