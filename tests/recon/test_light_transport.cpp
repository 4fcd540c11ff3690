// The light-transport operator of a calibrated rig (recon/light_transport.hpp): the adjoint
// dot-product test and diag(A^T A) on a perspective rig with a divergent, Dove-rotated projector
// and a tilted volume; equality with the aligned I (x) Phi on the aligned rig written as a
// calibrated geometry (both footprint models); 1-vs-2-thread bit-identity; the refusals; and a
// reconstruction without inverse crime (the twin's point-sampled rays against recon's exact
// frustum footprints) of the Dove-45 scene and of the perspective 32^3 two-plane scene by the
// whole-volume nonneg L1 (recon/volume_l1.hpp), against the orthographic operator on the same
// frames.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "core/capture.hpp"
#include "geometry/capture_rig.hpp"
#include "geometry/rig.hpp"
#include "recon/light_transport.hpp"
#include "recon/problem.hpp"
#include "recon/reconstruct.hpp"
#include "scene/scene_file.hpp"
#include "tests/recon/perspective_case.hpp"
#include "tests/recon/small_perspective_rig.hpp"
#include "tests/recon/volume_fixtures.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Vector;

using hcsl::test::bernoulli_codes;

namespace {

Vector random_vector(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vector v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = g(rng);
  return v;
}

}  // namespace

TEST_CASE("light transport: adjoint dot-product test and diag(A^T A) on a perspective rig") {
  std::mt19937 rng(11);
  const geometry::Rig rig = hcsl::test::small_perspective_rig();
  for (const auto model : {recon::FootprintModel::point_samples, recon::FootprintModel::frustum}) {
    const std::string model_name = recon::to_string(model);
    CAPTURE(model_name);
    recon::LightTransportStats stats;
    recon::LightTransportOptions o;
    o.footprint = model;
    o.subpixel_samples = 2;
    recon::LightTransport b = recon::LightTransport::build(rig, o, &stats);
    CHECK(stats.entries > 0);
    CHECK(stats.memory_bytes == b.memory_bytes());
    MESSAGE("entries " << stats.entries << ", runs " << stats.runs << ", " << stats.memory_bytes
                       << " bytes, estimate " << stats.estimated_bytes << " bytes");
    // The estimate is an upper bound for the stored entries (16 bytes each way at most 36).
    CHECK(stats.estimated_bytes >= static_cast<double>(stats.memory_bytes));
    std::vector<double> g(16);
    std::uniform_real_distribution<double> u(0.5, 1.5);
    for (double& v : g) v = u(rng);
    const auto codes = bernoulli_codes(7, 16, rng);
    const Eigen::MatrixXd dense_b = b.dense();
    recon::LightTransportOperator a(std::move(b), codes, g);
    // The dense reference A[(m, p), v] = sum_s C[m][s] g_s B[(p, s), v].
    const Eigen::Index P = a.transport().pixels(), V = a.voxels(), M = 7;
    Eigen::MatrixXd dense_a = Eigen::MatrixXd::Zero(M * P, V);
    for (Eigen::Index p = 0; p < P; ++p)
      for (Eigen::Index m = 0; m < M; ++m)
        for (int s = 0; s < 16; ++s)
          if (codes[m][s]) dense_a.row(m + M * p) += g[s] * dense_b.row(p * 16 + s);
    for (int trial = 0; trial < 3; ++trial) {
      const Vector x = random_vector(V, rng), y = random_vector(M * P, rng);
      Vector ax, aty;
      a.apply(x, ax);
      a.adjoint(y, aty);
      const double lhs = ax.dot(y), rhs = x.dot(aty);
      CHECK(std::abs(lhs - rhs) <= 1e-6 * std::abs(lhs));
      CHECK((ax - dense_a * x).norm() <= 1e-12 * (dense_a * x).norm());
      CHECK((aty - dense_a.transpose() * y).norm() <= 1e-12 * (dense_a.transpose() * y).norm());
    }
    const Vector diag = a.gram_diagonal();
    const Vector reference = dense_a.colwise().squaredNorm().transpose();
    CHECK((diag - reference).norm() <= 1e-12 * reference.norm());
    CHECK(a.norm_estimate() >=
          0.999 * Eigen::JacobiSVD<Eigen::MatrixXd>(dense_a).singularValues()(0));
  }
}

TEST_CASE(
    "light transport: equals the aligned I (x) Phi on the aligned rig written as calibrated") {
  std::mt19937 rng(12);
  for (int S : {0, 1, 2}) {  // 0: the frustum model
    const std::array<int, 3> n{6, 5, 4};
    const geometry::Rig aligned = geometry::aligned_rig(n, 0.5, n[0], 1, 1e-3);
    const CaptureGeometry calibrated = geometry::capture_geometry_from_rig(aligned);
    REQUIRE(calibrated.model == "calibrated");
    const geometry::Rig rig = geometry::rig_from_capture(calibrated, n[0]);
    recon::LightTransportOptions o;
    o.footprint = S == 0 ? recon::FootprintModel::frustum : recon::FootprintModel::point_samples;
    o.subpixel_samples = std::max(S, 1);
    const auto codes = bernoulli_codes(5, n[0], rng);
    recon::LightTransportOperator a(recon::LightTransport::build(rig, o), codes);
    const recon::AlignedOperator reference(recon::measurement_matrix(codes, n[0]), n[1] * n[2]);
    REQUIRE(a.measurements() == reference.measurements());
    REQUIRE(a.voxels() == reference.voxels());
    double worst = 0.0;
    for (Eigen::Index v = 0; v < a.voxels(); ++v) {
      Vector e = Vector::Zero(a.voxels()), ya, yr;
      e[v] = 1.0;
      a.apply(e, ya);
      reference.apply(e, yr);
      worst = std::max(worst, (ya - yr).cwiseAbs().maxCoeff());
    }
    MESSAGE("S = " << S << ": max |A - I (x) Phi| = " << worst);
    CHECK(worst <= 1e-12);
  }
}

TEST_CASE("light transport: build, apply and adjoint are bit-identical on 1 and 2 threads") {
  std::mt19937 rng(13);
  const geometry::Rig rig = hcsl::test::small_perspective_rig();
  const auto codes = bernoulli_codes(9, 16, rng);
  for (const auto model : {recon::FootprintModel::point_samples, recon::FootprintModel::frustum}) {
    const std::string model_name = recon::to_string(model);
    CAPTURE(model_name);
    recon::LightTransportOptions o;
    o.footprint = model;
    o.subpixel_samples = 3;
    auto run = [&](int threads, const Vector& x, const Vector& y, Vector& ax, Vector& aty) {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
      recon::LightTransportOperator a(recon::LightTransport::build(rig, o), codes);
      a.apply(x, ax);
      a.adjoint(y, aty);
      return a.gram_diagonal();
    };
    recon::LightTransportOperator probe(recon::LightTransport::build(rig, o), codes);
    const Vector x = random_vector(probe.voxels(), rng),
                 y = random_vector(probe.measurements(), rng);
    Vector ax1, aty1, ax2, aty2;
    const Vector d1 = run(1, x, y, ax1, aty1), d2 = run(2, x, y, ax2, aty2);
    CHECK(ax1 == ax2);
    CHECK(aty1 == aty2);
    CHECK(d1 == d2);
  }
}

TEST_CASE(
    "light transport: refuses a camera that sees none of the volume and an operator too big") {
  geometry::Rig rig = hcsl::test::small_perspective_rig();
  geometry::Rig away = rig;
  away.camera.pose = geometry::look_at({-100, 0, 0}, {-200, 0, 0}, {0, 0, -1});
  CHECK_THROWS_WITH_AS(recon::LightTransport::build(away),
                       doctest::Contains("camera sees none of the volume"), ValueError);
  recon::LightTransportOptions o;
  o.memory_limit_bytes = 1000.0;
  CHECK_THROWS_WITH_AS(recon::LightTransport::build(rig, o), doctest::Contains("needs about"),
                       ValueError);
  CHECK_THROWS_WITH_AS(recon::LightTransportOperator(recon::LightTransport::build(rig),
                                                     {std::vector<std::uint8_t>(3, 1)}),
                       doctest::Contains("has 3 stripes, the projector 16"), ValueError);
}

TEST_CASE("light transport: reconstructs the Dove-45 capture of the twin without inverse crime") {
  // The twin at 4 x 4 rays per superpixel (dilute, noise-free) against recon's default operator
  // (exact frustum footprints): the operator is not the simulator.
  scene::SceneOverrides overrides;
  overrides.noise = false;
  overrides.attenuation = false;
  scene::Scene s =
      scene::load_scene(std::string(HCSL_SOURCE_DIR) + "/scenes/bench/dove-45-32.json", overrides);
  REQUIRE_FALSE(s.aligned_layout);
  s.simulation.subpixel_samples = 4;
  const twin::SimulatedFrames sim = twin::simulate_frames(s);
  test::TempDir dir("hcsl-light-transport");
  twin::write_simulated_capture(s, sim, dir.path / "capture", false);
  const Capture capture = read_capture(dir.path / "capture");
  REQUIRE(capture.geometry.model == "calibrated");
  recon::ReconstructOptions options;
  options.attenuation_correction = false;
  options.progress = [](double) {};
  const recon::Reconstruction r = recon::reconstruct_capture(capture, options);
  REQUIRE(r.sets.size() == 1);
  REQUIRE_FALSE(r.sets[0].density.values.empty());
  const auto& truth = s.volume.materials[0].density.values;
  const auto& got = r.sets[0].density.values;
  REQUIRE(got.size() == truth.size());
  double diff = 0.0, norm = 0.0;
  for (std::size_t v = 0; v < truth.size(); ++v) {
    diff += (static_cast<double>(got[v]) - truth[v]) * (static_cast<double>(got[v]) - truth[v]);
    norm += static_cast<double>(truth[v]) * truth[v];
  }
  const double error = std::sqrt(diff / norm);
  const auto& solve = r.report.sets[0].solve;
  MESSAGE("Dove-45 32^3, twin S = 4 vs recon frustum: relative L2 error "
          << error << " after " << solve.iterations << " " << solve.solver << " iterations");
  CHECK(error <= 1e-2);
  CHECK(solve.solver == "nonneg-l1-fista");
  // The correction works through the operator now (recon/attenuation.hpp); here it is off.
  CHECK(r.report.sets[0].attenuation_decision == "off (requested)");
  // Written exactly as the aligned path writes it.
  recon::write_reconstruction(dir.path / "recon", capture, r, false);
  CHECK(std::filesystem::exists(dir.path / "recon" / "volume.vdb"));
  CHECK(std::filesystem::exists(dir.path / "recon" / "reconstruction.json"));
  CHECK(std::filesystem::exists(dir.path / "recon" / "evaluation.json"));
  // The TV solvers run over the operator too (isotropic 3-D TV by PDHG), named in the report.
  options.solver = recon::Solver::kTv3d;
  options.max_iterations = 200;
  const recon::Reconstruction tv = recon::reconstruct_capture(capture, options);
  CHECK(tv.report.sets[0].solve.solver == "tv3d-iso-pdhg");
  CHECK(tv.report.sets[0].solve.iterations >= 1);
}

TEST_CASE(
    "light transport: perspective 32^3 two-plane capture by nonneg L1, orthographic operator "
    "far worse") {
  // The twin at its finest setting here, 32 x 32 point rays per superpixel (dilute,
  // noise-free), against recon's default operator, the exact frustum footprint
  // (recon/light_transport.hpp): recon does not share the twin's sampler. The fidelity gap in
  // data space, ||A x_true - y|| / ||y||, is the twin's own sampling error: 0.46 % at twin S = 8,
  // 0.10 % at 16, 0.023 % at 32 (bench/recon_perspective_bench --gap-table); the error measured
  // at twin S = 32 is 9.3e-4 (0.064 with point samples at recon S = 4: docs/performance.md).
  const test::PerspectiveResult r =
      test::reconstruct_perspective("scenes/bench/perspective-two-planes-32.json", 32, 1,
                                    recon::Solver::kNonnegL1, recon::FootprintModel::frustum);
  MESSAGE("perspective 32^3, twin S = 32 vs recon frustum: light-transport L1 error "
          << r.error << " (" << r.report.solve.iterations << " iterations, "
          << r.report.solve.stop_reason << "); orthographic operator " << r.aligned_error);
  CHECK(r.report.solve.solver == "nonneg-l1-fista");
  CHECK(r.report.operator_footprint == "frustum");
  CHECK(r.report.operator_bytes > 0.0);
  CHECK(r.report.operator_estimated_bytes >= r.report.operator_bytes);
  CHECK(r.error <= 1e-2);
  CHECK(r.aligned_error >= 10.0 * r.error);
}
