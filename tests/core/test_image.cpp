#include <doctest/doctest.h>
#include <png.h>

#include <cmath>
#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/image.hpp"
#include "tests/test_support.hpp"

namespace fs = std::filesystem;
using hcsl::Image;

using hcsl::test::TempDir;

namespace {

std::uint32_t bits_of(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof(b));
  return b;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Writes a PNG with libpng directly (independent of hcsl::write_png). `rows` are raw PNG rows.
// Only trivially destructible locals here, since libpng longjmps on error.
bool write_png_raw(const char* path, png_uint_32 w, png_uint_32 h, int depth, int color,
                   png_bytepp rows, bool with_gamma) {
  std::FILE* fp = std::fopen(path, "wb");
  if (fp == nullptr) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    return false;
  }
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, depth, color, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (with_gamma) png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return std::fclose(fp) == 0;
}

// An uncompressed scanline EXR written byte by byte (independent of OpenEXR), so tests can make
// files hcsl never writes: HALF/UINT channels, several channels, odd data windows.
struct RawChannel {
  std::string name;                // Channels must be given in alphabetical order.
  int type;                        // 0 UINT, 1 HALF, 2 FLOAT
  std::vector<std::uint32_t> raw;  // Sample bits, row-major.
};

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
}
void put_i32(std::string& s, int v) {
  put_u32(s, static_cast<std::uint32_t>(v));
}
void put_f32(std::string& s, float v) {
  put_u32(s, bits_of(v));
}
void put_attr(std::string& s, const std::string& name, const std::string& type,
              const std::string& value) {
  s += name + '\0' + type + '\0';
  put_i32(s, static_cast<int>(value.size()));
  s += value;
}
std::string box(int x0, int y0, int x1, int y1) {
  std::string b;
  for (int v : {x0, y0, x1, y1}) put_i32(b, v);
  return b;
}

void write_exr_raw(const fs::path& path, int w, int h, const std::vector<RawChannel>& channels,
                   int x_origin = 0, int y_origin = 0) {
  std::string s;
  put_u32(s, 20000630u);  // Magic.
  put_u32(s, 2u);         // Version 2, scanline.
  std::string chlist;
  for (const RawChannel& c : channels) {
    chlist += c.name + '\0';
    put_i32(chlist, c.type);
    chlist += std::string(4, '\0');  // pLinear + reserved.
    put_i32(chlist, 1);
    put_i32(chlist, 1);
  }
  chlist += '\0';
  put_attr(s, "channels", "chlist", chlist);
  put_attr(s, "compression", "compression", std::string(1, '\0'));
  put_attr(s, "dataWindow", "box2i", box(x_origin, y_origin, x_origin + w - 1, y_origin + h - 1));
  put_attr(s, "displayWindow", "box2i", box(0, 0, w - 1, h - 1));
  put_attr(s, "lineOrder", "lineOrder", std::string(1, '\0'));
  std::string f;
  put_f32(f, 1.0f);
  put_attr(s, "pixelAspectRatio", "float", f);
  std::string c;
  put_f32(c, 0.0f);
  put_f32(c, 0.0f);
  put_attr(s, "screenWindowCenter", "v2f", c);
  put_attr(s, "screenWindowWidth", "float", f);
  s += '\0';
  std::size_t line_bytes = 0;
  for (const RawChannel& ch : channels)
    line_bytes += static_cast<std::size_t>(w) * (ch.type == 1 ? 2 : 4);
  std::size_t offset = s.size() + 8 * static_cast<std::size_t>(h);
  for (int y = 0; y < h; ++y) {
    put_u32(s, static_cast<std::uint32_t>(offset));
    put_u32(s, 0u);
    offset += 8 + line_bytes;
  }
  for (int y = 0; y < h; ++y) {
    put_i32(s, y_origin + y);
    put_i32(s, static_cast<int>(line_bytes));
    for (const RawChannel& ch : channels) {
      for (int x = 0; x < w; ++x) {
        const std::uint32_t v = ch.raw[static_cast<std::size_t>(y) * w + x];
        s.push_back(static_cast<char>(v & 0xffu));
        s.push_back(static_cast<char>((v >> 8) & 0xffu));
        if (ch.type != 1) {
          s.push_back(static_cast<char>((v >> 16) & 0xffu));
          s.push_back(static_cast<char>((v >> 24) & 0xffu));
        }
      }
    }
  }
  write_bytes(path, s);
}

template <typename F>
void check_io_error(F&& f, const fs::path& path, const std::string& fragment = "") {
  try {
    f();
    FAIL("expected hcsl::IoError for " << path);
  } catch (const hcsl::IoError& e) {
    const std::string what = e.what();
    CHECK_MESSAGE(what.find(path.string()) != std::string::npos, what);
    CHECK_MESSAGE(what.find(fragment) != std::string::npos, what);
  }
}

}  // namespace

TEST_CASE("EXR round trip is bit-exact, including tiny and huge values") {
  TempDir dir;
  std::mt19937 rng(12345);
  Image img(37, 23);           // Not square, so a row/column mix-up shows.
  for (float& v : img.data) {  // Random finite bit patterns: every exponent, tiny to huge.
    std::uint32_t b = 0;
    do b = static_cast<std::uint32_t>(rng());
    while ((b & 0x7f800000u) == 0x7f800000u);
    std::memcpy(&v, &b, sizeof(v));
  }
  using lim = std::numeric_limits<float>;
  const float specials[] = {0.0f,    -0.0f,      1e-40f,      lim::min(),      lim::denorm_min(),
                            3.0e38f, lim::max(), -lim::max(), lim::infinity(), 1.0f / 3.0f};
  for (std::size_t i = 0; i < std::size(specials); ++i) img.data[i * 7] = specials[i];
  img.at(22, 36) = 42.5f;

  const fs::path path = dir.path / "frame.exr";
  hcsl::write_exr(path, img);
  CHECK(dir.entries() == std::vector<std::string>{"frame.exr"});  // No temporary left.
  const Image back = hcsl::read_exr(path);
  REQUIRE(back.width == 37);
  REQUIRE(back.height == 23);
  REQUIRE(back.data.size() == img.data.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < img.data.size(); ++i)
    mismatches += bits_of(back.data[i]) != bits_of(img.data[i]);
  CHECK(mismatches == 0);
  CHECK(back.at(22, 36) == 42.5f);
  CHECK(std::signbit(back.data[7]));  // -0.0 kept.

  // read_frame dispatches on the extension, case-insensitively.
  const fs::path upper = dir.path / "FRAME.EXR";
  fs::copy_file(path, upper);
  CHECK(hcsl::read_frame(upper).data == back.data);

  // Overwriting an existing file replaces it.
  hcsl::write_exr(path, Image(2, 3, 7.0f));
  const Image small = hcsl::read_exr(path);
  CHECK(small.width == 2);
  CHECK(small.height == 3);
  CHECK(small.data == std::vector<float>(6, 7.0f));
}

TEST_CASE("read_exr converts HALF and UINT channels and accepts any single channel name") {
  TempDir dir;
  const fs::path half = dir.path / "half.exr";
  // 1.0, 0.5, -2, 1024, 65504 (half max), 0.
  write_exr_raw(half, 3, 2, {{"Y", 1, {0x3C00, 0x3800, 0xC000, 0x6400, 0x7BFF, 0x0000}}});
  Image img = hcsl::read_exr(half);
  REQUIRE(img.width == 3);
  REQUIRE(img.height == 2);
  CHECK(img.data == std::vector<float>{1.0f, 0.5f, -2.0f, 1024.0f, 65504.0f, 0.0f});

  const fs::path uint_path = dir.path / "uint.exr";
  write_exr_raw(uint_path, 2, 2, {{"L", 0, {0u, 7u, 123456u, 16777216u}}});
  img = hcsl::read_exr(uint_path);
  CHECK(img.data == std::vector<float>{0.0f, 7.0f, 123456.0f, 16777216.0f});

  const fs::path flt = dir.path / "float.exr";
  write_exr_raw(flt, 2, 1, {{"Z", 2, {bits_of(1.25f), bits_of(-3.5e-20f)}}});
  CHECK(hcsl::read_exr(flt).data == std::vector<float>{1.25f, -3.5e-20f});
}

TEST_CASE("read_exr rejects several channels and a shifted data window") {
  TempDir dir;
  const fs::path two = dir.path / "two.exr";
  write_exr_raw(two, 1, 1, {{"G", 2, {0u}}, {"R", 2, {0u}}});
  check_io_error([&] { hcsl::read_exr(two); }, two, "exactly one channel, found 2");

  const fs::path shifted = dir.path / "shifted.exr";
  write_exr_raw(shifted, 2, 2, {{"Y", 2, {0u, 0u, 0u, 0u}}}, 1, 1);
  check_io_error([&] { hcsl::read_exr(shifted); }, shifted, "data window");
}

TEST_CASE("16-bit PNG round trip of every value 0..65535 is exact") {
  TempDir dir;
  Image img(256, 256);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<float>(i);
  const fs::path path = dir.path / "all.png";
  hcsl::write_png(path, img, 16);
  CHECK(dir.entries() == std::vector<std::string>{"all.png"});
  int bits = 0;
  const Image back = hcsl::read_png(path, &bits);
  CHECK(bits == 16);
  REQUIRE(back.width == 256);
  REQUIRE(back.height == 256);
  CHECK(back.data == img.data);
  CHECK(hcsl::read_frame(path).data == img.data);
}

TEST_CASE("write_png rounds and clamps, NaN becomes 0") {
  TempDir dir;
  const float inf = std::numeric_limits<float>::infinity();
  Image img(5, 2);
  img.data = {255.7f, -3.0f, 1.5f, 0.49f, 254.5f, std::nanf(""), inf, -inf, 128.0f, 2.5f};
  const fs::path p8 = dir.path / "clamp8.png";
  hcsl::write_png(p8, img, 8);
  int bits = 0;
  Image back = hcsl::read_png(p8, &bits);
  CHECK(bits == 8);
  CHECK(back.width == 5);
  CHECK(back.height == 2);
  CHECK(back.data == std::vector<float>{255, 0, 2, 0, 255, 0, 255, 0, 128, 3});

  img.data = {70000.0f, -1.0f, 1234.4f, 1234.5f, 65534.6f, std::nanf(""), inf, -inf, 0.0f, 9.0f};
  const fs::path p16 = dir.path / "clamp16.png";
  hcsl::write_png(p16, img, 16);
  back = hcsl::read_png(p16, &bits);
  CHECK(bits == 16);
  CHECK(back.data == std::vector<float>{65535, 0, 1234, 1235, 65535, 0, 65535, 0, 0, 9});

  CHECK_THROWS_AS(hcsl::write_png(dir.path / "bad.png", img, 12), hcsl::ValueError);
  CHECK(!fs::exists(dir.path / "bad.png"));
}

TEST_CASE("PNG files written by libpng directly read back as their stored integers") {
  TempDir dir;
  // 16-bit gray, 3x2, big-endian samples.
  const std::uint16_t values[] = {0, 1, 256, 1234, 40000, 65535};
  png_byte bytes16[12];
  for (int i = 0; i < 6; ++i) {
    bytes16[2 * i] = static_cast<png_byte>(values[i] >> 8);
    bytes16[2 * i + 1] = static_cast<png_byte>(values[i] & 0xff);
  }
  png_bytep rows16[] = {bytes16, bytes16 + 6};
  const fs::path p16 = dir.path / "direct16.png";
  REQUIRE(write_png_raw(p16.c_str(), 3, 2, 16, PNG_COLOR_TYPE_GRAY, rows16, true));
  int bits = 0;
  Image img = hcsl::read_png(p16, &bits);
  CHECK(bits == 16);
  REQUIRE(img.width == 3);
  REQUIRE(img.height == 2);
  CHECK(img.data == std::vector<float>{0, 1, 256, 1234, 40000, 65535});
  CHECK(img.at(1, 0) == 1234.0f);

  // 8-bit gray with sRGB/gAMA chunks: no gamma conversion.
  png_byte bytes8[4] = {0, 10, 128, 255};
  png_bytep rows8[] = {bytes8};
  const fs::path p8 = dir.path / "direct8.png";
  REQUIRE(write_png_raw(p8.c_str(), 4, 1, 8, PNG_COLOR_TYPE_GRAY, rows8, true));
  CHECK(hcsl::read_png(p8, &bits).data == std::vector<float>{0, 10, 128, 255});
  CHECK(bits == 8);

  // 4-bit gray: values kept 0..15, not stretched to 0..255.
  png_byte packed[2] = {0x0F, 0x7A};  // 0, 15, 7, 10
  png_bytep rows4[] = {packed};
  const fs::path p4 = dir.path / "direct4.png";
  REQUIRE(write_png_raw(p4.c_str(), 4, 1, 4, PNG_COLOR_TYPE_GRAY, rows4, false));
  CHECK(hcsl::read_png(p4, &bits).data == std::vector<float>{0, 15, 7, 10});
  CHECK(bits == 4);

  // 8-bit gray + alpha: alpha dropped, gray kept.
  png_byte ga[6] = {5, 255, 200, 0, 77, 128};
  png_bytep rows_ga[] = {ga};
  const fs::path pga = dir.path / "direct_ga.png";
  REQUIRE(write_png_raw(pga.c_str(), 3, 1, 8, PNG_COLOR_TYPE_GRAY_ALPHA, rows_ga, false));
  CHECK(hcsl::read_png(pga, &bits).data == std::vector<float>{5, 200, 77});

  // RGB with equal channels converts to the same gray.
  png_byte rgb[6] = {9, 9, 9, 250, 250, 250};
  png_bytep rows_rgb[] = {rgb};
  const fs::path prgb = dir.path / "direct_rgb.png";
  REQUIRE(write_png_raw(prgb.c_str(), 2, 1, 8, PNG_COLOR_TYPE_RGB, rows_rgb, false));
  CHECK(hcsl::read_png(prgb).data == std::vector<float>{9, 250});
}

TEST_CASE("write_png_normalized maps [lo, hi] to 0..255") {
  TempDir dir;
  Image img(5, 1);
  img.data = {5.0f, 10.0f, 15.0f, 20.0f, 25.0f};
  const fs::path path = dir.path / "preview.png";
  hcsl::write_png_normalized(path, img, 10.0f, 20.0f);
  int bits = 0;
  CHECK(hcsl::read_png(path, &bits).data == std::vector<float>{0, 0, 128, 255, 255});
  CHECK(bits == 8);
  hcsl::write_png_normalized(path, img, 3.0f, 3.0f);
  CHECK(hcsl::read_png(path).data == std::vector<float>(5, 0.0f));
}

TEST_CASE("image read errors are IoErrors naming the file") {
  TempDir dir;
  const fs::path missing_exr = dir.path / "missing.exr";
  const fs::path missing_png = dir.path / "missing.png";
  check_io_error([&] { hcsl::read_exr(missing_exr); }, missing_exr, "file not found");
  check_io_error([&] { hcsl::read_png(missing_png); }, missing_png, "file not found");
  check_io_error([&] { hcsl::read_frame(missing_png); }, missing_png, "file not found");

  const fs::path tiff = dir.path / "frame.tiff";
  write_bytes(tiff, "II*\0");
  check_io_error([&] { hcsl::read_frame(tiff); }, tiff,
                 "unsupported frame format '.tiff' (expected .exr or .png)");
  const fs::path noext = dir.path / "frame";
  check_io_error([&] { hcsl::read_frame(noext); }, noext, "unsupported frame format");

  const std::string garbage = "this is not an image at all, just some garbage bytes \x01\x02\xff";
  const fs::path bad_exr = dir.path / "bad.exr";
  const fs::path bad_png = dir.path / "bad.png";
  write_bytes(bad_exr, garbage);
  write_bytes(bad_png, garbage);
  check_io_error([&] { hcsl::read_exr(bad_exr); }, bad_exr, "cannot read EXR");
  check_io_error([&] { hcsl::read_frame(bad_exr); }, bad_exr, "cannot read EXR");
  check_io_error([&] { hcsl::read_png(bad_png); }, bad_png, "cannot read PNG");
  check_io_error([&] { hcsl::read_frame(bad_png); }, bad_png, "cannot read PNG");

  // Truncated files fail inside the decoders, not at the signature.
  Image img(64, 64);
  std::mt19937 rng(7);
  for (float& v : img.data) v = static_cast<float>(rng() % 65536);
  const fs::path cut_png = dir.path / "cut.png";
  const fs::path cut_exr = dir.path / "cut.exr";
  hcsl::write_png(cut_png, img, 16);
  hcsl::write_exr(cut_exr, img);
  fs::resize_file(cut_png, fs::file_size(cut_png) / 2);
  fs::resize_file(cut_exr, fs::file_size(cut_exr) / 2);
  check_io_error([&] { hcsl::read_png(cut_png); }, cut_png, "cannot read PNG");
  check_io_error([&] { hcsl::read_exr(cut_exr); }, cut_exr, "cannot read EXR");
}

TEST_CASE("writing into a missing directory throws and leaves nothing") {
  TempDir dir;
  const fs::path sub = dir.path / "nope";
  check_io_error([&] { hcsl::write_exr(sub / "a.exr", Image(2, 2)); }, sub / "a.exr",
                 "does not exist");
  check_io_error([&] { hcsl::write_png(sub / "a.png", Image(2, 2), 8); }, sub / "a.png",
                 "does not exist");
  CHECK(!fs::exists(sub));
  CHECK(dir.entries().empty());
}
