// The must-show case on its own ctest entry (minutes, not a unit test): the perspective
// two-plane 128^3 capture (scenes/bench/perspective-two-planes-128.json: pinhole camera at
// 300 mm, divergent projector at 45 deg, volume turned 10 deg; M = 64 of N = 128), twin at 2 x 2
// rays per superpixel against recon's 1 (the fidelity gap), noise-free, dilute: the
// whole-volume nonneg L1 within 1e-2 relative L2 of the true density, the orthographic
// operator on the same frames measurably worse.
#include <doctest/doctest.h>

#include "tests/recon/perspective_case.hpp"

TEST_CASE("perspective 128: nonneg L1 of the two-plane capture within 1e-2, orthographic worse") {
  const hcsl::test::PerspectiveResult r = hcsl::test::reconstruct_perspective(
      "scenes/bench/perspective-two-planes-128.json", 2, hcsl::recon::Solver::kNonnegL1);
  MESSAGE("perspective 128^3, twin S = 2 vs recon S = 1: light-transport L1 error "
          << r.error << " (" << r.report.solve.iterations << " iterations, "
          << r.report.solve.seconds << " s, " << r.report.solve.stop_reason
          << "); orthographic operator " << r.aligned_error);
  CHECK(r.report.solve.solver == "nonneg-l1-fista");
  CHECK(r.error <= 1e-2);
  CHECK(r.aligned_error >= 10.0 * r.error);
}
