#include "nn/classifier.hpp"

#include <chrono>
#include <filesystem>

#include "core/errors.hpp"
#include "core/log.hpp"

namespace fs = std::filesystem;

namespace hcsl::nn {

std::string to_string(Trainer trainer) {
  return trainer == Trainer::adam ? "adam" : "scg";
}

Trainer trainer_from_string(const std::string& name) {
  if (name == "scg") return Trainer::scg;
  if (name == "adam") return Trainer::adam;
  throw ValueError("unknown trainer '" + name + "' (expected scg or adam)");
}

std::string to_string(ClassifierInput input) {
  return input == ClassifierInput::kSpcReadings ? "spc-readings" : "images";
}

ClassifierInput classifier_input_from_string(const std::string& name) {
  if (name == "images") return ClassifierInput::kImages;
  if (name == "spc-readings") return ClassifierInput::kSpcReadings;
  throw ValueError("unknown classifier input '" + name + "' (expected images or spc-readings)");
}

MeasurementSpec measurement_spec(const ClassifierConfig& c, std::int64_t pixels) {
  MeasurementSpec s;
  s.pixels = pixels;
  s.seed = c.seed;
  s.exclude_dc = c.exclude_dc;
  s.zero_pad = c.zero_pad;
  s.kind = c.kind;
  if (c.measurements != 0 && c.fraction != 0.0)
    throw ValueError("give the number of measurements or the fraction M/N, not both");
  if (c.measurements != 0) {
    s.measurements = c.measurements;
  } else if (c.fraction != 0.0) {
    // N is the transform length; validate padding first so the message names the real problem.
    MeasurementSpec probe = s;
    probe.measurements = 1;
    std::int64_t n = Measurement(probe).n();
    s.measurements = measurements_from_fraction(c.fraction, n);
    if (c.exclude_dc && s.measurements == n) s.measurements = n - 1;
  } else {
    throw ValueError(
        "the number of measurements M must be at least 1, got 0 (give M or a "
        "fraction M/N)");
  }
  return s;
}

NetworkFit fit_network(const Eigen::MatrixXd& y, const std::vector<int>& labels, int classes,
                       const Split& split, const ClassifierConfig& config) {
  if (split.train.empty()) throw ValueError("training: the training split is empty");
  if (config.hidden < 1) throw ValueError("training: the hidden layer needs at least 1 neuron");
  NetworkFit fit;
  fit.trainer = config.trainer;
  Eigen::MatrixXd y_train = columns(y, split.train);
  fit.normalizer = Normalizer::fit(y_train);
  Eigen::MatrixXd x = fit.normalizer.apply(y_train);
  Eigen::MatrixXd t = one_hot(pick(labels, split.train), classes);
  Eigen::MatrixXd xv, tv;
  if (!split.validation.empty()) {
    xv = fit.normalizer.apply(columns(y, split.validation));
    tv = one_hot(pick(labels, split.validation), classes);
  }
  MlpShape shape{static_cast<int>(x.rows()), config.hidden, classes};
  fit.network = Mlp(shape);
  nguyen_widrow_init(fit.network, config.seed);
  Validation validation;
  if (!split.validation.empty())
    validation = [&](const Eigen::VectorXd& w) { return crossentropy(shape, w, xv, tv); };
  if (config.trainer == Trainer::scg) {
    Objective objective = [&](const Eigen::VectorXd& w, Eigen::VectorXd* g) {
      return crossentropy(shape, w, x, t, g);
    };
    fit.record = train_scg(objective, fit.network.w, config.scg, validation);
  } else {
    AdamOptions a = config.adam;
    a.seed = config.seed;
    fit.record = train_adam(shape, fit.network.w, x, t, a, validation);
  }
  fit.network.w = fit.record.w;
  return fit;
}

std::vector<int> Classifier::predict_network(const Eigen::MatrixXd& y) const {
  return fit.network.predict(fit.normalizer.apply(y));
}

namespace {

// Split, network, smashed filter and metrics on out.measurements (all samples).
void train_on_measurements(TrainOutput& out, const std::vector<int>& labels, int classes,
                           const std::string& source, const ClassifierConfig& config,
                           double measure_seconds) {
  Classifier& m = out.model;
  auto t1 = std::chrono::steady_clock::now();
  SplitOptions so = config.split;
  so.seed = config.seed;
  m.split = split_dataset(labels, classes, so);
  if (m.split.test.empty()) throw ValueError(source + ": the test split is empty");
  m.fit = fit_network(out.measurements, labels, classes, m.split, config);
  auto t2 = std::chrono::steady_clock::now();
  m.smashed = SmashedFilter(columns(out.measurements, m.split.train), pick(labels, m.split.train));
  Eigen::MatrixXd y_test = columns(out.measurements, m.split.test);
  std::vector<int> truth = pick(labels, m.split.test);
  out.network_test = Confusion::from(truth, m.predict_network(y_test), m.classes);
  out.smashed_test = Confusion::from(truth, m.predict_smashed(y_test), m.classes);
  auto accuracy_of = [&](const std::vector<std::int64_t>& idx) {
    if (idx.empty()) return nlohmann::json(nullptr);
    return nlohmann::json(Confusion::from(pick(labels, idx),
                                          m.predict_network(columns(out.measurements, idx)),
                                          m.classes)
                              .accuracy());
  };
  const auto& r = m.fit.record;
  m.metrics = {{"network",
                {{"train_accuracy", accuracy_of(m.split.train)},
                 {"validation_accuracy", accuracy_of(m.split.validation)},
                 {"test_accuracy", out.network_test.accuracy()},
                 {"test_confusion", out.network_test.json()}}},
               {"smashed_filter",
                {{"test_accuracy", out.smashed_test.accuracy()},
                 {"test_confusion", out.smashed_test.json()}}},
               {"training",
                {{"trainer", to_string(config.trainer)},
                 {"epochs", r.epochs},
                 {"best_epoch", r.best_epoch},
                 {"stop_reason", to_string(r.stop_reason)},
                 {"best_train_crossentropy", r.best_perf},
                 {"best_validation_crossentropy", r.best_vperf},
                 {"final_gradient_norm", r.final_grad_norm},
                 {"measure_seconds", measure_seconds},
                 {"train_seconds", std::chrono::duration<double>(t2 - t1).count()}}},
               {"samples",
                {{"train", m.split.train.size()},
                 {"validation", m.split.validation.size()},
                 {"test", m.split.test.size()}}}};
}

std::string absolute_source(const std::string& source) {
  std::error_code ec;
  fs::path absolute = fs::absolute(source, ec);
  return ec ? source : absolute.lexically_normal().string();
}

}  // namespace

TrainOutput train_classifier(const Dataset& data, const ClassifierConfig& config) {
  if (data.size() < 3) throw ValueError(data.source + ": need at least 3 samples to split");
  TrainOutput out;
  Classifier& m = out.model;
  m.dataset = absolute_source(data.source);
  m.width = data.width;
  m.height = data.height;
  m.classes = data.class_names;
  m.seed = config.seed;
  m.measurement = measurement_spec(config, data.pixels());
  Measurement op(m.measurement);
  m.measurement_fingerprint = op.fingerprint();
  auto t0 = std::chrono::steady_clock::now();
  out.measurements = op.measure(data.images);
  auto t1 = std::chrono::steady_clock::now();
  train_on_measurements(out, data.labels, data.classes(), data.source, config,
                        std::chrono::duration<double>(t1 - t0).count());
  return out;
}

TrainOutput train_classifier(const FeatureSet& data, const ClassifierConfig& config) {
  if (data.size() < 3) throw ValueError(data.source + ": need at least 3 samples to split");
  TrainOutput out;
  Classifier& m = out.model;
  m.input = ClassifierInput::kSpcReadings;
  m.dataset = absolute_source(data.source);
  m.width = data.width;
  m.height = data.height;
  m.classes = data.class_names;
  m.seed = config.seed;
  m.measurement = data.measurement;
  m.measurement_fingerprint = Measurement(data.measurement).fingerprint();
  out.measurements = data.features;
  train_on_measurements(out, data.labels, data.classes(), data.source, config, 0.0);
  return out;
}

TestOutput test_classifier(const Classifier& model, const FeatureSet& data,
                           const std::vector<std::int64_t>& indices) {
  if (model.input != ClassifierInput::kSpcReadings)
    throw ValueError(data.source + ": the model was trained on images, not on SPC readings");
  if (Measurement(data.measurement).fingerprint() != model.measurement_fingerprint)
    throw ValueError(data.source +
                     ": the captures' patterns differ from those the model was trained on "
                     "(measurement fingerprint mismatch: seed, N, M, DC row or form)");
  if (data.class_names != model.classes)
    throw ValueError(data.source + ": the class folders differ from the model's classes");
  std::vector<std::int64_t> idx = indices;
  if (idx.empty())
    for (std::int64_t i = 0; i < data.size(); ++i) idx.push_back(i);
  Eigen::MatrixXd y = columns(data.features, idx);
  std::vector<int> truth = pick(data.labels, idx);
  return {Confusion::from(truth, model.predict_network(y), model.classes),
          Confusion::from(truth, model.predict_smashed(y), model.classes)};
}

void check_compatible(const Classifier& model, const Dataset& data) {
  if (data.pixels() != model.measurement.pixels)
    throw ValueError(data.source + ": images have " + std::to_string(data.pixels()) + " pixels (" +
                     std::to_string(data.width) + " x " + std::to_string(data.height) +
                     "), the model was trained on " + std::to_string(model.measurement.pixels) +
                     " (" + std::to_string(model.width) + " x " + std::to_string(model.height) +
                     ")");
  if (data.class_names != model.classes) {
    std::string a, b;
    for (const auto& c : data.class_names) a += (a.empty() ? "" : ", ") + c;
    for (const auto& c : model.classes) b += (b.empty() ? "" : ", ") + c;
    throw ValueError(data.source + ": classes [" + a + "] differ from the model's [" + b + "]");
  }
}

TestOutput test_classifier(const Classifier& model, const Dataset& data,
                           const std::vector<std::int64_t>& indices, const NoiseOptions& noise) {
  if (model.input != ClassifierInput::kImages)
    throw ValueError(data.source +
                     ": the model was trained on SPC readings; test it on a folder "
                     "of SPC captures");
  check_compatible(model, data);
  Measurement op(model.measurement);
  if (op.fingerprint() != model.measurement_fingerprint)
    throw ValueError(
        "the measurement rebuilt from the model's seed differs from the one it was "
        "trained with (fingerprint mismatch)");
  std::vector<std::int64_t> idx = indices;
  if (idx.empty())
    for (std::int64_t i = 0; i < data.size(); ++i) idx.push_back(i);
  Eigen::MatrixXd y = op.measure(columns(data.images, idx), noise, idx);
  std::vector<int> truth = pick(data.labels, idx);
  return {Confusion::from(truth, model.predict_network(y), model.classes),
          Confusion::from(truth, model.predict_smashed(y), model.classes)};
}

}  // namespace hcsl::nn
