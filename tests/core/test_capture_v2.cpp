// Capture format version 2 (calibrated geometry, per-stripe spectra): round trips, version 1
// unchanged byte for byte, the aligned layout as a calibrated geometry, the documented example,
// and one error naming the key for every bad case.
#include <cmath>
#include <limits>
#include <set>

#include "tests/core/capture_fixtures.hpp"
#include "tests/core/capture_v2_fixtures.hpp"

using namespace capture_v2_fixtures;

namespace {

const fs::path kData = fs::path(HCSL_SOURCE_DIR) / "tests" / "core" / "data";

std::set<std::string> keys_of(const nlohmann::json& object) {
  std::set<std::string> out;
  for (const auto& item : object.items()) out.insert(item.key());
  return out;
}

void check_same_rotation(const hcsl::Rotation3d& a, const hcsl::Rotation3d& b) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) CHECK(a[i][j] == b[i][j]);
}

void check_same_v2(const Capture& a, const Capture& b) {
  check_same(a, b);
  REQUIRE(a.geometry.calibrated.has_value());
  REQUIRE(b.geometry.calibrated.has_value());
  const auto &ca = *a.geometry.calibrated, &cb = *b.geometry.calibrated;
  CHECK(ca.volume.origin_mm == cb.volume.origin_mm);
  check_same_rotation(ca.volume.rotation, cb.volume.rotation);
  CHECK(ca.camera.model == cb.camera.model);
  CHECK(ca.camera.focal_length_mm == cb.camera.focal_length_mm);
  CHECK(ca.camera.pixel_pitch_um == cb.camera.pixel_pitch_um);
  CHECK(ca.camera.f_number == cb.camera.f_number);
  CHECK(ca.camera.principal_point_px == cb.camera.principal_point_px);
  CHECK(ca.camera.radial_k1 == cb.camera.radial_k1);
  CHECK(ca.camera.radial_k2 == cb.camera.radial_k2);
  CHECK(ca.camera.pixel_pitch_at_object_um == cb.camera.pixel_pitch_at_object_um);
  CHECK(ca.camera.collection_solid_angle_sr == cb.camera.collection_solid_angle_sr);
  CHECK(ca.camera.position_mm == cb.camera.position_mm);
  check_same_rotation(ca.camera.rotation, cb.camera.rotation);
  CHECK(ca.projector.model == cb.projector.model);
  CHECK(ca.projector.stripes == cb.projector.stripes);
  CHECK(ca.projector.stripe_pitch_mm == cb.projector.stripe_pitch_mm);
  CHECK(ca.projector.throw_distance_mm == cb.projector.throw_distance_mm);
  CHECK(ca.projector.stripe_length_mm == cb.projector.stripe_length_mm);
  CHECK(ca.projector.dove_angle_deg == cb.projector.dove_angle_deg);
  CHECK(ca.projector.position_mm == cb.projector.position_mm);
  check_same_rotation(ca.projector.rotation, cb.projector.rotation);
  for (std::size_t s = 0; s < a.pattern_sets.size(); ++s) {
    CHECK(a.pattern_sets[s].scattering_factors == b.pattern_sets[s].scattering_factors);
    CHECK(a.pattern_sets[s].stripe_irradiance_relative ==
          b.pattern_sets[s].stripe_irradiance_relative);
    CHECK(a.pattern_sets[s].stripe_scattering_factors ==
          b.pattern_sets[s].stripe_scattering_factors);
  }
}

// The v1 variant the reference capture_v1_b.json was written from (by the v1 writer, before
// version 2 existed): two sets, per-set dark frames and scattering factors, no provenance.
Capture v1_variant_b() {
  Capture c = make_capture(".png");
  c.camera.noise = false;
  c.camera.bits = 32;
  c.camera.full_well_electrons = 30000.0;
  c.pattern_sets[0].band_min_nm = 0.0;
  c.pattern_sets[0].band_max_nm = 0.0;
  c.pattern_sets[0].dark_frames = {"dark_000.png"};
  hcsl::PatternSet red = c.pattern_sets[0];
  red.name = "red";
  red.band_min_nm = 610.0;
  red.band_max_nm = 1e5;
  red.codes = {{0, 0, 1, 1}};
  red.dn_per_unit_scattering_depth = 0.1 + 0.2;
  red.scattering_factors = {0.5, 1.0 / 3.0};
  red.dark_frames.clear();
  c.pattern_sets.push_back(red);
  c.frames.push_back({"red_000.png", "red", 0});
  c.ground_truth->absorption_per_mm.clear();
  c.provenance.reset();
  return c;
}

// write_capture_json must refuse `c` with one error, leaving no capture.json behind.
ConfigError write_error(const Capture& c) {
  TempDir dir;
  auto e = config_error_of([&] { hcsl::write_capture_json(dir.path, c); });
  CHECK_FALSE(fs::exists(dir.path / "capture.json"));
  CHECK(e.file() == (dir.path / "capture.json").string());
  return e;
}

// read_capture on `j` (the capture's images are in dir) must fail with one error.
ConfigError read_error(const fs::path& dir, const nlohmann::json& j) {
  put_json(dir, j);
  return config_error_of([&] { (void)hcsl::read_capture(dir); });
}

}  // namespace

TEST_CASE("capture v2: a full calibrated capture round-trips through capture.json") {
  TempDir dir;
  Capture c = make_v2_capture();
  CHECK(hcsl::capture_format_version(c) == 2);
  auto j = written_json(dir.path, c);
  Capture back = hcsl::read_capture(dir.path);
  check_same_v2(c, back);

  // Independent expectations on the file itself: version 2, v2 keys only, rotations as rows.
  CHECK(j["version"] == 2);
  const auto& g = j["geometry"];
  CHECK(keys_of(g) == std::set<std::string>{"camera", "model", "projector", "volume"});
  CHECK(g["model"] == "calibrated");
  CHECK(keys_of(g["volume"]) ==
        std::set<std::string>{"origin_mm", "rotation", "voxel_size_mm", "voxels"});
  CHECK(g["volume"]["voxels"] == nlohmann::json::array({4, 3, 5}));
  CHECK(keys_of(g["camera"]) ==
        std::set<std::string>{"binning", "f_number", "focal_length_mm", "height_px", "model",
                              "pixel_pitch_um", "position_mm", "principal_point_px", "radial_k1",
                              "radial_k2", "rotation", "width_px"});
  CHECK(g["camera"]["width_px"] == 8);
  CHECK(g["camera"]["height_px"] == 6);
  CHECK(g["camera"]["binning"] == 2);
  // rotation_about(x, -90 deg): row 1 is (0, cos, sin) = (0, 0, 1) up to rounding.
  CHECK(g["camera"]["rotation"][1][2].get<double>() == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(g["camera"]["rotation"][2][1].get<double>() == doctest::Approx(-1.0).epsilon(1e-15));
  CHECK(keys_of(g["projector"]) == std::set<std::string>{"dove_angle_deg", "model", "position_mm",
                                                         "rotation", "stripe_length_mm",
                                                         "stripe_pitch_mm", "stripes",
                                                         "throw_distance_mm"});
  const auto& set = j["pattern_sets"][0];
  CHECK(set["stripe_irradiance_relative"] == nlohmann::json::array({1.0, 0.75, 0.5, 0.125}));
  CHECK(set["stripe_scattering_factors"][1] == nlohmann::json::array({0.1, 0.2, 0.3, 0.4}));
  // The frames are the camera's sensor: 8 x 6 px.
  Image frame = hcsl::load_capture_frame(back, 1);
  CHECK(frame.width == 8);
  CHECK(frame.height == 6);
  CHECK(hcsl::bin_superpixels(frame, back.geometry.binning).width == 4);

  // Writing what was read gives the same bytes.
  TempDir again;
  hcsl::write_capture_json(again.path, back);
  CHECK(read_text(again.path / "capture.json") == read_text(dir.path / "capture.json"));
}

TEST_CASE("capture v2: orthographic camera, collimated projector, defaults") {
  TempDir dir;
  Capture c = make_v2_capture(".png");
  auto& cal = *c.geometry.calibrated;
  cal.camera = {};
  cal.camera.model = hcsl::CalibratedCameraModel::orthographic;
  cal.camera.pixel_pitch_at_object_um = 125.0;
  cal.camera.collection_solid_angle_sr = 0.001;
  cal.camera.rotation = rotation_about({0.0, 1.0, 0.0}, 90.0);
  cal.projector.model = hcsl::CalibratedProjectorModel::collimated;
  cal.projector.throw_distance_mm = 0.0;
  cal.projector.stripe_length_mm.reset();
  cal.projector.dove_angle_deg = -200.0;
  c.pattern_sets[0].stripe_irradiance_relative.clear();
  c.pattern_sets[0].stripe_scattering_factors.clear();
  CHECK(hcsl::capture_format_version(c) == 2);  // calibrated: v2 without per-stripe keys too
  auto j = written_json(dir.path, c);
  Capture back = hcsl::read_capture(dir.path);
  check_same_v2(c, back);
  CHECK(keys_of(j["geometry"]["camera"]) ==
        std::set<std::string>{"binning", "collection_solid_angle_sr", "height_px", "model",
                              "pixel_pitch_at_object_um", "position_mm", "rotation", "width_px"});
  CHECK(keys_of(j["geometry"]["projector"]) == std::set<std::string>{"dove_angle_deg", "model",
                                                                     "position_mm", "rotation",
                                                                     "stripe_pitch_mm", "stripes"});
  CHECK_FALSE(j["pattern_sets"][0].contains("stripe_irradiance_relative"));
  // Absent principal point: the sensor's centre.
  CHECK(hcsl::principal_point_px(back.geometry) == std::array<double, 2>{4.0, 3.0});
  CHECK(hcsl::principal_point_px(make_v2_capture().geometry) == std::array<double, 2>{4.25, 2.875});
}

TEST_CASE("capture v2: version-1 captures read and write byte for byte as before") {
  // capture_v1_a.json and capture_v1_b.json were written by the version-1 writer (commit
  // "tests: v1 capture.json references ...") from make_capture() and v1_variant_b().
  for (auto [file, capture] : {std::pair{"capture_v1_a.json", make_capture()},
                               std::pair{"capture_v1_b.json", v1_variant_b()}}) {
    CAPTURE(file);
    const std::string reference = read_text(kData / file);
    REQUIRE(reference.size() > 1000);
    CHECK(hcsl::capture_format_version(capture) == 1);
    // Written now from the same in-memory capture: the same bytes.
    TempDir written;
    write_images(written.path, capture);
    hcsl::write_capture_json(written.path, capture);
    CHECK(read_text(written.path / "capture.json") == reference);
    // Read from the reference and written back: the same bytes, and the same meaning.
    TempDir dir;
    write_images(dir.path, capture);
    write_text(dir.path / "capture.json", reference);
    Capture back = hcsl::read_capture(dir.path);
    check_same(capture, back);
    CHECK_FALSE(back.geometry.calibrated.has_value());
    CHECK(back.geometry.model == "aligned-orthographic");
    TempDir again;
    hcsl::write_capture_json(again.path, back);
    CHECK(read_text(again.path / "capture.json") == reference);
    CHECK(nlohmann::json::parse(reference)["version"] == 1);
  }
}

TEST_CASE("capture v2: rotation checks measure |R R^T - I| and det") {
  // diag(1.01, 1, 1): R R^T - I = diag(0.0201, 0, 0).
  hcsl::Rotation3d scaled = hcsl::kIdentityRotation;
  scaled[0][0] = 1.01;
  CHECK(hcsl::rotation_orthonormality_error(scaled) == doctest::Approx(0.0201).epsilon(1e-12));
  CHECK(hcsl::rotation_determinant(scaled) == doctest::Approx(1.01).epsilon(1e-12));
  hcsl::Rotation3d mirror = hcsl::kIdentityRotation;
  mirror[2][2] = -1.0;
  CHECK(hcsl::rotation_orthonormality_error(mirror) == 0.0);
  CHECK(hcsl::rotation_determinant(mirror) == -1.0);
  // A rotation by 37 deg about an oblique axis: orthonormal to rounding, det 1.
  auto r = rotation_about({1.0, 2.0, -0.5}, 37.0);
  CHECK(hcsl::rotation_orthonormality_error(r) < 1e-15);
  CHECK(hcsl::rotation_determinant(r) == doctest::Approx(1.0).epsilon(1e-15));
}

TEST_CASE("capture v2: the aligned layout as a calibrated geometry keeps every stripe and pixel") {
  // The documented conventions, written out here independently: orthographic camera
  // col = cx + X / q, row = cy + Y / q; collimated stripe coordinate s_f = X_p / P + N / 2.
  auto local = [](const hcsl::Vec3d& world, const hcsl::Vec3d& origin, const hcsl::Rotation3d& r) {
    hcsl::Vec3d d{world[0] - origin[0], world[1] - origin[1], world[2] - origin[2]}, out{};
    for (int a = 0; a < 3; ++a) out[a] = r[0][a] * d[0] + r[1][a] * d[1] + r[2][a] * d[2];  // R^T d
    return out;
  };
  Capture c = make_capture();  // 4 x 3 x 5 voxels of 0.25 mm, binning 2, N = 4
  for (int stripes : {4, 8}) {
    CAPTURE(stripes);
    const auto cal = hcsl::calibrated_from_aligned(c.geometry, stripes, 0.002);
    CHECK(cal.camera.model == hcsl::CalibratedCameraModel::orthographic);
    CHECK(cal.camera.pixel_pitch_at_object_um == doctest::Approx(125.0));
    CHECK(cal.projector.model == hcsl::CalibratedProjectorModel::collimated);
    CHECK(hcsl::rotation_determinant(cal.camera.rotation) == 1.0);
    CHECK(hcsl::rotation_determinant(cal.projector.rotation) == 1.0);
    const double h = c.geometry.voxel_size_mm;
    const double cx = 0.5 * c.geometry.frame_width_px, cy = 0.5 * c.geometry.frame_height_px;
    int checked = 0;
    for (int i = 0; i < 4; ++i)
      for (int jy = 0; jy < 3; ++jy)
        for (int k = 0; k < 5; ++k) {
          const hcsl::Vec3d centre{(i + 0.5) * h, (jy + 0.5) * h, (k + 0.5) * h};
          auto cam = local(centre, cal.camera.position_mm, cal.camera.rotation);
          const double q = cal.camera.pixel_pitch_at_object_um / 1000.0;
          const double col = cx + cam[0] / q, row = cy + cam[1] / q;
          CHECK(cam[2] > 0.0);  // in front of the camera
          CHECK(static_cast<int>(std::floor(col / c.geometry.binning)) == jy);
          CHECK(static_cast<int>(std::floor(row / c.geometry.binning)) == k);
          auto p = local(centre, cal.projector.position_mm, cal.projector.rotation);
          const double s_f = p[0] / cal.projector.stripe_pitch_mm + 0.5 * stripes;
          // v1: stripe s lights x in [s nx h / N, (s+1) nx h / N); the centre is at s_f =
          // (i + 1/2) N / nx exactly.
          CHECK(s_f == doctest::Approx((i + 0.5) * stripes / 4.0).epsilon(1e-12));
          CHECK(p[2] > 0.0);  // downstream of the projector
          ++checked;
        }
    CHECK(checked == 60);
    // The converted geometry makes a valid version-2 capture with per-stripe spectra.
    Capture v2 = make_capture();
    v2.geometry.model = "calibrated";
    v2.geometry.calibrated = cal;
    for (auto& set : v2.pattern_sets) {
      set.stripes = stripes;
      for (auto& code : set.codes) code.resize(stripes, 1);
      set.stripe_irradiance_relative.assign(stripes, 0.5);
    }
    TempDir dir;
    write_images(dir.path, v2);
    hcsl::write_capture_json(dir.path, v2);
    check_same_v2(v2, hcsl::read_capture(dir.path));
  }
  // Camera on the -x side with rows along z and columns along y sees a mirror image.
  auto mirrored = c.geometry;
  mirrored.view_direction = "-x";
  CHECK_THROWS_AS((void)hcsl::calibrated_from_aligned(mirrored, 4, 0.002), hcsl::ValueError);
  CHECK_THROWS_AS((void)hcsl::calibrated_from_aligned(c.geometry, 4, 0.0), hcsl::ValueError);
}

TEST_CASE("capture v2: the documented example reads and means what the docs say") {
  TempDir dir;
  const std::string text = read_text(kData / "capture_v2_example.json");
  REQUIRE_FALSE(text.empty());
  write_text(dir.path / "capture.json", text);
  fs::create_directories(dir.path / "frames");
  for (const char* f : {"frames/white_0000.png", "frames/white_0001.png", "frames/white_0002.png",
                        "frames/dark.png"})
    hcsl::write_png(dir.path / f, Image(512, 512, 16.0f), 16);
  Capture c = hcsl::read_capture(dir.path);
  CHECK(hcsl::capture_format_version(c) == 2);
  const auto& g = c.geometry;
  REQUIRE(g.calibrated.has_value());
  const auto& cal = *g.calibrated;
  CHECK(g.volume_voxels == std::array<int, 3>{128, 128, 128});
  CHECK(g.voxel_size_mm == 0.1);
  CHECK(g.frame_width_px == 512);
  CHECK(g.binning == 2);
  CHECK(hcsl::load_capture_frame(c, 0).width == 512);
  // The volume's centre, origin + R (h n / 2), is the world origin; the tilt is 10 deg.
  hcsl::Vec3d centre{};
  for (int a = 0; a < 3; ++a)
    centre[a] =
        cal.volume.origin_mm[a] +
        6.4 * (cal.volume.rotation[a][0] + cal.volume.rotation[a][1] + cal.volume.rotation[a][2]);
  for (double v : centre) CHECK(std::fabs(v) < 1e-12);
  CHECK(std::acos(cal.volume.rotation[1][1]) * 180.0 / std::numbers::pi ==
        doctest::Approx(10.0).epsilon(1e-12));
  // The camera is 300 mm from the centre and looks at it (its z axis is R's third column).
  const auto& cr = cal.camera.rotation;
  const hcsl::Vec3d to_centre{-cal.camera.position_mm[0], -cal.camera.position_mm[1],
                              -cal.camera.position_mm[2]};
  const double distance = std::hypot(to_centre[0], to_centre[1], to_centre[2]);
  CHECK(distance == doctest::Approx(300.0));
  CHECK((cr[0][2] * to_centre[0] + cr[1][2] * to_centre[1] + cr[2][2] * to_centre[2]) / distance ==
        doctest::Approx(1.0));
  // Image rows go down: the camera's y axis (second column) is world -z.
  CHECK(cr[2][1] == -1.0);
  // Pinhole magnification f / d: the 12.8 mm volume spans 12.8 * 25 / 300 mm / 3.45 um = 309 px.
  CHECK(12.8 * cal.camera.focal_length_mm / distance / (cal.camera.pixel_pitch_um / 1000.0) ==
        doctest::Approx(309.18).epsilon(1e-4));
  // The projector: 45 deg elevation, its light (third column) passes through the centre at the
  // throw distance; the Dove angle turns the stripes by 45 deg.
  const auto& pr = cal.projector.rotation;
  const hcsl::Vec3d light{pr[0][2], pr[1][2], pr[2][2]};
  CHECK(std::asin(-light[2]) * 180.0 / std::numbers::pi == doctest::Approx(45.0));
  for (int a = 0; a < 3; ++a)
    CHECK(cal.projector.position_mm[a] + cal.projector.throw_distance_mm * light[a] ==
          doctest::Approx(0.0).scale(1.0));
  CHECK(cal.projector.model == hcsl::CalibratedProjectorModel::divergent);
  CHECK(2.0 * cal.projector.dove_angle_deg == 45.0);
  CHECK(cal.projector.stripes * cal.projector.stripe_pitch_mm == doctest::Approx(12.8));
  // Per-stripe irradiance: 1 - 0.2 ((s - 63.5) / 63.5)^2, to 4 decimals.
  const auto& g_s = c.pattern_sets[0].stripe_irradiance_relative;
  REQUIRE(g_s.size() == 128);
  for (int s = 0; s < 128; ++s)
    CHECK(g_s[s] == doctest::Approx(1.0 - 0.2 * std::pow((s - 63.5) / 63.5, 2)).epsilon(3e-5));
  // And it writes and reads back unchanged.
  TempDir again;
  hcsl::write_capture_json(again.path, c);
  fs::create_directories(again.path / "frames");
  for (const auto& e : fs::directory_iterator(dir.path / "frames"))
    fs::copy_file(e.path(), again.path / "frames" / e.path().filename());
  check_same_v2(c, hcsl::read_capture(again.path));
}

TEST_CASE("capture v2: each bad calibrated capture gives one error naming the key") {
  const Capture good = make_v2_capture();

  SUBCASE("a rotation that is not orthonormal") {
    Capture c = good;
    c.geometry.calibrated->camera.rotation[0][0] *= 1.01;  // row 0 no longer of unit length
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.camera.rotation");
    CHECK(contains(e.message(), "max |R R^T - I| = "));
    CHECK(contains(e.message(), "must be <= 1e-6"));
  }
  SUBCASE("a rotation with det -1") {
    Capture c = good;
    for (double& v : c.geometry.calibrated->projector.rotation[2]) v = -v;
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.projector.rotation");
    CHECK(contains(e.message(), "det = -1 (must be +1"));
  }
  SUBCASE("a rotation 2e-6 off in a file") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["volume"]["rotation"] = {{1.0, 0.0, 0.0}, {0.0, 1.000001, 0.0}, {0.0, 0.0, 1.0}};
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "geometry.volume.rotation");
    CHECK(contains(e.message(), "|R R^T - I| = 2e-06"));
  }
  SUBCASE("NaN in a pose") {
    Capture c = good;
    c.geometry.calibrated->camera.position_mm[1] = std::numeric_limits<double>::quiet_NaN();
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.camera.position_mm[1]");
    CHECK(contains(e.message(), "must be a finite number"));
    Capture c2 = good;
    c2.geometry.calibrated->volume.rotation[2][1] = std::numeric_limits<double>::infinity();
    CHECK(write_error(c2).key_path() == "geometry.volume.rotation[2][1]");
  }
  SUBCASE("stripe pitch 0") {
    Capture c = good;
    c.geometry.calibrated->projector.stripe_pitch_mm = 0.0;
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.projector.stripe_pitch_mm");
    CHECK(e.message() == "must be > 0, got 0");
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["projector"]["stripe_pitch_mm"] = 0;
    CHECK(read_error(dir.path, j).key_path() == "geometry.projector.stripe_pitch_mm");
  }
  SUBCASE("a divergent projector without a throw distance") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["projector"].erase("throw_distance_mm");
    std::string text = put_json(dir.path, j);
    auto e = config_error_of([&] { (void)hcsl::read_capture(dir.path); });
    CHECK(e.key_path() == "geometry.projector.throw_distance_mm");
    CHECK(contains(e.message(), "is required for projector.model 'divergent'"));
    CHECK(e.line() == line_of(text, "\"projector\""));
    Capture c = good;
    c.geometry.calibrated->projector.throw_distance_mm = 0.0;
    CHECK(write_error(c).key_path() == "geometry.projector.throw_distance_mm");
  }
  SUBCASE("a throw distance on a collimated projector") {
    Capture c = good;
    c.geometry.calibrated->projector.model = hcsl::CalibratedProjectorModel::collimated;
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.projector.throw_distance_mm");
    CHECK(contains(e.message(), "is only for projector.model 'divergent'"));
  }
  SUBCASE("binning that does not divide the sensor") {
    Capture c = good;
    c.geometry.binning = 4;  // 8 x 6 px: 6 is not a multiple of 4
    auto e = write_error(c);
    CHECK(e.key_path() == "geometry.camera.binning");
    CHECK(contains(e.message(), "4 does not divide the sensor of 8 x 6 px"));
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["camera"]["binning"] = 3;
    CHECK(read_error(dir.path, j).key_path() == "geometry.camera.binning");
  }
  SUBCASE("a pinhole key on an orthographic camera") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["camera"]["model"] = "orthographic";
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "geometry.camera.focal_length_mm");
    CHECK(e.message() == "is only for camera.model 'pinhole'; the model is 'orthographic'");
  }
  SUBCASE("stripe_irradiance_relative of the wrong length") {
    Capture c = good;
    c.pattern_sets[0].stripe_irradiance_relative.pop_back();
    auto e = write_error(c);
    CHECK(e.key_path() == "pattern_sets[0].stripe_irradiance_relative");
    CHECK(e.message() == "expected 4 values (one per stripe), got 3");
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["pattern_sets"][0]["stripe_irradiance_relative"].push_back(1.0);
    auto e2 = read_error(dir.path, j);
    CHECK(e2.key_path() == "pattern_sets[0].stripe_irradiance_relative");
    CHECK(e2.message() == "expected 4 values (one per stripe), got 5");
  }
  SUBCASE("a negative stripe irradiance") {
    Capture c = good;
    c.pattern_sets[0].stripe_irradiance_relative[2] = -0.5;
    CHECK(write_error(c).key_path() == "pattern_sets[0].stripe_irradiance_relative[2]");
  }
  SUBCASE("stripe_scattering_factors: one list per grid, N factors in [0, 1]") {
    Capture c = good;
    c.pattern_sets[0].stripe_scattering_factors.pop_back();
    auto e = write_error(c);
    CHECK(e.key_path() == "pattern_sets[0].stripe_scattering_factors");
    CHECK(e.message() ==
          "needs ground_truth and one list per ground-truth grid: expected 2 lists, got 1");
    Capture c2 = good;
    c2.pattern_sets[0].stripe_scattering_factors[1].push_back(0.5);
    CHECK(write_error(c2).key_path() == "pattern_sets[0].stripe_scattering_factors[1]");
    Capture c3 = good;
    c3.pattern_sets[0].stripe_scattering_factors[0][3] = 1.5;
    CHECK(write_error(c3).key_path() == "pattern_sets[0].stripe_scattering_factors[0][3]");
  }
  SUBCASE("a set whose stripes differ from the projector's") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["geometry"]["projector"]["stripes"] = 8;
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "pattern_sets[0].stripes");
    CHECK(contains(e.message(), "differs from geometry.projector.stripes (8)"));
  }
  SUBCASE("version-1 keys in a version-2 file") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    for (const char* key : {"light_direction", "frame_width_px", "volume_voxels"}) {
      CAPTURE(key);
      auto bad = j;
      bad["geometry"][key] =
          key == std::string("light_direction") ? nlohmann::json("+z") : nlohmann::json(8);
      auto e = read_error(dir.path, bad);
      CHECK(e.key_path() == std::string("geometry.") + key);
      CHECK(contains(e.message(), "is a version-1 key"));
    }
  }
  SUBCASE("per-stripe spectra on the aligned geometry") {
    Capture c = make_capture();
    c.pattern_sets[0].stripe_irradiance_relative = {1.0, 1.0, 1.0, 1.0};
    CHECK(hcsl::capture_format_version(c) == 2);
    auto e = write_error(c);
    CHECK(e.key_path() == "pattern_sets[0].stripe_irradiance_relative");
    CHECK(contains(e.message(), "calibrated_from_aligned"));
  }
  SUBCASE("version 3") {
    TempDir dir;
    auto j = written_json(dir.path, good);
    j["version"] = 3;
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "version");
    CHECK(e.message() == "this hcsl reads capture format versions 1 and 2, got 3");
  }
}

TEST_CASE("capture v2: version-2 keys in a version-1 file give one error naming the key") {
  TempDir dir;
  Capture v1 = make_capture();
  auto j = written_json(dir.path, v1);
  SUBCASE("a projector in the geometry") {
    j["geometry"]["projector"] = {{"model", "collimated"}};
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "geometry.projector");
    CHECK(contains(e.message(), "is a version-2 key"));
    CHECK(contains(e.message(), "\"version\": 1"));
  }
  SUBCASE("geometry.model 'calibrated'") {
    j["geometry"]["model"] = "calibrated";
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "geometry.model");
    CHECK(contains(e.message(), "version 2"));
  }
  SUBCASE("per-stripe spectra") {
    j["pattern_sets"][0]["stripe_irradiance_relative"] = {1.0, 1.0, 1.0, 1.0};
    auto e = read_error(dir.path, j);
    CHECK(e.key_path() == "pattern_sets[0].stripe_irradiance_relative");
    CHECK(contains(e.message(), "is a version-2 key"));
  }
  SUBCASE("a whole v2 file relabelled as version 1") {
    TempDir dir2;
    auto j2 = written_json(dir2.path, make_v2_capture());
    j2["version"] = 1;
    auto e = read_error(dir2.path, j2);
    CHECK(e.key_path() == "geometry.model");
  }
}

TEST_CASE("capture v2: code that needs version 1 refuses a calibrated capture") {
  TempDir dir;
  written_json(dir.path, make_v2_capture());
  Capture c = hcsl::read_capture(dir.path);
  auto e = config_error_of([&] { hcsl::require_aligned_geometry(c, "the aligned operator"); });
  CHECK(e.file() == (dir.path / "capture.json").string());
  CHECK(e.key_path() == "geometry.model");
  CHECK(contains(e.message(), "'calibrated' (capture format version 2)"));
  CHECK(contains(e.message(), "the aligned operator needs 'aligned-orthographic'"));
  CHECK_NOTHROW(hcsl::require_aligned_geometry(make_capture(), "the aligned operator"));
}

TEST_CASE("capture v2: a version-1 file relabelled as version 2 names geometry.model") {
  TempDir dir;
  auto j = written_json(dir.path, make_capture());
  j["version"] = 2;
  auto e = read_error(dir.path, j);
  CHECK(e.key_path() == "geometry.model");
  CHECK(e.message() ==
        "'aligned-orthographic' is capture format version 1; this file says \"version\": 2");
}
