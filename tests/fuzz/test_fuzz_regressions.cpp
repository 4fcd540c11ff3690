// Regression tests of the bugs found while fuzzing (docs/reliability.md, "Fuzzing"): each
// reproducer also sits in tests/fuzz/corpus/<target>/ and is replayed by fuzz.replay.<target>.
#include <doctest/doctest.h>

#include <string>

#include "core/config.hpp"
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
  const double a = hcsl::scene::estimate_simulation_bytes(voxels, 1, 65536, 1, 1);
  const double b = hcsl::scene::estimate_simulation_bytes(voxels, 1, 65536, 1, 1 + 1024);
  CHECK(b - a >= 1024.0 * 65536.0);
  CHECK(b - a <= 1024.0 * (65536.0 + 24.0 + 16.0 * 4.0 * 2.0));
}
