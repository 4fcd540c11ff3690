// .vdb reading under hostile input: a valid file written by hcsl, cut at every 1/32 of its size
// and with seeded random byte flips, must either read or fail with one bounded IoError naming
// the file, quickly, and never crash; tiny voxel sizes (documented valid) round-trip.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/errors.hpp"
#include "core/hash.hpp"
#include "scene/vdb_io.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using hcsl::test::TempDir;
namespace scene = hcsl::scene;

namespace {

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A 24^3 grid, 40 % of voxels non-zero (values from mix_seed), and a second smaller grid.
struct ValidFile {
  scene::DenseGrid density{{24, 24, 24}};
  scene::DenseGrid other{{24, 24, 24}};
  fs::path path;
  std::string bytes;
  explicit ValidFile(const fs::path& dir) : path(dir / "truth.vdb") {
    for (std::size_t n = 0; n < density.values.size(); ++n) {
      const std::uint64_t h = hcsl::mix_seed(20261215, n);
      if (h % 10 < 4) density.values[n] = static_cast<float>(h % 1000) / 100.0f;
      if (n % 97 == 0) other.values[n] = 1.0f;
    }
    scene::write_vdb(path, {{"density", &density}, {"other", &other}}, 0.5);
    bytes = read_bytes(path);
  }
};

struct ReadOutcome {
  bool ok = false;
  std::string message;
  double seconds = 0.0;
};

// Reads grid "density" from `path`; an hcsl::Error is a clean failure, anything else escapes
// and fails the test.
ReadOutcome try_read(const fs::path& path) {
  ReadOutcome out;
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)scene::read_vdb_grid(path, "density", {24, 24, 24}, 0.5);
    out.ok = true;
  } catch (const hcsl::Error& e) {
    out.message = e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace

TEST_CASE("vdb_io: a file cut at every 1/32 of its size fails cleanly, fast, naming the file") {
  TempDir dir;
  const ValidFile valid(dir.path);
  REQUIRE(valid.bytes.size() > 10000);
  REQUIRE(try_read(valid.path).ok);
  const fs::path cut = dir.path / "cut.vdb";
  for (int k = 0; k < 32; ++k) {
    const std::size_t size = valid.bytes.size() * static_cast<std::size_t>(k) / 32;
    CAPTURE(size);
    write_bytes(cut, valid.bytes.substr(0, size));
    const ReadOutcome r = try_read(cut);
    CHECK_FALSE(r.ok);
    CHECK(r.message.rfind(cut.string() + ": ", 0) == 0);
    CHECK(r.message.size() <= cut.string().size() + 2 + scene::kMaxVdbErrorChars + 100);
    CHECK(r.message.find('\n') == std::string::npos);
    CHECK(r.seconds < 1.0);
  }
  // The cut just before the end (the last byte missing) too.
  write_bytes(cut, valid.bytes.substr(0, valid.bytes.size() - 1));
  CHECK_FALSE(try_read(cut).ok);
}

TEST_CASE("vdb_io: seeded random byte flips never hang, crash or print more than one line") {
  TempDir dir;
  const ValidFile valid(dir.path);
  const fs::path flipped = dir.path / "flipped.vdb";
  int refused = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::string bytes = valid.bytes;
    const int flips = 1 + static_cast<int>(hcsl::mix_seed(7, t) % 4);
    for (int f = 0; f < flips; ++f) {
      const std::uint64_t h = hcsl::mix_seed(7, t, f + 1);
      // Half the flips hit the first 512 bytes, where the lengths and offsets are.
      const std::size_t span = (h & 1) ? 512 : bytes.size();
      bytes[(h >> 1) % span] ^= static_cast<char>(1 + (h >> 40) % 255);
    }
    write_bytes(flipped, bytes);
    CAPTURE(t);
    const ReadOutcome r = try_read(flipped);
    CHECK(r.seconds < 1.0);
    if (r.ok) continue;  // a flip outside the checksummed part (the UUID, say) is harmless
    ++refused;
    CHECK(r.message.rfind(flipped.string() + ": ", 0) == 0);
    CHECK(r.message.size() <= flipped.string().size() + 2 + scene::kMaxVdbErrorChars + 100);
    CHECK(r.message.find('\n') == std::string::npos);
  }
  MESSAGE(refused << " of " << trials << " flipped files refused");
  // hcsl's files carry a checksum of everything from the grid count on: a flip there, or in a
  // length before it, is refused before OpenVDB parses the tree (which a flip can make it crash).
  CHECK(refused >= trials * 9 / 10);
}

TEST_CASE("vdb_io: a corrupt grid-name length is refused at its byte offset, before any read") {
  TempDir dir;
  const ValidFile valid(dir.path);
  // The first grid descriptor starts after the fixed header (8 + 4 + 8 + 1 + 36 = 57 bytes),
  // the file metadata (a count, then the checksum entry: name 4 + 12, type 4 + 6, value 4 + 16:
  // 50 bytes) and the 4-byte grid count.
  std::string bytes = valid.bytes;
  const std::size_t name_length_at = 57 + 50 + 4;
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + name_length_at, 4);
  REQUIRE(length == 7);  // "density"
  length = 0xFFFFFFF0u;
  std::memcpy(bytes.data() + name_length_at, &length, 4);
  const fs::path bad = dir.path / "bad.vdb";
  write_bytes(bad, bytes);
  const ReadOutcome r = try_read(bad);
  CHECK(r.message == bad.string() + ": corrupt OpenVDB file at byte 111: a grid name claims " +
                         "4294967280 bytes (" + std::to_string(bytes.size() - 115) +
                         " remain, at most 4096 allowed)");
}

TEST_CASE("vdb_io: not a file, empty, foreign, and special files are one-line errors") {
  TempDir dir;
  CHECK_THROWS_WITH_AS((void)scene::read_vdb_grid(dir.path, "density", {2, 2, 2}, 1.0),
                       (dir.path.string() + ": is not a regular file (expected an OpenVDB .vdb "
                                            "file)")
                           .c_str(),
                       hcsl::IoError);
  const fs::path empty = dir.path / "empty.vdb";
  write_bytes(empty, "");
  CHECK(try_read(empty).message ==
        empty.string() + ": corrupt OpenVDB file at byte 0: truncated: the OpenVDB magic " +
            "number needs 8 bytes, 0 remain");
  const fs::path text = dir.path / "text.vdb";
  write_bytes(text, "this is a text file, not a volume\n");
  CHECK(try_read(text).message == text.string() + ": corrupt OpenVDB file at byte 0: not an " +
                                      "OpenVDB file (no OpenVDB magic number at its start)");
  CHECK_THROWS_AS((void)scene::vdb_grid_names("/dev/null"), hcsl::IoError);
}

TEST_CASE("vdb_io: tiny and huge voxel sizes round-trip (the documented 1e-9 .. 1e9 mm)") {
  TempDir dir;
  scene::DenseGrid g({4, 3, 2});
  for (std::size_t n = 0; n < g.values.size(); ++n) g.values[n] = static_cast<float>(n + 1);
  for (double h : {1e-9, 3e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 0.5, 1e6, 1e9}) {
    CAPTURE(h);
    const fs::path path = dir.path / "h.vdb";
    scene::write_vdb(path, {{"density", &g}}, h);
    const scene::VdbGridInfo info = scene::vdb_grid_info(path, "density");
    CHECK(std::fabs(info.voxel_size_mm - h) <= 1e-9 * h);
    CHECK(info.voxels == std::array<int, 3>{4, 3, 2});
    CHECK(scene::read_vdb_grid(path, "density", {4, 3, 2}, h).values == g.values);
  }
}
