// Single-channel images and their file formats: float EXR (the twin's frames) and 8/16-bit
// grayscale PNG (real cameras' frames, previews). Pixel values are kept as stored: a 16-bit PNG
// pixel of 1234 reads as 1234.0f (camera DN), never rescaled, so real and simulated frames load
// the same way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace hcsl {

// Row-major single-channel float image; pixel (row, col) at data[row * width + col].
struct Image {
  int width = 0;
  int height = 0;
  std::vector<float> data;

  Image() = default;
  Image(int width_px, int height_px, float fill = 0.0f);
  float& at(int row, int col) { return data[static_cast<std::size_t>(row) * width + col]; }
  float at(int row, int col) const { return data[static_cast<std::size_t>(row) * width + col]; }
};

// Float EXR, one channel named "Y", FLOAT pixels, ZIP compression. Atomic: written to a
// temporary name beside `path` and renamed into place. Throws IoError.
void write_exr(const std::filesystem::path& path, const Image& image);
// Reads a single-channel EXR (channel "Y", or the only channel). Throws IoError naming the file
// when it is missing, unreadable, or has not exactly one channel.
Image read_exr(const std::filesystem::path& path);

// Grayscale PNG, 8 or 16 bits. Values are rounded and clamped to [0, 2^bits - 1]. Atomic.
void write_png(const std::filesystem::path& path, const Image& image, int bits);
// Reads a grayscale PNG (8 or 16 bit, also palette/gray+alpha converted to gray). Values are the
// stored integers as floats. `bits_out`, when given, receives the file's bit depth.
Image read_png(const std::filesystem::path& path, int* bits_out = nullptr);
// An 8-bit RGB PNG from interleaved bytes (r, g, b per pixel, row-major), atomically.
void write_png_rgb8(const std::filesystem::path& path, int width, int height,
                    const std::vector<std::uint8_t>& rgb);

// Reads a frame by extension: .exr -> read_exr, .png -> read_png. Anything else: IoError.
Image read_frame(const std::filesystem::path& path);

// Writes a preview PNG: values mapped linearly from [lo, hi] to [0, 255] (8-bit).
void write_png_normalized(const std::filesystem::path& path, const Image& image, float lo,
                          float hi);

}  // namespace hcsl
