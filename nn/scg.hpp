// Scaled conjugate gradient (Moller 1993) exactly as Matlab's trainscg runs it:
// second-order step from a finite-difference Hessian-vector product, a Levenberg-Marquardt-like
// scale lambda adjusted by the comparison parameter Delta, restart every N iterations (N = the
// number of weights), validation early stopping returning the best-validation weights.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hcsl::nn {

// E(w); writes grad E(w) when grad != nullptr.
using Objective = std::function<double(const Eigen::VectorXd& w, Eigen::VectorXd* grad)>;
// Validation performance of w (lower is better).
using Validation = std::function<double(const Eigen::VectorXd& w)>;

struct ScgOptions {
  int epochs = 1000;
  double goal = 0.0;
  double min_grad = 1e-6;
  int max_fail = 6;
  double sigma = 5e-5;
  double lambda = 5e-7;
  bool keep_trace = false;
};

struct ScgStep {  // one iteration (epoch), for tests and the training record
  int epoch = 0;
  double perf = 0.0, vperf = 0.0, grad_norm = 0.0, lambda = 0.0, delta_ratio = 0.0, alpha = 0.0;
  bool success = false;
  Eigen::VectorXd w;  // weights after the iteration (only with keep_trace)
};

// Why training stopped: a non-finite performance or gradient, the performance goal, the
// gradient norm at or under min_grad, max_fail validation failures in a row, the epoch limit.
enum class StopReason { not_finite, goal, min_grad, max_fail, epochs };
// "not finite", "goal", "min_grad", "max_fail", "epochs" (the names of the training record).
std::string to_string(StopReason reason);

// The one early-stopping rule of both trainers (SCG and Adam), checked before each epoch in
// trainscg's order: non-finite, goal, min_grad, max_fail (only when validating), epochs.
// Returns the reason, or nullopt to go on.
std::optional<StopReason> training_stop_reason(double perf, double grad_norm, double goal,
                                               double min_grad, bool validating, int val_fail,
                                               int max_fail, int epoch, int epochs);

struct TrainRecord {
  Eigen::VectorXd w;  // best-validation weights (final weights without a validation set)
  int epochs = 0;     // iterations run
  int best_epoch = 0;
  double best_perf = 0.0, best_vperf = 0.0, final_grad_norm = 0.0;
  StopReason stop_reason = StopReason::epochs;
  std::vector<ScgStep> trace;
};

// Minimises E from w0. `validation` may be empty (no early stopping).
TrainRecord train_scg(const Objective& objective, const Eigen::VectorXd& w0,
                      const ScgOptions& options, const Validation& validation = {});

}  // namespace hcsl::nn
