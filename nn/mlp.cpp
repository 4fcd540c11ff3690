#include "nn/mlp.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/hash.hpp"
#include "core/random.hpp"

namespace hcsl::nn {

namespace {

struct Views {
  Eigen::Map<const Eigen::MatrixXd> w1;
  Eigen::Map<const Eigen::VectorXd> b1;
  Eigen::Map<const Eigen::MatrixXd> w2;
  Eigen::Map<const Eigen::VectorXd> b2;
  Views(const MlpShape& s, const double* p)
      : w1(p, s.hidden, s.inputs),
        b1(p + static_cast<Eigen::Index>(s.hidden) * s.inputs, s.hidden),
        w2(b1.data() + s.hidden, s.outputs, s.hidden),
        b2(w2.data() + static_cast<Eigen::Index>(s.outputs) * s.hidden, s.outputs) {}
};

// Column-wise log-softmax of z (in place).
void log_softmax(Eigen::MatrixXd& z) {
  for (Eigen::Index j = 0; j < z.cols(); ++j) {
    double mx = z.col(j).maxCoeff();
    double lse = mx + std::log((z.col(j).array() - mx).exp().sum());
    z.col(j).array() -= lse;
  }
}

void check(const MlpShape& s, const Eigen::VectorXd& w, const Eigen::MatrixXd& x) {
  if (w.size() != s.parameter_count())
    throw ValueError("network: parameter vector has the wrong size");
  if (x.rows() != s.inputs)
    throw ValueError("network: expected " + std::to_string(s.inputs) + " inputs, got " +
                     std::to_string(x.rows()));
}

}  // namespace

Eigen::MatrixXd Mlp::forward(const Eigen::MatrixXd& x) const {
  check(shape, w, x);
  Views v(shape, w.data());
  Eigen::MatrixXd a = ((v.w1 * x).colwise() + v.b1).array().tanh().matrix();
  Eigen::MatrixXd z = (v.w2 * a).colwise() + v.b2;
  log_softmax(z);
  return z.array().exp().matrix();
}

std::vector<int> Mlp::predict(const Eigen::MatrixXd& x) const {
  Eigen::MatrixXd y = forward(x);
  std::vector<int> out(static_cast<std::size_t>(y.cols()));
  for (Eigen::Index j = 0; j < y.cols(); ++j) {
    Eigen::Index best = 0;
    y.col(j).maxCoeff(&best);
    out[static_cast<std::size_t>(j)] = static_cast<int>(best);
  }
  return out;
}

Eigen::MatrixXd one_hot(const std::vector<int>& labels, int classes) {
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(classes, static_cast<Eigen::Index>(labels.size()));
  for (std::size_t j = 0; j < labels.size(); ++j) t(labels[j], static_cast<Eigen::Index>(j)) = 1.0;
  return t;
}

double crossentropy(const MlpShape& s, const Eigen::VectorXd& w, const Eigen::MatrixXd& x,
                    const Eigen::MatrixXd& t, Eigen::VectorXd* grad) {
  check(s, w, x);
  Views v(s, w.data());
  const double scale = 1.0 / static_cast<double>(t.size());  // 1 / numel(t)
  Eigen::MatrixXd a = ((v.w1 * x).colwise() + v.b1).array().tanh().matrix();
  Eigen::MatrixXd logy = (v.w2 * a).colwise() + v.b2;
  log_softmax(logy);
  double e = -(t.array() * logy.array()).sum() * scale;
  if (!grad) return e;
  grad->resize(w.size());
  // dE/dz2 = (y sum_i t_i - t) / numel(t)   (softmax + crossentropy)
  Eigen::MatrixXd dz2 = logy.array().exp().matrix();
  Eigen::RowVectorXd tsum = t.colwise().sum();
  dz2 = ((dz2.array().rowwise() * tsum.array()) - t.array()).matrix() * scale;
  // dE/dz1 = (W2^T dz2) .* (1 - a^2)   (tanh' = 1 - tanh^2)
  Eigen::MatrixXd dz1 = ((v.w2.transpose() * dz2).array() * (1.0 - a.array().square())).matrix();
  double* g = grad->data();
  Eigen::Map<Eigen::MatrixXd>(g, s.hidden, s.inputs).noalias() = dz1 * x.transpose();
  g += static_cast<Eigen::Index>(s.hidden) * s.inputs;
  Eigen::Map<Eigen::VectorXd>(g, s.hidden) = dz1.rowwise().sum();
  g += s.hidden;
  Eigen::Map<Eigen::MatrixXd>(g, s.outputs, s.hidden).noalias() = dz2 * a.transpose();
  g += static_cast<Eigen::Index>(s.outputs) * s.hidden;
  Eigen::Map<Eigen::VectorXd>(g, s.outputs) = dz2.rowwise().sum();
  return e;
}

void nguyen_widrow_init(Mlp& net, std::uint64_t seed) {
  const MlpShape& s = net.shape;
  Rng rng(seed, 5);
  net.w.resize(s.parameter_count());
  double* p = net.w.data();
  Eigen::Map<Eigen::MatrixXd> w1(p, s.hidden, s.inputs);
  Eigen::Map<Eigen::VectorXd> b1(p + w1.size(), s.hidden);
  Eigen::Map<Eigen::MatrixXd> w2(b1.data() + s.hidden, s.outputs, s.hidden);
  Eigen::Map<Eigen::VectorXd> b2(w2.data() + w2.size(), s.outputs);
  const double magnitude = 0.7 * std::pow(static_cast<double>(s.hidden), 1.0 / s.inputs);
  for (Eigen::Index i = 0; i < s.hidden; ++i) {
    for (Eigen::Index k = 0; k < s.inputs; ++k) w1(i, k) = rng.uniform(-1.0, 1.0);
    double norm = w1.row(i).norm();
    if (norm == 0.0) w1(i, 0) = norm = 1.0;
    w1.row(i) *= magnitude / norm;
  }
  for (Eigen::Index i = 0; i < s.hidden; ++i) {
    double position = s.hidden == 1 ? 0.0 : -1.0 + 2.0 * static_cast<double>(i) / (s.hidden - 1);
    b1(i) = magnitude * position * (w1(i, 0) >= 0.0 ? 1.0 : -1.0);
  }
  for (Eigen::Index i = 0; i < w2.size(); ++i) w2.data()[i] = rng.uniform(-1.0, 1.0);
  for (Eigen::Index i = 0; i < s.outputs; ++i) b2(i) = rng.uniform(-1.0, 1.0);
}

}  // namespace hcsl::nn
