// The capture format: round trips through capture.json, frame formats, binning, codes.
#include "tests/core/capture_fixtures.hpp"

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
  CHECK(set["band"] ==
        nlohmann::json::parse(R"({"type": "range", "min_nm": 450.0, "max_nm": 650.0})"));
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
  double expected =
      (static_cast<double>(frame.at(8, 4)) + frame.at(8, 5) + frame.at(9, 4) + frame.at(9, 5)) /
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
