// Input preprocessing as Matlab's patternnet does it, fit on the training data only:
// removeconstantrows (rows with max == min dropped) then mapminmax to [-1, 1]:
//   y = (ymax - ymin) (x - xmin) / (xmax - xmin) + ymin,  ymin = -1, ymax = 1.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hcsl::nn {

struct Normalizer {
  std::vector<std::int64_t> kept_rows;  // input rows that are not constant on the training set
  Eigen::VectorXd xmin, xmax;           // per kept row
  std::int64_t input_rows = 0;

  static Normalizer fit(const Eigen::MatrixXd& x);  // columns = samples
  // kept rows mapped to [-1, 1] (values outside the training range map outside it).
  Eigen::MatrixXd apply(const Eigen::MatrixXd& x) const;
  std::int64_t output_rows() const { return static_cast<std::int64_t>(kept_rows.size()); }
};

}  // namespace hcsl::nn
