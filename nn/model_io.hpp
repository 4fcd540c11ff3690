// A trained classifier on disk: MODEL_DIR/model.json (format "hcsl-classifier", version 1: the
// measurement definition and its fingerprint, classes, normalisation, network weights, split,
// training record and metrics) and MODEL_DIR/smashed_filter.csv (the measured training set the
// smashed filter searches: label index, then the M measurements; full double precision).
// Both are plain text readable without hcsl; docs/classification.md lists every field.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "nn/classifier.hpp"

namespace hcsl::nn {

nlohmann::json model_json(const Classifier& model);
// Writes model.json and smashed_filter.csv into `dir` (which must exist), each atomically.
void write_model(const std::filesystem::path& dir, const Classifier& model);
// Reads a model directory. Throws IoError (missing files) or ConfigError (bad content).
Classifier read_model(const std::filesystem::path& dir);

}  // namespace hcsl::nn
