// End-to-end studies (study/): key paths, shards, the grid order of the optics sweep, bad input
// refused before any point runs, a point's figures equal to a direct simulate + reconstruct +
// `hcsl evaluate` of the same scene written to disk, resume recomputing only the missing rows,
// thread-count independence, the Pareto front and the regression check.
#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <string>

#include "core/atomic_file.hpp"
#include "core/capture.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "recon/evaluate.hpp"
#include "recon/reconstruct.hpp"
#include "spc/spc_problem.hpp"
#include "study/key_path.hpp"
#include "study/point_run.hpp"
#include "study/regression.hpp"
#include "study/shard.hpp"
#include "study/spc_point.hpp"
#include "study/study_run.hpp"
#include "study/study_spec.hpp"
#include "tests/test_support.hpp"
#include "twin/simulate.hpp"

using namespace hcsl;
using namespace hcsl::study;
namespace fs = std::filesystem;

namespace {

const std::string kBw32 = std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/bw-two-planes-32.json";

// A small study of the two-plane target: M = 8 or 12 patterns x noise on/off.
std::string small_study(const std::string& extra = "") {
  return "{ \"scene\": \"" + kBw32 +
         "\",\n"
         "  \"parameters\": { \"projector.pattern_sets.0.patterns\": [8, 12],\n"
         "                    \"camera.noise\": [true, false] },\n"
         "  \"seeds\": [3, 4]" +
         extra + " }\n";
}

fs::path write_study(const test::TempDir& dir, const std::string& text,
                     const std::string& name = "study.json") {
  const fs::path p = dir.path / name;
  test::write_text(p, text);
  return p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("study: key paths set nested keys, list elements and every element with *") {
  nlohmann::json doc = {
      {"projector", {{"pattern_sets", {{{"patterns", 24}}, {{"patterns", 24}}}}}}};
  set_key_path(doc, "projector.pattern_sets.1.patterns", 8);
  CHECK(doc["projector"]["pattern_sets"][0]["patterns"] == 24);
  CHECK(doc["projector"]["pattern_sets"][1]["patterns"] == 8);
  set_key_path(doc, "projector.pattern_sets.*.exposure_s", 0.5);
  CHECK(doc["projector"]["pattern_sets"][0]["exposure_s"] == 0.5);
  CHECK(doc["projector"]["pattern_sets"][1]["exposure_s"] == 0.5);
  set_key_path(doc, "camera.noise", false);  // intermediate objects are created
  CHECK(doc["camera"]["noise"] == false);
  CHECK_THROWS_AS(set_key_path(doc, "projector.pattern_sets.2.patterns", 1), ValueError);
  CHECK_THROWS_AS(set_key_path(doc, "projector.pattern_sets.x", 1), ValueError);
  CHECK_THROWS_AS(set_key_path(doc, "camera.noise.deep", 1), ValueError);
  CHECK_THROWS_AS(parse_key_path("camera..noise"), ValueError);
  CHECK(parse_key_path("projector.design.grating.grooves_per_mm").target ==
        KeyTarget::kProjectorDesign);
  CHECK(parse_key_path("projector.design.grating.grooves_per_mm").rest == "grating.grooves_per_mm");
  CHECK(parse_key_path("solver.name").target == KeyTarget::kSolver);
  CHECK(parse_key_path("scene").target == KeyTarget::kSceneFile);
  CHECK(parse_key_path("projector.stripes").target == KeyTarget::kScene);
}

TEST_CASE("study: shard K/N holds every item exactly once and refuses 0/0 and 3/2") {
  CHECK_THROWS_AS(parse_shard("0/0"), ValueError);
  CHECK_THROWS_AS(parse_shard("3/2"), ValueError);
  CHECK_THROWS_AS(parse_shard("0/2"), ValueError);
  CHECK_THROWS_AS(parse_shard("1/x"), ValueError);
  CHECK_THROWS_AS(parse_shard("12"), ValueError);
  CHECK_THROWS_AS(parse_shard("1/2/3"), ValueError);
  const Shard s = parse_shard("2/3");
  CHECK(s.index == 2);
  CHECK(s.count == 3);
  for (std::size_t i = 0; i < 30; ++i) {
    int holders = 0;
    for (int k = 1; k <= 3; ++k) holders += parse_shard(std::to_string(k) + "/3").holds(i) ? 1 : 0;
    CHECK(holders == 1);
    CHECK(s.holds(i) == (i % 3 == 1));
  }
}

TEST_CASE(
    "study: the grid runs in the optics sweep's order (keys sorted, last fastest), list first") {
  test::TempDir dir;
  const auto path = write_study(
      dir, "{ \"scene\": \"" + kBw32 +
               "\", \"points\": [ {\"camera.noise\": true}, {\"camera.noise\": false} ],"
               " \"parameters\": { \"projector.pattern_sets.0.patterns\": [4, 6, 8],"
               " \"projector.pattern_sets.0.exposure_s\": [0.01, 0.02] } }");
  StudySpec spec = load_study(path);
  REQUIRE(spec.point_count() == 12);
  // JSON objects are unordered: the grid's keys in sorted order, as in `hcsl optics sweep`
  // (exposure_s before patterns). Point 9 = list entry 1, grid combination 3 = (exposure
  // index 1, patterns index 0).
  Changes c = spec.point_changes(9);
  REQUIRE(c.size() == 3);
  CHECK(c[0].first == "camera.noise");
  CHECK(c[0].second == false);
  CHECK(c[1].first == "projector.pattern_sets.0.exposure_s");
  CHECK(c[1].second == 0.02);
  CHECK(c[2].second == 4);
  CHECK(spec.point_changes(4)[2].second == 6);
  const auto keys = spec.changed_keys();
  REQUIRE(keys.size() == 3);
  CHECK(keys[0] == "projector.pattern_sets.0.exposure_s");
}

TEST_CASE("study: bad input is refused before any point runs, naming the key") {
  test::TempDir dir;
  auto refused = [&](const std::string& text) {
    const auto path = write_study(dir, text);
    return error_of([&] { (void)load_study(path); });
  };
  const std::string head = "{ \"scene\": \"" + kBw32 + "\", ";
  // A key path that names nothing (scene, design without a design file, solver option).
  CHECK(refused(head + "\"parameters\": { \"camera.nosie\": [true] } }").find("nosie") !=
        std::string::npos);
  CHECK(refused(head + "\"parameters\": { \"projector.pattern_sets.3.patterns\": [8] } }")
            .find("index 3 names nothing") != std::string::npos);
  CHECK(refused(head + "\"parameters\": { \"projector.design.grating.grooves_per_mm\": [300] } }")
            .find("no projector.design") != std::string::npos);
  CHECK(refused(head + "\"parameters\": { \"solver.nmae\": [\"ls\"] } }").find("nmae") !=
        std::string::npos);
  // A value of the wrong type for its key.
  CHECK(refused(head + "\"parameters\": { \"camera.noise\": [\"yes\"] } }").find("noise") !=
        std::string::npos);
  CHECK(refused(head + "\"parameters\": { \"solver.name\": [\"simplex\"] } }").find("name") !=
        std::string::npos);
  // A figure of merit this set-up cannot produce; an unrecorded rank_by; bad seeds.
  CHECK(refused(head + "\"figures\": [\"relative_l2\", \"classification_accuracy\"] }")
            .find("cannot be produced") != std::string::npos);
  CHECK(refused(head + "\"figures\": [\"relative_l2\", \"unmixing_error\"] }")
            .find("need a point that unmixes") != std::string::npos);
  CHECK(refused(head + "\"figures\": [\"relative_l2\"], \"rank_by\": \"iou\" }").find("rank_by") !=
        std::string::npos);
  CHECK(refused(head + "\"rank_by\": \"cyan.relative_l2\" }").find("no point has a pattern set") !=
        std::string::npos);
  CHECK(refused(head + "\"seeds\": [1, 1] }").find("twice") != std::string::npos);
  CHECK(refused(head + "\"paramters\": {} }").find("paramters") != std::string::npos);
}

TEST_CASE("study: a point's figures equal a direct simulate, reconstruct and hcsl evaluate") {
  test::TempDir dir;
  const auto path = write_study(dir, small_study());
  StudySpec spec = load_study(path);
  // Point 2: no noise (camera.noise sorts first, slowest), M = 8; seed 4.
  PointResult r = run_point(spec, 2, 4, dir.path / "scratch");
  CHECK_FALSE(fs::exists(dir.path / "scratch"));
  // The same scene through files, as `hcsl simulate` + `hcsl reconstruct` + `hcsl evaluate`.
  PointSetup setup = prepare_point(spec, 2, 4);
  CHECK(setup.scene.projector.pattern_sets[0].codes.size() == 8);
  CHECK_FALSE(setup.scene.camera.noise);
  twin::SimulatedFrames sim = twin::simulate_frames(setup.scene);
  twin::write_simulated_capture(setup.scene, sim, dir.path / "capture", false);
  Capture capture = read_capture(dir.path / "capture");
  recon::Reconstruction rec = recon::reconstruct_capture(capture, recon::ReconstructOptions{});
  recon::write_reconstruction(dir.path / "recon", capture, rec, false);
  recon::FileEvaluation e =
      recon::evaluate_files(dir.path / "recon/volume.vdb", "", dir.path / "capture/truth.vdb", "");
  auto figure = [&](const std::string& name) {
    for (const auto& [k, v] : r.figures)
      if (k == name) return v;
    return -1.0;
  };
  CHECK(figure("white.relative_l2") == e.metrics.relative_l2);
  CHECK(figure("relative_l2") == e.metrics.relative_l2);
  CHECK(figure("white.psnr_db") == e.metrics.psnr_db);
  CHECK(figure("white.iou") == e.metrics.iou);
  REQUIRE(e.metrics.structures.size() == 2);
  CHECK(figure("white.structure2.fraction_recovered") ==
        e.metrics.structures[1].fraction_recovered);
  // acquisition time = exposure x patterns = 0.01 s x 8.
  CHECK(figure("acquisition_s") == doctest::Approx(0.08).epsilon(1e-12));
  // Noise-free and over-determined enough to be a sane reconstruction.
  CHECK(e.metrics.relative_l2 < 1.0);
}

TEST_CASE(
    "study: unmixing figures equal a direct unmix of the point's capture, and the response "
    "condition the closed form") {
  test::TempDir dir;
  const std::string scene = std::string(HCSL_SOURCE_DIR) + "/scenes/thesis/red-c-cyan-v-32.json";
  const auto path = write_study(dir, "{ \"scene\": \"" + scene +
                                         "\",\n"
                                         "  \"points\": [ { \"solver.unmix\": true }, {} ],\n"
                                         "  \"parameters\": { \"camera.noise\": [false],\n"
                                         "    \"simulation.attenuation\": [false] },\n"
                                         "  \"figures\": [\"relative_l2\", \"unmixing_error\",\n"
                                         "    \"response_condition\"] }\n");
  StudySpec spec = load_study(path);
  PointResult unmixed = run_point(spec, 0, 1, dir.path / "scratch0");
  PointResult per_set = run_point(spec, 1, 1, dir.path / "scratch1");
  auto figure = [](const PointResult& r, const std::string& name) {
    for (const auto& [k, v] : r.figures)
      if (k == name) return v;
    return -1.0;
  };
  // The same point through files: simulate, reconstruct with unmixing, evaluate each material.
  PointSetup setup = prepare_point(spec, 0, 1);
  twin::SimulatedFrames sim = twin::simulate_frames(setup.scene);
  twin::write_simulated_capture(setup.scene, sim, dir.path / "capture", false);
  Capture capture = read_capture(dir.path / "capture");
  recon::ReconstructOptions options;
  options.unmix = true;
  recon::Reconstruction rec = recon::reconstruct_capture(capture, options);
  REQUIRE(rec.unmixing);
  recon::write_reconstruction(dir.path / "recon", capture, rec, false);
  double sum = 0.0;
  for (const char* m : {"red", "cyan"}) {
    recon::FileEvaluation e =
        recon::evaluate_files(dir.path / "recon/volume.vdb", m, dir.path / "capture/truth.vdb", m);
    CAPTURE(m);
    CHECK(figure(unmixed, std::string(m) + ".relative_l2") == e.metrics.relative_l2);
    CHECK(e.metrics.relative_l2 < 1e-2);  // noise-free, dilute: unmixing recovers each dye
    sum += e.metrics.relative_l2;
  }
  CHECK(figure(unmixed, "unmixing_error") == doctest::Approx(sum / 2).epsilon(1e-12));
  // Two unit columns at cosine c: cond = sqrt((1 + c) / (1 - c)).
  const auto& sets = capture.pattern_sets;
  REQUIRE(sets.size() == 2);
  double r[2][2];
  for (int j = 0; j < 2; ++j)
    for (int k = 0; k < 2; ++k) r[j][k] = sets[j].material_responses[k].scattering_per_mm;
  const double c = (r[0][0] * r[0][1] + r[1][0] * r[1][1]) / std::hypot(r[0][0], r[1][0]) /
                   std::hypot(r[0][1], r[1][1]);
  CHECK(figure(unmixed, "response_condition") ==
        doctest::Approx(std::sqrt((1 + c) / (1 - c))).epsilon(1e-9));
  // The point that reconstructs per set records per-set figures and no unmixing figures.
  CHECK(figure(per_set, "unmixing_error") == -1.0);
  CHECK(figure(per_set, "response_condition") == -1.0);
  CHECK(figure(per_set, "red.relative_l2") > 0.0);

  // No point unmixes: refused before any point runs, with the reason.
  const auto none = write_study(dir,
                                "{ \"scene\": \"" + kBw32 +
                                    "\", \"solver\": { \"unmix\": true },\n"
                                    "  \"figures\": [\"unmixing_error\"] }\n",
                                "none.json");
  const std::string error = error_of([&] { load_study(none); });
  CAPTURE(error);
  CHECK(error.find("need a point that unmixes; point 0 has 1 materials but 0 pattern sets") !=
        std::string::npos);
}

TEST_CASE("study: a point's figures do not depend on the thread count") {
  test::TempDir dir;
  StudySpec spec = load_study(write_study(dir, small_study()));
  std::vector<std::pair<std::string, double>> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = run_point(spec, 2, 3, dir.path / "a").figures;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = run_point(spec, 2, 3, dir.path / "b").figures;
  }
  REQUIRE(one.size() == two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    CHECK(one[i].first == two[i].first);
    CHECK(one[i].second == two[i].second);
  }
}

TEST_CASE(
    "study: a classification point does not depend on the thread count, and more measurements "
    "classify better") {
  test::TempDir dir;
  const auto path =
      write_study(dir,
                  "{ \"classification\": {\n"
                  "    \"dataset\": { \"per_class\": 20, \"size\": 16, \"seed\": 2 },\n"
                  "    \"classifier\": { \"fraction\": 0.1, \"hidden\": 6 } },\n"
                  "  \"parameters\": { \"classifier.measurements\": [1, 64] },\n"
                  "  \"seeds\": [5] }\n");
  // "fraction" in the base and "measurements" from the grid: both given is refused.
  CHECK(error_of([&] { load_study(path); }).find("either fraction or measurements") !=
        std::string::npos);
  const auto ok = write_study(dir,
                              "{ \"classification\": {\n"
                              "    \"dataset\": { \"per_class\": 20, \"size\": 16, \"seed\": 2 },\n"
                              "    \"classifier\": { \"fraction\": 0.1, \"hidden\": 6 } },\n"
                              "  \"parameters\": { \"classifier.fraction\": [0.004, 0.5] },\n"
                              "  \"seeds\": [5] }\n",
                              "ok.json");
  StudySpec spec = load_study(ok);
  CHECK(spec.rank_by == "classification_accuracy");
  std::vector<std::pair<std::string, double>> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = run_point(spec, 1, 5, dir.path / "a").figures;
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = run_point(spec, 1, 5, dir.path / "b").figures;
  }
  CHECK_FALSE(fs::exists(dir.path / "a"));
  REQUIRE(one.size() == 2);
  CHECK(one == two);
  // M = 1 (M/N 0.004 of 256 pixels) against M = 128: the latter is far better than chance.
  const auto few = run_point(spec, 0, 5, dir.path / "c").figures;
  CHECK(few[0].first == "classification_accuracy");
  CHECK(std::isfinite(few[0].second));
  CHECK(one[0].second > few[0].second);
  CHECK(one[0].second > 0.5);
}

TEST_CASE(
    "study: an spc point equals hcsl reconstruct of the capture its readings make, and the "
    "readings are the pattern-image products") {
  test::TempDir dir;
  const std::string image = std::string(HCSL_SOURCE_DIR) + "/scenes/spc/shapes-32.png";
  // Point 0: TV, noise off (the noise-free lambda rule); point 1: TV, shot + read noise stated
  // by the capture; point 2: least squares, noise off. A noise-free capture cannot state zero
  // noise in the EMVA model (hcsl reconstruct would estimate it), so point 0 is checked by its
  // error only, points 1 and 2 against hcsl reconstruct of the written capture.
  const auto path =
      write_study(dir, "{ \"spc\": { \"image\": \"" + image +
                           "\",\n"
                           "    \"patterns\": { \"fraction\": 0.4, \"seed\": 3 },\n"
                           "    \"detector\": { \"noise\": false, \"exposure_s\": 1e-4 },\n"
                           "    \"solver\": { \"name\": \"tv\" } },\n"
                           "  \"points\": [ {}, { \"detector.noise\": true },\n"
                           "    { \"solver.name\": \"ls\" } ] }\n");
  StudySpec spec = load_study(path);
  std::vector<double> errors;
  for (std::size_t point = 0; point < 3; ++point) {
    CAPTURE(point);
    const SpcSetup setup = prepare_spc_point(spec, point, 1);
    const PointResult r = run_point(spec, point, 1, dir.path / "scratch");
    // Readings: noise off, each equals the product of its 0/1 pattern row with the image (the
    // pattern rows from the operator's adjoint of unit vectors, independent of its apply).
    spc::SpcCapture capture = simulate_spc_capture(setup);
    if (point == 0) {
      const spc::SpcProblem p = spc::build_spc_problem(capture);
      Eigen::VectorXd row, unit = Eigen::VectorXd::Zero(p.op->measurements());
      double worst = 0.0;
      for (Eigen::Index k = 0; k < unit.size(); k += 7) {
        unit.setZero();
        unit[k] = 1.0;
        p.op->adjoint(unit, row);
        for (Eigen::Index j = 0; j < row.size(); ++j) REQUIRE((row[j] == 0.0 || row[j] == 1.0));
        const double expected =
            setup.electrons_per_pixel_per_s * setup.exposure_s * row.dot(setup.image);
        worst = std::max(
            worst, std::abs(capture.readings[static_cast<std::size_t>(k)] - expected) / expected);
      }
      CHECK(worst < 1e-12);
    }
    // The same readings through files, reconstructed as `hcsl reconstruct` does.
    const fs::path cap = dir.path / ("capture" + std::to_string(point));
    fs::create_directories(cap);
    Image truth(setup.width, setup.height);
    for (std::size_t i = 0; i < truth.data.size(); ++i)
      truth.data[i] = static_cast<float>(setup.image[static_cast<Eigen::Index>(i)] *
                                         setup.electrons_per_pixel_per_s * setup.exposure_s);
    write_exr(cap / "truth.exr", truth);
    capture.truth_file = "truth.exr";
    spc::write_spc_capture_json(cap, capture);
    spc::SpcReconstructOptions options = setup.solver;
    const spc::SpcReconstruction rec = spc::reconstruct_spc(spc::read_spc_capture(cap), options);
    REQUIRE(rec.results.front().relative_error);
    const double via_files = *rec.results.front().relative_error;
    double study_l2 = -1.0;
    for (const auto& [k, v] : r.figures)
      if (k == "relative_l2") study_l2 = v;
    if (point > 0) CHECK(study_l2 == doctest::Approx(via_files).epsilon(1e-5));
    errors.push_back(study_l2);
  }
  // TV beats least squares on the piecewise-constant image, noise-free and noisy.
  CHECK(errors[0] < 0.5 * errors[2]);
  CHECK(errors[1] < errors[2]);
}

TEST_CASE("study: an interrupted study resumes, computing only the missing rows") {
  test::TempDir dir;
  StudySpec spec = load_study(write_study(dir, small_study()));
  REQUIRE(spec.point_count() * spec.seeds.size() == 8);
  StudyRunOptions stop;
  stop.max_new_rows = 3;
  StudyRunReport first = run_study(spec, dir.path / "out", stop);
  CHECK(first.computed == 3);
  CHECK(first.reused == 0);
  CHECK_FALSE(first.complete);
  StudyRunReport second = run_study(spec, dir.path / "out");
  CHECK(second.computed == 5);
  CHECK(second.reused == 3);
  CHECK(second.complete);
  StudyRunReport again = run_study(spec, dir.path / "out");
  CHECK(again.computed == 0);
  CHECK(again.reused == 8);
  StudyRunReport whole = run_study(spec, dir.path / "fresh");
  CHECK(whole.computed == 8);
  for (const char* f : {"results.csv", "results.json", "summary.txt", "pareto.csv"})
    CHECK(read_text_file(dir.path / "out" / f) == read_text_file(dir.path / "fresh" / f));
  // Another study's output directory is refused.
  StudySpec other = load_study(write_study(dir, small_study(", \"description\": \"x\""), "b.json"));
  CHECK(error_of([&] { (void)run_study(other, dir.path / "out"); }).find("another study") !=
        std::string::npos);
}

TEST_CASE("study: the Pareto front keeps exactly the points no other beats in error and time") {
  StudyLayout layout;
  layout.rank_by = "relative_l2";
  layout.points = 4;
  layout.seeds = {1};
  auto row = [](std::size_t p, double err, double t) {
    PointResult r;
    r.point = p;
    r.seed = 1;
    r.figures = {{"acquisition_s", t}, {"relative_l2", err}};
    return r;
  };
  // (error, time): 0 (0.5, 1) front, 1 (0.2, 2) front, 2 (0.3, 3) dominated by 1, 3 (0.1, 4) front.
  std::vector<PointResult> rows = {row(0, 0.5, 1), row(1, 0.2, 2), row(2, 0.3, 3), row(3, 0.1, 4)};
  const auto ranked = rank_points(layout, rows);
  REQUIRE(ranked.size() == 4);
  CHECK(ranked[0].point == 3);
  CHECK(ranked[3].point == 0);
  const auto front = pareto_front(layout, ranked);
  REQUIRE(front.size() == 3);
  CHECK(front[0].point == 0);
  CHECK(front[1].point == 1);
  CHECK(front[2].point == 3);
}

TEST_CASE("study: the regression check flags a figure that moved the bad way beyond tolerance") {
  StudyOutput out;
  out.layout.study_file = "s.json";
  PointResult r;
  r.point = 2;
  r.seed = 7;
  r.changes = {{"camera.noise", true}};
  r.figures = {{"relative_l2", 0.10},
               {"white.iou", 0.80},
               {"white.structure1.mass_ratio", 0.95},
               {"twin_seconds", 1.0}};
  out.results = {r};
  Baseline b = make_baseline(out, std::nullopt);
  REQUIRE(b.rows.size() == 1);
  CHECK(b.rows[0].figures.size() == 3);  // wall times are not baselined
  // Round trip through JSON.
  b = baseline_from_json(to_json(b), "base.json");
  CHECK(check_against_baseline(out, b).regressions.empty());
  // relative_l2: tolerance max(1e-4, 2 % of 0.1) = 0.002.
  out.results[0].figures[0].second = 0.1019;
  CHECK(check_against_baseline(out, b).regressions.empty());
  out.results[0].figures[0].second = 0.1021;
  CheckResult c = check_against_baseline(out, b);
  REQUIRE(c.regressions.size() == 1);
  CHECK(c.regressions[0].point == 2);
  CHECK(c.regressions[0].seed == 7);
  CHECK(c.regressions[0].column == "relative_l2");
  // Lower error is an improvement, not a regression; a lower IoU regresses.
  out.results[0].figures[0].second = 0.05;
  out.results[0].figures[1].second = 0.78;
  c = check_against_baseline(out, b);
  REQUIRE(c.regressions.size() == 1);
  CHECK(c.regressions[0].column == "white.iou");
  CHECK(c.improvements.size() == 1);
  // A mass ratio regresses moving away from 1 either way (tolerance 0.02).
  out.results[0].figures[1].second = 0.80;
  out.results[0].figures[2].second = 1.04;
  CHECK(check_against_baseline(out, b).regressions.empty());
  out.results[0].figures[2].second = 0.92;
  CHECK(check_against_baseline(out, b).regressions.size() == 1);
  // A missing row regresses; the JUnit XML names the failing row.
  out.results.clear();
  c = check_against_baseline(out, b);
  REQUIRE(c.regressions.size() == 1);
  const std::string xml = junit_xml(b, c, "suite");
  CHECK(xml.find("failures=\"1\"") != std::string::npos);
  CHECK(xml.find("point 2 seed 7") != std::string::npos);
}
