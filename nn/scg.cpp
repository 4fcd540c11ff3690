#include "nn/scg.hpp"

#include <cmath>
#include <limits>

namespace hcsl::nn {

std::string to_string(StopReason reason) {
  switch (reason) {
    case StopReason::not_finite:
      return "not finite";
    case StopReason::goal:
      return "goal";
    case StopReason::min_grad:
      return "min_grad";
    case StopReason::max_fail:
      return "max_fail";
    case StopReason::epochs:
      return "epochs";
  }
  return "epochs";
}

std::optional<StopReason> training_stop_reason(double perf, double grad_norm, double goal,
                                               double min_grad, bool validating, int val_fail,
                                               int max_fail, int epoch, int epochs) {
  if (!std::isfinite(perf) || !std::isfinite(grad_norm)) return StopReason::not_finite;
  if (perf <= goal) return StopReason::goal;
  if (grad_norm <= min_grad) return StopReason::min_grad;
  if (validating && val_fail >= max_fail) return StopReason::max_fail;
  if (epoch >= epochs) return StopReason::epochs;
  return std::nullopt;
}

TrainRecord train_scg(const Objective& objective, const Eigen::VectorXd& w0, const ScgOptions& o,
                      const Validation& validation) {
  const Eigen::Index n_weights = w0.size();
  TrainRecord rec;
  Eigen::VectorXd w = w0, grad(n_weights), grad_temp(n_weights), w_temp(n_weights);
  double perf = objective(w, &grad);
  Eigen::VectorXd r = -grad;  // r = -grad E(w)
  Eigen::VectorXd p = r;
  double lambda = o.lambda, lambda_bar = 0.0, delta = 0.0;
  bool success = true;
  double p_sqr = p.squaredNorm();

  double vperf = validation ? validation(w) : perf;
  rec.w = w;
  rec.best_perf = perf;
  rec.best_vperf = vperf;
  int val_fail = 0;

  for (int epoch = 0;; ++epoch) {
    double grad_norm = r.norm();
    rec.epochs = epoch;
    rec.final_grad_norm = grad_norm;
    // Stopping criteria, checked before each iteration as trainscg does.
    if (const auto stop =
            training_stop_reason(perf, grad_norm, o.goal, o.min_grad, static_cast<bool>(validation),
                                 val_fail, o.max_fail, epoch, o.epochs)) {
      rec.stop_reason = *stop;
      break;
    }
    // 1. second-order information: s = (grad E(w + sigma_k p) - grad E(w)) / sigma_k
    if (success) {
      double sigma_k = o.sigma / std::sqrt(p_sqr);
      w_temp = w + sigma_k * p;
      objective(w_temp, &grad_temp);
      delta = p.dot(grad_temp - grad) / sigma_k;
    }
    // 2. scale delta
    delta += (lambda - lambda_bar) * p_sqr;
    // 3. make the Hessian approximation positive definite
    if (delta <= 0.0) {
      lambda_bar = 2.0 * (lambda - delta / p_sqr);
      delta = -delta + lambda * p_sqr;
      lambda = lambda_bar;
    }
    // 4. step size
    double mu = p.dot(r);
    double alpha = mu / delta;
    // 5. comparison parameter
    w_temp = w + alpha * p;
    double perf_temp = objective(w_temp, nullptr);
    double ratio = 2.0 * delta * (perf - perf_temp) / (mu * mu);
    // 6. accept or reject
    if (ratio >= 0.0) {
      w = w_temp;
      perf = objective(w, &grad);
      Eigen::VectorXd r_new = -grad;
      lambda_bar = 0.0;
      success = true;
      // Restart every N iterations (Moller: iteration k = epoch + 1).
      if ((epoch + 1) % n_weights == 0) {
        p = r_new;
      } else {
        double beta = (r_new.squaredNorm() - r_new.dot(r)) / mu;
        p = r_new + beta * p;
      }
      r = r_new;
      p_sqr = p.squaredNorm();
      if (ratio >= 0.75) lambda *= 0.25;
    } else {
      lambda_bar = lambda;
      success = false;
    }
    // 7. increase the scale when the quadratic model was poor
    if (ratio < 0.25) lambda += delta * (1.0 - ratio) / p_sqr;

    // Validation early stopping (the network after this iteration).
    if (validation) {
      vperf = validation(w);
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
    if (o.keep_trace) {
      ScgStep step;
      step.epoch = epoch + 1;
      step.perf = perf;
      step.vperf = vperf;
      step.grad_norm = r.norm();
      step.lambda = lambda;
      step.delta_ratio = ratio;
      step.alpha = alpha;
      step.success = ratio >= 0.0;
      step.w = w;
      rec.trace.push_back(std::move(step));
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
