// The projector as a whole on the thesis design (scenes/optics/thesis-projector.json):
// conservation (no stage creates light, the white frame delivers source x throughputs x fill),
// band-limited frames pass only their band, the stripe layout follows the codes, an 8-band frame
// (thesis Fig. 7) gives eight peaks at the requested centres with the predicted width, second
// order light lands where first-order 2 lambda does, and compile/decode round trips.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "optics/bit_planes.hpp"
#include "optics/halogen.hpp"
#include "optics/pattern_compiler.hpp"
#include "optics/projector.hpp"
#include "optics/projector_design.hpp"
#include "optics/spectral_selection.hpp"

using namespace hcsl::optics;

namespace {

ProjectorDesign thesis_design() {
  return load_projector_file(std::string(HCSL_SOURCE_DIR) + "/scenes/optics/thesis-projector.json");
}

int index_of(const WavelengthGrid& g, double nm) {
  return static_cast<int>(std::lround((nm - g.start_nm) / g.step_nm));
}

double column_sum(const StripeRadiance& L, int k) {
  double s = 0.0;
  for (int i = 0; i < L.stripes; ++i) s += L.at(i, k);
  return s;
}

}  // namespace

TEST_CASE(
    "projector: no stage creates light, the white frame delivers source x throughput x fill") {
  ProjectorDesign d = thesis_design();
  ProjectorModel model(d, 64);
  StripeRadiance white = model.project(model.white_frame());
  const double stripe_fraction =
      64.0 * model.lines_per_stripe() * d.dmd.line_spacing_um() /
      (d.slit_height_mm * 1e3 * d.achromat.focal_length_mm / d.collimator_focal_length_mm);
  CHECK(stripe_fraction <= 1.0);
  int checked = 0;
  for (int k = 0; k < model.grid().count; ++k) {
    const double nm = model.grid().at(k);
    CHECK(model.throughput(1)[static_cast<std::size_t>(k)] <= 1.0);
    CHECK(model.throughput(2)[static_cast<std::size_t>(k)] <= 1.0);
    const double sum = column_sum(white, k);
    CHECK(sum <= model.slit_power_w_per_nm()[static_cast<std::size_t>(k)] * (1.0 + 1e-12));
    // Where the whole first-order slit image lies on the array and no second order arrives,
    // the stripes carry exactly Phi T1 fill (stripe rows / slit image height), up to the light
    // the return-pass blur pushes past the outer stripes.
    const double x = model.position_mm(1, k);
    if (std::abs(x) < 0.5 * d.dmd.width_um() * 1e-3 - 0.3 &&
        std::abs(model.position_mm(2, k)) > 6.0 && nm > 420) {
      const double expected = model.slit_power_w_per_nm()[static_cast<std::size_t>(k)] *
                              model.throughput(1)[static_cast<std::size_t>(k)] * d.dmd.fill_factor *
                              stripe_fraction;
      CAPTURE(nm);
      CHECK(sum == doctest::Approx(expected).epsilon(3e-3));
      ++checked;
    }
  }
  CHECK(checked > 300);
  // Total power: the integral of those per-wavelength sums.
  double expected_total = 0.0;
  for (int k = 0; k < model.grid().count; ++k) expected_total += column_sum(white, k);
  expected_total -= 0.5 * (column_sum(white, 0) + column_sum(white, model.grid().count - 1));
  CHECK(white.total_power_w() ==
        doctest::Approx(expected_total * model.grid().step_nm).epsilon(1e-9));
  CHECK(white.total_power_w() > 0.0);
}

TEST_CASE(
    "projector: 400-750 nm fits the thesis design (f = 75 mm) and the DMD's wavelength map "
    "inverts") {
  ProjectorDesign d = thesis_design();
  ProjectorModel model(d, 64);
  const WavelengthGrid& g = model.grid();
  const double half_width_mm = 0.5 * d.dmd.width_um() * 1e-3;
  CHECK(std::abs(model.position_mm(1, index_of(g, 400))) < half_width_mm);
  CHECK(std::abs(model.position_mm(1, index_of(g, 750))) < half_width_mm);
  // Centred in angle: 400 and 750 nm sit symmetrically about the centre.
  CHECK(model.position_mm(1, index_of(g, 400)) ==
        doctest::Approx(-model.position_mm(1, index_of(g, 750))));
  for (double nm : {420.0, 575.0, 733.0})
    CHECK(model.wavelength_at_position_nm(model.position_mm(1, index_of(g, nm))) ==
          doctest::Approx(nm).epsilon(1e-9));
  // 2nd order of lambda lands where the 1st order of 2 lambda does.
  CHECK(model.position_mm(2, index_of(g, 360)) ==
        doctest::Approx(model.position_mm(1, index_of(g, 720))).epsilon(1e-9));
}

TEST_CASE("projector: a band-limited frame passes only its band and follows the stripe codes") {
  ProjectorDesign d = thesis_design();
  ProjectorModel model(d, 16);
  const WavelengthGrid& g = model.grid();
  StripeRadiance white = model.project(model.white_frame());
  std::vector<std::uint8_t> code = {1, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1};
  PatternCompiler red(model, band_between(610.0, 1e9), 1);
  StripeRadiance L = model.project(red.compile(code));
  for (int s = 0; s < 16; ++s) {
    const bool lit = code[static_cast<std::size_t>(s)] != 0;
    const bool neighbour_lit = (s > 0 && code[static_cast<std::size_t>(s - 1)]) ||
                               (s < 15 && code[static_cast<std::size_t>(s + 1)]);
    for (int k = index_of(g, 380); k <= index_of(g, 780); ++k) {
      const double nm = g.at(k), ref = white.at(s, k);
      CAPTURE(s);
      CAPTURE(nm);
      // First order below the band: dark (from 400 nm on, where no second order arrives).
      if (nm >= 400.0 && nm < 600.0) CHECK(L.at(s, k) <= 1e-9 * ref + 1e-30);
      if (nm > 620.0 && nm < 760.0) {
        if (lit)
          CHECK(L.at(s, k) >= 0.85 * ref);
        else if (!neighbour_lit)
          CHECK(L.at(s, k) <= 1e-9 * ref + 1e-30);
        else
          CHECK(L.at(s, k) <= 0.1 * ref);  // only the return-pass blur crosses over
      }
    }
  }
  // Second order is tracked, not dropped: 385 nm arrives through the mirrors of 770 nm.
  CHECK(std::abs(model.position_mm(2, index_of(g, 385))) < 0.5 * d.dmd.width_um() * 1e-3);
  CHECK(L.at(0, index_of(g, 385)) > 0.0);
  CHECK(L.at(2, index_of(g, 385)) == 0.0);
  // The cyan set of the thesis: < 570 nm.
  PatternCompiler cyan(model, band_between(0.0, 570.0), 1);
  StripeRadiance C = model.project(cyan.compile(std::vector<std::uint8_t>(16, 1)));
  for (int k = index_of(g, 585); k <= index_of(g, 780); ++k)
    CHECK(C.at(8, k) <= 1e-9 * white.at(8, k) + 1e-30);
  CHECK(C.at(8, index_of(g, 500)) == doctest::Approx(white.at(8, index_of(g, 500))).epsilon(0.01));
}

TEST_CASE(
    "projector: an 8-band frame (thesis Fig. 7) gives eight peaks at the centres, 10 nm wide") {
  ProjectorDesign d = thesis_design();
  ProjectorModel model(d, 8);
  const WavelengthGrid fine = WavelengthGrid::covering(420.0, 760.0, 0.05);
  d.grid = fine;
  ProjectorModel fine_model(d, 8);
  const std::vector<double> centres = {450, 490, 530, 570, 610, 650, 690, 730};
  const double width_nm = 10.0;
  PatternCompiler eight(fine_model, bands_around(centres, width_nm), 1);
  StripeRadiance L = fine_model.project(eight.compile(std::vector<std::uint8_t>(8, 1)));
  std::vector<double> spectrum(static_cast<std::size_t>(fine.count));
  for (int k = 0; k < fine.count; ++k) spectrum[static_cast<std::size_t>(k)] = L.at(4, k);
  for (double c : centres) {
    // Peak region: [c - 15, c + 15] nm; its half-maximum crossings give centre and FWHM.
    int lo = index_of(fine, c - 15), hi = index_of(fine, c + 15);
    double peak = 0.0;
    for (int k = lo; k <= hi; ++k) peak = std::max(peak, spectrum[static_cast<std::size_t>(k)]);
    int left = lo, right = hi;
    while (spectrum[static_cast<std::size_t>(left)] < 0.5 * peak) ++left;
    while (spectrum[static_cast<std::size_t>(right)] < 0.5 * peak) --right;
    const double centre = 0.5 * (fine.at(left) + fine.at(right));
    const double fwhm = fine.at(right) - fine.at(left);
    CAPTURE(c);
    CHECK(centre == doctest::Approx(c).epsilon(0.5 / c));  // within 0.5 nm
    // The mirror-line response (slit image * blur * diamond) is narrower than the band here, so
    // the half-maximum points are the band edges: FWHM = band width, up to one mirror line.
    CHECK(fwhm == doctest::Approx(width_nm).epsilon(0.05));
    // Separated: dark between the peaks.
    CHECK(spectrum[static_cast<std::size_t>(index_of(fine, c + 20))] < 1e-6 * peak);
  }
}

TEST_CASE("pattern compiler: decode(compile(code, band)) gives back the code and the band") {
  ProjectorDesign d = thesis_design();
  ProjectorModel model(d, 32);
  std::vector<std::uint8_t> code(32);
  for (int s = 0; s < 32; ++s)
    code[static_cast<std::size_t>(s)] = static_cast<std::uint8_t>((s * 7 + 3) % 5 < 2);
  PatternCompiler c(model, band_between(480.0, 620.0), 1);
  DmdFrame frame = c.compile(code);
  CHECK(frame.rows == 1140);
  CHECK(frame.columns == 912);
  DecodedFrame back = decode_frame(model, frame);
  CHECK(back.code == code);
  const double nm_per_line = 43.8e-3 * d.dmd.line_spacing_um();
  for (int s = 0; s < 32; ++s) {
    const auto& bands = back.passbands_nm[static_cast<std::size_t>(s)];
    if (!code[static_cast<std::size_t>(s)]) {
      CHECK(bands.empty());
      continue;
    }
    REQUIRE(bands.size() == 1);
    CHECK(bands[0].first == doctest::Approx(480.0).epsilon(1.5 * nm_per_line / 480.0));
    CHECK(bands[0].second == doctest::Approx(620.0).epsilon(1.5 * nm_per_line / 620.0));
  }
  // Wrong code length, arbitrary spectrum in a binary frame: clear errors.
  CHECK_THROWS_AS(c.compile(std::vector<std::uint8_t>(31, 1)), hcsl::ValueError);
  SpectralSelection ramp;
  ramp.kind = SpectralSelection::Kind::spectrum;
  ramp.weights = make_spectrum({400, 750}, {0.0, 1.0}, "ramp");
  CHECK_THROWS_AS(PatternCompiler(model, ramp, 1), hcsl::ValueError);
  // 8-bit frames follow an arbitrary spectrum: L / L_white = weight away from the ends.
  PatternCompiler grey(model, ramp, 8);
  StripeRadiance L = model.project(grey.compile(std::vector<std::uint8_t>(32, 1)));
  StripeRadiance W = model.project(model.white_frame());
  for (double nm : {450.0, 575.0, 700.0}) {
    const int k = index_of(model.grid(), nm);
    CHECK(L.at(10, k) / W.at(10, k) == doctest::Approx((nm - 400.0) / 350.0).epsilon(0.02));
  }
}

TEST_CASE("projector: too many stripes for the slit image is a clear error") {
  ProjectorDesign d = thesis_design();
  CHECK_THROWS_WITH_AS(ProjectorModel(d, 5000), doctest::Contains("mirror lines"),
                       hcsl::ValueError);
  ProjectorModel one(d, 1);  // N = 1: one stripe over the whole slit image
  CHECK(one.project(one.white_frame()).total_power_w() > 0.0);
}

TEST_CASE("projector: a tilted DMD adds the defocus x sin(tilt) where the light lands") {
  ProjectorDesign d = thesis_design();
  d.achromat.chromatic_model = "ideal";
  d.dmd.array_tilt_deg = 12.0;
  ProjectorModel model(d, 16);
  const double s = std::sin(12.0 * 3.14159265358979323846 / 180.0);
  for (double nm : {420.0, 575.0, 740.0}) {
    const int k = index_of(model.grid(), nm);
    const double expected = std::abs(model.position_mm(1, k)) * 1e3 * s * d.beam_diameter_mm() /
                            d.achromat.focal_length_mm;
    CHECK(model.blur_diameter_um(k) == doctest::Approx(expected).epsilon(1e-9));
  }
  // Across the 9.85 mm axis that is about +/- 1 mm out of focus (the array tilt of this design).
  CHECK(0.5 * d.dmd.width_um() * s * 1e-3 == doctest::Approx(1.02).epsilon(0.01));
  // Stripes spread into their neighbours more at the ends than at the centre.
  ProjectorDesign flat = d;
  flat.dmd.array_tilt_deg = 0.0;
  ProjectorModel focused(flat, 16);
  CHECK(focused.blur_diameter_um(index_of(focused.grid(), 740.0)) == 0.0);
}

TEST_CASE(
    "projector: a measured source table and a filter table replace the lamp model and filter") {
  ProjectorDesign d = thesis_design();
  ProjectorModel lamp(d, 8);
  ProjectorDesign measured = d;
  std::vector<double> nm, radiance;
  for (double l = 330.0; l <= 810.0; l += 0.5) {
    nm.push_back(l);
    radiance.push_back(halogen_radiance_w_per_m2_sr_nm(d.source, l));
  }
  measured.measured_source_radiance = make_spectrum(nm, radiance, "lamp table");
  measured.filter_transmission = make_spectrum({300.0, 900.0}, {0.5, 0.5}, "filter");
  ProjectorModel table(measured, 8);
  for (double l : {420.0, 555.0, 700.0}) {
    const int k = index_of(d.grid, l);
    CHECK(table.slit_power_w_per_nm()[static_cast<std::size_t>(k)] ==
          doctest::Approx(lamp.slit_power_w_per_nm()[static_cast<std::size_t>(k)]).epsilon(1e-9));
    CHECK(table.throughput(1)[static_cast<std::size_t>(k)] ==
          doctest::Approx(0.5 * lamp.throughput(1)[static_cast<std::size_t>(k)]));
  }
}

TEST_CASE("bit planes: 24 binary frames pack into one RGB video frame in DLPC350 order and back") {
  std::vector<DmdFrame> frames(24);
  for (int k = 0; k < 24; ++k) {
    frames[static_cast<std::size_t>(k)].rows = 3;
    frames[static_cast<std::size_t>(k)].columns = 5;
    frames[static_cast<std::size_t>(k)].value.resize(15);
    for (int i = 0; i < 15; ++i)
      frames[static_cast<std::size_t>(k)].value[static_cast<std::size_t>(i)] =
          ((i * 7 + k * 3) % 4 == 0) ? 1.0f : 0.0f;
  }
  std::vector<const DmdFrame*> ptrs;
  for (const auto& f : frames) ptrs.push_back(&f);
  auto rgb = pack_bit_planes(ptrs);
  for (int k = 0; k < 24; ++k)
    CHECK(unpack_bit_plane(rgb, 3, 5, k).value == frames[static_cast<std::size_t>(k)].value);
  // Pattern 0 alone is the green LSB; pattern 8 the red LSB; pattern 16 the blue LSB.
  DmdFrame on{1, 1, {1.0f}}, off{1, 1, {0.0f}};
  std::vector<const DmdFrame*> first = {&on};
  CHECK(pack_bit_planes(first) == std::vector<std::uint8_t>{0, 1, 0});
  std::vector<const DmdFrame*> ninth(9, &off);
  ninth[8] = &on;
  CHECK(pack_bit_planes(ninth) == std::vector<std::uint8_t>{1, 0, 0});
  std::vector<const DmdFrame*> last(17, &off);
  last[16] = &on;
  CHECK(pack_bit_planes(last) == std::vector<std::uint8_t>{0, 0, 1});
  std::vector<const DmdFrame*> too_many(25, &on);
  CHECK_THROWS_AS(pack_bit_planes(too_many), hcsl::ValueError);
}
