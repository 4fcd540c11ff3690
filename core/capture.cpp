#include "core/capture.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"

namespace hcsl {

namespace fs = std::filesystem;

const PatternSet& Capture::pattern_set(const std::string& name) const {
  for (const auto& set : pattern_sets)
    if (set.name == name) return set;
  throw ValueError("capture has no pattern set named '" + name + "'");
}

bool is_valid_set_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-' && ch != '.')
      return false;
  return name != "." && name != "..";
}

std::string code_to_string(const std::vector<std::uint8_t>& code) {
  std::string out(code.size(), '0');
  for (std::size_t i = 0; i < code.size(); ++i) out[i] = code[i] ? '1' : '0';
  return out;
}

std::vector<std::uint8_t> code_from_string(const std::string& text) {
  std::vector<std::uint8_t> out(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '0' && text[i] != '1')
      throw ValueError("stripe code has '" + std::string(1, text[i]) + "' at position " +
                       std::to_string(i) + " (expected only 0 and 1)");
    out[i] = text[i] == '1';
  }
  return out;
}

namespace {

const std::vector<std::string> kAxes = {"x", "y", "z"};
const std::vector<std::string> kDirections = {"+x", "-x", "+y", "-y", "+z", "-z"};

int axis_index(const std::string& axis) {
  return axis[axis.size() - 1] - 'x';
}

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& msg) {
  throw ConfigError(source, 0, key, msg);
}

nlohmann::json to_json(const Capture& c) {
  using nlohmann::json;
  const auto& g = c.geometry;
  json j;
  j["format"] = kCaptureFormatName;
  const int version = capture_format_version(c);
  j["version"] = version;
  j["geometry"] = {{"model", g.model},
                   {"volume_voxels", {g.volume_voxels[0], g.volume_voxels[1], g.volume_voxels[2]}},
                   {"voxel_size_mm", g.voxel_size_mm},
                   {"light_direction", g.light_direction},
                   {"view_direction", g.view_direction},
                   {"stripe_axis", g.stripe_axis},
                   {"frame_rows_axis", g.frame_rows_axis},
                   {"frame_cols_axis", g.frame_cols_axis},
                   {"binning", g.binning},
                   {"frame_width_px", g.frame_width_px},
                   {"frame_height_px", g.frame_height_px}};
  if (version >= 2) j["geometry"] = calibrated_geometry_json(g);
  const auto& cam = c.camera;
  j["camera"] = {{"noise", cam.noise},
                 {"bits", cam.bits},
                 {"gain_dn_per_electron", cam.gain_dn_per_electron},
                 {"quantum_efficiency", cam.quantum_efficiency},
                 {"dark_offset_dn", cam.dark_offset_dn},
                 {"read_noise_electrons", cam.read_noise_electrons},
                 {"dark_current_electrons_per_s", cam.dark_current_electrons_per_s},
                 {"full_well_electrons", cam.full_well_electrons}};
  j["pattern_sets"] = json::array();
  for (const auto& s : c.pattern_sets) {
    json codes = json::array();
    for (const auto& code : s.codes) codes.push_back(code_to_string(code));
    json band = (s.band_min_nm == 0.0 && s.band_max_nm == 0.0)
                    ? json{{"type", "full"}}
                    : json{{"type", "range"}, {"min_nm", s.band_min_nm}, {"max_nm", s.band_max_nm}};
    j["pattern_sets"].push_back({{"name", s.name},
                                 {"stripes", s.stripes},
                                 {"band", band},
                                 {"exposure_s", s.exposure_s},
                                 {"dn_per_unit_scattering_depth", s.dn_per_unit_scattering_depth},
                                 {"codes", codes}});
    if (!s.dark_frames.empty()) j["pattern_sets"].back()["dark_frames"] = s.dark_frames;
    if (!s.scattering_factors.empty())
      j["pattern_sets"].back()["scattering_factors"] = s.scattering_factors;
    if (!s.material_responses.empty()) {
      json responses = json::array();
      for (const auto& r : s.material_responses)
        responses.push_back({{"material", r.material},
                             {"scattering_per_mm", r.scattering_per_mm},
                             {"extinction_per_mm", r.extinction_per_mm}});
      j["pattern_sets"].back()["material_responses"] = responses;
    }
    if (!s.stripe_irradiance_relative.empty())
      j["pattern_sets"].back()["stripe_irradiance_relative"] = s.stripe_irradiance_relative;
    if (!s.stripe_scattering_factors.empty())
      j["pattern_sets"].back()["stripe_scattering_factors"] = s.stripe_scattering_factors;
  }
  j["frames"] = json::array();
  for (const auto& f : c.frames)
    j["frames"].push_back({{"file", f.file}, {"set", f.set}, {"pattern", f.pattern}});
  j["dark_frames"] = c.dark_frames;
  j["flat_frames"] = c.flat_frames;
  if (!c.dead_pixel_mask.empty()) j["dead_pixel_mask"] = c.dead_pixel_mask;
  if (c.ground_truth) {
    j["ground_truth"] = {{"file", c.ground_truth->file}, {"grids", c.ground_truth->grids}};
    if (!c.ground_truth->scattering_per_mm.empty())
      j["ground_truth"]["scattering_per_mm"] = c.ground_truth->scattering_per_mm;
    if (!c.ground_truth->absorption_per_mm.empty())
      j["ground_truth"]["absorption_per_mm"] = c.ground_truth->absorption_per_mm;
  }
  if (c.provenance) {
    const auto& p = *c.provenance;
    j["provenance"] = {{"hcsl_version", p.hcsl_version},   {"scene_file", p.scene_file},
                       {"scene_fnv1a64", p.scene_fnv1a64}, {"seed", p.seed},
                       {"integrator", p.integrator},       {"attenuation", p.attenuation}};
    if (!p.fidelity.empty()) j["provenance"]["fidelity"] = p.fidelity;
    if (!p.stripe_filter.empty()) j["provenance"]["stripe_filter"] = p.stripe_filter;
  }
  return j;
}

std::string axis_of(const ConfigNode& node, const std::string& key) {
  return node.choice(key, kAxes);
}

}  // namespace

int capture_format_version(const Capture& c) {
  if (c.geometry.calibrated || c.geometry.model == "calibrated") return 2;
  for (const auto& set : c.pattern_sets)
    if (!set.stripe_irradiance_relative.empty() || !set.stripe_scattering_factors.empty()) return 2;
  return 1;
}

void require_aligned_geometry(const Capture& c, const std::string& who) {
  if (c.geometry.model == "aligned-orthographic" && !c.geometry.calibrated) return;
  fail((c.directory / "capture.json").string(), "geometry.model",
       "'" + c.geometry.model + "' (capture format version 2): " + who +
           " needs 'aligned-orthographic' (version 1: orthographic camera and collimated light "
           "along the volume axes)");
}

namespace {

// Version 2: the calibrated geometry and the per-stripe spectra.
void validate_version2(const Capture& c, const std::string& source) {
  const auto& g = c.geometry;
  if (g.model != "calibrated" || !g.calibrated) {
    for (std::size_t s = 0; s < c.pattern_sets.size(); ++s) {
      const auto& set = c.pattern_sets[s];
      const char* key = !set.stripe_irradiance_relative.empty()  ? "stripe_irradiance_relative"
                        : !set.stripe_scattering_factors.empty() ? "stripe_scattering_factors"
                                                                 : nullptr;
      if (key)
        fail(source, "pattern_sets[" + std::to_string(s) + "]." + key,
             "needs capture format version 2, whose geometry.model is 'calibrated' (the "
             "geometry is '" +
                 g.model + "'; hcsl::calibrated_from_aligned converts it)");
    }
    if (g.model == "calibrated")
      fail(source, "geometry.model", "'calibrated' needs the calibrated geometry (none is set)");
    fail(source, "geometry.model",
         "'" + g.model + "' with a calibrated geometry set (model must be 'calibrated')");
  }
  validate_calibrated_geometry(g, source);
  const int stripes = g.calibrated->projector.stripes;
  const std::size_t grids = c.ground_truth ? c.ground_truth->grids.size() : 0;
  for (std::size_t s = 0; s < c.pattern_sets.size(); ++s) {
    const auto& set = c.pattern_sets[s];
    const std::string key = "pattern_sets[" + std::to_string(s) + "]";
    if (set.stripes != stripes)
      fail(source, key + ".stripes",
           std::to_string(set.stripes) + " differs from geometry.projector.stripes (" +
               std::to_string(stripes) + "): every set has the projector's stripes");
    const auto& g_s = set.stripe_irradiance_relative;
    if (!g_s.empty() && static_cast<int>(g_s.size()) != set.stripes)
      fail(source, key + ".stripe_irradiance_relative",
           "expected " + std::to_string(set.stripes) + " values (one per stripe), got " +
               std::to_string(g_s.size()));
    for (std::size_t i = 0; i < g_s.size(); ++i)
      if (!(std::isfinite(g_s[i]) && g_s[i] >= 0.0))
        fail(source, key + ".stripe_irradiance_relative[" + std::to_string(i) + "]",
             "must be a finite number >= 0");
    const auto& f = set.stripe_scattering_factors;
    if (f.empty()) continue;
    if (!c.ground_truth || f.size() != grids)
      fail(source, key + ".stripe_scattering_factors",
           "needs ground_truth and one list per ground-truth grid: expected " +
               std::to_string(grids) + " lists, got " + std::to_string(f.size()));
    for (std::size_t gi = 0; gi < f.size(); ++gi) {
      const std::string item = key + ".stripe_scattering_factors[" + std::to_string(gi) + "]";
      if (static_cast<int>(f[gi].size()) != set.stripes)
        fail(source, item,
             "expected " + std::to_string(set.stripes) + " factors (one per stripe), got " +
                 std::to_string(f[gi].size()));
      for (std::size_t i = 0; i < f[gi].size(); ++i)
        if (!(f[gi][i] >= 0.0 && f[gi][i] <= 1.0))
          fail(source, item + "[" + std::to_string(i) + "]", "factors must lie in [0, 1]");
    }
  }
}

// pattern_sets[].material_responses: all sets or none, the same materials in the same order,
// finite 0 <= scattering <= extinction, every material a ground-truth grid when there is one.
void validate_material_responses(const Capture& c, const std::string& source) {
  const PatternSet* first = nullptr;
  for (const auto& set : c.pattern_sets)
    if (!set.material_responses.empty()) first = first ? first : &set;
  if (!first) return;
  for (std::size_t s = 0; s < c.pattern_sets.size(); ++s) {
    const auto& set = c.pattern_sets[s];
    const std::string key = "pattern_sets[" + std::to_string(s) + "].material_responses";
    if (set.material_responses.size() != first->material_responses.size())
      fail(source, key,
           "expected responses for the " + std::to_string(first->material_responses.size()) +
               " materials of set '" + first->name + "' (every set or none carries them), got " +
               std::to_string(set.material_responses.size()));
    std::set<std::string> names;
    for (std::size_t k = 0; k < set.material_responses.size(); ++k) {
      const auto& r = set.material_responses[k];
      const std::string item = key + "[" + std::to_string(k) + "]";
      if (r.material != first->material_responses[k].material)
        fail(source, item + ".material",
             "'" + r.material + "' where set '" + first->name + "' has '" +
                 first->material_responses[k].material +
                 "' (every set lists the same materials in the same order)");
      if (r.material.empty() || !names.insert(r.material).second)
        fail(source, item + ".material",
             "'" + r.material + "': material names must be non-empty and unique");
      if (!(std::isfinite(r.scattering_per_mm) && r.scattering_per_mm >= 0.0))
        fail(source, item + ".scattering_per_mm", "must be a finite number >= 0");
      if (!(std::isfinite(r.extinction_per_mm) && r.extinction_per_mm >= r.scattering_per_mm))
        fail(source, item + ".extinction_per_mm",
             "must be a finite number >= scattering_per_mm (extinction = scattering + "
             "absorption)");
      if (c.ground_truth) {
        const auto& grids = c.ground_truth->grids;
        if (std::find(grids.begin(), grids.end(), r.material) == grids.end())
          fail(source, item + ".material",
               "'" + r.material +
                   "' is not a material of the scene (no ground_truth grid of "
                   "that name)");
      }
    }
  }
}

// Version 1 only: the aligned layout's axes and frame size.
void validate_version1_geometry(const CaptureGeometry& g, const std::string& source) {
  // Axis names index volume_voxels below: anything but the names read_capture accepts is an error.
  auto check_name = [&](const char* key, const std::string& value,
                        const std::vector<std::string>& allowed) {
    if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "'" : ", '") + a + "'";
    fail(source, std::string("geometry.") + key,
         "expected one of " + list + ", got '" + value + "'");
  };
  check_name("light_direction", g.light_direction, kDirections);
  check_name("view_direction", g.view_direction, kDirections);
  check_name("stripe_axis", g.stripe_axis, kAxes);
  check_name("frame_rows_axis", g.frame_rows_axis, kAxes);
  check_name("frame_cols_axis", g.frame_cols_axis, kAxes);
  std::set<int> axes = {axis_index(g.light_direction), axis_index(g.view_direction)};
  if (axes.size() != 2)
    fail(source, "geometry.view_direction", "must be orthogonal to geometry.light_direction");
  if (axis_index(g.stripe_axis) == axis_index(g.light_direction))
    fail(source, "geometry.stripe_axis", "stripes cannot vary along the light direction");
  if (axis_index(g.frame_rows_axis) == axis_index(g.frame_cols_axis) ||
      axis_index(g.frame_rows_axis) == axis_index(g.view_direction) ||
      axis_index(g.frame_cols_axis) == axis_index(g.view_direction))
    fail(source, "geometry.frame_rows_axis",
         "frame rows and columns must be the two axes orthogonal to the view direction");
  int rows = g.volume_voxels[axis_index(g.frame_rows_axis)] * g.binning;
  int cols = g.volume_voxels[axis_index(g.frame_cols_axis)] * g.binning;
  if (g.frame_height_px != rows)
    fail(source, "geometry.frame_height_px",
         "expected " + std::to_string(rows) + " (voxels along " + g.frame_rows_axis +
             " x binning), got " + std::to_string(g.frame_height_px));
  if (g.frame_width_px != cols)
    fail(source, "geometry.frame_width_px",
         "expected " + std::to_string(cols) + " (voxels along " + g.frame_cols_axis +
             " x binning), got " + std::to_string(g.frame_width_px));
}

}  // namespace

void validate_capture(const Capture& c, const std::string& source) {
  const auto& g = c.geometry;
  const bool v2 = capture_format_version(c) >= 2;
  for (int a = 0; a < 3; ++a)
    if (g.volume_voxels[a] < 1)
      fail(source, v2 ? "geometry.volume.voxels" : "geometry.volume_voxels",
           "every entry must be a positive integer");
  if (!(g.voxel_size_mm > 0.0))
    fail(source, v2 ? "geometry.volume.voxel_size_mm" : "geometry.voxel_size_mm",
         "must be positive");
  if (g.binning < 1)
    fail(source, v2 ? "geometry.camera.binning" : "geometry.binning", "must be a positive integer");
  if (v2)
    validate_version2(c, source);
  else
    validate_version1_geometry(g, source);
  if (c.camera.bits < 1 || c.camera.bits > 32) fail(source, "camera.bits", "expected 1..32");

  std::map<std::string, std::vector<int>> seen;  // set -> frames per pattern
  for (std::size_t s = 0; s < c.pattern_sets.size(); ++s) {
    const auto& set = c.pattern_sets[s];
    std::string key = "pattern_sets[" + std::to_string(s) + "]";
    if (!is_valid_set_name(set.name))
      fail(source, key + ".name",
           "'" + set.name + "' is not a valid set name (1-64 characters of A-Z a-z 0-9 _ - .)");
    if (seen.count(set.name)) fail(source, key + ".name", "duplicate set name '" + set.name + "'");
    if (set.stripes < 1) fail(source, key + ".stripes", "must be a positive integer");
    if (set.codes.empty()) fail(source, key + ".codes", "needs at least one code");
    for (std::size_t m = 0; m < set.codes.size(); ++m)
      if (static_cast<int>(set.codes[m].size()) != set.stripes)
        fail(source, key + ".codes[" + std::to_string(m) + "]",
             "expected " + std::to_string(set.stripes) + " entries (stripes), got " +
                 std::to_string(set.codes[m].size()));
    for (double f : set.scattering_factors)
      if (!(f >= 0.0 && f <= 1.0))
        fail(source, key + ".scattering_factors", "factors must lie in [0, 1]");
    if (!set.scattering_factors.empty() &&
        (!c.ground_truth || set.scattering_factors.size() != c.ground_truth->grids.size()))
      fail(source, key + ".scattering_factors",
           "needs ground_truth and one factor per ground-truth grid");
    seen[set.name].assign(set.codes.size(), 0);
  }
  if (c.pattern_sets.empty()) fail(source, "pattern_sets", "needs at least one pattern set");
  validate_material_responses(c, source);
  for (std::size_t f = 0; f < c.frames.size(); ++f) {
    const auto& frame = c.frames[f];
    std::string key = "frames[" + std::to_string(f) + "]";
    auto it = seen.find(frame.set);
    if (it == seen.end()) fail(source, key + ".set", "no pattern set named '" + frame.set + "'");
    if (frame.pattern < 0 || frame.pattern >= static_cast<int>(it->second.size()))
      fail(source, key + ".pattern",
           "pattern index " + std::to_string(frame.pattern) + " is out of range: set '" +
               frame.set + "' has " + std::to_string(it->second.size()) + " codes");
    if (++it->second[frame.pattern] > 1)
      fail(source, key,
           "pattern " + std::to_string(frame.pattern) + " of set '" + frame.set +
               "' has more than one frame");
    if (frame.file.empty()) fail(source, key + ".file", "must not be empty");
  }
  std::set<std::string> files;
  for (std::size_t f = 0; f < c.frames.size(); ++f)
    if (!files.insert(c.frames[f].file).second)
      fail(source, "frames[" + std::to_string(f) + "].file",
           "'" + c.frames[f].file + "' is listed for more than one frame");
  for (const auto& [name, counts] : seen)
    for (std::size_t m = 0; m < counts.size(); ++m)
      if (counts[m] == 0)
        fail(source, "frames",
             "set '" + name + "' has " + std::to_string(counts.size()) +
                 " codes but no frame for pattern " + std::to_string(m) +
                 " (codes and frames must match one to one)");
}

void write_capture_json(const fs::path& directory, const Capture& capture) {
  validate_capture(capture, (directory / "capture.json").string());
  write_text_file(directory / "capture.json", to_json(capture).dump(2) + "\n");
}

Capture read_capture(const fs::path& directory) {
  fs::path json_path = directory / "capture.json";
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw IoError(directory.string(), "capture directory not found");
  auto root = ConfigNode::load_file(json_path);
  std::string name = json_path.string();
  Capture c;
  c.directory = directory;
  if (root.string("format") != kCaptureFormatName)
    root.fail_key("format", std::string("expected \"") + kCaptureFormatName + "\"");
  auto version = root.integer("version");
  if (version < 1 || version > kCaptureFormatVersion)
    root.fail_key("version", "this hcsl reads capture format versions 1 and " +
                                 std::to_string(kCaptureFormatVersion) + ", got " +
                                 std::to_string(version));

  auto g = root.child("geometry");
  if (version >= 2) {
    read_calibrated_geometry(g, c.geometry);
  } else {
    if (g.has("model") && g.child("model").is_string() && g.string("model") == "calibrated")
      g.fail_key("model",
                 "'calibrated' is capture format version 2; this file says \"version\": 1");
    c.geometry.model = g.choice("model", {"aligned-orthographic"});
    for (const char* key : {"volume", "camera", "projector"})
      if (g.has(key))
        g.fail_key(key,
                   "is a version-2 key (geometry.model 'calibrated'); this file says "
                   "\"version\": 1");
    auto voxels = g.child("volume_voxels").as_integers(3);
    for (int a = 0; a < 3; ++a) {
      if (voxels[a] < 1 || voxels[a] > 1 << 16)
        g.fail_key("volume_voxels", "expected three integers in [1, 65536]");
      c.geometry.volume_voxels[a] = static_cast<int>(voxels[a]);
    }
    c.geometry.voxel_size_mm = g.number_in("voxel_size_mm", 1e-9, 1e9);
    c.geometry.light_direction = g.choice("light_direction", kDirections);
    c.geometry.view_direction = g.choice("view_direction", kDirections);
    c.geometry.stripe_axis = axis_of(g, "stripe_axis");
    c.geometry.frame_rows_axis = axis_of(g, "frame_rows_axis");
    c.geometry.frame_cols_axis = axis_of(g, "frame_cols_axis");
    c.geometry.binning = static_cast<int>(g.integer_in("binning", 1, 4096));
    c.geometry.frame_width_px = static_cast<int>(g.integer_in("frame_width_px", 1, 1 << 20));
    c.geometry.frame_height_px = static_cast<int>(g.integer_in("frame_height_px", 1, 1 << 20));
  }

  auto cam = root.child("camera");
  c.camera.noise = cam.boolean("noise");
  c.camera.bits = static_cast<int>(cam.integer_in("bits", 1, 32));
  c.camera.gain_dn_per_electron = cam.number_in("gain_dn_per_electron", 0.0, 1e9);
  c.camera.quantum_efficiency = cam.number_in("quantum_efficiency", 0.0, 1.0, 1.0);
  c.camera.dark_offset_dn = cam.number("dark_offset_dn", 0.0);
  c.camera.read_noise_electrons = cam.number_in("read_noise_electrons", 0.0, 1e9, 0.0);
  c.camera.dark_current_electrons_per_s =
      cam.number_in("dark_current_electrons_per_s", 0.0, 1e12, 0.0);
  c.camera.full_well_electrons = cam.number_in("full_well_electrons", 0.0, 1e15, 0.0);

  auto sets = root.child("pattern_sets").elements();
  for (const auto& s : sets) {
    PatternSet set;
    set.name = s.string("name");
    set.stripes = static_cast<int>(s.integer_in("stripes", 1, 1 << 20));
    auto band = s.child("band");
    if (band.choice("type", {"full", "range"}) == "range") {
      set.band_min_nm = band.number_in("min_nm", 0.0, 1e5);
      set.band_max_nm = band.number_in("max_nm", set.band_min_nm, 1e5);
    }
    set.exposure_s = s.number_in("exposure_s", 0.0, 1e6);
    set.dn_per_unit_scattering_depth = s.number("dn_per_unit_scattering_depth", 1.0);
    if (auto dark = s.optional_child("dark_frames"))
      for (const auto& item : dark->elements()) set.dark_frames.push_back(item.as_string());
    if (auto f = s.optional_child("scattering_factors")) set.scattering_factors = f->as_numbers();
    if (auto responses = s.optional_child("material_responses"))
      for (const auto& r : responses->elements()) {
        MaterialResponse response;
        response.material = r.string("material");
        response.scattering_per_mm = r.number("scattering_per_mm");
        response.extinction_per_mm = r.number("extinction_per_mm");
        set.material_responses.push_back(std::move(response));
      }
    for (const char* key : {"stripe_irradiance_relative", "stripe_scattering_factors"})
      if (version < 2 && s.has(key))
        s.fail_key(key, "is a version-2 key (per-stripe spectra); this file says \"version\": 1");
    if (auto f = s.optional_child("stripe_irradiance_relative"))
      set.stripe_irradiance_relative = f->as_numbers();
    if (auto f = s.optional_child("stripe_scattering_factors"))
      for (const auto& grid : f->elements())
        set.stripe_scattering_factors.push_back(grid.as_numbers());
    auto codes = s.child("codes");
    for (const auto& code : codes.elements()) {
      try {
        set.codes.push_back(code_from_string(code.as_string()));
      } catch (const ValueError& e) {
        code.fail(e.what());
      }
    }
    c.pattern_sets.push_back(std::move(set));
  }
  for (const auto& f : root.child("frames").elements()) {
    CaptureFrame frame;
    frame.file = f.string("file");
    frame.set = f.string("set");
    frame.pattern = static_cast<int>(f.integer("pattern"));
    c.frames.push_back(frame);
  }
  auto read_list = [&](const char* key) {
    std::vector<std::string> out;
    if (auto node = root.optional_child(key))
      for (const auto& item : node->elements()) out.push_back(item.as_string());
    return out;
  };
  c.dark_frames = read_list("dark_frames");
  c.flat_frames = read_list("flat_frames");
  c.dead_pixel_mask = root.string("dead_pixel_mask", "");
  if (root.has("dead_pixel_mask") && c.dead_pixel_mask.empty())
    root.fail_key("dead_pixel_mask", "must name an image file (PNG or EXR) when present");
  if (auto t = root.optional_child("ground_truth")) {
    CaptureGroundTruth truth;
    truth.file = t->string("file");
    for (const auto& item : t->child("grids").elements()) truth.grids.push_back(item.as_string());
    for (const char* key : {"scattering_per_mm", "absorption_per_mm"}) {
      if (!t->has(key)) continue;
      auto values = t->child(key).as_numbers();
      if (values.size() != truth.grids.size())
        t->fail_key(key,
                    "expected one value per grid (" + std::to_string(truth.grids.size()) + ")");
      (std::string(key) == "scattering_per_mm" ? truth.scattering_per_mm
                                               : truth.absorption_per_mm) = values;
    }
    c.ground_truth = truth;
  }
  if (auto p = root.optional_child("provenance")) {
    CaptureProvenance prov;
    prov.hcsl_version = p->string("hcsl_version", "");
    prov.scene_file = p->string("scene_file", "");
    prov.scene_fnv1a64 = p->string("scene_fnv1a64", "");
    prov.seed = static_cast<std::uint64_t>(p->integer("seed", 0));
    prov.integrator = p->string("integrator", "");
    prov.attenuation = p->boolean("attenuation", true);
    prov.fidelity = p->string("fidelity", "");
    prov.stripe_filter = p->choice("stripe_filter", {"point", "box"}, "");
    c.provenance = prov;
  }
  root.reject_unknown_keys();
  validate_capture(c, name);

  auto check_file = [&](const std::string& file, const std::string& key) {
    if (!fs::exists(directory / file, ec))
      throw ConfigError(name, 0, key, "file '" + (directory / file).string() + "' not found");
  };
  for (std::size_t f = 0; f < c.frames.size(); ++f)
    check_file(c.frames[f].file, "frames[" + std::to_string(f) + "].file");
  for (std::size_t f = 0; f < c.dark_frames.size(); ++f)
    check_file(c.dark_frames[f], "dark_frames[" + std::to_string(f) + "]");
  for (std::size_t f = 0; f < c.flat_frames.size(); ++f)
    check_file(c.flat_frames[f], "flat_frames[" + std::to_string(f) + "]");
  for (std::size_t s = 0; s < c.pattern_sets.size(); ++s)
    for (std::size_t f = 0; f < c.pattern_sets[s].dark_frames.size(); ++f)
      check_file(c.pattern_sets[s].dark_frames[f],
                 "pattern_sets[" + std::to_string(s) + "].dark_frames[" + std::to_string(f) + "]");
  if (c.ground_truth) check_file(c.ground_truth->file, "ground_truth.file");
  if (!c.dead_pixel_mask.empty()) check_file(c.dead_pixel_mask, "dead_pixel_mask");
  return c;
}

Image load_capture_image(const Capture& capture, const std::string& relative_file) {
  fs::path path = capture.directory / relative_file;
  Image image = read_frame(path);
  const auto& g = capture.geometry;
  if (image.width != g.frame_width_px || image.height != g.frame_height_px)
    throw IoError(path.string(), "frame is " + std::to_string(image.width) + " x " +
                                     std::to_string(image.height) + " px, capture.json expects " +
                                     std::to_string(g.frame_width_px) + " x " +
                                     std::to_string(g.frame_height_px) + " (width x height)");
  return image;
}

Image load_capture_frame(const Capture& capture, std::size_t frame_index) {
  if (frame_index >= capture.frames.size())
    throw ValueError("frame index " + std::to_string(frame_index) + " out of range");
  return load_capture_image(capture, capture.frames[frame_index].file);
}

std::vector<std::uint8_t> load_dead_pixel_mask(const Capture& capture) {
  if (capture.dead_pixel_mask.empty()) return {};
  const fs::path path = capture.directory / capture.dead_pixel_mask;
  const Image mask = read_frame(path);
  const auto& g = capture.geometry;
  if (mask.width != g.frame_width_px || mask.height != g.frame_height_px)
    throw ConfigError((capture.directory / "capture.json").string(), 0, "dead_pixel_mask",
                      "the mask '" + path.string() + "' is " + std::to_string(mask.width) + " x " +
                          std::to_string(mask.height) + " px, the frames are " +
                          std::to_string(g.frame_width_px) + " x " +
                          std::to_string(g.frame_height_px) + " (width x height)");
  std::vector<std::uint8_t> dead(mask.data.size());
  for (std::size_t p = 0; p < dead.size(); ++p) dead[p] = mask.data[p] != 0.0f;  // NaN: dead
  return dead;
}

Image bin_superpixels(const Image& frame, int binning) {
  if (binning < 1 || frame.width % binning || frame.height % binning)
    throw ValueError("cannot bin a " + std::to_string(frame.width) + " x " +
                     std::to_string(frame.height) + " frame into " + std::to_string(binning) +
                     " x " + std::to_string(binning) + " superpixels");
  Image out(frame.width / binning, frame.height / binning);
  double inv = 1.0 / (static_cast<double>(binning) * binning);
  for (int r = 0; r < out.height; ++r)
    for (int c = 0; c < out.width; ++c) {
      double sum = 0.0;
      for (int dr = 0; dr < binning; ++dr)
        for (int dc = 0; dc < binning; ++dc) sum += frame.at(r * binning + dr, c * binning + dc);
      out.at(r, c) = static_cast<float>(sum * inv);
    }
  return out;
}

}  // namespace hcsl
