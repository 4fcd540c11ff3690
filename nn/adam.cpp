#include "nn/adam.hpp"

#include <cmath>
#include <numeric>

#include "core/hash.hpp"
#include "core/random.hpp"

namespace hcsl::nn {

TrainRecord train_adam(const MlpShape& shape, const Eigen::VectorXd& w0, const Eigen::MatrixXd& x,
                       const Eigen::MatrixXd& t, const AdamOptions& o,
                       const Validation& validation) {
  TrainRecord rec;
  Eigen::VectorXd w = w0, grad(w.size());
  Eigen::VectorXd m1 = Eigen::VectorXd::Zero(w.size()), m2 = Eigen::VectorXd::Zero(w.size());
  Rng rng(o.seed, 6);
  std::vector<std::int64_t> order(static_cast<std::size_t>(x.cols()));
  std::iota(order.begin(), order.end(), std::int64_t{0});
  const auto batch = static_cast<Eigen::Index>(std::max(1, o.batch_size));
  rec.w = w;
  double perf = crossentropy(shape, w, x, t, &grad);
  rec.best_perf = perf;
  rec.best_vperf = validation ? validation(w) : perf;
  int val_fail = 0;
  long long step = 0;
  Eigen::MatrixXd xb, tb;
  for (int epoch = 0;; ++epoch) {
    rec.epochs = epoch;
    rec.final_grad_norm = grad.norm();
    // No performance goal for Adam (-inf); the other rules as SCG's.
    if (const auto stop = training_stop_reason(perf, rec.final_grad_norm, -HUGE_VAL, o.min_grad,
                                               static_cast<bool>(validation), val_fail, o.max_fail,
                                               epoch, o.epochs)) {
      rec.stop_reason = *stop;
      break;
    }
    rng.shuffle(order);
    for (Eigen::Index start = 0; start < x.cols(); start += batch) {
      Eigen::Index count = std::min(batch, x.cols() - start);
      xb.resize(x.rows(), count);
      tb.resize(t.rows(), count);
      for (Eigen::Index j = 0; j < count; ++j) {
        xb.col(j) = x.col(order[static_cast<std::size_t>(start + j)]);
        tb.col(j) = t.col(order[static_cast<std::size_t>(start + j)]);
      }
      crossentropy(shape, w, xb, tb, &grad);
      ++step;
      m1 = o.beta1 * m1 + (1.0 - o.beta1) * grad;
      m2 = o.beta2 * m2 + (1.0 - o.beta2) * grad.array().square().matrix();
      double c1 = 1.0 - std::pow(o.beta1, static_cast<double>(step));
      double c2 = 1.0 - std::pow(o.beta2, static_cast<double>(step));
      w.array() -= o.learning_rate * (m1.array() / c1) / ((m2.array() / c2).sqrt() + o.epsilon);
    }
    perf = crossentropy(shape, w, x, t, &grad);
    if (validation) {
      double vperf = validation(w);
      if (vperf < rec.best_vperf) {
        rec.best_vperf = vperf;
        rec.best_perf = perf;
        rec.best_epoch = epoch + 1;
        rec.w = w;
        val_fail = 0;
      } else if (vperf > rec.best_vperf) {
        ++val_fail;
      }
    }
  }
  if (!validation) {
    rec.w = w;
    rec.best_perf = perf;
    rec.best_vperf = perf;
    rec.best_epoch = rec.epochs;
  }
  return rec;
}

}  // namespace hcsl::nn
