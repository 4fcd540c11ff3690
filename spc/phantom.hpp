// The piecewise-constant test image of the SPC tests and bench: an n x n row-major image of
// background 0.1 with a 1.0 rectangle (rows [n/8, n/2), columns [n/6, 5n/8)) and a 0.6 disc
// (centre (0.68 n, 0.62 n), radius 0.2 n, tested at pixel centres) over it. Dimensionless.
#pragma once

#include <Eigen/Core>

namespace hcsl::spc {

Eigen::VectorXd piecewise_constant_phantom(int n);

}  // namespace hcsl::spc
