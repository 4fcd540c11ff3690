#include "optics/bit_planes.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"

namespace hcsl::optics {

namespace {
// Byte offset within a pixel (r, g, b) of plane k, and its bit.
constexpr int kChannelOfGroup[3] = {1, 0, 2};  // G, R, B
}  // namespace

std::vector<std::uint8_t> pack_bit_planes(const std::vector<const DmdFrame*>& frames) {
  if (frames.empty() || frames.size() > static_cast<std::size_t>(kPatternsPerVideoFrame))
    throw ValueError(
        fmt::format("a 24-bit video frame packs 1 to 24 binary patterns, got {}", frames.size()));
  const int rows = frames.front()->rows, columns = frames.front()->columns;
  const std::size_t pixels = static_cast<std::size_t>(rows) * columns;
  std::vector<std::uint8_t> rgb(pixels * 3, 0);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const DmdFrame& f = *frames[k];
    if (f.rows != rows || f.columns != columns || f.value.size() != pixels)
      throw ValueError("bit-plane packing: frames of different sizes");
    const int channel = kChannelOfGroup[k / 8];
    const auto bit = static_cast<std::uint8_t>(1u << (k % 8));
    for (std::size_t i = 0; i < pixels; ++i)
      if (f.value[i] >= 0.5f) rgb[3 * i + static_cast<std::size_t>(channel)] |= bit;
  }
  return rgb;
}

DmdFrame unpack_bit_plane(const std::vector<std::uint8_t>& rgb, int rows, int columns, int plane) {
  if (plane < 0 || plane >= kPatternsPerVideoFrame)
    throw ValueError(fmt::format("bit plane {} is not in 0..23", plane));
  const std::size_t pixels = static_cast<std::size_t>(rows) * columns;
  if (rgb.size() != 3 * pixels) throw ValueError("bit-plane unpacking: wrong byte count");
  DmdFrame f;
  f.rows = rows;
  f.columns = columns;
  f.value.resize(pixels);
  const int channel = kChannelOfGroup[plane / 8];
  const auto bit = static_cast<std::uint8_t>(1u << (plane % 8));
  for (std::size_t i = 0; i < pixels; ++i)
    f.value[i] = (rgb[3 * i + static_cast<std::size_t>(channel)] & bit) ? 1.0f : 0.0f;
  return f;
}

}  // namespace hcsl::optics
