#include "spc/phantom.hpp"

namespace hcsl::spc {

Eigen::VectorXd piecewise_constant_phantom(int n) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(Eigen::Index{n} * n, 0.1);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      if (r >= n / 8 && r < n / 2 && c >= n / 6 && c < (5 * n) / 8) x[r * n + c] = 1.0;
      const double dr = r + 0.5 - 0.68 * n, dc = c + 0.5 - 0.62 * n;
      if (dr * dr + dc * dc < 0.04 * n * n) x[r * n + c] = 0.6;
    }
  return x;
}

}  // namespace hcsl::spc
