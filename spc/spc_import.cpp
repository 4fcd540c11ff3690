#include "spc/spc_import.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/version.hpp"
#include "spc/mat_file.hpp"
#include "spc/npy_file.hpp"

namespace hcsl::spc {

namespace {

bool has_extension(const std::filesystem::path& p, const std::string& ext) {
  std::string e = p.extension().string();
  for (auto& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return e == ext;
}

std::vector<double> as_vector(const Eigen::MatrixXd& m, const std::string& file,
                              const std::string& what) {
  if (m.rows() != 1 && m.cols() != 1)
    throw IoError(file, fmt::format("{}: a {} x {} matrix, expected a vector (K x 1 or 1 x K)",
                                    what, m.rows(), m.cols()));
  std::vector<double> v(m.data(), m.data() + m.size());
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k]))
      throw IoError(file, fmt::format("{}: element {} (0-based) is {} (every reading must be a "
                                      "finite number)",
                                      what, k, std::isnan(v[k]) ? "NaN" : "infinite"));
  return v;
}

}  // namespace

void parse_shape(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 7 || s.find_first_not_of("0123456789") != std::string::npos)
      throw ValueError("--shape: expected WIDTHxHEIGHT such as 32x32, got '" + text + "'");
    return std::stoi(s);
  };
  if (x == std::string::npos)
    throw ValueError("--shape: expected WIDTHxHEIGHT such as 32x32, got '" + text + "'");
  width = number(text.substr(0, x));
  height = number(text.substr(x + 1));
  if (width < 1 || height < 1) throw ValueError("--shape: width and height must be >= 1");
}

SpcCapture load_spc_source(const SpcImportOptions& o, Eigen::MatrixXd& patterns) {
  const std::string file = o.source.string();
  const bool mat = has_extension(o.source, ".mat");
  if (!mat && !has_extension(o.source, ".npy"))
    throw IoError(file, "expected a MATLAB .mat file or a NumPy .npy pattern matrix");
  std::string readings_file = file, dark_file = file;
  std::string pattern_name = "variable '" + o.patterns + "'";
  std::string readings_name = "variable '" + o.readings + "'";
  std::string dark_name = "variable '" + o.dark + "'";
  Eigen::MatrixXd readings, dark;
  if (mat) {
    patterns = read_mat_variable(o.source, o.patterns);
    readings = read_mat_variable(o.source, o.readings);
    if (!o.dark.empty()) dark = read_mat_variable(o.source, o.dark);
  } else {
    pattern_name = "pattern matrix";
    readings_file = o.readings;
    readings_name = "readings";
    patterns = read_npy(o.source);
    readings = read_npy(o.readings);
    if (!o.dark.empty()) {
      dark_file = o.dark;
      dark_name = "dark readings";
      dark = read_npy(o.dark);
    }
  }
  const std::int64_t n = std::int64_t{o.width_px} * o.height_px;
  if (patterns.cols() != n)
    throw IoError(file, fmt::format("{}: {} x {} patterns, but --shape {}x{} has N = {} pixels "
                                    "(expected {} columns, one per pixel)",
                                    pattern_name, patterns.rows(), patterns.cols(), o.width_px,
                                    o.height_px, n, n));
  for (Eigen::Index i = 0; i < patterns.size(); ++i)
    if (!std::isfinite(patterns.data()[i]))
      throw IoError(file, pattern_name + ": holds a NaN or infinite value");
  SpcCapture c;
  c.width_px = o.width_px;
  c.height_px = o.height_px;
  c.pixel_order = o.pixel_order;
  c.patterns.source = PatternSource::kMatrix;
  c.patterns.file = "patterns.npy";
  c.patterns.complementary_pairs = o.complementary_pairs;
  c.readings = as_vector(readings, readings_file, readings_name);
  if (static_cast<Eigen::Index>(c.readings.size()) != patterns.rows())
    throw IoError(readings_file,
                  fmt::format("{}: {} readings for the {} patterns of {} (expected "
                              "one reading per pattern row)",
                              readings_name, c.readings.size(), patterns.rows(), pattern_name));
  if (o.complementary_pairs && patterns.rows() % 2 != 0)
    throw IoError(file, fmt::format("{}: {} rows do not form complementary pairs", pattern_name,
                                    patterns.rows()));
  if (dark.size() > 0) c.dark_readings = as_vector(dark, dark_file, dark_name);
  SpcProvenance prov;
  prov.hcsl_version = kVersion;
  prov.source_file = o.source.filename().string();
  prov.source_variables = mat ? o.patterns + ", " + o.readings : "";
  prov.description = o.description;
  c.provenance = prov;
  validate_spc_capture(c, file, patterns.rows(), patterns.cols());
  return c;
}

SpcCapture import_spc(const SpcImportOptions& o, const std::filesystem::path& out, bool overwrite) {
  Eigen::MatrixXd patterns;
  SpcCapture c = load_spc_source(o, patterns);
  StagedDirectory staged(out, overwrite);
  bool float32_exact = true;
  for (Eigen::Index i = 0; i < patterns.size() && float32_exact; ++i)
    float32_exact =
        static_cast<double>(static_cast<float>(patterns.data()[i])) == patterns.data()[i];
  write_npy(staged.staging() / c.patterns.file, patterns, float32_exact);
  write_spc_capture_json(staged.staging(), c, patterns.rows(), patterns.cols());
  staged.commit();
  c.directory = out;
  return c;
}

}  // namespace hcsl::spc
