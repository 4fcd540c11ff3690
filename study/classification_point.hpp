// A study's classification set-up (thesis ch. 5): instead of a scene, a study may name a
// synthetic vehicle data set and a compressive classifier; each point renders the data set,
// measures it with the double-permuted Walsh-Hadamard operator, trains the 2-layer network
// (and the smashed filter) on the training split and tests both on the test split, clean or at
// a test SNR. Its figure is classification_accuracy (the fraction of test samples classified
// right, in [0, 1]): columns "classification_accuracy" (network) and
// "smashed_filter.classification_accuracy".
//   "classification": {
//     "dataset":    { "kind": "chips", "per_class": 40, "size": 32, "seed": 1, "netd_mk": 50 },
//     "classifier": { "fraction": 0.1, "hidden": 10, "trainer": "scg" },
//     "test":       { "snr_db": 20, "noise_domain": "image" } }
// Dataset keys (as `hcsl dataset vehicles`): kind, per_class or counts [3], size, pixel_size_m,
// seed, supersampling, elevation_deg, elevation_jitter_deg, scale_jitter, dims_jitter, netd_mk,
// snr_db, fpn_mk, translate_px, occlusion. Classifier keys (as `hcsl classify train`):
// measurement ("hadamard", ...), fraction or measurements, hidden, trainer, keep_dc, epochs,
// stratified. Test keys: snr_db (absent: clean), noise_domain ("image" or "detector"). A study
// seed sets the classifier's seed (measurement permutations, split, initial weights) and the
// test noise's (seed + 1000, as `hcsl classify sweep`); the data set keeps its own seed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "nn/classifier.hpp"
#include "nn/measurement.hpp"
#include "vehicles/dataset_options.hpp"

namespace hcsl::study {

struct ClassificationSetup {
  vehicles::DatasetOptions dataset;  // resolved and validated
  nn::ClassifierConfig classifier;
  nn::NoiseOptions test_noise;  // snr_db infinity: clean
};

// Parses the "classification" document (after the point's changes). `label` names the study
// file and point in errors; every key is checked (unknown keys refused, with did-you-mean) and
// the data set options validated: throws ConfigError.
ClassificationSetup parse_classification_setup(const nlohmann::json& document,
                                               const std::string& label, std::uint64_t seed);
// The same from the study file's own node (its lines in messages; its keys marked as read: the
// caller's reject_unknown_keys() then checks them).
ClassificationSetup parse_classification_setup(const ConfigNode& node, std::uint64_t seed);

struct ClassificationFigures {
  double network_accuracy = 0.0;
  double smashed_filter_accuracy = 0.0;
  std::int64_t measurements = 0;  // M
  std::int64_t test_samples = 0;
};

// Renders the data set into `scratch` (a directory that does not exist yet; the caller removes
// or keeps it), trains and tests. Deterministic for a set-up, whatever the thread count.
ClassificationFigures run_classification(const ClassificationSetup& setup,
                                         const std::filesystem::path& scratch);

}  // namespace hcsl::study
