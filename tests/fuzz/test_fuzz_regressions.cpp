// Regression tests of the bugs found while fuzzing (docs/reliability.md, "Fuzzing"): each
// reproducer also sits in tests/fuzz/corpus/<target>/ and is replayed by fuzz.replay.<target>.
#include <doctest/doctest.h>

#include <string>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "nn/dataset.hpp"
#include "scene/scene_file.hpp"
#include "scene/volume.hpp"
#include "tests/test_support.hpp"

namespace {

std::string small_scene(const std::string& projector) {
  return R"({"version": 1, "volume": {"voxels": [4, 4, 4], "voxel_size_mm": 1.0,
    "materials": [{"name": "paper", "scattering_per_mm": 0.1,
                   "density": {"shapes": [{"type": "box", "min_mm": [1, 1, 1], "max_mm": [3, 3, 3]}]}}]},
    "projector": )" +
         projector + "}";
}

}  // namespace

TEST_CASE("scene file: stripe codes beyond the machine's memory are refused before they are made") {
  // 2^20 patterns of 2^16 stripes are 64 GiB of codes; load_scene used to generate them before
  // its memory estimate (which counted no codes), and ran out of memory.
  const double codes_bytes = double(1 << 20) * (1 << 16);
  const double have = static_cast<double>(hcsl::scene::available_memory_bytes());
  if (have > codes_bytes) {
    MESSAGE("skipped: this machine has more memory available than the codes need");
    return;
  }
  hcsl::test::TempDir dir("hcsl-fuzz-regression");
  auto path = dir.path / "codes.json";
  hcsl::test::write_text(path, small_scene(R"({"stripes": 65536, "pattern_sets": [
      {"name": "white", "patterns": 1048576}]})"));
  auto error = hcsl::test::config_error_of([&] { hcsl::scene::load_scene(path); });
  CHECK(error.key_path() == "volume.voxels");
  CHECK(error.message().find("a 4 x 4 x 4 volume with 1048576 patterns needs about 64.") == 0);
  CHECK(error.message().find("of memory; this machine has") != std::string::npos);
}

TEST_CASE("scene file: the memory estimate counts one byte per stripe and pattern for the codes") {
  // Same volume, 2^10 more patterns of 2^16 stripes: the estimate grows by at least the codes'
  // 2^10 x 2^16 bytes (and the frames), so the refusal above is not an accident of frame sizes.
  const std::array<int, 3> voxels{4, 4, 4};
  const double a = hcsl::scene::estimate_simulation_bytes(voxels, 1, 65536, {4, 4}, 1, 1,
                                                          hcsl::scene::Integrator::aligned);
  const double b = hcsl::scene::estimate_simulation_bytes(voxels, 1, 65536, {4, 4}, 1, 1 + 1024,
                                                          hcsl::scene::Integrator::aligned);
  CHECK(b - a >= 1024.0 * 65536.0);
  CHECK(b - a <= 1024.0 * (65536.0 + 24.0 + 16.0 * 4.0 * 2.0));
}

TEST_CASE("config: a key holding a dot and digits beside an array is checked, not a crash") {
  // reject_unknown_keys() used to re-find each object from its key path through a JSON
  // pointer: "x.99999999999999999999999" became /x/99999999999999999999999, an index into the
  // array x too large for size_t, and nlohmann's out_of_range escaped (not an hcsl::Error).
  // Reproducer: tests/fuzz/corpus/config/regression-dotted-key-array-index.json.
  auto root = hcsl::ConfigNode::parse(
      R"({"x": [{"a": 1}], "x.99999999999999999999999": {"b": 2, "typo": 3}})", "dots.json");
  CHECK(root.child("x").elements().size() == 1);
  CHECK(root.child("x.99999999999999999999999").integer("b") == 2);
  root.child("x").elements()[0].integer("a");
  auto error = hcsl::test::config_error_of([&] { root.reject_unknown_keys(); });
  CHECK(error.key_path() == "x.99999999999999999999999.typo");
  CHECK(error.message().find("unknown key") == 0);
  CHECK(error.line() == 1);
}

TEST_CASE("config: an unknown key inside an object whose key holds a dot is reported") {
  // The path "a.b" of the member "a.b" re-resolved to /a/b, which does not exist, so the
  // object was skipped and its unknown keys accepted silently.
  auto root = hcsl::ConfigNode::parse("{\n  \"a.b\": {\"k\": 1,\n    \"kk\": 2}\n}", "dotted.json");
  CHECK(root.child("a.b").integer("k") == 1);
  auto error = hcsl::test::config_error_of([&] { root.reject_unknown_keys(); });
  CHECK(error.key_path() == "a.b.kk");
  CHECK(error.message() == "unknown key (did you mean 'k'?); expected one of: k");
  // And an object at the same path through real nesting keeps its own known keys.
  auto both = hcsl::ConfigNode::parse(R"({"a.b": {"k": 1}, "a": {"b": {"m": 2}}})", "both.json");
  CHECK(both.child("a.b").integer("k") == 1);
  CHECK(both.child("a").child("b").integer("m") == 2);
  CHECK_NOTHROW(both.reject_unknown_keys());
}

TEST_CASE("nn.data: a numeric CSV label beyond 2^63 is a class name, not an overflowing cast") {
  // The class name of an integral label came from static_cast<long long>(4.1e21): undefined
  // behaviour (UBSan: outside the range of long long). Reproducer:
  // tests/fuzz/corpus/csv/regression-label-4e21.csv.
  hcsl::test::TempDir dir("hcsl-fuzz-regression");
  hcsl::test::write_text(dir.path / "big.csv", "1,2,4.1e21\n3,4,7\n");
  auto d = hcsl::nn::read_csv(dir.path / "big.csv");
  REQUIRE(d.class_names.size() == 2);
  CHECK(d.class_names[0] == "7");
  CHECK(d.class_names[1] == std::to_string(4.1e21));
  CHECK(d.labels == std::vector<int>{1, 0});
}

TEST_CASE("image: an EXR header attribute whose size exceeds the file is refused at once") {
  // Reproducer: tests/fuzz/corpus/exr/regression-opaque-attribute-size.exr (370 bytes whose
  // "compression" attribute claims 1.98e9 bytes); Imf alone took over 1 s on it;
  // OpenEXRCore's strict header parse now refuses it before Imf reads anything.
  const std::string path =
      std::string(HCSL_SOURCE_DIR) + "/tests/fuzz/corpus/exr/regression-opaque-attribute-size.exr";
  std::string message;
  try {
    (void)hcsl::read_exr(path);
  } catch (const hcsl::IoError& e) {
    message = e.what();
  }
  CHECK(message.find("regression-opaque-attribute-size.exr") != std::string::npos);
  CHECK(message.find("invalid header") != std::string::npos);
}
