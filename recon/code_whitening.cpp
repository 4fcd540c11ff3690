#include "recon/code_whitening.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/errors.hpp"

namespace hcsl::recon {

const char* to_string(CodeWhiteningMode mode) {
  switch (mode) {
    case CodeWhiteningMode::none:
      return "none";
    case CodeWhiteningMode::full:
      return "full";
    case CodeWhiteningMode::mean:
      return "mean";
  }
  return "none";
}

CodeWhiteningMode code_whitening_mode_from_string(const std::string& text) {
  for (CodeWhiteningMode m :
       {CodeWhiteningMode::none, CodeWhiteningMode::full, CodeWhiteningMode::mean})
    if (text == to_string(m)) return m;
  throw ValueError("code whitening: unknown mode '" + text + "' (expected none, full or mean)");
}

CodeWhitening code_whitening(const Matrix& k, CodeWhiteningMode mode) {
  if (k.size() == 0) throw ValueError("code whitening: empty code matrix");
  if (!k.allFinite()) throw ValueError("code whitening: non-finite code matrix");
  if (mode == CodeWhiteningMode::none) {
    CodeWhitening out;
    out.w = Matrix::Identity(k.rows(), k.rows());
    out.rank = static_cast<int>(k.rows());
    out.condition = 1.0;
    out.noise_gain = 1.0;
    return out;
  }
  const Matrix gram = k * k.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix> eig(gram);
  const Vector& e = eig.eigenvalues();  // ascending
  const double largest = e[e.size() - 1];
  CodeWhitening out;
  out.w = Matrix::Zero(k.rows(), k.rows());
  if (!(largest > 0.0)) return out;
  Vector inv_sqrt = Vector::Zero(e.size());
  double trace_inverse = 0.0, smallest = largest;
  for (Eigen::Index i = 0; i < e.size(); ++i)
    if (e[i] > 1e-12 * largest) {
      inv_sqrt[i] = 1.0 / std::sqrt(e[i]);
      trace_inverse += 1.0 / e[i];
      smallest = std::min(smallest, e[i]);
      ++out.rank;
    }
  out.condition = largest / smallest;
  if (mode == CodeWhiteningMode::full) {
    out.w = eig.eigenvectors() * inv_sqrt.asDiagonal() * eig.eigenvectors().transpose();
    out.noise_gain = std::sqrt(trace_inverse / static_cast<double>(k.rows()));
  } else {
    // Deflate the largest eigenvalue to the second: W = I - (1 - sqrt(e2 / e1)) u1 u1^T.
    const Eigen::Index n = e.size();
    const double second = n > 1 ? std::max(e[n - 2], 0.0) : largest;
    const double f = std::sqrt(second / largest);
    const Vector u = eig.eigenvectors().col(n - 1);
    out.w = Matrix::Identity(n, n) - (1.0 - f) * u * u.transpose();
    out.noise_gain = std::sqrt((static_cast<double>(n) - 1.0 + f * f) / static_cast<double>(n));
  }
  return out;
}

}  // namespace hcsl::recon
