// Packing binary DMD frames into 24-bit RGB video frames for the LightCrafter 4500's pattern
// sequence mode over HDMI: one 60 Hz frame carries 24 binary patterns, one per bit plane, in the
// DLPC350 order G0..G7, R0..R7, B0..B7 (pattern k of the group -> bit k mod 8 of channel
// G, R, B for k / 8 = 0, 1, 2). Unused planes of a last, partial group are 0 (all mirrors OFF).
#pragma once

#include <cstdint>
#include <vector>

#include "optics/projector.hpp"

namespace hcsl::optics {

inline constexpr int kPatternsPerVideoFrame = 24;

// Interleaved RGB bytes (rows x columns x 3) of up to 24 binary frames (values 0 or 1; any value
// >= 0.5 counts as ON). Throws ValueError for more than 24 frames or mismatched sizes.
std::vector<std::uint8_t> pack_bit_planes(const std::vector<const DmdFrame*>& frames);
// Bit plane k (0..23) of packed RGB bytes, as a binary frame.
DmdFrame unpack_bit_plane(const std::vector<std::uint8_t>& rgb, int rows, int columns, int plane);

}  // namespace hcsl::optics
