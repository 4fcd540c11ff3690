#include "spc/spc_dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "spc/spc_capture.hpp"

namespace fs = std::filesystem;

namespace hcsl::spc {

namespace {

std::vector<std::string> subfolders(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string()[0] != '.')
      names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

nn::MeasurementKind kind_of(HadamardForm form) {
  switch (form) {
    case HadamardForm::kZeroOne:
      return nn::MeasurementKind::binary;
    case HadamardForm::kComplementary:
      return nn::MeasurementKind::complementary;
    case HadamardForm::kPlusMinusOne:
      return nn::MeasurementKind::hadamard;
  }
  return nn::MeasurementKind::hadamard;
}

}  // namespace

bool is_spc_dataset(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& cls : subfolders(dir))
    for (const auto& sample : subfolders(dir / cls))
      if (is_spc_capture(dir / cls / sample)) return true;
  return false;
}

nn::FeatureSet read_spc_dataset(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir.string(), "SPC dataset folder not found");
  nn::FeatureSet d;
  d.source = dir.string();
  const fs::path manifest = dir / "dataset.json";
  if (fs::exists(manifest, ec)) {
    ConfigNode root = ConfigNode::load_file(manifest);
    if (root.string("format") != kSpcDatasetFormatName)
      root.fail_key("format", std::string("expected \"") + kSpcDatasetFormatName + "\"");
    if (root.integer("version") != 1) root.fail_key("version", "expected version 1");
    for (const ConfigNode& c : root.child("classes").elements()) {
      const std::string name = c.as_string();
      if (!fs::is_directory(dir / name))
        c.fail("unknown class '" + name + "': there is no folder " + (dir / name).string());
      d.class_names.push_back(name);
    }
    // The rest of the manifest is provenance, not read.
  } else {
    d.class_names = subfolders(dir);
  }
  if (d.class_names.empty())
    throw ValueError(dir.string() + ": no class folders (expected DIR/<class>/<capture>/)");
  std::vector<std::vector<double>> columns;
  std::optional<SpcPatterns> first;
  std::string first_name;
  for (int c = 0; c < d.classes(); ++c) {
    const auto samples = subfolders(dir / d.class_names[static_cast<std::size_t>(c)]);
    if (samples.empty())
      throw ValueError((dir / d.class_names[static_cast<std::size_t>(c)]).string() +
                       ": class folder has no SPC captures");
    for (const auto& s : samples) {
      const fs::path cap_dir = dir / d.class_names[static_cast<std::size_t>(c)] / s;
      const std::string name = (fs::path(d.class_names[static_cast<std::size_t>(c)]) / s).string();
      const SpcCapture cap = read_spc_capture(cap_dir);
      const SpcPatterns& p = cap.patterns;
      if (p.source != PatternSource::kWalshHadamard)
        throw ValueError((cap_dir / "capture.json").string() +
                         ": classification from SPC readings needs walsh-hadamard patterns "
                         "(matrix patterns are not supported)");
      if (!first) {
        first = p;
        first_name = name;
        d.width = cap.width_px;
        d.height = cap.height_px;
      } else if (p.seed != first->seed || p.measurements != first->measurements ||
                 p.exclude_dc != first->exclude_dc || p.form != first->form ||
                 cap.width_px != d.width || cap.height_px != d.height) {
        throw ValueError(fmt::format(
            "{}: its patterns (seed {}, M = {}, {} x {}, {}{}) differ from {}'s (seed {}, M = "
            "{}, {} x {}, {}{}): one data set, one set of patterns",
            (cap_dir / "capture.json").string(), p.seed, p.measurements, cap.width_px,
            cap.height_px, to_string(p.form), p.exclude_dc ? ", no DC row" : "", first_name,
            first->seed, first->measurements, d.width, d.height, to_string(first->form),
            first->exclude_dc ? ", no DC row" : ""));
      }
      if (cap.pixel_order != PixelOrder::kRowMajor)
        throw ValueError((cap_dir / "capture.json").string() +
                         ": classification expects row-major captures");
      const auto m = static_cast<std::size_t>(p.measurements);
      std::vector<double> y(m);
      const auto& r = cap.readings;
      if (p.form == HadamardForm::kComplementary) {
        for (std::size_t k = 0; k < m; ++k) y[k] = r[2 * k] - r[2 * k + 1];
      } else {
        double offset = 0.0;
        if (p.form == HadamardForm::kZeroOne)
          offset = cap.dark_readings.empty()
                       ? cap.detector.offset_dn
                       : std::accumulate(cap.dark_readings.begin(), cap.dark_readings.end(), 0.0) /
                             static_cast<double>(cap.dark_readings.size());
        for (std::size_t k = 0; k < m; ++k) y[k] = r[k] - offset;
      }
      columns.push_back(std::move(y));
      d.labels.push_back(c);
      d.sample_names.push_back(name);
    }
  }
  d.measurement.pixels = static_cast<std::int64_t>(d.width) * d.height;
  d.measurement.measurements = first->measurements;
  d.measurement.seed = first->seed;
  d.measurement.exclude_dc = first->exclude_dc;
  d.measurement.zero_pad = false;
  d.measurement.kind = kind_of(first->form);
  d.features.resize(first->measurements, static_cast<Eigen::Index>(columns.size()));
  for (std::size_t j = 0; j < columns.size(); ++j)
    d.features.col(static_cast<Eigen::Index>(j)) =
        Eigen::Map<const Eigen::VectorXd>(columns[j].data(), first->measurements);
  return d;
}

}  // namespace hcsl::spc
