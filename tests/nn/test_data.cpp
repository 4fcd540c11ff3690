// Dataset readers and their errors, the split, the smashed filter, confusion matrices, and a
// trained model written and read back.
#include <doctest/doctest.h>
#include <zlib.h>

#include <Eigen/Dense>
#include <fstream>
#include <limits>
#include <random>
#include <set>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "nn/classifier.hpp"
#include "nn/dataset.hpp"
#include "nn/model_io.hpp"
#include "nn/smashed_filter.hpp"
#include "tests/test_support.hpp"

using namespace hcsl::nn;
namespace fs = std::filesystem;
using hcsl::test::TempDir;
using hcsl::test::write_text;

namespace {

// Class c: a bright square at a class-specific place plus noise (8-bit PNG, w x h).
void write_folder_dataset(const fs::path& dir, const std::vector<std::string>& classes,
                          int per_class, int w, int h, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 60.0f);
  for (std::size_t c = 0; c < classes.size(); ++c) {
    fs::create_directories(dir / classes[c]);
    for (int k = 0; k < per_class; ++k) {
      hcsl::Image img(w, h);
      for (auto& v : img.data) v = u(rng);
      int x0 = static_cast<int>(c) * w / static_cast<int>(classes.size());
      for (int r = 0; r < h / 2; ++r)
        for (int q = x0; q < x0 + w / static_cast<int>(classes.size()); ++q) img.at(r, q) += 150.0f;
      char name[32];
      std::snprintf(name, sizeof name, "img_%03d.png", k);
      hcsl::write_png(dir / classes[c] / name, img, 8);
    }
  }
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

void put32(std::vector<unsigned char>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<unsigned char>(x >> s));
}

}  // namespace

TEST_CASE("nn.data: folder dataset: manifest class order, sorted files, labels") {
  TempDir t;
  write_folder_dataset(t.path, {"ram", "corolla", "frontier"}, 4, 8, 8, 1);
  write_text(
      t.path / "dataset.json",
      R"({"format": "hcsl-dataset", "version": 1, "classes": ["ram", "corolla", "frontier"], "generator": {"x": 1}})");
  Dataset d = read_image_folder(t.path);
  CHECK(d.class_names == std::vector<std::string>{"ram", "corolla", "frontier"});
  CHECK(d.size() == 12);
  CHECK(d.pixels() == 64);
  CHECK(d.labels[0] == 0);
  CHECK(d.labels[4] == 1);
  CHECK(d.sample_names[5] == "corolla/img_001.png");
  // without the manifest: sorted folder names
  fs::remove(t.path / "dataset.json");
  Dataset e = read_image_folder(t.path);
  CHECK(e.class_names == std::vector<std::string>{"corolla", "frontier", "ram"});
}

TEST_CASE(
    "nn.data: folder dataset errors: mixed sizes, empty class, unknown class in the manifest") {
  {
    TempDir t;
    write_folder_dataset(t.path, {"a", "b"}, 2, 8, 8, 1);
    hcsl::write_png(t.path / "b" / "zz.png", hcsl::Image(16, 8), 8);
    CHECK_THROWS_WITH_AS(read_image_folder(t.path),
                         doctest::Contains("zz.png: image is 16 x 8, expected 8 x 8"),
                         hcsl::ValueError);
  }
  {
    TempDir t;
    write_folder_dataset(t.path, {"a", "b"}, 2, 8, 8, 1);
    fs::create_directories(t.path / "c");
    CHECK_THROWS_WITH_AS(read_image_folder(t.path),
                         doctest::Contains("class folder 'c' has no .png"), hcsl::ValueError);
  }
  {
    TempDir t;
    write_folder_dataset(t.path, {"a", "b"}, 2, 8, 8, 1);
    write_text(t.path / "dataset.json",
               R"({"format": "hcsl-dataset", "version": 1, "classes": ["a", "x"]})");
    auto e = hcsl::test::config_error_of([&] { read_image_folder(t.path); });
    CHECK(e.key_path() == "classes[1]");
    CHECK(std::string(e.what()).find("unknown class 'x'") != std::string::npos);
  }
}

TEST_CASE("nn.data: IDX images + labels (plain and gzip) and CSV (header, .csv.gz)") {
  TempDir t;
  std::vector<unsigned char> img, lab;
  put32(img, 0x803);
  put32(img, 3);
  put32(img, 2);
  put32(img, 2);
  for (int i = 0; i < 12; ++i) img.push_back(static_cast<unsigned char>(i * 10));
  put32(lab, 0x801);
  put32(lab, 3);
  lab.push_back(7);
  lab.push_back(2);
  lab.push_back(7);
  write_bytes(t.path / "img.idx", img);
  write_bytes(t.path / "lab.idx", lab);
  Dataset d = read_dataset(t.path / "img.idx", t.path / "lab.idx");
  CHECK(d.size() == 3);
  CHECK(d.width == 2);
  CHECK(d.class_names == std::vector<std::string>{"2", "7"});
  CHECK(d.labels == std::vector<int>{1, 0, 1});
  CHECK(d.images(3, 1) == 70.0f);
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "img.idx"), doctest::Contains("--labels"),
                       hcsl::ValueError);
  // gzip the labels file: read transparently
  gzFile gz = gzopen((t.path / "lab.idx.gz").c_str(), "wb");
  gzwrite(gz, lab.data(), static_cast<unsigned>(lab.size()));
  gzclose(gz);
  CHECK(read_dataset(t.path / "img.idx", t.path / "lab.idx.gz").labels == d.labels);
  write_bytes(t.path / "short.idx", {0, 0, 8, 1, 0, 0, 0, 5, 1});
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "img.idx", t.path / "short.idx"),
                       doctest::Contains("expected 3 labels"), hcsl::IoError);

  write_text(t.path / "a.csv", "p0,p1,p2,p3,label\n1,2,3,4,cat\n5,6,7,8,dog\n0,0,1,1,cat\n");
  Dataset c = read_dataset(t.path / "a.csv");
  CHECK(c.size() == 3);
  CHECK(c.pixels() == 4);
  CHECK(c.width == 2);
  CHECK(c.class_names == std::vector<std::string>{"cat", "dog"});
  CHECK(c.labels == std::vector<int>{0, 1, 0});
  write_text(t.path / "bad.csv", "1,2,3,4,0\n1,2,3,0\n");
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "bad.csv"),
                       doctest::Contains("bad.csv:2: row has 3 pixel values, expected 4"),
                       hcsl::ValueError);
  std::string digits = "/usr/lib/python3/dist-packages/sklearn/datasets/data/digits.csv.gz";
  if (fs::exists(digits)) {
    Dataset g = read_dataset(digits);
    CHECK(g.size() == 1797);
    CHECK(g.pixels() == 64);
    CHECK(g.classes() == 10);
    CHECK(g.images(2, 0) == 5.0f);  // first row: 0,0,5,13,...
  }
}

TEST_CASE("nn.data: a non-finite CSV value names the file, line and column") {
  TempDir t;
  // Line 1 is a header, line 3 holds the NaN in its third column.
  write_text(t.path / "nan.csv", "p0,p1,p2,p3,label\n1,2,3,4,0\n5,6,nan,8,1\n0,0,1,1,0\n");
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "nan.csv"),
                       doctest::Contains("nan.csv:3: column 3: pixel value 'nan' is not a finite"),
                       hcsl::ValueError);
  write_text(t.path / "inf.csv", "1,2,3,4,0\n1,-inf,3,4,1\n");
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "inf.csv"),
                       doctest::Contains("inf.csv:2: column 2: pixel value '-inf'"),
                       hcsl::ValueError);
  // 1e39 is a finite double but infinite as the float the dataset stores.
  write_text(t.path / "big.csv", "1,2,3,1e39,0\n1,2,3,4,1\n");
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "big.csv"),
                       doctest::Contains("big.csv:1: column 4: pixel value '1e39'"),
                       hcsl::ValueError);
  // Labels that read as non-finite numbers are names, so the classes stay sortable.
  write_text(t.path / "names.csv", "1,2,3,4,nan\n1,2,3,5,1\n1,2,3,6,nan\n");
  Dataset d = read_dataset(t.path / "names.csv");
  CHECK(d.class_names == std::vector<std::string>{"1", "nan"});
  CHECK(d.labels == std::vector<int>{1, 0, 1});
  // check_finite on any dataset names the source, the sample and the pixel (x, y).
  d.images(2, 1) = std::numeric_limits<float>::infinity();  // 2 x 2 images: pixel (0, 1)
  CHECK_THROWS_WITH_AS(check_finite(d), doctest::Contains("names.csv: row 1: pixel (0, 1)"),
                       hcsl::ValueError);
}

TEST_CASE("nn.data: an IDX header whose size overflows 64 bits names the file and the dims") {
  TempDir t;
  // 65536 images of 2^24 x 2^24 pixels: 2^16 * 2^48 = 2^64 bytes wraps to 0, so a 16-byte file
  // would pass a size check done modulo 2^64 and then ask for 2^64 bytes of memory.
  std::vector<unsigned char> img, lab;
  put32(img, 0x803);
  put32(img, 65536);
  put32(img, 1u << 24);
  put32(img, 1u << 24);
  put32(lab, 0x801);
  put32(lab, 65536);
  lab.resize(8 + 65536, 0);
  write_bytes(t.path / "huge.idx", img);
  write_bytes(t.path / "lab.idx", lab);
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "huge.idx", t.path / "lab.idx"),
                       doctest::Contains("huge.idx: the IDX header gives 65536 images of "
                                         "16777216 x 16777216 pixels, more than 2^64 bytes, but "
                                         "the file has 16 bytes"),
                       hcsl::IoError);
  // Without overflow but larger than the file: the byte count the header implies.
  std::vector<unsigned char> big;
  put32(big, 0x803);
  put32(big, 2);
  put32(big, 1000);
  put32(big, 1000);
  write_bytes(t.path / "big.idx", big);
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "big.idx", t.path / "lab.idx"),
                       doctest::Contains("2 images of 1000 x 1000 pixels, 2000016 bytes, but the "
                                         "file has 16 bytes"),
                       hcsl::IoError);
  std::vector<unsigned char> empty;
  put32(empty, 0x803);
  put32(empty, 2);
  put32(empty, 0);
  put32(empty, 5);
  write_bytes(t.path / "empty.idx", empty);
  CHECK_THROWS_WITH_AS(read_dataset(t.path / "empty.idx", t.path / "lab.idx"),
                       doctest::Contains("2 images of 0 x 5 pixels; images need pixels"),
                       hcsl::IoError);
}

TEST_CASE(
    "nn.data: split 70/15/15: disjoint, complete, seeded, stratified keeps class proportions") {
  std::vector<int> labels;
  for (int i = 0; i < 364; ++i) labels.push_back(i < 196 ? 0 : i < 282 ? 1 : 2);
  SplitOptions o;
  o.seed = 3;
  Split s = split_dataset(labels, 3, o);
  CHECK(s.train.size() == 255);  // round(0.7 * 364)
  CHECK(s.validation.size() == 55);
  CHECK(s.test.size() == 54);
  std::set<std::int64_t> all(s.train.begin(), s.train.end());
  all.insert(s.validation.begin(), s.validation.end());
  all.insert(s.test.begin(), s.test.end());
  CHECK(all.size() == 364);
  CHECK(split_dataset(labels, 3, o).test == s.test);
  o.seed = 4;
  CHECK(split_dataset(labels, 3, o).test != s.test);
  o.stratified = true;
  Split st = split_dataset(labels, 3, o);
  int test_ram = 0;
  for (auto i : st.test) test_ram += labels[static_cast<std::size_t>(i)] == 0;
  CHECK(test_ram == 196 - 137 - 29);  // round(0.7 * 196) = 137, round(0.15 * 196) = 29
}

TEST_CASE("nn.data: smashed filter equals brute-force nearest neighbour") {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd train(5, 300), test(5, 150);
  std::vector<int> labels;
  for (Eigen::Index i = 0; i < train.size(); ++i) train.data()[i] = nd(rng);
  for (Eigen::Index i = 0; i < test.size(); ++i) test.data()[i] = nd(rng);
  for (int j = 0; j < 300; ++j) labels.push_back(j % 7);
  SmashedFilter sf(train, labels);
  auto got = sf.predict(test);
  for (int j = 0; j < 150; ++j) {
    Eigen::Index best = 0;
    (train.colwise() - test.col(j)).colwise().squaredNorm().minCoeff(&best);
    CHECK(got[static_cast<std::size_t>(j)] == labels[static_cast<std::size_t>(best)]);
  }
}

TEST_CASE("nn.data: confusion matrix counts, text and PNG") {
  Confusion c = Confusion::from({0, 0, 1, 1, 2, 2}, {0, 1, 1, 1, 2, 0}, {"a", "b", "c"});
  CHECK(c.counts(0, 1) == 1);
  CHECK(c.counts(2, 0) == 1);
  CHECK(c.accuracy() == doctest::Approx(4.0 / 6.0));
  CHECK(c.text("t").find("4 of 6 correct, accuracy 66.67 %") != std::string::npos);
  TempDir t;
  write_confusion_png(t.path / "c.png", c);
  CHECK(fs::file_size(t.path / "c.png") > 100);
  hcsl::Image back = hcsl::read_png(t.path / "c.png");  // read as gray: 40 + 3*64 + 8 wide
  CHECK(back.width == 40 + 3 * 64 + 8);
  CHECK(back.height == 40 + 3 * 64 + 48);
  // The accuracy line is the core 5 x 7 font (core/bitmap_font.hpp) at 3 px per dot, centred
  // below the grid: every pixel of its box is black exactly where the font has a dot.
  const std::string accuracy = "66.7%";
  const int scale = 3, width = 6 * 5 * scale - scale;
  const int col0 = back.width / 2 - width / 2, row0 = 40 + 3 * 64 + 24 - 7 * scale / 2;
  int mismatches = 0, dots = 0;
  for (int row = 0; row < 7 * scale; ++row)
    for (int col = 0; col < width; ++col) {
      const bool dot = hcsl::text_covers(accuracy, (col + 0.5) / scale, (row + 0.5) / scale);
      dots += dot;
      mismatches += dot != (back.at(row0 + row, col0 + col) < 128.0f);
    }
  CHECK(dots > 0);
  CHECK(mismatches == 0);
}

TEST_CASE(
    "nn.data: train a classifier on a folder dataset, write the model, read it back: same "
    "predictions") {
  TempDir t;
  write_folder_dataset(t.path / "data", {"a", "b", "c"}, 30, 16, 16, 2);
  Dataset d = read_dataset(t.path / "data");
  ClassifierConfig cfg;
  cfg.fraction = 0.1;
  cfg.hidden = 5;
  cfg.seed = 7;
  TrainOutput out = train_classifier(d, cfg);
  CHECK(out.model.measurement.measurements == 26);  // round(0.1 * 256)
  CHECK(out.network_test.accuracy() >= 0.9);
  CHECK(out.smashed_test.accuracy() >= 0.9);
  fs::create_directories(t.path / "model");
  write_model(t.path / "model", out.model);
  Classifier back = read_model(t.path / "model");
  CHECK(back.fit.network.w == out.model.fit.network.w);
  CHECK(back.split.test == out.model.split.test);
  TestOutput again = test_classifier(back, d, back.split.test, {});
  CHECK(again.network.counts == out.network_test.counts);
  CHECK(again.smashed.counts == out.smashed_test.counts);
  // the same training run again: bit-identical weights (seeded)
  CHECK(train_classifier(d, cfg).model.fit.network.w == out.model.fit.network.w);
  // a dataset of another size is refused with a clear message
  write_folder_dataset(t.path / "other", {"a", "b", "c"}, 2, 8, 8, 2);
  CHECK_THROWS_WITH_AS(test_classifier(back, read_dataset(t.path / "other"), {}, {}),
                       doctest::Contains("images have 64 pixels"), hcsl::ValueError);
}
