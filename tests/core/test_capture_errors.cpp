// The capture format: every invalid capture gives one clear error naming the key or file.
#include "tests/core/capture_fixtures.hpp"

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
    j["version"] = 3;
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "version");
    CHECK(e.line() == line_of(text, "\"version\""));
    CHECK(e.message() == "this hcsl reads capture format versions 1 and 2, got 3");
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
