// The single-pixel-camera (SPC) capture: one detector reading per DMD pattern. A directory with
// capture.json whose "format" is "hcsl-spc-capture" (version 1) and, for matrix patterns, a
// .npy pattern matrix (docs/capture-format.md, "Single-pixel captures"). The measurement model:
//   reading_k = offset + g * sum_j P_kj x_j + noise,       k = 0 .. K-1
// P_kj: pattern k's weight on image pixel j (0/1 for DMD mirrors, or +-1 where a pattern and
// its complement were differenced before storage, as in the Rice data), x_j the radiance the
// detector collects from pixel j per unit weight (the image hcsl reconstructs, in reading units:
// g = 1), offset the detector's dark level (DN). Patterns come as
//   matrix:          patterns.npy, K x N (N = width * height, pixels in `pixel_order`), or
//   walsh-hadamard:  the double-permuted Walsh-Hadamard rows of nn/measurement.hpp (seed, N, M)
//                    in form zero-one (DMD 0/1 frames: (H + 1) / 2, K = M), complementary
//                    (each row as a 0/1 frame and its complement, readings interleaved
//                    +, -, +, -: K = 2M) or plus-minus-one (H rows, K = M), or
//   dmd-frames:      8-bit PNG DMD frames listed in the pattern compiler's frames.txt format,
//                    binned onto the image (spc/dmd_frame_patterns.hpp); row-major only.
// Matrix patterns may also be complementary pairs (rows 2k and 2k + 1 are a pattern and its
// complement, K even). Dark readings (light blocked or every mirror off) estimate the offset; a
// detector model in EMVA 1288 terms (gain K in DN per electron, dark offset, read noise, ADC
// bits) states the noise of each reading when it is known.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hcsl::spc {

inline constexpr const char* kSpcCaptureFormatName = "hcsl-spc-capture";
inline constexpr int kSpcCaptureFormatVersion = 1;

// How a pattern vector (and the image vector x) maps to image pixels (row r, column c) of a
// width x height image: row-major j = r * width + c (C, NumPy), column-major j = c * height + r
// (MATLAB's A(:)).
enum class PixelOrder { kRowMajor, kColumnMajor };
std::string_view to_string(PixelOrder order);               // "row-major", "column-major"
PixelOrder pixel_order_from_string(std::string_view text);  // ValueError naming the choices

enum class PatternSource { kMatrix, kWalshHadamard, kDmdFrames };
std::string_view to_string(PatternSource source);  // "matrix", "walsh-hadamard", "dmd-frames"

enum class HadamardForm { kZeroOne, kComplementary, kPlusMinusOne };
std::string_view to_string(HadamardForm form);  // "zero-one", "complementary", "plus-minus-one"
HadamardForm hadamard_form_from_string(std::string_view text);

struct SpcPatterns {
  PatternSource source = PatternSource::kMatrix;
  // matrix
  std::string file = "patterns.npy";  // relative to the capture directory; K x N
  bool complementary_pairs = false;   // also for dmd-frames
  // dmd-frames (spc/dmd_frame_patterns.hpp): the pattern compiler's frame list, relative to the
  // capture directory; one reading per listed frame
  std::string frame_list = "frames.txt";
  // walsh-hadamard (nn/measurement.hpp: P_c from Rng(seed, 1), P_r from Rng(seed, 2))
  std::uint64_t seed = 1;
  std::int64_t measurements = 0;  // M rows of H
  bool exclude_dc = false;        // row 0 (all ones) never used when true
  HadamardForm form = HadamardForm::kZeroOne;
};

// EMVA 1288 terms of the photodiode + ADC. With noise_stated, the variance of reading k in DN^2
// is  K^2 sigma_d^2 + K max(reading_k - offset, 0) + q^2/12,  q = 1 DN when bits > 0 (else 0).
struct SpcDetector {
  bool noise_stated = false;          // false: the noise is unknown (estimated, spc/noise_estimate)
  double gain_dn_per_electron = 1.0;  // K
  double offset_dn = 0.0;             // mu_y.dark; used when there are no dark readings
  double read_noise_electrons = 0.0;  // sigma_d
  int bits = 0;                       // ADC bit depth; 0 = readings are not quantised
};

struct SpcProvenance {
  std::string hcsl_version;
  std::string source_file;       // e.g. the .mat it was imported from
  std::string source_variables;  // e.g. "A, y"
  std::string description;
};

struct SpcCapture {
  std::filesystem::path directory;  // where it was read from (not stored)
  int width_px = 0;
  int height_px = 0;
  PixelOrder pixel_order = PixelOrder::kRowMajor;
  SpcPatterns patterns;
  std::vector<double> readings;       // K values, DN
  std::vector<double> dark_readings;  // optional, DN
  SpcDetector detector;
  std::string truth_file;  // optional: a simulated capture's true image (float EXR)
  std::optional<SpcProvenance> provenance;

  std::int64_t pixels() const { return std::int64_t{width_px} * height_px; }
};

// The reading count the patterns imply (K). For matrix patterns it needs the pattern rows (for
// dmd-frames the frame count).
std::int64_t expected_reading_count(const SpcPatterns& patterns, std::int64_t matrix_rows);

// True when <directory>/capture.json exists and its "format" is kSpcCaptureFormatName (any
// parse problem: false; read_spc_capture then reports it).
bool is_spc_capture(const std::filesystem::path& directory);

// Checks sizes and values (finite readings, shape vs N, count vs patterns, power-of-two N for
// walsh-hadamard, row-major for dmd-frames). `matrix_rows` / `matrix_cols`: the pattern
// matrix's size (matrix source; for dmd-frames the frame count and -1).
// Throws ConfigError naming `source_name` and the key.
void validate_spc_capture(const SpcCapture& capture, const std::string& source_name,
                          std::int64_t matrix_rows = -1, std::int64_t matrix_cols = -1);

// Writes <directory>/capture.json atomically (the directory must exist; validates first).
void write_spc_capture_json(const std::filesystem::path& directory, const SpcCapture& capture,
                            std::int64_t matrix_rows = -1, std::int64_t matrix_cols = -1);

// Reads and validates <directory>/capture.json (and the pattern matrix's shape).
SpcCapture read_spc_capture(const std::filesystem::path& directory);

}  // namespace hcsl::spc
