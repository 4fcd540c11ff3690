#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "core/errors.hpp"
#include "recon/evaluate.hpp"
#include "scene/vdb_io.hpp"
#include "tests/test_support.hpp"

using hcsl::ValueError;
using hcsl::recon::DenseGrid;
using hcsl::recon::evaluate;
using hcsl::recon::Metrics;

namespace {

DenseGrid grid_of(std::array<int, 3> size, std::vector<float> values) {
  DenseGrid grid(size);
  grid.values = std::move(values);
  return grid;
}

// Truth of the thesis target in miniature: planes at x = 10 and x = 21 of a 32 x 4 x 2 grid.
DenseGrid two_planes() {
  DenseGrid truth({32, 4, 2});
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 4; ++j) {
      truth.at(10, j, k) = 1.0f;
      truth.at(21, j, k) = 1.0f;
    }
  }
  return truth;
}

std::string error_of(const auto& f) {
  try {
    f();
  } catch (const ValueError& e) {
    return e.what();
  }
  return "no ValueError thrown";
}

}  // namespace

TEST_CASE("evaluate: relative L2, PSNR and IoU against hand-computed values") {
  // t = (0, 1, 2, 0), v = (0, 1, 1, 1): v - t = (0, 0, -1, 1).
  const DenseGrid truth = grid_of({2, 2, 1}, {0, 1, 2, 0});
  const DenseGrid volume = grid_of({2, 2, 1}, {0, 1, 1, 1});
  const Metrics m = evaluate(volume, truth);
  CHECK(m.relative_l2 == doctest::Approx(std::sqrt(2.0 / 5.0)));
  // RMSE = sqrt(2 / 4), max(t) = 2.
  CHECK(m.psnr_db == doctest::Approx(20.0 * std::log10(2.0 / std::sqrt(0.5))));
  CHECK(m.psnr_db == doctest::Approx(9.0309).epsilon(1e-4));
  // Default threshold 0.5 max(t) = 1: truth occupies voxel 2 only, the volume nothing.
  CHECK(m.threshold == 1.0);
  CHECK(m.iou == 0.0);
  // Threshold 0.5: truth {1, 2}, volume {1, 2, 3}: IoU 2 / 3.
  const Metrics half = evaluate(volume, truth, 0.5);
  CHECK(half.threshold == 0.5);
  CHECK(half.iou == doctest::Approx(2.0 / 3.0));
  CHECK(half.relative_l2 == m.relative_l2);
}

TEST_CASE("evaluate: an exact reconstruction has zero error, 999 dB and IoU 1") {
  const DenseGrid truth = two_planes();
  const Metrics m = evaluate(truth, truth);
  CHECK(m.relative_l2 == 0.0);
  CHECK(m.psnr_db == 999.0);
  CHECK(m.iou == 1.0);
  REQUIRE(m.structures.size() == 2);
  for (const auto& s : m.structures) {
    CHECK(s.fraction_recovered == 1.0);
    CHECK(s.mass_ratio == 1.0);
  }
}

TEST_CASE("evaluate: all-zero truth keeps every metric finite") {
  const DenseGrid zero({3, 2, 2});
  const Metrics both_zero = evaluate(zero, zero);
  CHECK(both_zero.relative_l2 == 0.0);  // 0 / 0 -> 0
  CHECK(both_zero.psnr_db == 999.0);
  CHECK(both_zero.iou == 1.0);  // empty union
  CHECK(both_zero.threshold == 0.0);
  CHECK(both_zero.structures.empty());

  DenseGrid volume = zero;
  volume.at(1, 1, 1) = 3.0f;
  volume.at(0, 0, 0) = 4.0f;
  const Metrics m = evaluate(volume, zero);
  CHECK(m.relative_l2 == doctest::Approx(5.0));  // the absolute error ||v||
  CHECK(m.psnr_db == -999.0);
  CHECK(m.iou == 0.0);  // the volume occupies 2 voxels above 0, the truth none
  CHECK(std::isfinite(m.relative_l2));
}

TEST_CASE("evaluate: planes_along_x groups runs of non-empty x-slices front to back") {
  DenseGrid truth({8, 3, 2});
  truth.at(1, 0, 0) = 0.5f;
  truth.at(1, 2, 1) = 1.0f;
  truth.at(4, 1, 0) = 1.0f;
  truth.at(5, 1, 1) = 0.25f;
  truth.at(5, 2, 1) = 1.0f;
  truth.at(7, 0, 0) = 2.0f;
  const auto planes = hcsl::recon::planes_along_x(truth);
  REQUIRE(planes.size() == 3);
  CHECK(planes[0].name == "plane 1 (x 1-1)");
  CHECK(planes[1].name == "plane 2 (x 4-5)");
  CHECK(planes[2].name == "plane 3 (x 7-7)");
  CHECK(planes[0].voxels == std::vector<std::size_t>{truth.index(1, 0, 0), truth.index(1, 2, 1)});
  CHECK(planes[1].voxels.size() == 3);
  CHECK(planes[2].voxels == std::vector<std::size_t>{truth.index(7, 0, 0)});
  CHECK(hcsl::recon::planes_along_x(DenseGrid({4, 4, 4})).empty());

  // The thesis target: planes at x = 10 and x = 21.
  const auto thesis = hcsl::recon::planes_along_x(two_planes());
  REQUIRE(thesis.size() == 2);
  CHECK(thesis[0].name == "plane 1 (x 10-10)");
  CHECK(thesis[1].name == "plane 2 (x 21-21)");
  CHECK(thesis[0].voxels.size() == 8);
  CHECK(thesis[1].voxels.size() == 8);
}

TEST_CASE("evaluate: per-plane recovery with the back plane half recovered") {
  const DenseGrid truth = two_planes();
  DenseGrid volume = truth;
  // Lose the lower half (k = 1) of the back plane: 4 of its 8 voxels.
  for (int j = 0; j < 4; ++j) volume.at(21, j, 1) = 0.0f;
  const Metrics m = evaluate(volume, truth);
  CHECK(m.threshold == 0.5);
  REQUIRE(m.structures.size() == 2);
  const auto& front = m.structures[0];
  const auto& back = m.structures[1];
  CHECK(front.name == "plane 1 (x 10-10)");
  CHECK(front.voxels == 8);
  CHECK(front.occupied_voxels == 8);
  CHECK(front.recovered_voxels == 8);
  CHECK(front.fraction_recovered == 1.0);
  CHECK(front.mass_ratio == 1.0);
  CHECK(back.name == "plane 2 (x 21-21)");
  CHECK(back.recovered_voxels == 4);
  CHECK(back.fraction_recovered == 0.5);
  CHECK(back.true_mass == 8.0);
  CHECK(back.recovered_mass == 4.0);
  CHECK(back.mass_ratio == 0.5);
  // 12 voxels of the 16 are recovered, no spurious ones.
  CHECK(m.iou == doctest::Approx(12.0 / 16.0));
  CHECK(m.relative_l2 == doctest::Approx(std::sqrt(4.0 / 16.0)));

  // Mass moved into the neighbouring slab is not the plane's: recovered mass counts the plane's
  // own voxels only.
  DenseGrid shifted(truth.size);
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 4; ++j) {
      shifted.at(10, j, k) = 1.0f;
      shifted.at(22, j, k) = 1.0f;
    }
  }
  const Metrics s = evaluate(shifted, truth);
  CHECK(s.structures[1].fraction_recovered == 0.0);
  CHECK(s.structures[1].mass_ratio == 0.0);
}

TEST_CASE("evaluate: partial voxels below the threshold count in the mass, not the fraction") {
  DenseGrid truth({3, 2, 1});
  truth.at(1, 0, 0) = 1.0f;
  truth.at(1, 1, 0) = 0.25f;  // an edge voxel of a glyph (partly covered)
  DenseGrid volume(truth.size);
  volume.at(1, 0, 0) = 0.75f;
  const Metrics m = evaluate(volume, truth);
  REQUIRE(m.structures.size() == 1);
  CHECK(m.structures[0].voxels == 2);
  CHECK(m.structures[0].occupied_voxels == 1);
  CHECK(m.structures[0].fraction_recovered == 1.0);
  CHECK(m.structures[0].mass_ratio == doctest::Approx(0.75 / 1.25));
}

TEST_CASE("evaluate: structures from a labelled mask") {
  DenseGrid labels({4, 1, 1});
  labels.values = {0.0f, 2.0f, 1.0f, 2.0f};
  const auto structures = hcsl::recon::structures_from_labels(labels);
  REQUIRE(structures.size() == 2);
  CHECK(structures[0].name == "label 1");
  CHECK(structures[0].voxels == std::vector<std::size_t>{2});
  CHECK(structures[1].name == "label 2");
  CHECK(structures[1].voxels == std::vector<std::size_t>{1, 3});

  const DenseGrid truth = grid_of({4, 1, 1}, {0, 1, 1, 1});
  const DenseGrid volume = grid_of({4, 1, 1}, {0, 1, 0, 0});
  const Metrics m = evaluate(volume, truth, structures);
  CHECK(m.structures[0].fraction_recovered == 0.0);
  CHECK(m.structures[1].fraction_recovered == 0.5);

  labels.values[0] = 1.5f;
  CHECK(error_of([&] { hcsl::recon::structures_from_labels(labels); }).find("1.5") !=
        std::string::npos);
  labels.values[0] = -1.0f;
  CHECK_THROWS_AS(hcsl::recon::structures_from_labels(labels), ValueError);
}

TEST_CASE("evaluate: a size mismatch is a ValueError naming both sizes") {
  const DenseGrid volume({32, 32, 16});
  const DenseGrid truth({32, 32, 32});
  const std::string message = error_of([&] { evaluate(volume, truth); });
  CHECK(message.find("32 x 32 x 16") != std::string::npos);
  CHECK(message.find("32 x 32 x 32") != std::string::npos);
  CHECK_THROWS_AS(evaluate(volume, truth, std::vector<hcsl::recon::Structure>{}), ValueError);
}

TEST_CASE("evaluate: files of different sizes or voxel sizes are an error naming both") {
  hcsl::test::TempDir t;
  DenseGrid small({16, 16, 16});
  small.at(5, 3, 2) = 1.0f;
  DenseGrid big({32, 32, 32});
  big.at(10, 6, 4) = 1.0f;
  hcsl::scene::write_vdb(t.path / "volume.vdb", {{"paper_density", &small}}, 2.0);
  hcsl::scene::write_vdb(t.path / "truth.vdb", {{"paper", &big}}, 1.0);
  hcsl::scene::write_vdb(t.path / "truth16.vdb", {{"paper", &small}}, 1.0);
  hcsl::scene::write_vdb(t.path / "same.vdb", {{"paper", &small}}, 2.0);
  const std::string volume = (t.path / "volume.vdb").string();
  const std::string message = error_of(
      [&] { hcsl::recon::evaluate_files(volume, "", (t.path / "truth.vdb").string(), ""); });
  CHECK(message.find(volume + " (grid 'paper_density', 16 x 16 x 16 voxels of 2 mm)") !=
        std::string::npos);
  CHECK(message.find("the truth grid " + (t.path / "truth.vdb").string() +
                     " (grid 'paper', 32 x 32 x 32 voxels of 1 mm)") != std::string::npos);
  CHECK(message.find("differ in size") != std::string::npos);
  CHECK(message.find("scene") == std::string::npos);
  // Same size, other voxel size: also refused.
  CHECK(error_of([&] {
          hcsl::recon::evaluate_files(volume, "", (t.path / "truth16.vdb").string(), "");
        }).find("differ in voxel size") != std::string::npos);
  // Matching grids: compared voxel by voxel, identical here.
  const auto e = hcsl::recon::evaluate_files(volume, "", (t.path / "same.vdb").string(), "");
  CHECK(e.volume_grid == "paper_density");
  CHECK(e.truth_grid == "paper");
  CHECK(e.voxels == std::array<int, 3>{16, 16, 16});
  CHECK(e.metrics.relative_l2 == 0.0);
  CHECK(e.metrics.iou == 1.0);
}

TEST_CASE("evaluate: non-finite values, NaN thresholds and bad structure voxels are errors") {
  const DenseGrid truth = two_planes();
  DenseGrid volume = truth;
  volume.at(3, 2, 1) = std::numeric_limits<float>::quiet_NaN();
  const std::string message = error_of([&] { evaluate(volume, truth); });
  CHECK(message.find("(3, 2, 1)") != std::string::npos);
  CHECK(message.find("volume") != std::string::npos);
  CHECK_THROWS_AS(evaluate(truth, truth, std::numeric_limits<double>::quiet_NaN()), ValueError);
  const std::vector<hcsl::recon::Structure> bad = {{"outside", {truth.voxel_count()}}};
  CHECK(error_of([&] { evaluate(truth, truth, bad); }).find("outside") != std::string::npos);
}

TEST_CASE("evaluate: metrics_json and metrics_table") {
  const DenseGrid truth = two_planes();
  DenseGrid volume = truth;
  for (int j = 0; j < 4; ++j) volume.at(21, j, 1) = 0.0f;
  const Metrics m = evaluate(volume, truth);

  const std::string text = hcsl::recon::metrics_json(m);
  CHECK(text.find("\n  \"relative_l2\"") != std::string::npos);  // pretty, 2-space indent
  const auto j = nlohmann::json::parse(text);
  CHECK(j.at("relative_l2").get<double>() == m.relative_l2);
  CHECK(j.at("psnr_db").get<double>() == m.psnr_db);
  CHECK(j.at("iou").get<double>() == m.iou);
  CHECK(j.at("threshold").get<double>() == 0.5);
  REQUIRE(j.at("structures").size() == 2);
  CHECK(j["structures"][1].at("name") == "plane 2 (x 21-21)");
  CHECK(j["structures"][1].at("fraction_recovered").get<double>() == 0.5);
  CHECK(j["structures"][1].at("recovered_voxels").get<int>() == 4);
  CHECK(j["structures"][0].at("mass_ratio").get<double>() == 1.0);

  // An exact reconstruction's 999 dB cap survives the round trip (no inf / null in the JSON).
  const auto exact = nlohmann::json::parse(hcsl::recon::metrics_json(evaluate(truth, truth)));
  CHECK(exact.at("psnr_db").get<double>() == 999.0);

  const std::string table = hcsl::recon::metrics_table(m);
  CHECK(table.find("relative L2") != std::string::npos);
  CHECK(table.find("PSNR") != std::string::npos);
  CHECK(table.find("IoU") != std::string::npos);
  CHECK(table.find("plane 1 (x 10-10)") != std::string::npos);
  CHECK(table.find("0.5000") != std::string::npos);
  CHECK(table.back() == '\n');
  // Aligned: the fraction column ends at the same offset on both structure lines.
  const auto line1 = table.find("plane 1");
  const auto line2 = table.find("plane 2");
  const auto eol1 = table.find('\n', line1);
  const auto eol2 = table.find('\n', line2);
  CHECK(eol1 - line1 == eol2 - line2);
}
