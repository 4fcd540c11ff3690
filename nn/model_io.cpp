#include "nn/model_io.hpp"

#include <fmt/format.h>

#include <sstream>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/version.hpp"

namespace fs = std::filesystem;

namespace hcsl::nn {

namespace {

std::vector<double> to_vector(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

Eigen::VectorXd to_eigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

nlohmann::json model_json(const Classifier& m) {
  const auto& s = m.measurement;
  const auto& net = m.fit.network;
  nlohmann::json j;
  j["format"] = "hcsl-classifier";
  j["version"] = 2;  // 2: permutations from core/random.hpp (1: mt19937_64)
  j["hcsl_version"] = kVersion;
  j["input"] = to_string(m.input);
  j["dataset"] = m.dataset;
  j["image"] = {{"width", m.width}, {"height", m.height}, {"pixels", s.pixels}};
  j["classes"] = m.classes;
  j["seed"] = m.seed;
  j["measurement"] = {{"kind", to_string(s.kind)},
                      {"pixels", s.pixels},
                      {"measurements", s.measurements},
                      {"seed", s.seed},
                      {"exclude_dc", s.exclude_dc},
                      {"zero_pad", s.zero_pad},
                      {"fingerprint", hex64(m.measurement_fingerprint)},
                      {"definition",
                       "y = first M rows of P_r H P_c x / sqrt(N), permutations from seed "
                       "(nn/measurement.hpp)"}};
  j["normalization"] = {{"method", "removeconstantrows + mapminmax [-1, 1]"},
                        {"input_rows", m.fit.normalizer.input_rows},
                        {"kept_rows", m.fit.normalizer.kept_rows},
                        {"xmin", to_vector(m.fit.normalizer.xmin)},
                        {"xmax", to_vector(m.fit.normalizer.xmax)}};
  j["network"] = {{"layers", "tansig hidden, softmax output"},
                  {"inputs", net.shape.inputs},
                  {"hidden", net.shape.hidden},
                  {"outputs", net.shape.outputs},
                  {"weights_layout",
                   "W1 (hidden x inputs, column-major), b1, W2 (outputs x "
                   "hidden, column-major), b2"},
                  {"weights", to_vector(net.w)}};
  j["split"] = {
      {"train", m.split.train}, {"validation", m.split.validation}, {"test", m.split.test}};
  j["metrics"] = m.metrics;
  return j;
}

void write_model(const fs::path& dir, const Classifier& m) {
  write_text_file(dir / "model.json", model_json(m).dump(1) + "\n");
  std::string csv;
  const Eigen::MatrixXd& t = m.smashed.train();
  for (Eigen::Index j = 0; j < t.cols(); ++j) {
    csv += std::to_string(m.smashed.labels()[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < t.rows(); ++i) csv += fmt::format(",{:.17g}", t(i, j));
    csv += "\n";
  }
  write_text_file(dir / "smashed_filter.csv", csv);
}

Classifier read_model(const fs::path& dir) {
  fs::path file = dir / "model.json";
  if (!fs::is_directory(dir)) throw IoError(dir.string(), "model directory not found");
  if (!fs::exists(file)) throw IoError(file.string(), "file not found (not a model directory?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file.string(), 0, "", std::string("invalid JSON: ") + e.what());
  }
  std::string key;
  try {
    key = "format";
    if (j.at("format") != "hcsl-classifier")
      throw ConfigError(file.string(), 0, key, "expected \"hcsl-classifier\"");
    key = "version";
    if (j.at("version") == 1)
      throw ConfigError(file.string(), 0, key,
                        "version 1 models drew their measurement permutations from an older "
                        "generator; retrain the model (expected version 2)");
    if (j.at("version") != 2) throw ConfigError(file.string(), 0, key, "expected version 2");
    Classifier m;
    key = "input";
    if (j.contains("input"))
      m.input = classifier_input_from_string(j.at("input").get<std::string>());
    key = "dataset";
    m.dataset = j.at("dataset").get<std::string>();
    key = "image";
    m.width = j.at("image").at("width").get<int>();
    m.height = j.at("image").at("height").get<int>();
    key = "classes";
    m.classes = j.at("classes").get<std::vector<std::string>>();
    key = "seed";
    m.seed = j.at("seed").get<std::uint64_t>();
    key = "measurement";
    const auto& js = j.at("measurement");
    m.measurement.kind = measurement_kind_from_string(js.at("kind").get<std::string>());
    m.measurement.pixels = js.at("pixels").get<std::int64_t>();
    m.measurement.measurements = js.at("measurements").get<std::int64_t>();
    m.measurement.seed = js.at("seed").get<std::uint64_t>();
    m.measurement.exclude_dc = js.at("exclude_dc").get<bool>();
    m.measurement.zero_pad = js.at("zero_pad").get<bool>();
    m.measurement_fingerprint = std::stoull(js.at("fingerprint").get<std::string>(), nullptr, 16);
    key = "normalization";
    const auto& jn = j.at("normalization");
    m.fit.normalizer.input_rows = jn.at("input_rows").get<std::int64_t>();
    m.fit.normalizer.kept_rows = jn.at("kept_rows").get<std::vector<std::int64_t>>();
    m.fit.normalizer.xmin = to_eigen(jn.at("xmin").get<std::vector<double>>());
    m.fit.normalizer.xmax = to_eigen(jn.at("xmax").get<std::vector<double>>());
    key = "network";
    const auto& jw = j.at("network");
    MlpShape shape{jw.at("inputs").get<int>(), jw.at("hidden").get<int>(),
                   jw.at("outputs").get<int>()};
    m.fit.network = Mlp(shape);
    std::vector<double> w = jw.at("weights").get<std::vector<double>>();
    if (static_cast<Eigen::Index>(w.size()) != shape.parameter_count())
      throw ConfigError(
          file.string(), 0, "network.weights",
          fmt::format("expected {} weights for a {}-{}-{} network, got {}", shape.parameter_count(),
                      shape.inputs, shape.hidden, shape.outputs, w.size()));
    if (shape.inputs != m.fit.normalizer.output_rows() ||
        shape.outputs != static_cast<int>(m.classes.size()))
      throw ConfigError(file.string(), 0, "network", "sizes do not match normalization/classes");
    m.fit.network.w = to_eigen(w);
    key = "split";
    m.split.train = j.at("split").at("train").get<std::vector<std::int64_t>>();
    m.split.validation = j.at("split").at("validation").get<std::vector<std::int64_t>>();
    m.split.test = j.at("split").at("test").get<std::vector<std::int64_t>>();
    key = "metrics";
    m.metrics = j.value("metrics", nlohmann::json::object());
    key = "metrics.training.trainer";
    m.fit.trainer = trainer_from_string(m.metrics.at("training").at("trainer").get<std::string>());
    // The smashed filter's training measurements.
    fs::path sf = dir / "smashed_filter.csv";
    std::string text = read_text_file(sf);
    std::vector<int> labels;
    std::vector<double> values;
    std::istringstream in(text);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      std::istringstream fields(line);
      std::string f;
      std::getline(fields, f, ',');
      labels.push_back(std::stoi(f));
      std::int64_t count = 0;
      while (std::getline(fields, f, ',')) {
        values.push_back(std::stod(f));
        ++count;
      }
      if (count != m.measurement.measurements)
        throw ConfigError(sf.string(), line_no, "",
                          fmt::format("expected a label and {} measurements, got {} values",
                                      m.measurement.measurements, count));
    }
    if (labels.empty()) throw ConfigError(sf.string(), 0, "", "no training samples");
    Eigen::MatrixXd train = Eigen::Map<Eigen::MatrixXd>(values.data(), m.measurement.measurements,
                                                        static_cast<Eigen::Index>(labels.size()));
    m.smashed = SmashedFilter(std::move(train), std::move(labels));
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file.string(), 0, key, std::string("missing or wrong value: ") + e.what());
  } catch (const std::invalid_argument&) {
    throw ConfigError(file.string(), 0, key, "not a number");
  }
}

}  // namespace hcsl::nn
