// The data set writer: layout, dataset.json, determinism across thread counts, bad input, the
// video route and the composites' translation/occlusion, and how hard the chips are (1-NN).
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/random.hpp"
#include "tests/test_support.hpp"
#include "vehicles/dataset_writer.hpp"
#include "vehicles/samples.hpp"

using namespace hcsl;
using namespace hcsl::vehicles;
namespace fs = std::filesystem;

namespace {

std::map<std::string, std::string> read_tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file())
      files[fs::relative(e.path(), root).string()] = read_text_file(e.path());
  return files;
}

DatasetOptions small_chips() {
  DatasetOptions o;
  o.counts = {5, 3, 2};
  o.size = 32;
  o.supersampling = 2;
  o.seed = 11;
  return o;
}

bool no_leftovers(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return false;
  return true;
}

}  // namespace

TEST_CASE("vehicles: chips: the layout and counts and dataset.json are exactly as requested") {
  test::TempDir tmp;
  const fs::path out = tmp.path / "chips";
  const DatasetSummary s = write_vehicle_dataset(small_chips(), out, false);
  CHECK(s.images == 10);
  const auto json = nlohmann::json::parse(read_text_file(out / "dataset.json"));
  CHECK(json["format"] == "hcsl-dataset");
  CHECK(json["version"] == 1);
  CHECK(json["kind"] == "chips");
  CHECK(json["classes"] ==
        nlohmann::json({"full_size_pickup", "compact_sedan", "mid_size_pickup"}));
  CHECK(json["image_size"] == nlohmann::json({32, 32}));
  CHECK(json["count_per_class"] == nlohmann::json({5, 3, 2}));
  CHECK(json["value_scale"].get<double>() > 0.0);
  CHECK(json["generator"]["seed"] == 11);
  CHECK(json["generator"]["size"] == 32);
  CHECK(json["generator"]["hcsl_version"].is_string());
  // Round trip: what is written parses back to the same document.
  CHECK(nlohmann::json::parse(json.dump()) == json);
  REQUIRE(json["images"].size() == 10);

  std::vector<std::string> top;
  for (const auto& e : fs::directory_iterator(out)) top.push_back(e.path().filename().string());
  std::sort(top.begin(), top.end());
  CHECK(top == std::vector<std::string>{".hcsl-output", "compact_sedan", "dataset.json",
                                        "full_size_pickup", "mid_size_pickup"});
  const int expected[3] = {5, 3, 2};
  int listed = 0;
  for (int c = 0; c < 3; ++c) {
    const std::string name = json["classes"][c];
    int files = 0;
    for (const auto& e : fs::directory_iterator(out / name)) {
      ++files;
      CHECK(e.path().extension() == ".png");
      CHECK(e.path().filename().string().rfind(name + "_", 0) == 0);
    }
    CHECK(files == expected[c]);
    for (int i = 0; i < expected[c]; ++i) {
      const auto& entry = json["images"][listed++];
      CHECK(entry["file"] == image_relative_path(c, i));
      CHECK(entry["class"] == c);
      int bits = 0;
      const Image img = read_png(out / entry["file"].get<std::string>(), &bits);
      CHECK(bits == 16);
      CHECK(img.width == 32);
      CHECK(img.height == 32);
    }
  }
  CHECK(image_relative_path(1, 7) == "compact_sedan/compact_sedan_0007.png");
}

TEST_CASE(
    "vehicles: the same seed gives identical bytes with 1 and 2 threads and another seed differs") {
  test::TempDir tmp;
  DatasetOptions o = small_chips();
  o.netd_mk = 60.0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    write_vehicle_dataset(o, tmp.path / "t1", false);
  }
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    write_vehicle_dataset(o, tmp.path / "t2", false);
  }
  const auto a = read_tree(tmp.path / "t1"), b = read_tree(tmp.path / "t2");
  CHECK(a.size() == 12);  // 10 images, dataset.json and the .hcsl-output marker
  CHECK(a == b);
  o.seed = 12;
  write_vehicle_dataset(o, tmp.path / "t3", false);
  const auto c = read_tree(tmp.path / "t3");
  CHECK(c.at("compact_sedan/compact_sedan_0000.png") !=
        a.at("compact_sedan/compact_sedan_0000.png"));
  // Composites and video are deterministic too.
  for (DatasetKind kind : {DatasetKind::Video, DatasetKind::Composite}) {
    DatasetOptions v;
    v.kind = kind;
    v.counts = {3, 2, 2};
    v.size = kind == DatasetKind::Video ? 16 : 64;
    v.frames_per_lap = 8;
    v.supersampling = 1;
    v.fpn_mk = 30.0;
    if (kind == DatasetKind::Composite) v.occlusion = 0.2, v.translate_px = 5.0;
    const fs::path p1 = tmp.path / (std::string("k1") + kind_name(kind));
    const fs::path p2 = tmp.path / (std::string("k2") + kind_name(kind));
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      write_vehicle_dataset(v, p1, false);
    }
    {
      tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
      write_vehicle_dataset(v, p2, false);
    }
    CAPTURE(kind_name(kind));
    CHECK(read_tree(p1) == read_tree(p2));
  }
}

TEST_CASE("vehicles: bad input gives one clear error and leaves nothing behind") {
  test::TempDir tmp;
  const fs::path out = tmp.path / "bad";
  auto expect_error = [&](DatasetOptions o, const std::string& fragment) {
    std::string message;
    try {
      write_vehicle_dataset(o, out, false);
    } catch (const ValueError& e) {
      message = e.what();
    }
    CAPTURE(message);
    CHECK(message.find(fragment) != std::string::npos);
    CHECK(!fs::exists(out));
    CHECK(no_leftovers(tmp.path));
  };
  DatasetOptions o = small_chips();
  o.counts = {5, 3};
  expect_error(o, "--counts needs 3 numbers");
  o.counts = {5, -1, 2};
  expect_error(o, "must not be negative");
  o.counts = {0, 0, 0};
  expect_error(o, "empty");
  o = small_chips();
  o.size = -4;
  expect_error(o, "--size must be positive");
  o.size = 48;
  expect_error(o, "power of two");
  o = small_chips();
  o.pixel_size_m = 0.05;
  expect_error(o, "too small");
  o = small_chips();
  o.occlusion = 0.3;
  expect_error(o, "composites only");
  o = small_chips();
  o.elevation_deg = 88.0;
  expect_error(o, "elevation");
  CHECK_THROWS_WITH_AS(parse_kind("movie"),
                       "unknown dataset kind 'movie'; expected chips, video or composite",
                       ValueError);
  // An existing non-empty output is refused without --overwrite, and left as it was.
  fs::create_directories(out);
  test::write_text(out / "keep.txt", "x");
  CHECK_THROWS_AS(write_vehicle_dataset(small_chips(), out, false), IoError);
  CHECK(fs::exists(out / "keep.txt"));
  CHECK(no_leftovers(tmp.path));
  // Not a directory hcsl wrote (no .hcsl-output marker): refused even with --overwrite.
  CHECK_THROWS_AS(write_vehicle_dataset(small_chips(), out, true), IoError);
  CHECK(fs::exists(out / "keep.txt"));
  test::write_text(out / ".hcsl-output", "hcsl output directory\n");
  write_vehicle_dataset(small_chips(), out, true);
  CHECK(!fs::exists(out / "keep.txt"));
  CHECK(fs::exists(out / "dataset.json"));
}

TEST_CASE(
    "vehicles: video: the vehicle stays inside the patch and its heading follows the route "
    "tangent") {
  DatasetOptions o;
  o.kind = DatasetKind::Video;
  o.counts = {40, 40, 40};
  o.frames_per_lap = 40;
  o.supersampling = 1;
  o = resolve(o);
  validate(o);
  const SampleRenderer r(o);
  CHECK(image_width_px(o) == 256);
  CHECK(image_height_px(o) == 64);
  for (int c = 0; c < 3; ++c) {
    double previous_x = 0, previous_y = 0, min_heading = 360, max_heading = 0;
    for (int f = 0; f <= 40; ++f) {
      const Sample s = r.video_frame(c, f % 40);
      REQUIRE(s.value.width == 256);
      REQUIRE(s.value.height == 64);
      double border = 0.0, inside = 0.0;
      for (int row = 0; row < 64; ++row)
        for (int col = 0; col < 256; ++col) {
          const float m = s.vehicle_mask.at(row, col);
          inside += m;
          if (row == 0 || row == 63 || col == 0 || col == 255) border += m;
        }
      CAPTURE(c);
      CAPTURE(f);
      CHECK(border == 0.0);
      CHECK(inside > 100.0);
      const double x = s.meta["position_m"][0], y = s.meta["position_m"][1];
      const double heading = s.meta["heading_deg"];
      min_heading = std::min(min_heading, heading);
      max_heading = std::max(max_heading, heading);
      if (f > 0) {  // the displacement since the last frame points along the heading (+-1 step)
        const double dx = x - previous_x, dy = y - previous_y;
        const double move = std::atan2(dy, dx) * 180.0 / M_PI;
        double diff = std::fmod(std::abs(move - heading) + 360.0, 360.0);
        diff = std::min(diff, 360.0 - diff);
        CHECK(diff < 25.0);
      }
      previous_x = x;
      previous_y = y;
    }
    CHECK(max_heading - min_heading > 300.0);  // all rotation angles in one lap
  }
}

TEST_CASE(
    "vehicles: composites: translation moves the vehicle and the occluder hides the requested "
    "fraction") {
  DatasetOptions o;
  o.kind = DatasetKind::Composite;
  o.counts = {4, 4, 4};
  o.supersampling = 2;
  o.netd_mk = 0.0;
  o.translate_px = 60.0;
  o = resolve(o);
  validate(o);
  const SampleRenderer r(o);
  for (int i = 0; i < 4; ++i) {
    const Sample s = r.composite(i % 3, i);
    double sum = 0, sc = 0, sr = 0;
    for (int row = 0; row < 256; ++row)
      for (int col = 0; col < 256; ++col) {
        const double m = s.vehicle_mask.at(row, col);
        sum += m, sc += m * (col + 0.5), sr += m * (row + 0.5);
      }
    const double tx = s.meta["translation_px"][0], ty = s.meta["translation_px"][1];
    CAPTURE(i);
    // The silhouette's centroid is near the translated centre (it is not symmetric: +-4 px).
    CHECK(std::abs(sc / sum - (128.0 + tx)) < 4.0);
    CHECK(std::abs(sr / sum - (128.0 + ty)) < 4.0);
  }
  o.translate_px = 0.0;
  for (double f : {0.1, 0.3, 0.5}) {
    o.occlusion = f;
    o.vehicles_per_image = 2;
    const SampleRenderer ro(o);
    for (int i = 0; i < 3; ++i) {
      const Sample s = ro.composite(i, i);
      CAPTURE(f);
      CHECK(s.meta["occlusion_target"] == f);
      MESSAGE("occlusion target " << f << ": measured "
                                  << s.meta["occlusion_fraction"].get<double>());
      CHECK(std::abs(s.meta["occlusion_fraction"].get<double>() - f) < 0.02);
      CHECK(s.meta["vehicles"].size() == 2);
    }
  }
}

TEST_CASE("vehicles: how hard the chips are: 1-nearest-neighbour accuracy in pixel space") {
  // The default data set (thesis counts 196/86/82, 64 x 64, NETD 50 mK), stratified 70/30 split.
  DatasetOptions o = resolve(DatasetOptions{});
  validate(o);
  const SampleRenderer r(o);
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  const auto start = std::chrono::steady_clock::now();
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < o.counts[static_cast<std::size_t>(c)]; ++i) {
      x.push_back(r.chip(c, i).value.data);
      y.push_back(c);
    }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  MESSAGE("rendered " << x.size() << " chips on one thread in " << seconds << " s ("
                      << 1e3 * seconds / static_cast<double>(x.size()) << " ms per chip)");
  // Stratified split by a seeded shuffle inside each class.
  Rng rng(2024);
  std::vector<int> train, test;
  for (int c = 0; c < 3; ++c) {
    std::vector<int> idx;
    for (int k = 0; k < static_cast<int>(y.size()); ++k)
      if (y[static_cast<std::size_t>(k)] == c) idx.push_back(k);
    for (std::size_t k = idx.size(); k > 1; --k)
      std::swap(idx[k - 1], idx[static_cast<std::size_t>(rng.next() % k)]);
    const std::size_t n_train = (idx.size() * 7 + 5) / 10;
    train.insert(train.end(), idx.begin(), idx.begin() + static_cast<long>(n_train));
    test.insert(test.end(), idx.begin() + static_cast<long>(n_train), idx.end());
  }
  int correct = 0;
  int confusion[3][3] = {};
  for (int t : test) {
    double best = 1e300;
    int label = -1;
    for (int k : train) {
      double d = 0.0;
      const auto& a = x[static_cast<std::size_t>(t)];
      const auto& b = x[static_cast<std::size_t>(k)];
      for (std::size_t p = 0; p < a.size(); ++p) d += (a[p] - b[p]) * (a[p] - b[p]);
      if (d < best) best = d, label = y[static_cast<std::size_t>(k)];
    }
    correct += label == y[static_cast<std::size_t>(t)];
    ++confusion[y[static_cast<std::size_t>(t)]][label];
  }
  const double accuracy = static_cast<double>(correct) / static_cast<double>(test.size());
  std::ostringstream m;
  for (auto& row : confusion) m << " [" << row[0] << " " << row[1] << " " << row[2] << "]";
  MESSAGE("1-NN pixel-space test accuracy " << accuracy << " on " << test.size()
                                            << " chips; confusion (rows true):" << m.str());
  // Learnable, but not trivially so for a nearest-neighbour rule (measured 0.97 with these
  // defaults; the mid-size pickup is the class it confuses). A drop below 0.9 means the classes
  // got much harder to tell apart; docs/vehicles.md has the numbers.
  CHECK(accuracy > 0.9);
}
