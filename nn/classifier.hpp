// A compressive classifier end to end: measure a dataset with the double-permuted
// Walsh-Hadamard operator, split it, fit the normalisation and the network on the training
// measurements (validation early stopping), build the smashed filter from the same training
// measurements, and test both on the test split.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/adam.hpp"
#include "nn/confusion.hpp"
#include "nn/dataset.hpp"
#include "nn/measurement.hpp"
#include "nn/mlp.hpp"
#include "nn/normalize.hpp"
#include "nn/scg.hpp"
#include "nn/smashed_filter.hpp"

namespace hcsl::nn {

// The network trainer: Matlab's trainscg (full batch) or minibatch Adam.
enum class Trainer { scg, adam };
std::string to_string(Trainer trainer);                // "scg", "adam"
Trainer trainer_from_string(const std::string& name);  // ValueError naming the choices

struct ClassifierConfig {
  MeasurementKind kind = MeasurementKind::hadamard;
  bool exclude_dc = true;
  bool zero_pad = false;
  std::int64_t measurements = 0;  // M; when 0, round(fraction * N)
  double fraction = 0.0;
  int hidden = 10;
  Trainer trainer = Trainer::scg;
  ScgOptions scg;
  AdamOptions adam;
  // One seed for everything random, each use on its own stream: the measurement permutations,
  // the split, the initial weights, Adam's minibatch order.
  std::uint64_t seed = 1;
  SplitOptions split;  // split.seed is replaced by seed
};

// Resolves M and builds the measurement spec for `pixels`-pixel images (ValueError).
MeasurementSpec measurement_spec(const ClassifierConfig& config, std::int64_t pixels);

struct NetworkFit {
  Normalizer normalizer;
  Mlp network;
  TrainRecord record;
  Trainer trainer = Trainer::scg;
};

// Trains the network on measurements y (features x samples): normaliser fit on split.train,
// Nguyen-Widrow init from `seed`, SCG or Adam with early stopping on split.validation.
NetworkFit fit_network(const Eigen::MatrixXd& y, const std::vector<int>& labels, int classes,
                       const Split& split, const ClassifierConfig& config);

// What a classifier reads: images it measures itself (nn/measurement.hpp), or the readings of
// single-pixel-camera captures taken with the same double-permuted Walsh-Hadamard patterns
// (spc/spc_dataset.hpp turns a folder of SPC captures into a FeatureSet): no reconstruction.
enum class ClassifierInput { kImages, kSpcReadings };
std::string to_string(ClassifierInput input);                           // "images", "spc-readings"
ClassifierInput classifier_input_from_string(const std::string& name);  // ValueError

// Measurements taken elsewhere: one column per sample, their measurement definition (the spec
// whose rows and permutations the patterns were, and its fingerprint).
struct FeatureSet {
  std::string source;
  int width = 0, height = 0;  // image shape the patterns were defined on
  std::vector<std::string> class_names;
  std::vector<int> labels;
  std::vector<std::string> sample_names;
  Eigen::MatrixXd features;  // M x samples
  MeasurementSpec measurement;
  std::int64_t size() const { return features.cols(); }
  int classes() const { return static_cast<int>(class_names.size()); }
};

struct Classifier {
  ClassifierInput input = ClassifierInput::kImages;
  std::string dataset;
  int width = 0, height = 0;
  std::vector<std::string> classes;
  MeasurementSpec measurement;
  std::uint64_t measurement_fingerprint = 0;
  NetworkFit fit;
  SmashedFilter smashed;
  Split split;
  std::uint64_t seed = 1;
  nlohmann::json metrics;  // filled by train_classifier

  std::vector<int> predict_network(const Eigen::MatrixXd& y) const;
  std::vector<int> predict_smashed(const Eigen::MatrixXd& y) const { return smashed.predict(y); }
};

struct TrainOutput {
  Classifier model;
  Eigen::MatrixXd measurements;  // all samples, clean
  Confusion network_test, smashed_test;
};

TrainOutput train_classifier(const Dataset& data, const ClassifierConfig& config);

struct TestOutput {
  Confusion network, smashed;
};

// Classifies data's samples `indices` (all when empty), measured with `noise`.
TestOutput test_classifier(const Classifier& model, const Dataset& data,
                           const std::vector<std::int64_t>& indices, const NoiseOptions& noise);

// Checks that data fits the model (pixel count, classes); ValueError otherwise.
void check_compatible(const Classifier& model, const Dataset& data);

// The same on measurements taken elsewhere (input kSpcReadings): split, network and smashed
// filter on `data.features` as they are.
TrainOutput train_classifier(const FeatureSet& data, const ClassifierConfig& config);
// Classifies samples `indices` (all when empty); the model must have been trained on features of
// the same measurement (fingerprint) and classes (ValueError otherwise).
TestOutput test_classifier(const Classifier& model, const FeatureSet& data,
                           const std::vector<std::int64_t>& indices);

}  // namespace hcsl::nn
