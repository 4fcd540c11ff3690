// The issue-11 must-show number at 128^3: the perspective two-plane capture of the ray-march twin,
// noise-free, reconstructed by the whole-volume nonneg L1 (recon/volume_l1.hpp) through the
// light-transport operator's default footprint (the exact frustum overlaps,
// recon/light_transport.hpp), relative L2 error against the true density <= 1e-2; the
// orthographic (aligned) operator on the same frames is printed next to it and must be far
// worse. Its own executable and ctest entry (minutes on a 2-core machine).
//
// The scene is scenes/bench/perspective-two-planes-128-fine-pitch.json: 288 stripes of
// 0.178 mm, one stripe per voxel along the camera's line of sight. On the base bench
// (perspective-two-planes-128.json, 128 stripes of 0.4 mm: a stripe spans 2.3 voxels along the
// line of sight) the same pipeline ends at 0.047-0.052 with the residual at the model gap: the
// data do not determine the volume there (docs/performance.md), so no test asserts 1e-2 on it.
#include <doctest/doctest.h>

#include "tests/recon/perspective_case.hpp"

using namespace hcsl;

TEST_CASE(
    "light transport: perspective 128^3 fine-pitch two-plane capture by nonneg L1 within 1e-2, "
    "orthographic operator far worse") {
  // No inverse crime: the twin renders at its finest setting here, 32 x 32 point rays per
  // superpixel (its sampler, twin/ray_march.hpp; dilute, noise-free), recon integrates each
  // footprint exactly (frustum). The fidelity gap in data space, ||A x_true - y|| / ||y|| of
  // recon's operator on the twin's frames, is the twin's own sampling error: 9.1e-4 at twin
  // S = 8, 2.1e-4 at 16, 4.1e-5 at 32 (bench/recon_perspective_bench
  // scenes/bench/perspective-two-planes-128-fine-pitch.json --twin-samples S); the L1 error
  // measured there is 1.7e-3, 3.5e-4 and 5.7e-5.
  const test::PerspectiveResult r =
      test::reconstruct_perspective("scenes/bench/perspective-two-planes-128-fine-pitch.json", 32,
                                    1, recon::Solver::kNonnegL1, recon::FootprintModel::frustum);
  MESSAGE("perspective 128^3 fine pitch, twin S = 32 vs recon frustum: light-transport L1 error "
          << r.error << " (" << r.report.solve.iterations << " iterations, "
          << r.report.solve.stop_reason << "); orthographic operator " << r.aligned_error);
  CHECK(r.report.solve.solver == "nonneg-l1-fista");
  CHECK(r.report.operator_footprint == "frustum");
  CHECK(r.report.operator_bytes > 0.0);
  CHECK(r.error <= 1e-2);
  CHECK(r.aligned_error >= 10.0 * r.error);
}
