#include "recon/active_set.hpp"

#include <algorithm>
#include <cmath>

namespace hcsl::recon {

ActiveSetResult solve_active_set(const ActiveSetProblem& problem, double tolerance,
                                 const std::vector<int>* warm) {
  const Eigen::Index n = problem.size;
  ActiveSetResult out;
  std::vector<char> passive(n, 0);
  std::vector<char> excluded(n, 0);  // columns dependent on the support (no progress)
  Vector x = Vector::Zero(n);
  if (warm && !warm->empty()) {
    Vector s = problem.solve_support(*warm);
    if (s.size() && s.minCoeff() > 0.0)
      for (std::size_t c = 0; c < warm->size(); ++c) {
        x[(*warm)[c]] = s[static_cast<Eigen::Index>(c)];
        passive[(*warm)[c]] = 1;
      }
  }
  const int max_outer = 3 * static_cast<int>(n) + 10;
  std::vector<int> support;
  for (int outer = 0; outer < max_outer; ++outer) {
    const Vector descent = problem.descent(x);
    Eigen::Index best = -1;
    double best_value = tolerance;
    for (Eigen::Index i = 0; i < n; ++i)
      if (!passive[i] && !excluded[i] && descent[i] > best_value) best_value = descent[i], best = i;
    if (best < 0) {
      out.converged = true;
      break;
    }
    passive[best] = 1;
    ++out.iterations;
    for (int inner = 0; inner < max_outer; ++inner) {
      support.clear();
      for (Eigen::Index i = 0; i < n; ++i)
        if (passive[i]) support.push_back(static_cast<int>(i));
      const Vector s = problem.solve_support(support);
      if (s.minCoeff() > 0.0) {
        x.setZero();
        for (std::size_t c = 0; c < support.size(); ++c)
          x[support[c]] = s[static_cast<Eigen::Index>(c)];
        break;
      }
      // Step from x towards s until the first support variable hits zero.
      double alpha = 1.0;
      for (std::size_t c = 0; c < support.size(); ++c) {
        const double sc = s[static_cast<Eigen::Index>(c)], xc = x[support[c]];
        if (sc <= 0.0) alpha = std::min(alpha, xc / std::max(xc - sc, 1e-300));
      }
      for (std::size_t c = 0; c < support.size(); ++c) {
        const int i = support[c];
        const double sc = s[static_cast<Eigen::Index>(c)];
        x[i] += alpha * (sc - x[i]);
        if (x[i] <= 1e-15 * std::max(1.0, std::abs(sc))) {
          x[i] = 0.0;
          passive[i] = 0;
        }
      }
      if (!passive[best]) {
        excluded[best] = 1;  // the new column could not enter: dependent on the support
        break;
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (x[i] > 0.0) out.support.push_back(static_cast<int>(i));
  out.x = std::move(x);
  return out;
}

}  // namespace hcsl::recon
