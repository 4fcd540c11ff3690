// Design-space sweeps: the shipped 60-design study says the 400-750 nm band fits a 300/mm
// grating at f = 75 mm but not at f = 100 mm (10.7 mm > 9.85 mm); per-design figures match the
// closed forms (nm per mirror pitch, slit-limited bandwidth); bad sweep files give clear errors.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "optics/design_sweep.hpp"
#include "tests/test_support.hpp"

using namespace hcsl::optics;

namespace {
const DesignSummary* find_design(const SweepResult& r, double grooves, double f_mm,
                                 double slit_um) {
  for (std::size_t i = 0; i < r.designs.size(); ++i) {
    double g = 0, f = 0, w = 0;
    for (const auto& [k, v] : r.designs[i]) {
      if (k == "grating.grooves_per_mm") g = v.get<double>();
      if (k == "achromat.focal_length_mm") f = v.get<double>();
      if (k == "slit.width_um") w = v.get<double>();
    }
    if (g == grooves && f == f_mm && w == slit_um) return &r.reports[i].summary;
  }
  return nullptr;
}
}  // namespace

TEST_CASE(
    "sweep: 300/mm fits 400-750 nm at f = 75 mm, not at f = 100 mm, figures match closed forms") {
  SweepSpec spec =
      load_sweep(std::string(HCSL_SOURCE_DIR) + "/scenes/optics/grating-lens-sweep.json");
  SweepResult r = run_sweep(spec);
  REQUIRE(r.reports.size() == 60);
  const DesignSummary* f75 = find_design(r, 300, 75, 50);
  const DesignSummary* f100 = find_design(r, 300, 100, 50);
  REQUIRE(f75);
  REQUIRE(f100);
  CHECK(f75->goal_fits);
  CHECK_FALSE(f100->goal_fits);
  CHECK(f75->goal_span_mm == doctest::Approx(8.0).epsilon(0.01));
  CHECK(f100->goal_span_mm == doctest::Approx(10.7).epsilon(0.01));
  CHECK(f100->dmd_axis_mm == doctest::Approx(9.85).epsilon(0.002));
  // Band per mirror line p d cos(beta) / (m f): 0.355 nm per column and 0.178 nm per row at
  // f = 100 mm (at 550 nm; the centre wavelength here is 562 nm, hence 1 %).
  CHECK(f100->nm_per_column_pitch == doctest::Approx(0.355).epsilon(0.01));
  CHECK(f100->nm_per_row_pitch == doctest::Approx(0.178).epsilon(0.01));
  // Slit-limited bandwidth w cos(alpha) d / (m f_collimator): 50 um, f1 = 50 mm, 300/mm: 3.3 nm
  // for every achromat focal length.
  CHECK(f75->slit_limited_nm == doctest::Approx(3.3).epsilon(0.02));
  CHECK(f100->slit_limited_nm == doctest::Approx(3.3).epsilon(0.02));
  // The resolution FWHM is bounded by its parts: at least ~the slit image (exactly the slit
  // image when the blur and mirror together are narrower; a wider symmetric blur can lower the
  // half-maximum width by < 1 %), at most their sum.
  for (const auto& rep : r.reports) {
    CHECK(rep.summary.resolution_median_nm > 0.0);
    CHECK(rep.summary.throughput_mean <= 1.0);
    for (std::size_t k = 0; k < rep.curves.resolution_nm.size(); ++k) {
      const auto& c = rep.curves;
      CHECK(c.resolution_nm[k] >= 0.99 * c.slit_limited_nm[k]);
      CHECK(c.resolution_nm[k] <=
            c.slit_limited_nm[k] + c.blur_limited_nm[k] + 2.0 * c.mirror_limited_nm[k]);
    }
  }
  // 400-750 nm at 300/mm: second order from 340 nm (where the lamp model starts) to half the
  // longest first-order wavelength on the DMD.
  CHECK(f75->second_order_min_nm == doctest::Approx(340.0));
  CHECK(f75->second_order_max_nm == doctest::Approx(0.5 * f75->band_on_dmd_max_nm).epsilon(0.005));
  CHECK(f75->second_order_fraction > 0.0);
  CHECK(f75->second_order_fraction < 0.05);
  // 1200/mm: the second order of everything above 417 nm is evanescent; nothing fits at f >= 75.
  const DesignSummary* g1200 = find_design(r, 1200, 150, 50);
  REQUIRE(g1200);
  CHECK_FALSE(g1200->goal_fits);
  // Ranking: fitting designs first, best median resolution first among them.
  const auto& best = r.reports[r.ranking.front()].summary;
  CHECK(best.goal_fits);
  for (const auto& rep : r.reports)
    if (rep.summary.goal_fits) CHECK(best.resolution_median_nm <= rep.summary.resolution_median_nm);
  std::string summary = sweep_summary(spec, r, 5);
  CHECK(summary.find("60 designs, 10 fit the band") != std::string::npos);
}

TEST_CASE("sweep: bad sweep files name the file and the key") {
  hcsl::test::TempDir dir;
  const std::string projector =
      std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json";
  hcsl::test::write_text(dir.path / "p.json", hcsl::read_text_file(projector));
  hcsl::test::write_text(
      dir.path / "typo.json",
      R"({"projector": "p.json", "parameters": {"grating.groove_density": [300]}})");
  CHECK_THROWS_WITH_AS(load_sweep(dir.path / "typo.json"), doctest::Contains("groove_density"),
                       hcsl::ConfigError);
  hcsl::test::write_text(dir.path / "empty.json",
                         R"({"projector": "p.json", "parameters": {"slit.width_um": []}})");
  CHECK_THROWS_WITH_AS(load_sweep(dir.path / "empty.json"), doctest::Contains("non-empty list"),
                       hcsl::ConfigError);
  hcsl::test::write_text(dir.path / "value.json",
                         R"({"projector": "p.json", "parameters": {"slit.width_um": [50, -3]}})");
  SweepSpec spec = load_sweep(dir.path / "value.json");
  CHECK_THROWS_WITH_AS(run_sweep(spec), doctest::Contains("width_um"), hcsl::ConfigError);
  hcsl::test::write_text(
      dir.path / "goal.json",
      R"({"projector": "p.json", "parameters": {"slit.width_um": [50]}, "goal": {"rank_by": "sharpness"}})");
  CHECK_THROWS_WITH_AS(load_sweep(dir.path / "goal.json"), doctest::Contains("rank_by"),
                       hcsl::ConfigError);
}
