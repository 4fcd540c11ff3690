// Shared by the capture tests: a small in-memory capture, its frames, and comparisons.
#pragma once

#include <doctest/doctest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using hcsl::Capture;
using hcsl::ConfigError;
using hcsl::Image;
using hcsl::IoError;

using hcsl::test::config_error_of;
using hcsl::test::TempDir;
using hcsl::test::write_text;

namespace capture_fixtures {

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// 1-based line of the first occurrence of `needle` in `text` (0 when absent).
inline int line_of(const std::string& text, const std::string& needle) {
  auto at = text.find(needle);
  if (at == std::string::npos) return 0;
  int line = 1;
  for (std::size_t i = 0; i < at; ++i)
    if (text[i] == '\n') ++line;
  return line;
}

template <typename F>
inline IoError io_error_of(F&& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e;
  }
  FAIL("expected hcsl::IoError");
  return IoError("", "");
}

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Integer-valued test pixels in [0, 65535] (exact in float, in EXR and in 16-bit PNG), with
// both ends of the range present.
inline Image frame_image(int index, int width, int height) {
  Image image(width, height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      image.at(r, c) = static_cast<float>((index * 7919 + r * 613 + c * 101) % 65536);
  image.at(0, 0) = 0.0f;
  image.at(height - 1, width - 1) = 65535.0f;
  return image;
}

// Volume 4 x 3 x 5 voxels, binning 2: frame columns run along y (3 * 2 = 6 px wide), rows
// along z (5 * 2 = 10 px high). One pattern set of N = 4 stripes with 3 codes, 3 frames.
inline Capture make_capture(const std::string& ext = ".exr") {
  Capture c;
  auto& g = c.geometry;
  g.volume_voxels = {4, 3, 5};
  g.voxel_size_mm = 0.25;
  g.binning = 2;
  g.frame_width_px = 3 * 2;
  g.frame_height_px = 5 * 2;
  c.camera.noise = true;
  c.camera.bits = 12;
  c.camera.gain_dn_per_electron = 0.5;
  c.camera.quantum_efficiency = 0.7;
  c.camera.dark_offset_dn = 100.0;
  c.camera.read_noise_electrons = 2.5;
  c.camera.dark_current_electrons_per_s = 0.125;
  hcsl::PatternSet set;
  set.name = "white";
  set.stripes = 4;
  set.codes = {{1, 0, 1, 1}, {0, 1, 1, 0}, {1, 1, 0, 0}};
  set.band_min_nm = 450.0;
  set.band_max_nm = 650.0;
  set.exposure_s = 0.02;
  set.dn_per_unit_scattering_depth = 1234.5;
  c.pattern_sets = {set};
  // Stored out of pattern order on purpose.
  c.frames = {{"frame_002" + ext, "white", 2},
              {"frame_000" + ext, "white", 0},
              {"frame_001" + ext, "white", 1}};
  c.dark_frames = {"dark_000" + ext, "dark_001" + ext};
  c.flat_frames = {"flat_000" + ext};
  c.ground_truth = hcsl::CaptureGroundTruth{"truth.vdb", {"ink", "milk"}, {0.5, 0.25}, {0.1, 0.0}};
  hcsl::CaptureProvenance prov;
  prov.hcsl_version = "0.1.0";
  prov.scene_file = "scenes/x.json";
  prov.scene_fnv1a64 = "0123456789abcdef";
  prov.seed = 42;
  prov.integrator = "aligned";
  prov.attenuation = false;
  c.provenance = prov;
  return c;
}

inline void write_image(const fs::path& path, const Image& image) {
  if (path.extension() == ".png")
    hcsl::write_png(path, image, 16);
  else
    hcsl::write_exr(path, image);
}

// Writes every image the capture names: frame i gets frame_image(i), dark/flat images others.
inline void write_images(const fs::path& dir, const Capture& c) {
  const int w = c.geometry.frame_width_px, h = c.geometry.frame_height_px;
  for (std::size_t i = 0; i < c.frames.size(); ++i)
    write_image(dir / c.frames[i].file, frame_image(static_cast<int>(i), w, h));
  for (std::size_t i = 0; i < c.dark_frames.size(); ++i)
    write_image(dir / c.dark_frames[i], frame_image(100 + static_cast<int>(i), w, h));
  for (std::size_t i = 0; i < c.flat_frames.size(); ++i)
    write_image(dir / c.flat_frames[i], frame_image(200 + static_cast<int>(i), w, h));
  // read_capture checks that the ground truth file exists (its content is not read here).
  if (c.ground_truth) std::ofstream(dir / c.ground_truth->file) << "placeholder";
}

inline void check_same(const Capture& a, const Capture& b) {
  const auto &ga = a.geometry, &gb = b.geometry;
  CHECK(ga.model == gb.model);
  CHECK(ga.volume_voxels == gb.volume_voxels);
  CHECK(ga.voxel_size_mm == gb.voxel_size_mm);
  CHECK(ga.light_direction == gb.light_direction);
  CHECK(ga.view_direction == gb.view_direction);
  CHECK(ga.stripe_axis == gb.stripe_axis);
  CHECK(ga.frame_rows_axis == gb.frame_rows_axis);
  CHECK(ga.frame_cols_axis == gb.frame_cols_axis);
  CHECK(ga.binning == gb.binning);
  CHECK(ga.frame_width_px == gb.frame_width_px);
  CHECK(ga.frame_height_px == gb.frame_height_px);
  const auto &ca = a.camera, &cb = b.camera;
  CHECK(ca.noise == cb.noise);
  CHECK(ca.bits == cb.bits);
  CHECK(ca.gain_dn_per_electron == cb.gain_dn_per_electron);
  CHECK(ca.quantum_efficiency == cb.quantum_efficiency);
  CHECK(ca.dark_offset_dn == cb.dark_offset_dn);
  CHECK(ca.read_noise_electrons == cb.read_noise_electrons);
  CHECK(ca.dark_current_electrons_per_s == cb.dark_current_electrons_per_s);
  REQUIRE(a.pattern_sets.size() == b.pattern_sets.size());
  for (std::size_t s = 0; s < a.pattern_sets.size(); ++s) {
    const auto &sa = a.pattern_sets[s], &sb = b.pattern_sets[s];
    CHECK(sa.name == sb.name);
    CHECK(sa.stripes == sb.stripes);
    CHECK(sa.codes == sb.codes);
    CHECK(sa.band_min_nm == sb.band_min_nm);
    CHECK(sa.band_max_nm == sb.band_max_nm);
    CHECK(sa.exposure_s == sb.exposure_s);
    CHECK(sa.dn_per_unit_scattering_depth == sb.dn_per_unit_scattering_depth);
  }
  REQUIRE(a.frames.size() == b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    CHECK(a.frames[f].file == b.frames[f].file);
    CHECK(a.frames[f].set == b.frames[f].set);
    CHECK(a.frames[f].pattern == b.frames[f].pattern);
  }
  CHECK(a.dark_frames == b.dark_frames);
  CHECK(a.flat_frames == b.flat_frames);
  REQUIRE(a.ground_truth.has_value() == b.ground_truth.has_value());
  if (a.ground_truth) {
    CHECK(a.ground_truth->file == b.ground_truth->file);
    CHECK(a.ground_truth->grids == b.ground_truth->grids);
    CHECK(a.ground_truth->scattering_per_mm == b.ground_truth->scattering_per_mm);
    CHECK(a.ground_truth->absorption_per_mm == b.ground_truth->absorption_per_mm);
  }
  REQUIRE(a.provenance.has_value() == b.provenance.has_value());
  if (a.provenance) {
    const auto &pa = *a.provenance, &pb = *b.provenance;
    CHECK(pa.hcsl_version == pb.hcsl_version);
    CHECK(pa.scene_file == pb.scene_file);
    CHECK(pa.scene_fnv1a64 == pb.scene_fnv1a64);
    CHECK(pa.seed == pb.seed);
    CHECK(pa.integrator == pb.integrator);
    CHECK(pa.attenuation == pb.attenuation);
  }
}

inline void check_same_image(const Image& a, const Image& b) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  REQUIRE(a.data.size() == b.data.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i)
    if (a.data[i] != b.data[i]) ++mismatches;
  CHECK(mismatches == 0);
}

// A valid capture written to `dir`; returns capture.json as nlohmann JSON for mutation.
inline nlohmann::json written_json(const fs::path& dir, const Capture& c) {
  write_images(dir, c);
  hcsl::write_capture_json(dir, c);
  return nlohmann::json::parse(read_text(dir / "capture.json"));
}

// Writes `j` as capture.json and returns the text written.
inline std::string put_json(const fs::path& dir, const nlohmann::json& j) {
  std::string text = j.dump(2) + "\n";
  write_text(dir / "capture.json", text);
  return text;
}

}  // namespace capture_fixtures

using namespace capture_fixtures;
