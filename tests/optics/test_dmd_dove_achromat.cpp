// The DMD's diamond geometry (logical <-> physical round trips, extents), the Dove prism
// (rotation by twice the prism angle, involution, L/H for N-BK7, Fresnel transmission) and the
// achromat (paraxial trace of the Thorlabs AC254-100-A prescription against its published focal
// lengths and its chromatic focal shifts).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "core/errors.hpp"
#include "optics/achromat.hpp"
#include "optics/dmd.hpp"
#include "optics/dove_prism.hpp"
#include "optics/glass.hpp"

using namespace hcsl::optics;

TEST_CASE("dmd: DLP4500 diamond layout, extents and logical <-> physical round trip") {
  Dmd dmd;
  CHECK(dmd.column_pitch_um() == doctest::Approx(10.8).epsilon(1e-3));
  CHECK(dmd.line_spacing_um() == doctest::Approx(5.4).epsilon(1e-3));
  CHECK(dmd.width_um() * 1e-3 == doctest::Approx(9.85).epsilon(0.002));
  CHECK(dmd.height_um() * 1e-3 == doctest::Approx(6.16).epsilon(0.002));
  MirrorPosition p = mirror_position(dmd, 3, 7);
  CHECK(p.x_um == doctest::Approx(7.5 * dmd.column_pitch_um()));
  CHECK(p.y_um == doctest::Approx(3 * dmd.line_spacing_um()));
  int mismatches = 0;
  for (int r = 0; r < dmd.rows; ++r)
    for (int c = 0; c < dmd.columns; ++c) {
      MirrorPosition q = mirror_position(dmd, r, c);
      // The centre and points inside the diamond (|dx| + |dy| < half diagonal) map back.
      const double h = 0.45 * dmd.column_pitch_um();
      for (auto [dx, dy] : {std::pair{0.0, 0.0}, {0.6 * h, 0.3 * h}, {-0.2 * h, -0.7 * h}}) {
        MirrorIndex m = mirror_at(dmd, q.x_um + dx, q.y_um + dy);
        if (m.row != r || m.column != c) ++mismatches;
      }
    }
  CHECK(mismatches == 0);
  CHECK_FALSE(mirror_at(dmd, -20.0, 0.0).inside());
  CHECK_FALSE(mirror_at(dmd, 0.0, dmd.height_um() + 10.0).inside());
  // Lines: dispersion along columns has 2 x 912 lines; a mirror's line is 2c + (r mod 2).
  CHECK(dmd.dispersion_lines() == 1824);
  CHECK(dmd.slit_lines() == 1140);
  CHECK(dmd.dispersion_line(5, 10) == 21);
  dmd.dispersion_axis = hcsl::optics::DispersionAxis::rows;
  CHECK(dmd.dispersion_lines() == 1140);
  CHECK(dmd.slit_line(5, 10) == 21);
}

TEST_CASE("dmd: the dispersion axis reads and writes its two names, others are refused") {
  using hcsl::optics::DispersionAxis;
  for (DispersionAxis a : {DispersionAxis::columns, DispersionAxis::rows})
    CHECK(hcsl::optics::dispersion_axis_from_string(hcsl::optics::to_string(a)) == a);
  CHECK(hcsl::optics::to_string(DispersionAxis::rows) == "rows");
  CHECK_THROWS_WITH_AS(hcsl::optics::dispersion_axis_from_string("diagonal"),
                       doctest::Contains("'diagonal' (expected columns or rows)"),
                       hcsl::ValueError);
}

TEST_CASE("dove prism: rotating by theta turns stripes by 2 theta, twice is the identity") {
  for (double theta : {0.0, 10.0, 22.5, 45.0, 73.0, -30.0}) {
    Mat2 t = dove_image_transform(theta);
    Mat2 t0 = dove_image_transform(0.0);
    // T(theta) T(0) is a rotation by 2 theta.
    double c = t[0][0] * t0[0][0] + t[0][1] * t0[1][0];
    double s = t[1][0] * t0[0][0] + t[1][1] * t0[1][0];
    CHECK(std::atan2(s, c) ==
          doctest::Approx(std::remainder(2.0 * theta, 360.0) * std::numbers::pi / 180.0));
    // T(theta)^2 = I.
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        double v = t[i][0] * t[0][j] + t[i][1] * t[1][j];
        CHECK(v == doctest::Approx(i == j ? 1.0 : 0.0));
      }
    // det = -1: one inversion.
    CHECK(t[0][0] * t[1][1] - t[0][1] * t[1][0] == doctest::Approx(-1.0));
  }
  // A horizontal stripe (0 deg) after a 30-deg prism runs at 60 deg; back through: 0 again.
  CHECK(dove_rotated_direction_deg(0.0, 30.0) == doctest::Approx(60.0));
  CHECK(dove_rotated_direction_deg(dove_rotated_direction_deg(17.0, 30.0), 30.0) ==
        doctest::Approx(17.0));
}

TEST_CASE("dove prism: N-BK7 L/H = 4.228 at 587.6 nm, uncoated faces Ts = 0.82, Tp = 0.98") {
  DovePrism p;
  CHECK(dove_length_to_aperture(p, 587.6) == doctest::Approx(4.228).epsilon(2e-4));
  CHECK(dove_length_to_aperture(p, 450.0) == doctest::Approx(4.195).epsilon(1e-3));
  CHECK(dove_length_to_aperture(p, 750.0) == doctest::Approx(4.248).epsilon(1e-3));
  FresnelTransmission t = dove_transmission(p, 587.6);
  CHECK(t.s == doctest::Approx(0.82).epsilon(0.01));
  CHECK(t.p == doctest::Approx(0.98).epsilon(0.01));
  CHECK(t.s <= 1.0);
  CHECK(t.p <= 1.0);
  p.enabled = false;
  CHECK(dove_transmission(p, 587.6).unpolarized() == 1.0);
  CHECK(glass_by_name("N-BK7").index(587.6) == doctest::Approx(1.5168).epsilon(1e-4));
  CHECK_THROWS(glass_by_name("BK-7"));
}

TEST_CASE("achromat: AC254-100-A paraxial EFL 100.1 / BFL 97.1 mm and its chromatic focal shift") {
  DoubletPrescription rx;
  ParaxialFocus f = paraxial_focus(rx, 587.6);
  CHECK(f.efl_mm == doctest::Approx(100.1).epsilon(1e-3));
  // Thorlabs quotes 97.1 mm; the paraxial trace with Schott glass data gives 97.23 (0.13 %).
  CHECK(f.bfl_mm == doctest::Approx(97.1).epsilon(2e-3));
  Achromat a;
  a.focal_length_mm = f.efl_mm;  // the lens itself, unscaled
  a.focus_wavelength_nm = 587.6;
  const std::vector<std::pair<double, double>> shifts = {
      {400, 325}, {450, 27}, {486, -37}, {550, -33}, {656, 85}, {700, 147}, {750, 221}};
  for (auto [nm, um] : shifts) {
    CAPTURE(nm);
    CHECK(a.focal_shift_um(nm) == doctest::Approx(um).epsilon(0.05));
  }
  // A 10 mm beam at 400 nm: ~33 um blur on the DMD (about three columns).
  CHECK(a.blur_diameter_um(400.0, 10.0) == doctest::Approx(32.5).epsilon(0.05));
  // Scaled to f = 50 mm the shifts halve; "ideal" has none.
  Achromat half = a;
  half.focal_length_mm = 0.5 * f.efl_mm;
  CHECK(half.focal_shift_um(700.0) == doctest::Approx(0.5 * a.focal_shift_um(700.0)).epsilon(1e-9));
  half.chromatic_model = "ideal";
  CHECK(half.blur_diameter_um(400.0, 10.0) == 0.0);
}
