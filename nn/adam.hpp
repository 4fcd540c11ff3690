// Minibatch Adam (Kingma & Ba 2015) for the same network and loss, with the same validation
// early stopping (checked once per epoch = one pass over the shuffled training set) and
// best-validation weights returned; the second trainer for data sets too large for full-batch
// SCG.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "nn/mlp.hpp"
#include "nn/scg.hpp"

namespace hcsl::nn {

struct AdamOptions {
  int epochs = 1000;
  int batch_size = 32;
  double learning_rate = 0.01;
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  int max_fail = 20;       // per-epoch validation is noisier than SCG's, so more patience
  double min_grad = 1e-6;  // full-batch gradient norm checked each epoch
  std::uint64_t seed = 1;  // minibatch order: Rng(seed, 6) (core/random.hpp)
};

TrainRecord train_adam(const MlpShape& shape, const Eigen::VectorXd& w0, const Eigen::MatrixXd& x,
                       const Eigen::MatrixXd& t, const AdamOptions& options,
                       const Validation& validation = {});

}  // namespace hcsl::nn
