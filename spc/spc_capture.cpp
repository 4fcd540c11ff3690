#include "spc/spc_capture.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "nn/fwht.hpp"
#include "spc/dmd_frame_patterns.hpp"
#include "spc/npy_file.hpp"

namespace hcsl::spc {

std::string_view to_string(PixelOrder order) {
  return order == PixelOrder::kRowMajor ? "row-major" : "column-major";
}

PixelOrder pixel_order_from_string(std::string_view text) {
  if (text == "row-major") return PixelOrder::kRowMajor;
  if (text == "column-major") return PixelOrder::kColumnMajor;
  throw ValueError("unknown pixel order '" + std::string(text) +
                   "' (expected row-major or column-major)");
}

std::string_view to_string(PatternSource source) {
  switch (source) {
    case PatternSource::kMatrix:
      return "matrix";
    case PatternSource::kWalshHadamard:
      return "walsh-hadamard";
    case PatternSource::kDmdFrames:
      return "dmd-frames";
  }
  return "?";
}

std::string_view to_string(HadamardForm form) {
  switch (form) {
    case HadamardForm::kZeroOne:
      return "zero-one";
    case HadamardForm::kComplementary:
      return "complementary";
    case HadamardForm::kPlusMinusOne:
      return "plus-minus-one";
  }
  return "?";
}

HadamardForm hadamard_form_from_string(std::string_view text) {
  if (text == "zero-one") return HadamardForm::kZeroOne;
  if (text == "complementary") return HadamardForm::kComplementary;
  if (text == "plus-minus-one") return HadamardForm::kPlusMinusOne;
  throw ValueError("unknown Walsh-Hadamard form '" + std::string(text) +
                   "' (expected zero-one, complementary or plus-minus-one)");
}

std::int64_t expected_reading_count(const SpcPatterns& patterns, std::int64_t matrix_rows) {
  if (patterns.source != PatternSource::kWalshHadamard) return matrix_rows;
  return patterns.form == HadamardForm::kComplementary ? 2 * patterns.measurements
                                                       : patterns.measurements;
}

bool is_spc_capture(const std::filesystem::path& directory) {
  try {
    const auto file = directory / "capture.json";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) return false;
    ConfigNode root = ConfigNode::load_file(file);
    return root.is_object() && root.has("format") && root.child("format").is_string() &&
           root.child("format").as_string() == kSpcCaptureFormatName;
  } catch (const Error&) {
    return false;
  }
}

void validate_spc_capture(const SpcCapture& c, const std::string& source, std::int64_t matrix_rows,
                          std::int64_t matrix_cols) {
  auto fail = [&](const std::string& key, const std::string& message) {
    throw ConfigError(source, 0, key, message);
  };
  if (c.width_px < 1 || c.height_px < 1 || c.pixels() > (std::int64_t{1} << 26))
    fail("image", fmt::format("width_px x height_px = {} x {}: expected 1 .. 2^26 pixels",
                              c.width_px, c.height_px));
  const std::int64_t n = c.pixels();
  const SpcPatterns& p = c.patterns;
  if (p.source == PatternSource::kMatrix) {
    if (matrix_cols >= 0 && matrix_cols != n)
      fail("image", fmt::format("the pattern matrix '{}' has {} columns but the image shape {} x "
                                "{} has N = {} pixels",
                                p.file, matrix_cols, c.width_px, c.height_px, n));
    if (matrix_rows == 0) fail("patterns.file", "the pattern matrix '" + p.file + "' has no rows");
    if (p.complementary_pairs && matrix_rows >= 0 && matrix_rows % 2 != 0)
      fail("patterns.complementary_pairs",
           fmt::format("{} pattern rows do not form pairs", matrix_rows));
  } else if (p.source == PatternSource::kDmdFrames) {
    if (c.pixel_order != PixelOrder::kRowMajor)
      fail("image.pixel_order",
           "DMD frames are images (frame row r is image row r): expected \"row-major\"");
    if (p.complementary_pairs && matrix_rows >= 0 && matrix_rows % 2 != 0)
      fail("patterns.complementary_pairs",
           fmt::format("{} DMD frames do not form pairs", matrix_rows));
  } else {
    if (!nn::is_power_of_two(static_cast<std::size_t>(n)))
      fail("image", fmt::format("Walsh-Hadamard patterns need N = width x height to be a power "
                                "of two, got {} x {} = {}",
                                c.width_px, c.height_px, n));
    const std::int64_t available = p.exclude_dc ? n - 1 : n;
    if (p.measurements < 1 || p.measurements > available)
      fail("patterns.measurements",
           fmt::format("expected 1 .. {} rows of the N = {} Walsh-Hadamard matrix, got {}",
                       available, n, p.measurements));
  }
  const std::int64_t expected = expected_reading_count(p, matrix_rows);
  if (expected >= 0 && static_cast<std::int64_t>(c.readings.size()) != expected)
    fail("readings", fmt::format("{} readings for {} patterns{} (expected one per pattern)",
                                 c.readings.size(), expected,
                                 p.form == HadamardForm::kComplementary &&
                                         p.source == PatternSource::kWalshHadamard
                                     ? " (complementary: 2 per Walsh-Hadamard row)"
                                     : ""));
  for (std::size_t k = 0; k < c.readings.size(); ++k)
    if (!std::isfinite(c.readings[k]))
      fail(fmt::format("readings[{}]", k), "is not a finite number (NaN or infinite reading)");
  for (std::size_t k = 0; k < c.dark_readings.size(); ++k)
    if (!std::isfinite(c.dark_readings[k]))
      fail(fmt::format("dark_readings[{}]", k), "is not a finite number");
  const SpcDetector& d = c.detector;
  if (!(d.gain_dn_per_electron > 0.0) || !std::isfinite(d.gain_dn_per_electron))
    fail("detector.gain_dn_per_electron", "expected a finite number > 0");
  if (!std::isfinite(d.offset_dn)) fail("detector.offset_dn", "expected a finite number");
  if (!(d.read_noise_electrons >= 0.0) || !std::isfinite(d.read_noise_electrons))
    fail("detector.read_noise_electrons", "expected a finite number >= 0");
  if (d.bits < 0 || d.bits > 32) fail("detector.bits", "expected 0 .. 32");
}

namespace {

nlohmann::json to_json(const SpcCapture& c) {
  nlohmann::json j;
  j["format"] = kSpcCaptureFormatName;
  j["version"] = kSpcCaptureFormatVersion;
  j["image"] = {{"width_px", c.width_px},
                {"height_px", c.height_px},
                {"pixel_order", std::string(to_string(c.pixel_order))}};
  nlohmann::json p;
  p["source"] = std::string(to_string(c.patterns.source));
  if (c.patterns.source == PatternSource::kMatrix) {
    p["file"] = c.patterns.file;
    p["complementary_pairs"] = c.patterns.complementary_pairs;
  } else if (c.patterns.source == PatternSource::kDmdFrames) {
    p["frame_list"] = c.patterns.frame_list;
    p["complementary_pairs"] = c.patterns.complementary_pairs;
  } else {
    p["seed"] = c.patterns.seed;
    p["measurements"] = c.patterns.measurements;
    p["exclude_dc"] = c.patterns.exclude_dc;
    p["form"] = std::string(to_string(c.patterns.form));
  }
  j["patterns"] = p;
  j["readings"] = c.readings;
  if (!c.dark_readings.empty()) j["dark_readings"] = c.dark_readings;
  j["detector"] = {{"noise_stated", c.detector.noise_stated},
                   {"gain_dn_per_electron", c.detector.gain_dn_per_electron},
                   {"offset_dn", c.detector.offset_dn},
                   {"read_noise_electrons", c.detector.read_noise_electrons},
                   {"bits", c.detector.bits}};
  if (!c.truth_file.empty()) j["truth"] = c.truth_file;
  if (c.provenance)
    j["provenance"] = {{"hcsl_version", c.provenance->hcsl_version},
                       {"source_file", c.provenance->source_file},
                       {"source_variables", c.provenance->source_variables},
                       {"description", c.provenance->description}};
  return j;
}

std::vector<double> numbers(const ConfigNode& node, const std::string& key) {
  std::vector<double> out;
  ConfigNode list = node.child(key);
  if (!list.is_array()) list.fail("expected an array of numbers");
  const auto& json = list.json();
  out.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    if (!json[i].is_number())
      throw ConfigError(list.file_name(), list.line(), fmt::format("{}[{}]", list.key_path(), i),
                        "expected a number, got " + json_type_name(json[i]) +
                            (json[i].is_null() ? " (a NaN reading?)" : ""));
    out.push_back(json[i].get<double>());
  }
  return out;
}

}  // namespace

void write_spc_capture_json(const std::filesystem::path& directory, const SpcCapture& capture,
                            std::int64_t matrix_rows, std::int64_t matrix_cols) {
  validate_spc_capture(capture, (directory / "capture.json").string(), matrix_rows, matrix_cols);
  write_text_file(directory / "capture.json", to_json(capture).dump(2) + "\n");
}

SpcCapture read_spc_capture(const std::filesystem::path& directory) {
  const auto file = directory / "capture.json";
  ConfigNode root = ConfigNode::load_file(file);
  const std::string name = file.string();
  if (root.string("format") != kSpcCaptureFormatName)
    root.fail_key("format", std::string("expected \"") + kSpcCaptureFormatName + "\"");
  const std::int64_t version = root.integer("version");
  if (version != kSpcCaptureFormatVersion)
    root.fail_key("version", fmt::format("single-pixel capture version {} is not supported (this "
                                         "hcsl reads version {})",
                                         version, kSpcCaptureFormatVersion));
  SpcCapture c;
  c.directory = directory;
  ConfigNode image = root.child("image");
  c.width_px = static_cast<int>(image.integer_in("width_px", 1, 1 << 20));
  c.height_px = static_cast<int>(image.integer_in("height_px", 1, 1 << 20));
  c.pixel_order =
      pixel_order_from_string(image.choice("pixel_order", {"row-major", "column-major"}));
  ConfigNode p = root.child("patterns");
  const std::string source = p.choice("source", {"matrix", "walsh-hadamard", "dmd-frames"});
  std::int64_t rows = -1, cols = -1;
  if (source == "matrix") {
    c.patterns.source = PatternSource::kMatrix;
    c.patterns.file = p.string("file");
    c.patterns.complementary_pairs = p.boolean("complementary_pairs", false);
    const Eigen::MatrixXd m = read_npy(directory / c.patterns.file);
    rows = m.rows();
    cols = m.cols();
    for (Eigen::Index i = 0; i < m.size(); ++i)
      if (!std::isfinite(m.data()[i]))
        p.fail_key("file", "the pattern matrix '" + c.patterns.file + "' holds a non-finite value");
  } else if (source == "dmd-frames") {
    c.patterns.source = PatternSource::kDmdFrames;
    c.patterns.frame_list = p.string("frame_list");
    c.patterns.complementary_pairs = p.boolean("complementary_pairs", false);
    // the frames themselves are read (and their sizes checked) when the problem is built
    rows = static_cast<std::int64_t>(read_frame_list(directory / c.patterns.frame_list).size());
  } else {
    c.patterns.source = PatternSource::kWalshHadamard;
    c.patterns.seed = static_cast<std::uint64_t>(p.integer_in("seed", 0, INT64_MAX));
    c.patterns.measurements = p.integer("measurements");
    c.patterns.exclude_dc = p.boolean("exclude_dc", false);
    c.patterns.form = hadamard_form_from_string(
        p.choice("form", {"zero-one", "complementary", "plus-minus-one"}));
  }
  c.readings = numbers(root, "readings");
  if (root.has("dark_readings")) c.dark_readings = numbers(root, "dark_readings");
  if (auto d = root.optional_child("detector")) {
    c.detector.noise_stated = d->boolean("noise_stated", false);
    c.detector.gain_dn_per_electron = d->number("gain_dn_per_electron", 1.0);
    c.detector.offset_dn = d->number("offset_dn", 0.0);
    c.detector.read_noise_electrons = d->number("read_noise_electrons", 0.0);
    c.detector.bits = static_cast<int>(d->integer_in("bits", 0, 32, 0));
  }
  c.truth_file = root.string("truth", "");
  if (auto pr = root.optional_child("provenance")) {
    SpcProvenance prov;
    prov.hcsl_version = pr->string("hcsl_version", "");
    prov.source_file = pr->string("source_file", "");
    prov.source_variables = pr->string("source_variables", "");
    prov.description = pr->string("description", "");
    c.provenance = prov;
  }
  root.reject_unknown_keys();
  validate_spc_capture(c, name, rows, cols);
  if (!c.truth_file.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(directory / c.truth_file, ec))
      throw ConfigError(name, root.line_of("truth"), "truth",
                        "file '" + c.truth_file + "' does not exist");
  }
  return c;
}

}  // namespace hcsl::spc
