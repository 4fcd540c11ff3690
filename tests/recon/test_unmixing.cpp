// Joint spectral unmixing (recon/unmixing.hpp): the block operator against its adjoint and its
// explicit per-row matrix, the response matrix's condition number against the closed form, and
// end to end on simulated captures.
// No inverse crime: the twin renders each stripe with that stripe's own material factor (the
// material spectrum weighted by the lit stripe's photon spectrum, crosstalk and band edges
// included: optics/projector.hpp) from supersampled glyph shapes, and writes float32 EXR frames;
// recon sees only the capture and models each set with one band-mean response per material.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "core/random.hpp"
#include "optics/stripe_codes.hpp"
#include "recon/output.hpp"
#include "recon/reconstruct.hpp"
#include "recon/response_calibration.hpp"
#include "recon/response_matrix.hpp"
#include "recon/unmixing.hpp"
#include "recon/unmixing_operator.hpp"
#include "scene/scene_file.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using recon::Matrix;
using recon::Vector;

namespace {

Vector random_vector(Eigen::Index n, Rng& rng) {
  Vector v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = rng.normal();
  return v;
}

recon::SparseMatrixF random_sparse(Eigen::Index m, Eigen::Index n, Rng& rng) {
  std::vector<Eigen::Triplet<float, std::int64_t>> t;
  for (Eigen::Index r = 0; r < m; ++r)
    for (int k = 0; k < 6; ++k)
      t.emplace_back(r, static_cast<Eigen::Index>(rng.uniform() * static_cast<double>(n)) % n,
                     static_cast<float>(rng.uniform()));
  recon::SparseMatrixF a(m, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

recon::ResponseMatrix two_materials(double cosine) {
  // Unit columns at the given cosine: (1, 0) and (c, sqrt(1 - c^2)).
  recon::ResponseMatrix r;
  r.sets = {"a", "b"};
  r.materials = {"red", "cyan"};
  r.scattering_per_mm.resize(2, 2);
  r.scattering_per_mm << 2.0, 0.5 * cosine, 0.0, 0.5 * std::sqrt(1.0 - cosine * cosine);
  r.extinction_per_mm = r.scattering_per_mm;
  return r;
}

}  // namespace

TEST_CASE("unmixing: the block operator passes the adjoint dot-product test") {
  Rng rng(31);
  const int nx = 16, rows = 20;
  std::vector<std::shared_ptr<const recon::MeasurementOperator>> aligned, mixed;
  for (int j = 0; j < 3; ++j) {
    const Matrix phi =
        recon::measurement_matrix(optics::bernoulli_codes(10 + j, nx, 0.5, 5 + j), nx);
    aligned.push_back(std::make_shared<recon::AlignedOperator>(phi, rows));
  }
  mixed = aligned;
  mixed[1] = std::make_shared<recon::SparseOperator>(random_sparse(9 * rows, nx * rows, rng), 9);
  Matrix r(3, 2);
  r << 0.9, 0.1, 0.3, 0.7, 0.05, 0.95;
  for (const auto& ops : {aligned, mixed}) {
    const recon::UnmixingOperator u(ops, r);
    CHECK(u.voxels() == 2 * nx * rows);
    for (int trial = 0; trial < 5; ++trial) {
      const Vector x = random_vector(u.voxels(), rng), y = random_vector(u.measurements(), rng);
      Vector ux, uty;
      u.apply(x, ux);
      u.adjoint(y, uty);
      const double lhs = ux.dot(y), rhs = x.dot(uty);
      CHECK(std::abs(lhs - rhs) <= 1e-12 * std::max(1.0, std::abs(lhs)));
    }
    // diag(U^T U) against U applied to unit vectors (a few columns).
    const Vector d = u.gram_diagonal();
    for (Eigen::Index v : {Eigen::Index{0}, Eigen::Index{37}, u.voxels() - 1}) {
      Vector e = Vector::Zero(u.voxels()), col;
      e[v] = 1.0;
      u.apply(e, col);
      CHECK(d[v] == doctest::Approx(col.squaredNorm()).epsilon(1e-6));
    }
  }
}

TEST_CASE("unmixing: the block operator of aligned sets is the joint per-row matrix") {
  const int nx = 12, rows = 7;
  std::vector<std::shared_ptr<const recon::MeasurementOperator>> ops;
  for (int j = 0; j < 2; ++j)
    ops.push_back(std::make_shared<recon::AlignedOperator>(
        recon::measurement_matrix(optics::bernoulli_codes(8, nx, 0.5, 9 + j), nx), rows));
  Matrix r(2, 2);
  r << 0.8, 0.2, 0.1, 0.6;
  const recon::UnmixingOperator u(ops, r);
  const auto phi = u.joint_phi();
  REQUIRE(phi);
  CHECK(phi->rows() == 16);
  CHECK(phi->cols() == 2 * nx);
  Rng rng(5);
  const Vector x = random_vector(u.voxels(), rng);
  Vector y;
  u.apply(x, y);
  for (Eigen::Index row = 0; row < rows; ++row) {
    Vector x_r(2 * nx);
    x_r << x.segment(row * nx, nx), x.segment(nx * rows + row * nx, nx);
    const Vector y_r = *phi * x_r;
    for (Eigen::Index m = 0; m < 8; ++m) {
      CHECK(y_r[m] == doctest::Approx(y[row * 8 + m]).epsilon(1e-12));
      CHECK(y_r[8 + m] == doctest::Approx(y[u.measurement_offset(1) + row * 8 + m]).epsilon(1e-12));
    }
  }
  // A sparse block: no joint matrix.
  ops[1] = std::make_shared<recon::SparseOperator>(
      recon::aligned_as_sparse(
          recon::measurement_matrix(optics::bernoulli_codes(8, nx, 0.5, 1), nx), rows),
      8);
  CHECK_FALSE(recon::UnmixingOperator(ops, r).joint_phi());
  // J < K is refused with the reason.
  CHECK_THROWS_WITH_AS(recon::UnmixingOperator({ops[0]}, Matrix::Ones(1, 2)),
                       doctest::Contains("J >= K"), ValueError);
}

TEST_CASE("unmixing: condition number of two unit responses at cosine c is sqrt((1+c)/(1-c))") {
  for (double c : {0.0, 0.5, 0.9, 0.999}) {
    const recon::Separability s = recon::analyse_separability(two_materials(c));
    CAPTURE(c);
    CHECK(s.condition_number == doctest::Approx(std::sqrt((1 + c) / (1 - c))).epsilon(1e-9));
  }
  // kappa(0.95) = 6.24 > 4.5: the warning names both materials and the cosine.
  const recon::Separability bad = recon::analyse_separability(two_materials(0.95));
  CHECK_FALSE(bad.separable);
  CHECK(bad.reason.find("'red' and 'cyan'") != std::string::npos);
  CHECK(bad.reason.find("0.95") != std::string::npos);
  CHECK(recon::analyse_separability(two_materials(0.9)).separable);  // kappa 4.36
  // J < K.
  recon::ResponseMatrix one = two_materials(0.5);
  one.scattering_per_mm.conservativeResize(1, 2);
  const recon::Separability few = recon::analyse_separability(one);
  CHECK_FALSE(few.separable);
  CHECK(few.reason.find("1 pattern sets cannot separate 2 materials") != std::string::npos);
}

namespace {

struct Simulated {
  scene::Scene scene;
  Capture capture;
};

Simulated simulate_dilute(const std::string& scene_file, const std::filesystem::path& dir) {
  scene::SceneOverrides o;
  o.noise = false;
  o.attenuation = false;
  Simulated s{scene::load_scene(std::string(HCSL_SOURCE_DIR) + scene_file, o), {}};
  twin::SimulatedFrames frames = twin::simulate_frames(s.scene);
  twin::write_simulated_capture(s.scene, frames, dir, false);
  s.capture = read_capture(dir);
  return s;
}

double relative_error(const scene::DenseGrid& x, const scene::DenseGrid& truth) {
  return (recon::from_grid(x) - recon::from_grid(truth)).norm() / recon::from_grid(truth).norm();
}

}  // namespace

TEST_CASE("unmixing: red C and cyan V, noise-free, each density to 1e-2") {
  test::TempDir dir;
  const Simulated s = simulate_dilute("/scenes/thesis/red-c-cyan-v-32.json", dir.path / "c");
  // The capture carries its own responses: sigma_s times the band's factor, grey extinction.
  REQUIRE(s.capture.pattern_sets[0].material_responses.size() == 2);
  const auto& red_in_red = s.capture.pattern_sets[0].material_responses[0];
  CHECK(red_in_red.material == "red");
  CHECK(red_in_red.scattering_per_mm ==
        doctest::Approx(0.06 * s.capture.pattern_sets[0].scattering_factors[0]));
  CHECK(red_in_red.extinction_per_mm == doctest::Approx(0.07));
  recon::Reconstruction r = recon::reconstruct_capture(s.capture, {});
  REQUIRE(r.unmixing);
  CHECK(r.sets.empty());
  const auto& u = *r.unmixing;
  REQUIRE(u.materials.size() == 2);
  CHECK(u.report.separable);
  CHECK(u.report.condition_number < 1.5);
  for (std::size_t k = 0; k < 2; ++k) {
    CAPTURE(k);
    CHECK(u.materials[k].name == s.scene.volume.materials[k].material.name);
    const double err = relative_error(u.materials[k].density, s.scene.volume.materials[k].density);
    MESSAGE("material ", u.materials[k].name, ": relative error ", err);
    CHECK(err <= 1e-2);
  }
  // --no-unmix keeps the per-set volumes.
  recon::ReconstructOptions per_set;
  per_set.unmix = false;
  const recon::Reconstruction sets = recon::reconstruct_capture(s.capture, per_set);
  CHECK_FALSE(sets.unmixing);
  CHECK(sets.sets.size() == 2);
  // Unmixing one set for two materials is refused with the reason.
  recon::ReconstructOptions one;
  one.unmix = true;
  one.sets = {"red"};
  CHECK_THROWS_WITH_AS(recon::reconstruct_capture(s.capture, one),
                       doctest::Contains("1 pattern sets cannot separate 2 materials"), ValueError);
  one.unmix.reset();  // auto: falls back to the per-set volume
  CHECK_FALSE(recon::reconstruct_capture(s.capture, one).unmixing);
}

TEST_CASE("unmixing: bad material responses are refused naming file and key, nothing written") {
  test::TempDir dir;
  const Simulated s = simulate_dilute("/scenes/thesis/red-c-cyan-v-32.json", dir.path / "c");
  struct Case {
    const char* what;
    std::function<void(Capture&)> edit;
    const char* key;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"wrong shape", [](Capture& c) { c.pattern_sets[1].material_responses.pop_back(); },
       "pattern_sets[1].material_responses", "expected responses for the 2 materials"},
      {"negative",
       [](Capture& c) { c.pattern_sets[0].material_responses[1].scattering_per_mm = -0.1; },
       "pattern_sets[0].material_responses[1].scattering_per_mm", ">= 0"},
      {"absorbing below zero",
       [](Capture& c) { c.pattern_sets[0].material_responses[0].extinction_per_mm = 0.001; },
       "pattern_sets[0].material_responses[0].extinction_per_mm", ">= scattering_per_mm"},
      {"material absent",
       [](Capture& c) {
         for (auto& set : c.pattern_sets) set.material_responses[1].material = "green";
       },
       "pattern_sets[0].material_responses[1].material", "not a material of the scene"},
      {"order differs",
       [](Capture& c) {
         std::swap(c.pattern_sets[1].material_responses[0],
                   c.pattern_sets[1].material_responses[1]);
       },
       "pattern_sets[1].material_responses[0].material", "same materials in the same order"},
      {"one set only", [](Capture& c) { c.pattern_sets[1].material_responses.clear(); },
       "pattern_sets[1].material_responses", "every set or none"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.what);
    Capture bad = s.capture;
    c.edit(bad);
    const auto out = dir.path / (std::string("bad-") + c.what);
    std::filesystem::create_directories(out);
    const ConfigError e = test::config_error_of([&] { write_capture_json(out, bad); });
    CHECK(e.file() == (out / "capture.json").string());
    CHECK(e.key_path() == c.key);
    CHECK(e.message().find(c.message) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out / "capture.json"));
  }
  // The same on read: a capture.json edited by hand.
  std::ifstream in(dir.path / "c" / "capture.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["pattern_sets"][1]["material_responses"][0]["scattering_per_mm"] = -1.0;
  test::write_text(dir.path / "c" / "capture.json", j.dump(2));
  const ConfigError e = test::config_error_of([&] { (void)read_capture(dir.path / "c"); });
  CHECK(e.key_path() == "pattern_sets[1].material_responses[0].scattering_per_mm");
}

TEST_CASE("unmixing: three overlapping dyes, noise-free, each density to 5 %, per set worse") {
  test::TempDir dir;
  const Simulated s = simulate_dilute("/scenes/spectral/three-dyes-64.json", dir.path / "c");
  const auto r = recon::read_response_matrix(s.capture);
  REQUIRE(r);
  REQUIRE(r->scattering_per_mm.rows() == 4);
  REQUIRE(r->scattering_per_mm.cols() == 3);
  // No band isolates a dye: in every band at least two dyes scatter >= 15 % of the band's most.
  for (Eigen::Index j = 0; j < 4; ++j) {
    const double most = r->scattering_per_mm.row(j).maxCoeff();
    int seen = 0;
    for (Eigen::Index k = 0; k < 3; ++k) seen += r->scattering_per_mm(j, k) >= 0.15 * most;
    CHECK(seen >= 2);
  }
  const recon::UnmixingResult u = recon::unmix_capture(s.capture);
  MESSAGE("condition number ", u.report.condition_number, ", ", u.report.seconds, " s");
  CHECK(u.report.separable);
  // Per set (no unmixing): each dye from the band that sees it most exclusively, its depth
  // divided by that band's response (the one-band-per-object reading of the thesis).
  recon::ReconstructOptions per_set;
  per_set.unmix = false;
  const recon::Reconstruction sets = recon::reconstruct_capture(s.capture, per_set);
  const double h = s.capture.geometry.voxel_size_mm;
  for (std::size_t k = 0; k < 3; ++k) {
    CAPTURE(k);
    const auto& truth = s.scene.volume.materials[k].density;
    const double err = relative_error(u.materials[k].density, truth);
    Eigen::Index best = 0;
    double best_share = -1.0;
    for (Eigen::Index j = 0; j < 4; ++j) {
      const double share =
          r->scattering_per_mm(j, static_cast<Eigen::Index>(k)) / r->scattering_per_mm.row(j).sum();
      if (share > best_share) best_share = share, best = j;
    }
    const Matrix per_set_density =
        recon::from_grid(sets.sets[static_cast<std::size_t>(best)].scattering_depth) /
        (r->scattering_per_mm(best, static_cast<Eigen::Index>(k)) * h);
    const double per_set_err =
        (per_set_density - recon::from_grid(truth)).norm() / recon::from_grid(truth).norm();
    MESSAGE(u.materials[k].name, ": unmixed ", err, ", per set (", sets.sets[best].name, ") ",
            per_set_err);
    CHECK(err <= 0.05);
    CHECK(per_set_err > 0.2);
    CHECK(per_set_err > 5.0 * err);
  }
}

TEST_CASE("unmixing: calibrate-response recovers the twin's response matrix to 1e-3") {
  test::TempDir dir;
  const Simulated s = simulate_dilute("/scenes/thesis/red-c-cyan-v-32.json", dir.path / "c");
  std::vector<recon::ReferenceDensity> reference;
  for (const auto& m : s.scene.volume.materials) reference.push_back({m.material.name, m.density});
  const recon::ResponseCalibration cal = recon::calibrate_response(s.capture, reference);
  const auto truth = recon::read_response_matrix(s.capture);
  REQUIRE(truth);
  REQUIRE(cal.scattering_per_mm.rows() == 2);
  REQUIRE(cal.scattering_per_mm.cols() == 2);
  for (Eigen::Index j = 0; j < 2; ++j)
    for (Eigen::Index k = 0; k < 2; ++k) {
      CAPTURE(j);
      CAPTURE(k);
      const double want = truth->scattering_per_mm(j, k);
      MESSAGE("R(", j, ",", k, ") = ", cal.scattering_per_mm(j, k), " +- ",
              cal.standard_error_per_mm(j, k), ", capture ", want);
      CHECK(std::abs(cal.scattering_per_mm(j, k) - want) <=
            1e-3 * truth->scattering_per_mm.row(j).maxCoeff());
      CHECK(std::isfinite(cal.standard_error_per_mm(j, k)));
    }
  // Samples that cannot separate the materials (the same density twice) are refused.
  std::vector<recon::ReferenceDensity> twice = {reference[0], reference[0]};
  twice[1].material = "cyan";
  CHECK_THROWS_WITH_AS(recon::calibrate_response(s.capture, twice),
                       doctest::Contains("cannot separate the materials"), ValueError);
}
