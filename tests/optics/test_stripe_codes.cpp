// Tests of the binary stripe codes (optics/stripe_codes.hpp) and of the white projector's
// "projector" block (optics/white_projector.hpp): Bernoulli generation, codes files and their
// error messages, and pattern sets from files or from a seed.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "optics/stripe_codes.hpp"
#include "optics/white_projector.hpp"

namespace fs = std::filesystem;
using hcsl::optics::bernoulli_codes;
using hcsl::optics::parse_white_projector;
using hcsl::optics::read_codes_file;
using hcsl::optics::StripeCodes;

namespace {

// A scratch folder unique to this process and test, removed afterwards (ctest may run the test
// cases of this executable in parallel processes).
struct ScratchDir {
  fs::path path;
  explicit ScratchDir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("hcsl-test-codes-" + std::to_string(::getpid()) + "-" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  fs::path write(const std::string& file, const std::string& text) const {
    fs::path p = path / file;
    std::ofstream out(p, std::ios::binary);
    out << text;
    return p;
  }
};

std::size_t count_ones(const StripeCodes& codes) {
  std::size_t ones = 0;
  for (const auto& code : codes)
    for (auto bit : code) ones += bit;
  return ones;
}

bool only_zeros_and_ones(const StripeCodes& codes) {
  for (const auto& code : codes)
    for (auto bit : code)
      if (bit != 0 && bit != 1) return false;
  return true;
}

// Runs f, expecting a ConfigError; returns it (or a placeholder and a failed check).
template <class F>
hcsl::ConfigError expect_config_error(F&& f) {
  try {
    f();
  } catch (const hcsl::ConfigError& e) {
    return e;
  }
  FAIL_CHECK("expected hcsl::ConfigError");
  return hcsl::ConfigError("", 0, "", "none thrown");
}

}  // namespace

TEST_CASE("codes: bernoulli_codes has the requested shape and only 0/1 entries") {
  StripeCodes codes = bernoulli_codes(24, 32, 0.5, 1);
  REQUIRE(codes.size() == 24);
  for (const auto& code : codes) CHECK(code.size() == 32);
  CHECK(only_zeros_and_ones(codes));
}

TEST_CASE("codes: bernoulli_codes is reproducible for a seed and differs between seeds") {
  CHECK(bernoulli_codes(24, 32, 0.5, 7) == bernoulli_codes(24, 32, 0.5, 7));
  CHECK(bernoulli_codes(24, 32, 0.5, 7) != bernoulli_codes(24, 32, 0.5, 8));
  CHECK(bernoulli_codes(24, 32, 0.5, 0) != bernoulli_codes(24, 32, 0.5, 1));
  // Patterns within one draw differ from each other.
  StripeCodes codes = bernoulli_codes(24, 32, 0.5, 7);
  CHECK(codes[0] != codes[1]);
  // The draw is a single stream: a taller draw extends a shorter one with the same seed.
  StripeCodes more = bernoulli_codes(30, 32, 0.5, 7);
  for (std::size_t i = 0; i < codes.size(); ++i) CHECK(more[i] == codes[i]);
}

TEST_CASE("codes: bernoulli_codes fraction of ones is p within 5 sigma") {
  const int patterns = 400, stripes = 500;  // 200000 draws
  const double n = static_cast<double>(patterns) * stripes;
  std::uint64_t seed = 2024;
  for (double p : {0.5, 0.2, 0.9}) {
    CAPTURE(p);
    StripeCodes codes = bernoulli_codes(patterns, stripes, p, seed++);
    const double fraction = static_cast<double>(count_ones(codes)) / n;
    const double sigma = std::sqrt(p * (1.0 - p) / n);
    CAPTURE(fraction);
    CHECK(std::fabs(fraction - p) < 5.0 * sigma);
  }
}

TEST_CASE("codes: bernoulli_codes with p = 0 is all zeros and with p = 1 all ones") {
  StripeCodes zeros = bernoulli_codes(50, 64, 0.0, 3);
  StripeCodes ones = bernoulli_codes(50, 64, 1.0, 3);
  CHECK(count_ones(zeros) == 0);
  CHECK(count_ones(ones) == 50 * 64);
  CHECK(only_zeros_and_ones(ones));
}

TEST_CASE("codes: bernoulli_codes works for one pattern and one stripe") {
  StripeCodes one_pattern = bernoulli_codes(1, 16, 0.5, 5);
  REQUIRE(one_pattern.size() == 1);
  CHECK(one_pattern[0].size() == 16);
  StripeCodes one_stripe = bernoulli_codes(8, 1, 0.5, 5);
  REQUIRE(one_stripe.size() == 8);
  for (const auto& code : one_stripe) CHECK(code.size() == 1);
  StripeCodes single = bernoulli_codes(1, 1, 1.0, 5);
  CHECK(single == StripeCodes{{1}});
}

TEST_CASE("codes: bernoulli_codes rejects invalid arguments with ValueError") {
  CHECK_THROWS_AS(bernoulli_codes(0, 8, 0.5, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(-1, 8, 0.5, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, 0, 0.5, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, -3, 0.5, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, 8, -0.01, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, 8, 1.01, 1), hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, 8, std::numeric_limits<double>::quiet_NaN(), 1),
                  hcsl::ValueError);
  CHECK_THROWS_AS(bernoulli_codes(8, 8, std::numeric_limits<double>::infinity(), 1),
                  hcsl::ValueError);
}

TEST_CASE("codes: read_codes_file skips comments and blank lines and ignores spaces") {
  ScratchDir dir("parse");
  fs::path file = dir.write("codes.txt",
                            "# codes of a real acquisition\n"
                            "\n"
                            "0101\n"
                            "   # indented comment\n"
                            "1 1 0 0\n"
                            "\t\n"
                            "0011\r\n"
                            "1111");  // no final newline
  StripeCodes codes = read_codes_file(file, 4);
  StripeCodes expected = {{0, 1, 0, 1}, {1, 1, 0, 0}, {0, 0, 1, 1}, {1, 1, 1, 1}};
  CHECK(codes == expected);
}

TEST_CASE("codes: read_codes_file names the file and line of a code of the wrong length") {
  ScratchDir dir("length");
  fs::path file = dir.write("codes.txt", "# header\n0101\n\n01011\n0101\n");
  hcsl::ConfigError e = expect_config_error([&] { read_codes_file(file, 4); });
  const std::string what = e.what();
  CAPTURE(what);
  CHECK(e.line() == 4);
  CHECK(what.find(file.string() + ":4:") != std::string::npos);
  CHECK(what.find("5 entries") != std::string::npos);
  // Too short also fails.
  fs::path short_file = dir.write("short.txt", "0101\n010\n");
  hcsl::ConfigError e2 = expect_config_error([&] { read_codes_file(short_file, 4); });
  CHECK(e2.line() == 2);
  CHECK(std::string(e2.what()).find(short_file.string() + ":2:") != std::string::npos);
}

TEST_CASE("codes: read_codes_file names the file and line of a bad character") {
  ScratchDir dir("character");
  for (const std::string bad : {"0121", "01x1", "0,11", "01-1"}) {
    CAPTURE(bad);
    fs::path file = dir.write("codes.txt", "0000\n# ok\n1111\n" + bad + "\n");
    hcsl::ConfigError e = expect_config_error([&] { read_codes_file(file, 4); });
    const std::string what = e.what();
    CAPTURE(what);
    CHECK(e.line() == 4);
    CHECK(what.find(file.string() + ":4:") != std::string::npos);
    CHECK(what.find("unexpected character") != std::string::npos);
  }
}

TEST_CASE("codes: read_codes_file rejects a file with no codes") {
  ScratchDir dir("empty");
  fs::path empty = dir.write("empty.txt", "");
  hcsl::ConfigError e = expect_config_error([&] { read_codes_file(empty, 4); });
  CHECK(std::string(e.what()).find(empty.string()) != std::string::npos);
  fs::path comments = dir.write("comments.txt", "# nothing\n\n   \n# here\n");
  CHECK_THROWS_AS(read_codes_file(comments, 4), hcsl::ConfigError);
}

TEST_CASE("codes: read_codes_file of a missing file throws IoError naming it") {
  ScratchDir dir("missing");
  fs::path missing = dir.path / "no-such-codes.txt";
  bool threw = false;
  try {
    read_codes_file(missing, 4);
  } catch (const hcsl::IoError& e) {
    threw = true;
    CHECK(e.path() == missing.string());
    CHECK(std::string(e.what()).find("no-such-codes.txt") != std::string::npos);
  }
  CHECK(threw);
}

TEST_CASE("codes: parse_white_projector loads a codes file and generates seeded sets") {
  ScratchDir dir("projector");
  dir.write("measured.txt", "# measured\n01010101\n11110000\n00111100\n");
  auto root = hcsl::ConfigNode::parse(R"({
    "stripes": 8,
    "stripe_irradiance_photons_per_s_mm2": 2e10,
    "pattern_sets": [
      { "name": "measured", "codes_file": "measured.txt", "exposure_s": 0.02 },
      { "name": "random", "patterns": 12, "probability": 0.3, "seed": 99 },
      { "name": "default_seed", "patterns": 5 }
    ]
  })",
                                      "scene.json");
  auto projector = parse_white_projector(root, dir.path.string(), 1000);
  CHECK(projector.stripes == 8);
  CHECK(projector.stripe_irradiance_photons_per_s_mm2 == 2e10);
  REQUIRE(projector.pattern_sets.size() == 3);

  const auto& measured = projector.pattern_sets[0];
  CHECK(measured.name == "measured");
  CHECK(measured.exposure_s == 0.02);
  CHECK(measured.codes ==
        StripeCodes{{0, 1, 0, 1, 0, 1, 0, 1}, {1, 1, 1, 1, 0, 0, 0, 0}, {0, 0, 1, 1, 1, 1, 0, 0}});

  const auto& random = projector.pattern_sets[1];
  CHECK(random.name == "random");
  CHECK(random.exposure_s == 0.01);
  REQUIRE(random.codes.size() == 12);
  for (const auto& code : random.codes) CHECK(code.size() == 8);
  CHECK(random.codes == bernoulli_codes(12, 8, 0.3, 99));

  // A set without its own seed takes default_seed + its index; probability defaults to 0.5.
  const auto& defaulted = projector.pattern_sets[2];
  CHECK(defaulted.codes == bernoulli_codes(5, 8, 0.5, 1002));
  CHECK_NOTHROW(root.reject_unknown_keys());
}

TEST_CASE("codes: parse_white_projector checks the codes file against the stripe count") {
  ScratchDir dir("projector-count");
  fs::path file = dir.write("codes.txt", "0101\n");
  auto root = hcsl::ConfigNode::parse(
      R"({"stripes": 8, "pattern_sets": [{"name": "a", "codes_file": "codes.txt"}]})", "s.json");
  hcsl::ConfigError e =
      expect_config_error([&] { parse_white_projector(root, dir.path.string(), 1); });
  CHECK(std::string(e.what()).find(file.string() + ":1:") != std::string::npos);
  // A codes file that is not there is an IoError.
  auto missing = hcsl::ConfigNode::parse(
      R"({"stripes": 4, "pattern_sets": [{"name": "a", "codes_file": "gone.txt"}]})", "s.json");
  CHECK_THROWS_AS(parse_white_projector(missing, dir.path.string(), 1), hcsl::IoError);
}

TEST_CASE("codes: parse_white_projector rejects duplicate set names") {
  auto root = hcsl::ConfigNode::parse(R"({
    "stripes": 8,
    "pattern_sets": [
      { "name": "white", "patterns": 4 },
      { "name": "white", "patterns": 6 }
    ]
  })",
                                      "scene.json");
  hcsl::ConfigError e = expect_config_error([&] { parse_white_projector(root, ".", 1); });
  const std::string what = e.what();
  CAPTURE(what);
  CHECK(e.file() == "scene.json");
  CHECK(e.line() == 5);
  CHECK(what.find("duplicate") != std::string::npos);
  CHECK(e.key_path().find("pattern_sets[1]") != std::string::npos);
  CHECK(e.key_path().find("name") != std::string::npos);

  // Two unnamed sets both default to "white": also duplicates.
  auto unnamed = hcsl::ConfigNode::parse(
      R"({"stripes": 8, "pattern_sets": [{"patterns": 4}, {"patterns": 4}]})", "scene.json");
  CHECK_THROWS_AS(parse_white_projector(unnamed, ".", 1), hcsl::ConfigError);
}

TEST_CASE("codes: parse_white_projector rejects an empty or invalid projector block") {
  auto none = hcsl::ConfigNode::parse(R"({"stripes": 8, "pattern_sets": []})", "scene.json");
  CHECK_THROWS_AS(parse_white_projector(none, ".", 1), hcsl::ConfigError);
  auto no_stripes = hcsl::ConfigNode::parse(R"({"pattern_sets": [{"patterns": 4}]})", "scene.json");
  CHECK_THROWS_AS(parse_white_projector(no_stripes, ".", 1), hcsl::ConfigError);
  auto zero_patterns =
      hcsl::ConfigNode::parse(R"({"stripes": 8, "pattern_sets": [{"patterns": 0}]})", "scene.json");
  CHECK_THROWS_AS(parse_white_projector(zero_patterns, ".", 1), hcsl::ConfigError);
  auto bad_p = hcsl::ConfigNode::parse(
      R"({"stripes": 8, "pattern_sets": [{"patterns": 4, "probability": 2}]})", "scene.json");
  CHECK_THROWS_AS(parse_white_projector(bad_p, ".", 1), hcsl::ConfigError);
}
