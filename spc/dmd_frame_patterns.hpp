// SPC patterns given as DMD frames in the pattern compiler's format (tools/cmd_patterns.cpp,
// optics/pattern_compiler.hpp): a frame list, one line per frame in display order,
//   FILE [SET PATTERN BITS]     ('#' starts a comment; blank lines are skipped)
// FILE a grayscale 8-bit PNG relative to the list's directory (e.g. dmd/red_0000.png, 0 = mirror
// OFF, 255 = ON, values between: the duty cycle of an 8-bit frame), all frames of one size R x C
// (912 x 1140 for the LightCrafter 4500 as `hcsl patterns` writes them). Pattern k's weight on
// image pixel (r, c) of a W x H image is the mean mirror state over the frame's block of
// (R / H) x (C / W) mirrors, rows r R / H .. (r + 1) R / H - 1 and columns c C / W .. (c + 1) C /
// W - 1 of the stored frame: R must be a multiple of H and C of W (R = H, C = W: one mirror per
// pixel). The blocks are those of the stored mirror grid; how the DLP4500's diamond layout places
// those mirrors physically is the twin's concern (issue 14), not this reader's.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace hcsl::spc {

// The FILE column of a frame list, paths as written (relative to the list's directory).
// Throws IoError naming the list when it cannot be read or names no frame.
std::vector<std::string> read_frame_list(const std::filesystem::path& list);

// K x N pattern matrix (row-major pixel order, j = r * width + c) of the frames the list names.
// Throws IoError naming the frame file (unreadable, not 8-bit, a size that differs from the
// first frame's or is not a multiple of width x height).
Eigen::MatrixXd read_dmd_frame_patterns(const std::filesystem::path& list, int width, int height);

}  // namespace hcsl::spc
