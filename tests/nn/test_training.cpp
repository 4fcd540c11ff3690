// The network (loss, gradient, initialisation), SCG against exact conjugate gradients on a
// quadratic, the min_grad and max_fail stops, XOR, Adam, normalisation.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "core/errors.hpp"
#include "nn/adam.hpp"
#include "nn/classifier.hpp"
#include "nn/mlp.hpp"
#include "nn/normalize.hpp"
#include "nn/scg.hpp"

using namespace hcsl::nn;

TEST_CASE("nn.train: crossentropy is sum(-t log y) / numel(t): zero weights give log(C) / C") {
  MlpShape s{3, 4, 5};
  Eigen::VectorXd w = Eigen::VectorXd::Zero(s.parameter_count());
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(3, 7);
  Eigen::MatrixXd t = one_hot({0, 1, 2, 3, 4, 0, 1}, 5);
  CHECK(crossentropy(s, w, x, t) == doctest::Approx(std::log(5.0) / 5.0).epsilon(1e-14));
  Mlp net(s);
  Eigen::MatrixXd y = net.forward(x);
  CHECK((y.array() - 0.2).abs().maxCoeff() < 1e-15);
}

TEST_CASE("nn.train: analytic gradient matches central finite differences") {
  MlpShape s{6, 5, 4};
  Mlp net(s);
  nguyen_widrow_init(net, 3);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd x(6, 23);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
  std::vector<int> labels;
  for (int j = 0; j < 23; ++j) labels.push_back(j % 4);
  Eigen::MatrixXd t = one_hot(labels, 4);
  Eigen::VectorXd g;
  crossentropy(s, net.w, x, t, &g);
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < net.w.size(); ++k) {
    Eigen::VectorXd wp = net.w, wm = net.w;
    wp(k) += h;
    wm(k) -= h;
    double fd = (crossentropy(s, wp, x, t) - crossentropy(s, wm, x, t)) / (2 * h);
    worst = std::max(worst, std::abs(fd - g(k)) / std::max(1e-3, std::abs(g(k))));
  }
  CHECK(worst < 1e-6);
}

TEST_CASE(
    "nn.train: Nguyen-Widrow: hidden weight rows of length 0.7 H^(1/D), biases spread, seeded") {
  MlpShape s{8, 10, 3};
  Mlp a(s), b(s), c(s);
  nguyen_widrow_init(a, 1);
  nguyen_widrow_init(b, 1);
  nguyen_widrow_init(c, 2);
  CHECK(a.w == b.w);
  CHECK(a.w != c.w);
  Eigen::Map<const Eigen::MatrixXd> w1(a.w.data(), 10, 8);
  Eigen::Map<const Eigen::VectorXd> b1(a.w.data() + 80, 10);
  double magnitude = 0.7 * std::pow(10.0, 1.0 / 8.0);
  for (int i = 0; i < 10; ++i) {
    CHECK(w1.row(i).norm() == doctest::Approx(magnitude));
    CHECK(std::abs(b1(i)) == doctest::Approx(magnitude * std::abs(-1.0 + 2.0 * i / 9.0)));
  }
  Eigen::Map<const Eigen::VectorXd> out(a.w.data() + 90, 33);
  CHECK(out.cwiseAbs().maxCoeff() <= 1.0);
}

namespace {

// Textbook linear conjugate gradients (Hestenes-Stiefel 1952) for A w = b from w0, returning
// the iterates: independent of the SCG code.
std::vector<Eigen::VectorXd> exact_cg(const Eigen::MatrixXd& a, const Eigen::VectorXd& b,
                                      Eigen::VectorXd w, int steps) {
  std::vector<Eigen::VectorXd> iterates;
  Eigen::VectorXd r = b - a * w, p = r;
  for (int k = 0; k < steps; ++k) {
    double alpha = r.squaredNorm() / p.dot(a * p);
    w += alpha * p;
    Eigen::VectorXd r_new = r - alpha * (a * p);
    p = r_new + (r_new.squaredNorm() / r.squaredNorm()) * p;
    r = r_new;
    iterates.push_back(w);
  }
  return iterates;
}

}  // namespace

TEST_CASE(
    "nn.train: SCG on a quadratic follows exact conjugate gradients and stops at min_grad in ~n "
    "steps") {
  const int n = 8;
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd q(n, n);
  for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = u(rng);
  // SPD with eigenvalues in [1, 4]: A = Q diag Q^T with Q orthogonal
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(q);
  Eigen::MatrixXd orth = qr.householderQ();
  Eigen::VectorXd eig = Eigen::VectorXd::LinSpaced(n, 1.0, 4.0);
  Eigen::MatrixXd a = orth * eig.asDiagonal() * orth.transpose();
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) b(i) = u(rng);
  Objective quadratic = [&](const Eigen::VectorXd& w, Eigen::VectorXd* g) {
    if (g) *g = a * w - b;  // E = 1/2 w^T A w - b^T w
    return 0.5 * w.dot(a * w) - b.dot(w);
  };
  Eigen::VectorXd w0 = Eigen::VectorXd::Zero(n);
  ScgOptions o;
  o.keep_trace = true;
  o.goal = -1e300;  // E is negative here; disable the goal stop
  TrainRecord rec = train_scg(quadratic, w0, o);
  auto cg = exact_cg(a, b, w0, n);
  REQUIRE(rec.trace.size() >= static_cast<std::size_t>(n - 1));
  // Step for step: the same iterates (lambda = 5e-7 and the finite-difference curvature
  // perturb the exact line search only slightly).
  for (int k = 0; k < n - 1; ++k) {
    CAPTURE(k);
    CHECK(rec.trace[static_cast<std::size_t>(k)].success);
    CHECK((rec.trace[static_cast<std::size_t>(k)].w - cg[static_cast<std::size_t>(k)]).norm() <
          1e-5 * cg[static_cast<std::size_t>(k)].norm());
    // exact line search on a quadratic: Delta = 1
    CHECK(rec.trace[static_cast<std::size_t>(k)].delta_ratio == doctest::Approx(1.0).epsilon(1e-4));
  }
  CHECK(rec.stop_reason == StopReason::min_grad);
  CHECK(rec.final_grad_norm <= 1e-6);
  CHECK(rec.epochs >= n - 1);
  CHECK(rec.epochs <= n + 3);  // ~n steps (exact arithmetic: n)
  Eigen::VectorXd exact = a.ldlt().solve(b);
  CHECK((rec.w - exact).norm() < 1e-6);
}

TEST_CASE(
    "nn.train: SCG on a non-convex 2-D function: lambda grows after failures and it still "
    "converges") {
  // Rosenbrock: E = (1 - x)^2 + 100 (y - x^2)^2, minimum at (1, 1)
  Objective rosen = [](const Eigen::VectorXd& w, Eigen::VectorXd* g) {
    double x = w(0), y = w(1);
    if (g) {
      g->resize(2);
      (*g)(0) = -2 * (1 - x) - 400 * x * (y - x * x);
      (*g)(1) = 200 * (y - x * x);
    }
    return (1 - x) * (1 - x) + 100 * (y - x * x) * (y - x * x);
  };
  ScgOptions o;
  o.epochs = 5000;
  o.keep_trace = true;
  o.goal = -1;
  TrainRecord rec = train_scg(rosen, Eigen::Vector2d(-1.2, 1.0), o);
  CHECK(rec.stop_reason == StopReason::min_grad);
  CHECK((rec.w - Eigen::Vector2d(1, 1)).norm() < 1e-5);
  bool had_failure = false;
  for (const auto& s : rec.trace) had_failure |= !s.success;
  CHECK(had_failure);  // the non-convex start exercises the rejection branch (step 6 else)
}

TEST_CASE("nn.train: XOR: a 2-4-2 network trained by SCG classifies all four points") {
  Eigen::MatrixXd x(2, 4);
  x << -1, 1, -1, 1, -1, -1, 1, 1;
  std::vector<int> labels{0, 1, 1, 0};
  Eigen::MatrixXd t = one_hot(labels, 2);
  MlpShape s{2, 4, 2};
  Mlp net(s);
  nguyen_widrow_init(net, 1);
  Objective obj = [&](const Eigen::VectorXd& w, Eigen::VectorXd* g) {
    return crossentropy(s, w, x, t, g);
  };
  ScgOptions o;
  TrainRecord rec = train_scg(obj, net.w, o);
  net.w = rec.w;
  CHECK(net.predict(x) == labels);
  CHECK(rec.best_perf < 0.01);
  CHECK(rec.stop_reason != StopReason::not_finite);
  // Adam reaches the same
  Mlp net2(s);
  nguyen_widrow_init(net2, 1);
  AdamOptions ao;
  ao.batch_size = 4;
  ao.epochs = 3000;
  TrainRecord rec2 = train_adam(s, net2.w, x, t, ao);
  net2.w = rec2.w;
  CHECK(net2.predict(x) == labels);
}

TEST_CASE("nn.train: early stopping returns the best-validation weights and stops after max_fail") {
  // A noisy 1-D problem where validation error rises while training continues.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nd(0.0, 1.0);
  const int n = 40;
  Eigen::MatrixXd x(1, n), xv(1, n);
  std::vector<int> l(n), lv(n);
  for (int j = 0; j < n; ++j) {
    l[j] = j % 2;
    lv[j] = j % 2;
    x(0, j) = (l[j] ? 0.3 : -0.3) + nd(rng);
    xv(0, j) = (lv[j] ? 0.3 : -0.3) + nd(rng);
  }
  Eigen::MatrixXd t = one_hot(l, 2), tv = one_hot(lv, 2);
  MlpShape s{1, 20, 2};
  Mlp net(s);
  nguyen_widrow_init(net, 4);
  Objective obj = [&](const Eigen::VectorXd& w, Eigen::VectorXd* g) {
    return crossentropy(s, w, x, t, g);
  };
  Validation val = [&](const Eigen::VectorXd& w) { return crossentropy(s, w, xv, tv); };
  ScgOptions o;
  o.keep_trace = true;
  TrainRecord rec = train_scg(obj, net.w, o, val);
  CHECK(rec.stop_reason == StopReason::max_fail);
  REQUIRE(rec.trace.size() == static_cast<std::size_t>(rec.epochs));
  // the returned weights are those of the best validation epoch
  CHECK(val(rec.w) == doctest::Approx(rec.best_vperf));
  for (const auto& st : rec.trace) CHECK(st.vperf >= rec.best_vperf);
  CHECK(rec.epochs - rec.best_epoch >= o.max_fail);
}

TEST_CASE(
    "nn.train: normalisation: removeconstantrows then mapminmax to [-1, 1] on the training data") {
  Eigen::MatrixXd x(3, 4);
  x << 1, 2, 3, 5,  //
      7, 7, 7, 7,   // constant: removed
      -2, 0, 2, 6;
  Normalizer n = Normalizer::fit(x);
  REQUIRE(n.kept_rows == std::vector<std::int64_t>{0, 2});
  Eigen::MatrixXd y = n.apply(x);
  CHECK(y(0, 0) == -1.0);
  CHECK(y(0, 3) == 1.0);
  CHECK(y(0, 1) == doctest::Approx(2.0 * (2 - 1) / 4.0 - 1.0));
  CHECK(y(1, 2) == doctest::Approx(2.0 * (2 + 2) / 8.0 - 1.0));
  Eigen::MatrixXd outside(3, 1);
  outside << 9, 0, -2;
  CHECK(n.apply(outside)(0, 0) == doctest::Approx(3.0));  // no clipping, as mapminmax
}

TEST_CASE("nn.train: trainer and stop-reason names read and write, unknown trainers are refused") {
  for (Trainer t : {Trainer::scg, Trainer::adam}) CHECK(trainer_from_string(to_string(t)) == t);
  CHECK(to_string(Trainer::adam) == "adam");
  CHECK_THROWS_WITH_AS(trainer_from_string("lbfgs"),
                       doctest::Contains("'lbfgs' (expected scg or adam)"), hcsl::ValueError);
  CHECK(to_string(StopReason::not_finite) == "not finite");
  CHECK(to_string(StopReason::max_fail) == "max_fail");
  // The one rule, in trainscg's order: non-finite before goal before min_grad before max_fail
  // (only when validating) before the epoch limit.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(training_stop_reason(nan, 0.0, 1.0, 1.0, true, 9, 6, 9, 5) == StopReason::not_finite);
  CHECK(training_stop_reason(0.5, 0.0, 1.0, 1.0, true, 9, 6, 9, 5) == StopReason::goal);
  CHECK(training_stop_reason(2.0, 0.5, 1.0, 1.0, true, 9, 6, 9, 5) == StopReason::min_grad);
  CHECK(training_stop_reason(2.0, 2.0, 1.0, 1.0, true, 9, 6, 9, 5) == StopReason::max_fail);
  CHECK(training_stop_reason(2.0, 2.0, 1.0, 1.0, false, 9, 6, 9, 5) == StopReason::epochs);
  CHECK_FALSE(training_stop_reason(2.0, 2.0, 1.0, 1.0, true, 5, 6, 4, 5).has_value());
}
