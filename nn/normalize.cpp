#include "nn/normalize.hpp"

#include <string>

#include "core/errors.hpp"

namespace hcsl::nn {

Normalizer Normalizer::fit(const Eigen::MatrixXd& x) {
  if (x.cols() < 1) throw ValueError("normalisation: no training samples");
  Normalizer n;
  n.input_rows = x.rows();
  std::vector<double> lo, hi;
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    double a = x.row(r).minCoeff(), b = x.row(r).maxCoeff();
    if (b > a) {
      n.kept_rows.push_back(r);
      lo.push_back(a);
      hi.push_back(b);
    }
  }
  if (n.kept_rows.empty())
    throw ValueError("normalisation: every input is constant over the training set");
  n.xmin = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
  n.xmax = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
  return n;
}

Eigen::MatrixXd Normalizer::apply(const Eigen::MatrixXd& x) const {
  if (x.rows() != input_rows)
    throw ValueError("normalisation: expected " + std::to_string(input_rows) + " inputs, got " +
                     std::to_string(x.rows()));
  Eigen::MatrixXd y(output_rows(), x.cols());
  for (std::size_t k = 0; k < kept_rows.size(); ++k) {
    auto r = static_cast<Eigen::Index>(k);
    double gain = 2.0 / (xmax(r) - xmin(r));
    y.row(r) = ((x.row(kept_rows[k]).array() - xmin(r)) * gain - 1.0).matrix();
  }
  return y;
}

}  // namespace hcsl::nn
