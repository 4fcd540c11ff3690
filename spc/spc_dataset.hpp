// A folder of single-pixel-camera captures as a labelled data set for classification from the
// readings themselves (no reconstruction; docs/classification.md, "From SPC captures"):
//   DIR/<class>/<sample>/capture.json   one SPC capture per image (spc/spc_capture.hpp)
//   DIR/dataset.json                    optional: {"format": "hcsl-spc-dataset", "version": 1,
//                                       "classes": [...], ...}: the class order (else sorted
//                                       folder names); other keys are provenance.
// Every capture must use the same double-permuted Walsh-Hadamard patterns (seed, N, M, DC row,
// form) and image shape. Features per capture, in reading units:
//   zero-one:        y_k = reading_k - offset    (offset: mean dark reading, else
//                                                 detector.offset_dn)
//   complementary:   y_k = reading_2k - reading_2k+1
//   plus-minus-one:  y_k = reading_k
// and the measurement is the nn/measurement.hpp spec of the same rows (kind binary,
// complementary, hadamard), whose fingerprint a model trained on them records.
#pragma once

#include <filesystem>

#include "nn/classifier.hpp"

namespace hcsl::spc {

inline constexpr const char* kSpcDatasetFormatName = "hcsl-spc-dataset";

// True when DIR holds at least one DIR/<class>/<sample>/capture.json that is an SPC capture.
bool is_spc_dataset(const std::filesystem::path& dir);

// Reads every capture (sorted by name within each class). IoError / ConfigError / ValueError
// naming the capture for a bad capture, matrix patterns, or patterns that differ between
// captures; ValueError for an empty class.
nn::FeatureSet read_spc_dataset(const std::filesystem::path& dir);

}  // namespace hcsl::spc
