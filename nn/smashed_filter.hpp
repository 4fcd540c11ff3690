// The smashed filter (Davenport et al. 2007): maximum likelihood under white Gaussian noise in
// the measurement domain, with the unknown pose handled by a GLRT over the articulation
// manifold sampled by the training images:
//   class(y) = argmin_c min_{i in class c} || y - Phi x_i ||^2
// i.e. 1-nearest-neighbour over the measured training set. The rows of Phi are orthonormal
// (Phi Phi^T = I, nn/measurement.hpp), so no whitening (Phi Phi^T)^(-1/2) is needed.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hcsl::nn {

class SmashedFilter {
 public:
  SmashedFilter() = default;
  // training measurements (M x n) and their labels
  SmashedFilter(Eigen::MatrixXd train, std::vector<int> labels);
  // Nearest training sample's class for each column of y (ties: the lowest training index).
  // Distances ||y||^2 + ||t||^2 - 2 t.y in blocks of matrix products, blocks run in parallel.
  std::vector<int> predict(const Eigen::MatrixXd& y) const;
  const Eigen::MatrixXd& train() const { return m_train; }
  const std::vector<int>& labels() const { return m_labels; }

 private:
  Eigen::MatrixXd m_train;
  Eigen::VectorXd m_norms;
  std::vector<int> m_labels;
};

}  // namespace hcsl::nn
