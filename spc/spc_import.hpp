// Importing foreign SPC data as an SPC capture (`hcsl import spc`): a pattern matrix and a
// reading vector from a MATLAB .mat file (two named variables, spc/mat_file.hpp) or from two
// NumPy .npy files (spc/npy_file.hpp), plus the image shape and the pixel order the patterns
// were flattened in. Everything is checked before anything is written: the variables exist, the
// matrix has width x height columns, one reading per pattern row (a vector: K x 1 or 1 x K),
// every value finite. Each failure is one IoError naming the file and the variable. The capture
// directory (capture.json + patterns.npy) is staged and renamed into place when complete.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "spc/spc_capture.hpp"

namespace hcsl::spc {

struct SpcImportOptions {
  std::filesystem::path source;  // .mat, or .npy (then the pattern matrix itself)
  std::string patterns = "A";    // .mat: variable name (ignored for .npy)
  std::string readings = "y";    // .mat: variable name; .npy source: path of the readings .npy
  std::string dark;              // optional .mat variable (or .npy path) of dark readings
  int width_px = 0;
  int height_px = 0;
  PixelOrder pixel_order = PixelOrder::kRowMajor;
  bool complementary_pairs = false;
  std::string description;
};

// Reads and checks the source; returns the capture (directory unset) and the pattern matrix.
SpcCapture load_spc_source(const SpcImportOptions& options, Eigen::MatrixXd& patterns);

// load_spc_source, then writes the capture directory `out` atomically.
SpcCapture import_spc(const SpcImportOptions& options, const std::filesystem::path& out,
                      bool overwrite);

// "32x32" -> width 32, height 32 (WIDTHxHEIGHT). ValueError naming the text otherwise.
void parse_shape(const std::string& text, int& width, int& height);

}  // namespace hcsl::spc
