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

TrainOutput train_classifier(const Dataset& data, const ClassifierConfig& config) {
  if (data.size() < 3) throw ValueError(data.source + ": need at least 3 samples to split");
  TrainOutput out;
  Classifier& m = out.model;
  std::error_code ec;
  fs::path absolute = fs::absolute(data.source, ec);
  m.dataset = ec ? data.source : absolute.lexically_normal().string();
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
  SplitOptions so = config.split;
  so.seed = config.seed;
  m.split = split_dataset(data.labels, data.classes(), so);
  if (m.split.test.empty()) throw ValueError(data.source + ": the test split is empty");
  m.fit = fit_network(out.measurements, data.labels, data.classes(), m.split, config);
  auto t2 = std::chrono::steady_clock::now();
  m.smashed =
      SmashedFilter(columns(out.measurements, m.split.train), pick(data.labels, m.split.train));
  Eigen::MatrixXd y_test = columns(out.measurements, m.split.test);
  std::vector<int> truth = pick(data.labels, m.split.test);
  out.network_test = Confusion::from(truth, m.predict_network(y_test), m.classes);
  out.smashed_test = Confusion::from(truth, m.predict_smashed(y_test), m.classes);
  auto accuracy_of = [&](const std::vector<std::int64_t>& idx) {
    if (idx.empty()) return nlohmann::json(nullptr);
    return nlohmann::json(Confusion::from(pick(data.labels, idx),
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
                 {"measure_seconds", std::chrono::duration<double>(t1 - t0).count()},
                 {"train_seconds", std::chrono::duration<double>(t2 - t1).count()}}},
               {"samples",
                {{"train", m.split.train.size()},
                 {"validation", m.split.validation.size()},
                 {"test", m.split.test.size()}}}};
  return out;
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
