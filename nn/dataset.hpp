// Labelled image sets for classification, and their random train/validation/test split.
// Formats (docs/classification.md):
//   folder: DIR/<class>/*.png, 8- or 16-bit grayscale (core/image.hpp), files sorted by name;
//           class order = "classes" of DIR/dataset.json ({"format": "hcsl-dataset",
//           "version": 1, "classes": [...]}, other keys ignored) or else sorted folder names.
//   IDX:    MNIST-style big-endian ubyte files (images magic 0x00000803, labels 0x00000801),
//           optionally gzip-compressed.
//   CSV:    one sample per row, pixel values then the label last; an optional header row;
//           .csv or .csv.gz (read through zlib).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hcsl::nn {

struct Dataset {
  std::string source;
  int width = 0;  // image size (CSV: a square side when the pixel count is a square, else 1 row)
  int height = 0;
  std::vector<std::string> class_names;
  Eigen::MatrixXf images;                 // pixels x samples; column j = sample j, pixels row-major
  std::vector<int> labels;                // index into class_names, one per sample
  std::vector<std::string> sample_names;  // file name or "row K"
  std::int64_t size() const { return images.cols(); }
  std::int64_t pixels() const { return images.rows(); }
  int classes() const { return static_cast<int>(class_names.size()); }
};

// Every reader refuses a non-finite value (a NaN pixel would train an untrained model): CSV
// names the file, line and column; check_finite the dataset's source, sample and pixel (x, y).
Dataset read_image_folder(const std::filesystem::path& dir);
Dataset read_idx(const std::filesystem::path& images, const std::filesystem::path& labels);
Dataset read_csv(const std::filesystem::path& path);
// Chooses by the path: a directory -> folder; *.csv / *.csv.gz -> CSV; anything else -> IDX
// images with `labels` (required then). Throws IoError / ValueError naming the file; an IDX
// header whose sizes disagree with the file (or overflow 64 bits) names the header's dims.
Dataset read_dataset(const std::filesystem::path& path, const std::filesystem::path& labels = {});
// Throws ValueError "SOURCE: SAMPLE: pixel (x, y) is not a finite number" for the first NaN/Inf.
void check_finite(const Dataset& data);

struct SplitOptions {
  double train = 0.70;  // fractions (Matlab dividerand defaults); test = the rest
  double validation = 0.15;
  std::uint64_t seed = 1;
  bool stratified = false;  // split each class separately in the same proportions
};

struct Split {
  std::vector<std::int64_t> train, validation, test;  // sample indices, in random order
};

// dividerand: a seeded random permutation; the first round(train * n) samples train, the next
// round(validation * n) validate, the rest test (per class when stratified).
Split split_dataset(const std::vector<int>& labels, int classes, const SplitOptions& options);

// Columns `indices` of a matrix.
Eigen::MatrixXd columns(const Eigen::MatrixXd& m, const std::vector<std::int64_t>& indices);
Eigen::MatrixXf columns(const Eigen::MatrixXf& m, const std::vector<std::int64_t>& indices);
std::vector<int> pick(const std::vector<int>& labels, const std::vector<std::int64_t>& indices);

}  // namespace hcsl::nn
