#include "nn/smashed_filter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/errors.hpp"

namespace hcsl::nn {

SmashedFilter::SmashedFilter(Eigen::MatrixXd train, std::vector<int> labels)
    : m_train(std::move(train)), m_labels(std::move(labels)) {
  if (m_train.cols() != static_cast<Eigen::Index>(m_labels.size()) || m_train.cols() == 0)
    throw ValueError("smashed filter: need one label per training sample (and at least one)");
  m_norms = m_train.colwise().squaredNorm().transpose();
}

std::vector<int> SmashedFilter::predict(const Eigen::MatrixXd& y) const {
  if (y.rows() != m_train.rows())
    throw ValueError("smashed filter: measurements have " + std::to_string(y.rows()) +
                     " rows, the training set " + std::to_string(m_train.rows()));
  std::vector<int> out(static_cast<std::size_t>(y.cols()));
  constexpr Eigen::Index kBlock = 64;
  tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, (y.cols() + kBlock - 1) / kBlock),
                    [&](const tbb::blocked_range<Eigen::Index>& range) {
                      for (Eigen::Index b = range.begin(); b != range.end(); ++b) {
                        Eigen::Index start = b * kBlock;
                        Eigen::Index count = std::min(kBlock, y.cols() - start);
                        auto block = y.middleCols(start, count);
                        // d(i, j) = |t_i|^2 - 2 t_i . y_j  (|y_j|^2 is the same for all i)
                        Eigen::MatrixXd d = -2.0 * (m_train.transpose() * block);
                        d.colwise() += m_norms;
                        for (Eigen::Index j = 0; j < count; ++j) {
                          Eigen::Index best = 0;
                          d.col(j).minCoeff(&best);
                          out[static_cast<std::size_t>(start + j)] =
                              m_labels[static_cast<std::size_t>(best)];
                        }
                      }
                    });
  return out;
}

}  // namespace hcsl::nn
