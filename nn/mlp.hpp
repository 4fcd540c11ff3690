// The 2-layer pattern-recognition network of the thesis (Matlab patternnet): inputs ->
// hidden (tansig = tanh) -> softmax outputs, performance crossentropy
//   E = sum(-t .* log(y)) / numel(t)          (mean over classes x samples, Matlab's crossentropy)
// All parameters live in one vector w = [W1 (H x D, column-major), b1 (H), W2 (C x H), b2 (C)]
// so that the trainers see a plain function of w. Samples are matrix columns; forward and
// backward passes are Eigen matrix products over the whole batch.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hcsl::nn {

struct MlpShape {
  int inputs = 0, hidden = 0, outputs = 0;
  Eigen::Index parameter_count() const {
    return static_cast<Eigen::Index>(hidden) * inputs + hidden +
           static_cast<Eigen::Index>(outputs) * hidden + outputs;
  }
};

struct Mlp {
  MlpShape shape;
  Eigen::VectorXd w;

  explicit Mlp(MlpShape s = {}) : shape(s), w(Eigen::VectorXd::Zero(s.parameter_count())) {}
  // Class probabilities (outputs x samples).
  Eigen::MatrixXd forward(const Eigen::MatrixXd& x) const;
  // Winner-take-all class per column.
  std::vector<int> predict(const Eigen::MatrixXd& x) const;
};

// One-hot targets (classes x samples).
Eigen::MatrixXd one_hot(const std::vector<int>& labels, int classes);

// E(w) on (x, t); when grad is given it receives dE/dw (same layout as w).
double crossentropy(const MlpShape& shape, const Eigen::VectorXd& w, const Eigen::MatrixXd& x,
                    const Eigen::MatrixXd& t, Eigen::VectorXd* grad = nullptr);

// Nguyen-Widrow initialisation (Matlab initnw) of the tansig layer for inputs in [-1, 1]:
// rows of W1 random directions of length 0.7 H^(1/D), b1 = that length * linspace(-1, 1, H) *
// sign(W1(:, 1)); the softmax layer (no finite active region) gets uniform [-1, 1] weights and
// biases as initnw falls back to rands. Seeded: Rng(seed, 5) (core/random.hpp).
void nguyen_widrow_init(Mlp& net, std::uint64_t seed);

}  // namespace hcsl::nn
