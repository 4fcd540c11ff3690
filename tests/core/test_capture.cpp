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

using hcsl::test::TempDir;
using hcsl::test::write_text;
using hcsl::test::config_error_of;

namespace {


std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}


// 1-based line of the first occurrence of `needle` in `text` (0 when absent).
int line_of(const std::string& text, const std::string& needle) {
  auto at = text.find(needle);
  if (at == std::string::npos) return 0;
  int line = 1;
  for (std::size_t i = 0; i < at; ++i)
    if (text[i] == '\n') ++line;
  return line;
}


template <typename F>
IoError io_error_of(F&& f) {
  try {
    f();
  } catch (const IoError& e) {
    return e;
  }
  FAIL("expected hcsl::IoError");
  return IoError("", "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Integer-valued test pixels in [0, 65535] (exact in float, in EXR and in 16-bit PNG), with
// both ends of the range present.
Image frame_image(int index, int width, int height) {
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
Capture make_capture(const std::string& ext = ".exr") {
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

void write_image(const fs::path& path, const Image& image) {
  if (path.extension() == ".png")
    hcsl::write_png(path, image, 16);
  else
    hcsl::write_exr(path, image);
}

// Writes every image the capture names: frame i gets frame_image(i), dark/flat images others.
void write_images(const fs::path& dir, const Capture& c) {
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

void check_same(const Capture& a, const Capture& b) {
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

void check_same_image(const Image& a, const Image& b) {
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);
  REQUIRE(a.data.size() == b.data.size());
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i)
    if (a.data[i] != b.data[i]) ++mismatches;
  CHECK(mismatches == 0);
}

// A valid capture written to `dir`; returns capture.json as nlohmann JSON for mutation.
nlohmann::json written_json(const fs::path& dir, const Capture& c) {
  write_images(dir, c);
  hcsl::write_capture_json(dir, c);
  return nlohmann::json::parse(read_text(dir / "capture.json"));
}

// Writes `j` as capture.json and returns the text written.
std::string put_json(const fs::path& dir, const nlohmann::json& j) {
  std::string text = j.dump(2) + "\n";
  write_text(dir / "capture.json", text);
  return text;
}

}  // namespace

TEST_CASE("capture: an in-memory capture round-trips through capture.json") {
  TempDir dir;
  Capture c = make_capture();
  write_images(dir.path, c);
  hcsl::write_capture_json(dir.path, c);
  REQUIRE(fs::exists(dir.path / "capture.json"));

  Capture back = hcsl::read_capture(dir.path);
  CHECK(back.directory == dir.path);
  check_same(c, back);
  // Independent expectations, not only "same as written".
  CHECK(back.geometry.volume_voxels == std::array<int, 3>{4, 3, 5});
  CHECK(back.geometry.frame_width_px == 6);
  CHECK(back.geometry.frame_height_px == 10);
  CHECK(back.geometry.model == "aligned-orthographic");
  CHECK(back.geometry.light_direction == "+z");
  CHECK(back.geometry.view_direction == "+x");
  CHECK(back.geometry.frame_rows_axis == "z");
  CHECK(back.geometry.frame_cols_axis == "y");
  CHECK(back.camera.bits == 12);
  CHECK(back.camera.dark_offset_dn == 100.0);
  REQUIRE(back.pattern_sets.size() == 1);
  CHECK(back.pattern_sets[0].codes[1] == std::vector<std::uint8_t>{0, 1, 1, 0});
  CHECK(back.pattern_sets[0].band_min_nm == 450.0);
  CHECK(back.pattern_sets[0].dn_per_unit_scattering_depth == 1234.5);
  CHECK(back.frames[0].file == "frame_002.exr");
  CHECK(back.frames[0].pattern == 2);
  CHECK(back.dark_frames == std::vector<std::string>{"dark_000.exr", "dark_001.exr"});
  REQUIRE(back.provenance.has_value());
  CHECK(back.provenance->seed == 42u);
  CHECK(back.provenance->attenuation == false);
  REQUIRE(back.ground_truth.has_value());
  CHECK(back.ground_truth->grids == std::vector<std::string>{"ink", "milk"});
  CHECK(&back.pattern_set("white") == &back.pattern_sets[0]);
  CHECK_THROWS_AS((void)back.pattern_set("red"), hcsl::ValueError);

  // The frames load as written, pixel for pixel.
  for (std::size_t i = 0; i < back.frames.size(); ++i) {
    Image frame = hcsl::load_capture_frame(back, i);
    CHECK(frame.width == 6);
    CHECK(frame.height == 10);
    check_same_image(frame, frame_image(static_cast<int>(i), 6, 10));
  }
  check_same_image(hcsl::load_capture_image(back, back.dark_frames[1]), frame_image(101, 6, 10));
  check_same_image(hcsl::load_capture_image(back, back.flat_frames[0]), frame_image(200, 6, 10));
  CHECK_THROWS_AS((void)hcsl::load_capture_frame(back, 3), hcsl::ValueError);

  // Writing what was read gives the same file.
  TempDir dir2;
  hcsl::write_capture_json(dir2.path, back);
  CHECK(read_text(dir2.path / "capture.json") == read_text(dir.path / "capture.json"));
}

TEST_CASE("capture: capture.json holds the documented fields") {
  TempDir dir;
  auto j = written_json(dir.path, make_capture());
  CHECK(j["format"] == "hcsl-capture");
  CHECK(j["version"] == 1);
  CHECK(j["geometry"]["volume_voxels"] == nlohmann::json::parse("[4, 3, 5]"));
  CHECK(j["geometry"]["frame_width_px"] == 6);
  CHECK(j["geometry"]["frame_height_px"] == 10);
  CHECK(j["geometry"]["binning"] == 2);
  CHECK(j["geometry"]["voxel_size_mm"] == 0.25);
  CHECK(j["camera"]["bits"] == 12);
  CHECK(j["camera"]["noise"] == true);
  const auto& set = j["pattern_sets"][0];
  CHECK(set["name"] == "white");
  CHECK(set["stripes"] == 4);
  CHECK(set["codes"] == nlohmann::json::parse(R"(["1011", "0110", "1100"])"));
  CHECK(set["band"] == nlohmann::json::parse(R"({"type": "range", "min_nm": 450.0, "max_nm": 650.0})"));
  CHECK(set["exposure_s"] == 0.02);
  CHECK(j["frames"][0] ==
        nlohmann::json::parse(R"({"file": "frame_002.exr", "set": "white", "pattern": 2})"));
  CHECK(j["dark_frames"] == nlohmann::json::parse(R"(["dark_000.exr", "dark_001.exr"])"));
  CHECK(j["flat_frames"] == nlohmann::json::parse(R"(["flat_000.exr"])"));
  CHECK(j["ground_truth"]["file"] == "truth.vdb");
  CHECK(j["provenance"]["seed"] == 42);
  CHECK(j["provenance"]["scene_fnv1a64"] == "0123456789abcdef");
  CHECK(j["provenance"]["attenuation"] == false);
}

TEST_CASE("capture: two sets, a full band, no optional parts round-trip") {
  TempDir dir;
  Capture c = make_capture();
  c.pattern_sets[0].band_min_nm = 0.0;
  c.pattern_sets[0].band_max_nm = 0.0;
  hcsl::PatternSet red;
  red.name = "red";
  red.stripes = 4;
  red.codes = {{0, 0, 0, 1}};
  red.band_min_nm = 600.0;
  red.band_max_nm = 700.0;
  red.exposure_s = 0.5;
  c.pattern_sets.push_back(red);
  c.frames.push_back({"red_000.exr", "red", 0});
  c.dark_frames.clear();
  c.flat_frames.clear();
  c.ground_truth.reset();
  c.provenance.reset();
  auto j = written_json(dir.path, c);
  CHECK(j["pattern_sets"][0]["band"] == nlohmann::json::parse(R"({"type": "full"})"));
  Capture back = hcsl::read_capture(dir.path);
  check_same(c, back);
  CHECK(back.pattern_sets[1].name == "red");
  CHECK(back.pattern_sets[1].band_max_nm == 700.0);
  CHECK(back.pattern_sets[0].band_min_nm == 0.0);
  CHECK(back.pattern_sets[0].band_max_nm == 0.0);
  CHECK_FALSE(back.provenance.has_value());
  CHECK_FALSE(back.ground_truth.has_value());
  CHECK(back.dark_frames.empty());
}

TEST_CASE("capture: 16-bit PNG frames load the same floats as EXR frames") {
  TempDir exr_dir, png_dir;
  Capture exr = make_capture(".exr");
  Capture png = make_capture(".png");
  write_images(exr_dir.path, exr);
  write_images(png_dir.path, png);
  hcsl::write_capture_json(exr_dir.path, exr);
  hcsl::write_capture_json(png_dir.path, png);
  Capture exr_back = hcsl::read_capture(exr_dir.path);
  Capture png_back = hcsl::read_capture(png_dir.path);
  CHECK(png_back.frames[1].file == "frame_000.png");
  for (std::size_t i = 0; i < exr_back.frames.size(); ++i) {
    Image a = hcsl::load_capture_frame(exr_back, i);
    Image b = hcsl::load_capture_frame(png_back, i);
    check_same_image(a, b);
    // Stored DN, never rescaled: the corners hold 0 and 65535.
    CHECK(b.at(0, 0) == 0.0f);
    CHECK(b.at(9, 5) == 65535.0f);
    CHECK(b.at(3, 2) == static_cast<float>((static_cast<int>(i) * 7919 + 3 * 613 + 2 * 101)));
  }
  check_same_image(hcsl::load_capture_image(exr_back, "dark_001.exr"),
                   hcsl::load_capture_image(png_back, "dark_001.png"));
}

TEST_CASE("capture: bin_superpixels averages b x b blocks") {
  // 4 x 2 frame:  1 2 3 4 / 5 6 7 8  -> (1+2+5+6)/4 = 3.5, (3+4+7+8)/4 = 5.5
  Image small(4, 2);
  for (int i = 0; i < 8; ++i) small.data[static_cast<std::size_t>(i)] = static_cast<float>(i + 1);
  Image b2 = hcsl::bin_superpixels(small, 2);
  CHECK(b2.width == 2);
  CHECK(b2.height == 1);
  CHECK(b2.at(0, 0) == 3.5f);
  CHECK(b2.at(0, 1) == 5.5f);

  // 6 x 3 frame of r * 6 + c, 3 x 3 blocks: block 0 sums 3*(0+1+2) + 3*6*(0+1+2) = 63 -> 7;
  // block 1 adds 3 to every pixel -> 10.
  Image mid(6, 3);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) mid.at(r, c) = static_cast<float>(r * 6 + c);
  Image b3 = hcsl::bin_superpixels(mid, 3);
  REQUIRE(b3.width == 2);
  REQUIRE(b3.height == 1);
  CHECK(b3.at(0, 0) == 7.0f);
  CHECK(b3.at(0, 1) == 10.0f);

  // A full frame of the capture: 6 x 10 px at binning 2 -> 3 x 5 superpixels.
  Image frame = frame_image(1, 6, 10);
  Image binned = hcsl::bin_superpixels(frame, 2);
  CHECK(binned.width == 3);
  CHECK(binned.height == 5);
  double expected = (static_cast<double>(frame.at(8, 4)) + frame.at(8, 5) + frame.at(9, 4) +
                     frame.at(9, 5)) /
                    4.0;
  CHECK(binned.at(4, 2) == doctest::Approx(expected).epsilon(1e-7));

  // Binning 1 is the identity.
  check_same_image(hcsl::bin_superpixels(mid, 1), mid);

  CHECK_THROWS_AS((void)hcsl::bin_superpixels(Image(5, 4), 2), hcsl::ValueError);
  CHECK_THROWS_AS((void)hcsl::bin_superpixels(Image(4, 5), 2), hcsl::ValueError);
  CHECK_THROWS_AS((void)hcsl::bin_superpixels(Image(4, 4), 0), hcsl::ValueError);
  try {
    (void)hcsl::bin_superpixels(Image(5, 4), 2);
  } catch (const hcsl::ValueError& e) {
    CHECK(std::string(e.what()) == "cannot bin a 5 x 4 frame into 2 x 2 superpixels");
  }
}

TEST_CASE("capture: a hand-written capture.json reads, with defaults for optional keys") {
  TempDir dir;
  const std::string text = R"({
  "format": "hcsl-capture",
  "version": 1,
  "geometry": {
    "model": "aligned-orthographic",
    "volume_voxels": [4, 3, 5],
    "voxel_size_mm": 0.5,
    "light_direction": "+z",
    "view_direction": "+x",
    "stripe_axis": "x",
    "frame_rows_axis": "z",
    "frame_cols_axis": "y",
    "binning": 2,
    "frame_width_px": 6,
    "frame_height_px": 10
  },
  "camera": { "noise": false, "bits": 16, "gain_dn_per_electron": 1 },
  "pattern_sets": [
    { "name": "white", "stripes": 4, "band": { "type": "full" }, "exposure_s": 0.1,
      "codes": ["1000", "0100"] }
  ],
  "frames": [
    { "file": "a.exr", "set": "white", "pattern": 0 },
    { "file": "b.exr", "set": "white", "pattern": 1 }
  ]
}
)";
  write_text(dir.path / "capture.json", text);
  hcsl::write_exr(dir.path / "a.exr", frame_image(0, 6, 10));
  hcsl::write_exr(dir.path / "b.exr", frame_image(1, 6, 10));
  const std::string json_name = (dir.path / "capture.json").string();

  SUBCASE("valid") {
    Capture c = hcsl::read_capture(dir.path);
    CHECK(c.geometry.voxel_size_mm == 0.5);
    CHECK(c.camera.quantum_efficiency == 1.0);
    CHECK(c.camera.dark_offset_dn == 0.0);
    CHECK(c.camera.read_noise_electrons == 0.0);
    CHECK(c.pattern_sets[0].dn_per_unit_scattering_depth == 1.0);
    CHECK(c.pattern_sets[0].codes ==
          std::vector<std::vector<std::uint8_t>>{{1, 0, 0, 0}, {0, 1, 0, 0}});
    CHECK(c.dark_frames.empty());
    CHECK(c.flat_frames.empty());
    CHECK_FALSE(c.ground_truth.has_value());
    CHECK_FALSE(c.provenance.has_value());
  }
  SUBCASE("an extra key with a typo is an unknown key") {
    std::string bad = text;
    bad.replace(bad.find("    \"light_direction\""), 0, "    \"voxel_sise_mm\": 0.5,\n");
    write_text(dir.path / "capture.json", bad);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.file() == json_name);
    CHECK(e.key_path() == "geometry.voxel_sise_mm");
    CHECK(e.line() == 8);
    CHECK(contains(e.what(), "unknown key (did you mean 'voxel_size_mm'?)"));
    CHECK(contains(e.what(), json_name + ":8: geometry.voxel_sise_mm: "));
  }
  SUBCASE("a typo instead of the key is a missing key that names the typo") {
    std::string bad = text;
    bad.replace(bad.find("\"voxel_size_mm\""), 15, "\"voxel_sise_mm\"");
    write_text(dir.path / "capture.json", bad);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "geometry");
    CHECK(e.line() == 4);
    CHECK(e.message() == "missing required key 'voxel_size_mm' (found 'voxel_sise_mm': a typo?)");
  }
  SUBCASE("an unknown top-level key") {
    std::string bad = text;
    bad.replace(bad.find("  \"frames\""), 0, "  \"dark_frame\": [],\n");
    write_text(dir.path / "capture.json", bad);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "dark_frame");
    CHECK(e.line() == 22);
    CHECK(contains(e.what(), "did you mean 'dark_frames'"));
  }
  SUBCASE("a code containing '2'") {
    std::string bad = text;
    bad.replace(bad.find("\"0100\""), 6, "\"0120\"");
    write_text(dir.path / "capture.json", bad);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "pattern_sets[0].codes[1]");
    CHECK(e.line() == 20);
    CHECK(e.message() == "stripe code has '2' at position 2 (expected only 0 and 1)");
  }
}

TEST_CASE("capture: errors in capture.json name the problem") {
  TempDir dir;
  Capture c = make_capture();
  auto j = written_json(dir.path, c);
  const std::string json_name = (dir.path / "capture.json").string();

  SUBCASE("a missing frame file") {
    fs::remove(dir.path / c.frames[1].file);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.file() == json_name);
    CHECK(e.key_path() == "frames[1].file");
    CHECK(contains(e.what(), "frames[1].file"));
    CHECK(contains(e.what(), "frame_000.exr"));
    CHECK(contains(e.what(), "not found"));
  }
  SUBCASE("a missing dark frame file") {
    fs::remove(dir.path / "dark_001.exr");
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "dark_frames[1]");
    CHECK(contains(e.what(), "dark_001.exr"));
  }
  SUBCASE("3 codes but 2 frames") {
    j["frames"].erase(0);  // drops pattern 2's frame
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "frames");
    CHECK(contains(e.message(), "set 'white' has 3 codes but no frame for pattern 2"));
  }
  SUBCASE("a code of the wrong length") {
    j["pattern_sets"][0]["codes"][1] = "011";
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "pattern_sets[0].codes[1]");
    CHECK(e.message() == "expected 4 entries (stripes), got 3");
  }
  SUBCASE("a code containing '2'") {
    j["pattern_sets"][0]["codes"][2] = "1120";
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "pattern_sets[0].codes[2]");
    CHECK(e.line() == line_of(text, "\"1120\""));
    CHECK(e.line() > 0);
    CHECK(contains(e.message(), "'2' at position 2"));
  }
  SUBCASE("a code that is not a string") {
    j["pattern_sets"][0]["codes"][0] = 1011;
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "pattern_sets[0].codes[0]");
    CHECK(e.message() == "expected a string, got a number");
  }
  SUBCASE("a wrong version") {
    j["version"] = 2;
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "version");
    CHECK(e.line() == line_of(text, "\"version\""));
    CHECK(e.message() == "this hcsl reads capture format version 1, got 2");
  }
  SUBCASE("a wrong format name") {
    j["format"] = "something-else";
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "format");
    CHECK(e.message() == "expected \"hcsl-capture\"");
  }
  SUBCASE("an unknown key") {
    j["geometry"]["voxel_sise_mm"] = 0.25;
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "geometry.voxel_sise_mm");
    CHECK(e.line() == line_of(text, "\"voxel_sise_mm\""));
    CHECK(contains(e.message(), "did you mean 'voxel_size_mm'"));
  }
  SUBCASE("duplicate pattern frames") {
    j["frames"][2]["pattern"] = 0;  // frames 1 and 2 both claim pattern 0
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "frames[2]");
    CHECK(e.message() == "pattern 0 of set 'white' has more than one frame");
  }
  SUBCASE("a frame of an unknown set or pattern") {
    j["frames"][0]["set"] = "red";
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "frames[0].set");
    CHECK(e.message() == "no pattern set named 'red'");
    j["frames"][0]["set"] = "white";
    j["frames"][0]["pattern"] = 3;
    put_json(dir.path, j);
    auto e2 = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e2.key_path() == "frames[0].pattern");
    CHECK(e2.message() == "pattern index 3 is out of range: set 'white' has 3 codes");
  }
  SUBCASE("a frame size that does not match the geometry") {
    j["geometry"]["frame_width_px"] = 8;
    put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "geometry.frame_width_px");
    CHECK(e.message() == "expected 6 (voxels along y x binning), got 8");
  }
  SUBCASE("an out-of-range camera value") {
    j["camera"]["bits"] = 40;
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "camera.bits");
    CHECK(e.line() == line_of(text, "\"bits\""));
    CHECK(e.message() == "expected an integer in [1, 32], got 40");
  }
  SUBCASE("a missing directory or capture.json is an IoError naming it") {
    fs::path missing = dir.path / "nope";
    auto e = io_error_of([&] { (void)hcsl::read_capture(missing); });
    CHECK(contains(e.what(), missing.string()));
    fs::remove(dir.path / "capture.json");
    auto e2 = io_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(contains(e2.what(), json_name));
  }
}

TEST_CASE("capture: a frame of the wrong size is an IoError naming the file and both sizes") {
  TempDir dir;
  Capture c = make_capture();
  write_images(dir.path, c);
  hcsl::write_exr(dir.path / c.frames[1].file, frame_image(1, 4, 4));
  hcsl::write_capture_json(dir.path, c);
  Capture back = hcsl::read_capture(dir.path);  // sizes are checked when frames load
  CHECK_NOTHROW((void)hcsl::load_capture_frame(back, 0));
  auto e = io_error_of([&] { (void)hcsl::load_capture_frame(back, 1); });
  CHECK(e.path() == (dir.path / "frame_000.exr").string());
  CHECK(std::string(e.what()) == (dir.path / "frame_000.exr").string() +
                                     ": frame is 4 x 4 px, capture.json expects 6 x 10 (width x "
                                     "height)");
}

TEST_CASE("capture: write_capture_json validates first") {
  TempDir dir;
  const std::string json_name = (dir.path / "capture.json").string();
  SUBCASE("3 codes, 2 frames") {
    Capture c = make_capture();
    c.frames.pop_back();
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.file() == json_name);
    CHECK(e.key_path() == "frames");
    CHECK(contains(e.message(), "3 codes but no frame for pattern 1"));
  }
  SUBCASE("a code of the wrong length") {
    Capture c = make_capture();
    c.pattern_sets[0].codes[1] = {1, 0, 1};
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "pattern_sets[0].codes[1]");
    CHECK(e.message() == "expected 4 entries (stripes), got 3");
  }
  SUBCASE("duplicate pattern frames") {
    Capture c = make_capture();
    c.frames[0].pattern = 1;
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "frames[2]");
    CHECK(e.message() == "pattern 1 of set 'white' has more than one frame");
  }
  SUBCASE("a wrong frame height") {
    Capture c = make_capture();
    c.geometry.frame_height_px = 5;
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "geometry.frame_height_px");
    CHECK(e.message() == "expected 10 (voxels along z x binning), got 5");
  }
  SUBCASE("rows and columns along the view direction") {
    Capture c = make_capture();
    c.geometry.frame_rows_axis = "x";
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "geometry.frame_rows_axis");
  }
  SUBCASE("the light along the view direction") {
    Capture c = make_capture();
    c.geometry.view_direction = "-z";
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "geometry.view_direction");
  }
  SUBCASE("axis names read_capture would refuse") {
    Capture c = make_capture();
    c.geometry.frame_rows_axis = "w";
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "geometry.frame_rows_axis");
    CHECK(e.message() == "expected one of 'x', 'y', 'z', got 'w'");
    Capture c2 = make_capture();
    c2.geometry.light_direction = "z";  // a direction needs its sign
    auto e2 = config_error_of([&] { hcsl::write_capture_json(dir.path, c2); });
    CHECK(e2.key_path() == "geometry.light_direction");
    Capture c3 = make_capture();
    c3.geometry.stripe_axis = "";
    auto e3 = config_error_of([&] { hcsl::write_capture_json(dir.path, c3); });
    CHECK(e3.key_path() == "geometry.stripe_axis");
  }
  SUBCASE("an empty or duplicated set name") {
    Capture c = make_capture();
    c.pattern_sets.push_back(c.pattern_sets[0]);
    auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e.key_path() == "pattern_sets[1].name");
    CHECK(e.message() == "duplicate set name 'white'");
    c.pattern_sets.pop_back();
    c.pattern_sets[0].name.clear();
    auto e2 = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
    CHECK(e2.key_path() == "pattern_sets[0].name");
  }
  // Nothing was written by the failed calls.
  CHECK_FALSE(fs::exists(dir.path / "capture.json"));
}

TEST_CASE("capture: code strings round trip") {
  CHECK(hcsl::code_to_string({0, 1, 1, 0, 1}) == "01101");
  CHECK(hcsl::code_to_string({}).empty());
  CHECK(hcsl::code_from_string("0110") == std::vector<std::uint8_t>{0, 1, 1, 0});
  CHECK(hcsl::code_from_string("").empty());
  try {
    (void)hcsl::code_from_string("1021");
    FAIL("expected hcsl::ValueError");
  } catch (const hcsl::ValueError& e) {
    CHECK(std::string(e.what()) == "stripe code has '2' at position 2 (expected only 0 and 1)");
  }
  CHECK_THROWS_AS((void)hcsl::code_from_string("01 1"), hcsl::ValueError);

  std::mt19937 rng(20240611u);
  std::uniform_int_distribution<int> length(1, 96), bit(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> code(static_cast<std::size_t>(length(rng)));
    std::string expected;
    for (auto& v : code) {
      v = static_cast<std::uint8_t>(bit(rng));
      expected += v ? '1' : '0';
    }
    std::string text = hcsl::code_to_string(code);
    REQUIRE(text == expected);
    REQUIRE(hcsl::code_from_string(text) == code);
  }
}

TEST_CASE("capture: set names, duplicate frame files and per-set dark frames") {
  CHECK(hcsl::is_valid_set_name("white"));
  CHECK(hcsl::is_valid_set_name("red_610-750.v2"));
  CHECK_FALSE(hcsl::is_valid_set_name(""));
  CHECK_FALSE(hcsl::is_valid_set_name("a/b"));
  CHECK_FALSE(hcsl::is_valid_set_name(".."));
  CHECK_FALSE(hcsl::is_valid_set_name(std::string(65, 'a')));
}
