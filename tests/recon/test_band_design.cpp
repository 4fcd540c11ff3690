// Band design (optics/band_design.hpp) with recon's condition number as its objective: a band's
// response from the projected line segments against the scene pipeline's photon-weighted factor
// (the whole band projected at once, optics/pattern_compiler.hpp), the optimiser against brute
// force over every pair of disjoint bands, and its refusals.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "optics/band_design.hpp"
#include "optics/pattern_compiler.hpp"
#include "recon/response_matrix.hpp"

using namespace hcsl;

namespace {

optics::ProjectorModel thesis_model(int stripes) {
  return optics::ProjectorModel(optics::load_projector_file(std::string(HCSL_SOURCE_DIR) +
                                                            "/scenes/optics/thesis-projector.json"),
                                stripes);
}

// Blue-only and red-only dyes: nothing scattered between 510 and 570 nm.
std::vector<optics::BandMaterial> disjoint_dyes() {
  return {{"blue", 0.1,
           optics::make_spectrum({380, 420, 430, 500, 510, 800}, {0, 0, 1, 1, 0, 0}, "blue")},
          {"red", 0.2,
           optics::make_spectrum({380, 570, 580, 680, 690, 800}, {0, 0, 1, 1, 0, 0}, "red")}};
}

double kappa(const std::vector<double>& r, int j, int k) {
  recon::ResponseMatrix m;
  for (int i = 0; i < k; ++i) m.materials.push_back("m" + std::to_string(i));
  m.scattering_per_mm.resize(j, k);
  for (int a = 0; a < j; ++a)
    for (int b = 0; b < k; ++b) m.scattering_per_mm(a, b) = r[static_cast<std::size_t>(a * k + b)];
  return recon::analyse_separability(m).condition_number;
}

}  // namespace

TEST_CASE("band design: a band's response from its line segments is the whole band's factor") {
  const optics::ProjectorModel model = thesis_model(16);
  const auto dyes = disjoint_dyes();
  const optics::SegmentResponses table(model, dyes, 420.0, 700.0, 40);
  REQUIRE(table.segments() > 10);
  for (const auto& [a, b] : std::vector<std::pair<int, int>>{{0, 3}, {2, 9}, {5, 6}}) {
    const auto [lo, hi] = table.band_nm(a, b);
    // Independent: the band compiled and projected as one frame, its photon-weighted factor.
    const std::vector<double> photons =
        optics::lit_stripe_photon_spectrum(model, optics::band_between(lo, hi));
    const optics::WavelengthGrid& grid = model.grid();
    const double total = optics::integrate(grid, photons);
    CHECK(table.photons_per_s(a, b) == doctest::Approx(total).epsilon(1e-9));
    const std::vector<double> r = table.response_per_mm(a, b);
    for (std::size_t k = 0; k < dyes.size(); ++k) {
      std::vector<double> w(photons.size());
      for (int i = 0; i < grid.count; ++i)
        w[static_cast<std::size_t>(i)] =
            photons[static_cast<std::size_t>(i)] * dyes[k].scattering_spectrum.at(grid.at(i));
      CAPTURE(a);
      CAPTURE(b);
      CHECK(r[k] == doctest::Approx(dyes[k].scattering_per_mm * optics::integrate(grid, w) / total)
                        .epsilon(1e-9));
    }
  }
  // The segment table is built in parallel: 1 and 2 threads agree bit for bit.
  std::vector<double> one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    const optics::SegmentResponses t(model, dyes, 420.0, 700.0, 40);
    for (int s = 0; s < t.segments(); ++s)
      for (double v : t.response_per_mm(s, s + 1)) one.push_back(v);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    const optics::SegmentResponses t(model, dyes, 420.0, 700.0, 40);
    for (int s = 0; s < t.segments(); ++s)
      for (double v : t.response_per_mm(s, s + 1)) two.push_back(v);
  }
  CHECK(one == two);
}

TEST_CASE("band design: two disjoint dyes are cut between them, within 1 % of brute force") {
  const optics::ProjectorModel model = thesis_model(16);
  const optics::SegmentResponses table(model, disjoint_dyes(), 420.0, 700.0, 24);
  const int S = table.segments();
  REQUIRE(S >= 30);
  optics::BandDesignOptions o;
  o.bands = 2;
  o.min_width_nm = 10.0;
  const optics::BandDesign d = optics::design_bands(table, o, kappa);
  // Brute force: every pair of disjoint bands [a1, b1) [a2, b2) of at least 10 nm.
  double best = std::numeric_limits<double>::infinity();
  long candidates = 0;
  for (int a1 = 0; a1 < S; ++a1)
    for (int b1 = a1 + 1; b1 <= S; ++b1) {
      const auto n1 = table.band_nm(a1, b1);
      if (n1.second - n1.first < 10.0) continue;
      const std::vector<double> r1 = table.response_per_mm(a1, b1);
      for (int a2 = b1; a2 < S; ++a2)
        for (int b2 = a2 + 1; b2 <= S; ++b2) {
          const auto n2 = table.band_nm(a2, b2);
          if (n2.second - n2.first < 10.0) continue;
          std::vector<double> r = r1;
          for (double v : table.response_per_mm(a2, b2)) r.push_back(v);
          best = std::min(best, kappa(r, 2, 2));
          ++candidates;
        }
    }
  MESSAGE("segments ", S, ", brute force ", candidates, " candidates: kappa ", best, "; design ",
          d.condition_number, " (coarse ", d.coarse_condition_number, ", ", d.evaluations,
          " evaluations)");
  REQUIRE(d.bands.size() == 2);
  CHECK(d.condition_number <= 1.01 * best);
  CHECK(d.condition_number ==
        doctest::Approx(kappa({d.bands[0].scattering_per_mm[0], d.bands[0].scattering_per_mm[1],
                               d.bands[1].scattering_per_mm[0], d.bands[1].scattering_per_mm[1]},
                              2, 2)));
  // The cut lies between the dyes: the blue band ends before red scatters, the red band starts
  // after blue stops.
  CHECK(d.bands[0].max_nm <= 570.0);
  CHECK(d.bands[1].min_nm >= 510.0);
  CHECK(d.bands[0].scattering_per_mm[0] > 10.0 * d.bands[0].scattering_per_mm[1]);
  CHECK(d.bands[1].scattering_per_mm[1] > 10.0 * d.bands[1].scattering_per_mm[0]);
  // The bands select exactly their lines: compiled at their own edges they pass the same light.
  for (const auto& b : d.bands)
    CHECK(optics::integrate(model.grid(), optics::lit_stripe_photon_spectrum(
                                              model, optics::band_between(b.min_nm, b.max_nm))) ==
          doctest::Approx(b.photons_per_s).epsilon(1e-9));
}

TEST_CASE("band design: fewer bands than materials and an impossible width are refused") {
  const optics::ProjectorModel model = thesis_model(8);
  optics::BandDesignOptions o;
  o.bands = 1;
  CHECK_THROWS_WITH_AS(optics::design_bands(model, disjoint_dyes(), o, kappa),
                       doctest::Contains("1 bands cannot separate 2 materials"), ValueError);
  o.bands = 3;
  o.min_width_nm = 200.0;
  CHECK_THROWS_WITH_AS(optics::design_bands(model, disjoint_dyes(), o, kappa),
                       doctest::Contains("cannot hold 3 bands of at least 200 nm"), ValueError);
  o.min_width_nm = 10.0;
  o.min_nm = 900.0;
  o.max_nm = 950.0;
  CHECK_THROWS_WITH_AS(optics::design_bands(model, disjoint_dyes(), o, kappa),
                       doctest::Contains("is off the DMD"), ValueError);
}

namespace {

// The smallest condition number over every set of J disjoint, ordered bands of segments.
void brute_force(const optics::SegmentResponses& t, int bands, int from, std::vector<double>& r,
                 double& best, long& candidates) {
  const int k = t.materials();
  if (static_cast<int>(r.size()) == bands * k) {
    best = std::min(best, kappa(r, bands, k));
    ++candidates;
    return;
  }
  for (int a = from; a < t.segments(); ++a)
    for (int b = a + 1; b <= t.segments(); ++b) {
      const auto nm = t.band_nm(a, b);
      if (nm.second - nm.first < 10.0) continue;
      for (double v : t.response_per_mm(a, b)) r.push_back(v);
      brute_force(t, bands, b, r, best, candidates);
      r.resize(r.size() - static_cast<std::size_t>(k));
    }
}

}  // namespace

TEST_CASE("band design: three overlapping dyes, within 1 % of brute force over 3 bands") {
  // The dyes of scenes/spectral/three-dyes-64.json: no band isolates any of them.
  const std::vector<optics::BandMaterial> dyes = {
      {"yellow", 0.1, optics::make_spectrum({380, 480, 540, 800}, {0.1, 0.1, 0.9, 0.9}, "y")},
      {"magenta", 0.1,
       optics::make_spectrum({380, 480, 525, 585, 630, 800}, {0.8, 0.8, 0.15, 0.15, 0.8, 0.8},
                             "m")},
      {"cyan", 0.1, optics::make_spectrum({380, 540, 600, 800}, {0.9, 0.9, 0.1, 0.1}, "c")}};
  const optics::ProjectorModel model = thesis_model(16);
  const optics::SegmentResponses table(model, dyes, 420.0, 700.0, 40);
  REQUIRE(table.segments() >= 25);
  optics::BandDesignOptions o;
  o.bands = 3;
  const optics::BandDesign d = optics::design_bands(table, o, kappa);
  double best = std::numeric_limits<double>::infinity();
  long candidates = 0;
  std::vector<double> r;
  brute_force(table, 3, 0, r, best, candidates);
  MESSAGE("segments ", table.segments(), ", brute force ", candidates, " candidates: kappa ", best,
          "; design ", d.condition_number, " (coarse ", d.coarse_condition_number, ", ",
          d.evaluations, " evaluations)");
  CHECK(d.condition_number <= 1.01 * best);
  CHECK(d.condition_number <= d.coarse_condition_number);
  CHECK(d.evaluations < candidates / 5);  // far fewer than brute force
}
