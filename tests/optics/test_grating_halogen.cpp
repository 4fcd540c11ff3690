// Grating equation, dispersion and efficiency against the closed forms and the published
// efficiency table of the grating; Planck and the halogen lamp against Wien's displacement law,
// the Stefan-Boltzmann law and the sheet's relative photon fluxes at 3000 K.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "optics/grating.hpp"
#include "optics/halogen.hpp"
#include "optics/planck.hpp"

using namespace hcsl::optics;

namespace {
double deg(double rad) {
  return rad * 180.0 / std::numbers::pi;
}
}  // namespace

TEST_CASE("grating: 300/mm, 550 nm, normal incidence diffracts to 9.50 deg, 0.30 mrad/nm") {
  Grating g;
  Diffraction d = diffract(g, 550.0, 1);
  CHECK_FALSE(d.evanescent);
  CHECK(deg(d.angle_rad) == doctest::Approx(9.497).epsilon(1e-4));
  CHECK(angular_dispersion_rad_per_nm(g, 550.0, 1) * 1e3 == doctest::Approx(0.304).epsilon(0.01));
  // The grating equation holds for an oblique incidence too: m l = d (sin a + sin b).
  g.incidence_deg = 10.0;
  d = diffract(g, 600.0, 1);
  CHECK(g.period_nm() * (std::sin(10.0 * std::numbers::pi / 180.0) + std::sin(d.angle_rad)) ==
        doctest::Approx(600.0).epsilon(1e-12));
}

TEST_CASE("grating: linear dispersion matches the optics-facts table to 1 %") {
  struct Row {
    double grooves, f_mm, nm_per_mm;
  };
  const std::vector<Row> table = {{300, 50, 65.8},  {300, 75, 43.8},  {300, 100, 32.9},
                                  {300, 150, 21.9}, {600, 50, 31.5},  {600, 75, 21.0},
                                  {600, 100, 15.7}, {600, 150, 10.5}, {1200, 50, 12.5}};
  for (const auto& row : table) {
    Grating g;
    g.grooves_per_mm = row.grooves;
    CAPTURE(row.grooves);
    CAPTURE(row.f_mm);
    CHECK(linear_dispersion_nm_per_mm(g, 550.0, 1, row.f_mm) ==
          doctest::Approx(row.nm_per_mm).epsilon(0.01));
  }
  // 1200/mm sends 750 nm to 64 deg.
  Grating g;
  g.grooves_per_mm = 1200;
  CHECK(deg(diffract(g, 750.0, 1).angle_rad) == doctest::Approx(64.2).epsilon(0.005));
}

TEST_CASE(
    "grating: the 400-750 nm band spans 5.3 / 8.0 / 10.7 / 16.0 mm at f = 50 / 75 / 100 / 150") {
  Grating g;
  const double b400 = diffract(g, 400.0, 1).angle_rad, b750 = diffract(g, 750.0, 1).angle_rad;
  const double centre = 0.5 * (b400 + b750);
  const std::vector<std::pair<double, double>> spans = {
      {50, 5.3}, {75, 8.0}, {100, 10.7}, {150, 16.0}};
  for (auto [f, mm] : spans) {
    double span = f * (std::tan(b750 - centre) - std::tan(b400 - centre));
    CHECK(span == doctest::Approx(mm).epsilon(0.01));
  }
}

TEST_CASE("grating: evanescent orders are reported as such, never NaN") {
  Grating g;
  g.grooves_per_mm = 1200;
  Diffraction d = diffract(g, 900.0, 1);  // 1.08 > 1
  CHECK(d.evanescent);
  CHECK(d.angle_rad == 0.0);
  CHECK(efficiency(g, 900.0, 1) == 0.0);
  CHECK(angular_dispersion_rad_per_nm(g, 900.0, 1) == 0.0);
  CHECK(std::isinf(linear_dispersion_nm_per_mm(g, 900.0, 1, 100.0)));
  CHECK(diffract(g, 450.0, 2).evanescent);  // 2 x 450 / 833 = 1.08
  CHECK_FALSE(diffract(g, 400.0, 2).evanescent);
}

TEST_CASE(
    "grating: scalar blaze efficiency 0.70 / 1.00 / 0.75 at 400 / 550 / 750 nm (blaze 530 nm)") {
  Grating g;
  g.blaze_wavelength_nm = 530.0;
  CHECK(efficiency(g, 400.0, 1) == doctest::Approx(0.70).epsilon(0.01));
  CHECK(efficiency(g, 530.0, 1) == doctest::Approx(1.0));
  CHECK(efficiency(g, 550.0, 1) == doctest::Approx(0.995).epsilon(0.01));
  CHECK(efficiency(g, 750.0, 1) == doctest::Approx(0.75).epsilon(0.01));
  // The second order peaks at half the blaze wavelength; no order exceeds 1.
  CHECK(efficiency(g, 265.0, 2) == doctest::Approx(1.0));
  for (double nm = 300; nm <= 900; nm += 7)
    for (int m : {0, 1, 2, 3}) CHECK(efficiency(g, nm, m) <= 1.0);
  // A measured table replaces the model for the first order.
  g.measured_first_order_efficiency = make_spectrum({400, 800}, {0.5, 0.7}, "test");
  CHECK(efficiency(g, 600.0, 1) == doctest::Approx(0.6));
}

TEST_CASE("planck: Wien's displacement law and the Stefan-Boltzmann total") {
  for (double t : {2800.0, 3000.0, 5800.0}) {
    double best_nm = 0.0, best = 0.0;
    for (double nm = 200.0; nm <= 2000.0; nm += 0.01) {
      double v = planck_radiance_w_per_m2_sr_nm(nm, t);
      if (v > best) best = v, best_nm = nm;
    }
    CAPTURE(t);
    CHECK(best_nm == doctest::Approx(kWienDisplacementMK / t * 1e9).epsilon(2e-5));
    // pi * integral of L over wavelength = sigma T^4 (the tail beyond 200 um is < 1e-6 here).
    double sum = 0.0, step = 0.05;
    for (double nm = 20.0; nm < 200000.0; nm += step)
      sum += planck_radiance_w_per_m2_sr_nm(nm + 0.5 * step, t) * step;
    CHECK(std::numbers::pi * sum ==
          doctest::Approx(kStefanBoltzmann * std::pow(t, 4)).epsilon(1e-4));
  }
  CHECK(planck_radiance_w_per_m2_sr_nm(500.0, 0.0) == 0.0);
  CHECK(planck_radiance_w_per_m2_sr_nm(10.0, 300.0) == 0.0);  // underflows to 0, not NaN
  CHECK(std::isfinite(planck_radiance_w_per_m2_sr_nm(1e7, 5000.0)));
}

TEST_CASE("halogen: photon flux relative to 550 nm at 3000 K within 5 % of 0.14 / 0.33 / 2.75") {
  HalogenSource lamp;
  lamp.filament_temperature_k = 3000.0;
  auto photons = [&](double nm) {
    return halogen_radiance_w_per_m2_sr_nm(lamp, nm) * nm;  // proportional to photon radiance
  };
  CHECK(photons(400.0) / photons(550.0) == doctest::Approx(0.14).epsilon(0.05));
  CHECK(photons(450.0) / photons(550.0) == doctest::Approx(0.33).epsilon(0.05));
  CHECK(photons(750.0) / photons(550.0) == doctest::Approx(2.75).epsilon(0.05));
}

TEST_CASE("halogen: de Vos emissivity, recycling and envelope stay physical") {
  // de Vos' table: 0.32725 at 1275.5 nm, 0.22405 at 2600 nm (2800 K) for the bare filament.
  CHECK(tungsten_emissivity_de_vos(1275.5, 2000.0) == doctest::Approx(0.32725).epsilon(1e-4));
  CHECK(tungsten_emissivity_de_vos(2600.0, 2800.0) == doctest::Approx(0.22405).epsilon(1e-4));
  CHECK(tungsten_emissivity_de_vos(300.0, 3000.0) == 0.0);  // outside the model: no light assumed
  HalogenSource lamp;
  for (double nm = 340.0; nm <= 2600.0; nm += 5.0) {
    const double eps = tungsten_emissivity_de_vos(nm, lamp.filament_temperature_k);
    CHECK(eps > 0.1);
    CHECK(eps < 0.6);
    CHECK(quartz_envelope_transmission(nm) <= 1.0);
    // Never brighter than a blackbody at the filament temperature.
    CHECK(halogen_radiance_w_per_m2_sr_nm(lamp, nm) <=
          planck_radiance_w_per_m2_sr_nm(nm, lamp.filament_temperature_k));
  }
  CHECK(quartz_envelope_transmission(400.0) == doctest::Approx(0.9806).epsilon(4e-3));
  lamp.fiber_transmission = make_spectrum({300.0, 1000.0}, {0.5, 0.5}, "fiber");
  HalogenSource bare;
  CHECK(halogen_radiance_w_per_m2_sr_nm(lamp, 600.0) ==
        doctest::Approx(0.5 * halogen_radiance_w_per_m2_sr_nm(bare, 600.0)));
}
