// LWIR emission and sensor noise against independent references.
#include <doctest/doctest.h>

#include <cmath>

#include "vehicles/background.hpp"
#include "vehicles/ir_camera.hpp"
#include "vehicles/samples.hpp"
#include "vehicles/sensor_noise.hpp"
#include "vehicles/thermal.hpp"

using namespace hcsl;
using namespace hcsl::vehicles;

namespace {

// Independent reference: the band radiance from the series for the fraction of black-body
// emission beyond x = hc / (lambda k T):
//   int_x^inf t^3 / (e^t - 1) dt = sum_n e^(-n x) (x^3/n + 3x^2/n^2 + 6x/n^3 + 6/n^4),
// times 2 k^4 T^4 / (h^3 c^2) (no wavelength quadrature at all).
double series_band_radiance(double t_k, double lo_um, double hi_um) {
  const double h = 6.62607015e-34, c = 299792458.0, k = 1.380649e-23;
  auto tail = [](double x) {
    double sum = 0.0;
    for (int n = 1; n < 400; ++n) {
      const double dn = n;
      sum += std::exp(-dn * x) * (x * x * x / dn + 3 * x * x / (dn * dn) + 6 * x / (dn * dn * dn) +
                                  6 / (dn * dn * dn * dn));
    }
    return sum;
  };
  const double x_lo = h * c / (lo_um * 1e-6 * k * t_k), x_hi = h * c / (hi_um * 1e-6 * k * t_k);
  return 2.0 * std::pow(k * t_k, 4) / (h * h * h * c * c) * (tail(x_hi) - tail(x_lo));
}

}  // namespace

TEST_CASE("vehicles: 8-14 um band radiance agrees with the series reference") {
  const double simpson = band_radiance_w_per_m2_sr(300.0, 8.0, 14.0);
  const double series = series_band_radiance(300.0, 8.0, 14.0);
  MESSAGE("L(8-14 um, 300 K) = " << simpson << " W/(m^2 sr); series reference " << series);
  CHECK(std::abs(simpson - series) / series < 1e-4);
  // 54.93 W/(m^2 sr): 37.6 % of sigma T^4 / pi = 146.2 W/(m^2 sr) (a midpoint rule with 20000
  // steps in Python gives 54.9335 too; "45-46" sometimes quoted is not the 8-14 um value).
  CHECK(simpson > 54.9);
  CHECK(simpson < 54.97);
  for (double t : {250.0, 320.0, 370.0})
    CHECK(std::abs(band_radiance_w_per_m2_sr(t, 8.0, 14.0) - series_band_radiance(t, 8.0, 14.0)) /
              series_band_radiance(t, 8.0, 14.0) <
          1e-4);
  // A 3-5 um band too (different regime of the integrand).
  CHECK(
      std::abs(band_radiance_w_per_m2_sr(300.0, 3.0, 5.0) - series_band_radiance(300.0, 3.0, 5.0)) /
          series_band_radiance(300.0, 3.0, 5.0) <
      1e-4);
}

TEST_CASE("vehicles: the band lookup table and its derivative match the exact integral") {
  const ThermalBand band(8.0, 14.0);
  double worst = 0.0;
  for (double t = 200.0; t <= 500.0; t += 0.737) {
    const double exact = series_band_radiance(t, 8.0, 14.0);
    worst = std::max(worst, std::abs(band.radiance(t) - exact) / exact);
  }
  MESSAGE("worst relative table error 200-500 K: " << worst);
  CHECK(worst < 1e-5);
  const double dt = 0.05;
  const double slope =
      (series_band_radiance(300.0 + dt, 8, 14) - series_band_radiance(300.0 - dt, 8, 14)) /
      (2 * dt);
  MESSAGE("dL/dT at 300 K = " << band.radiance_per_kelvin(300.0) << " W/(m^2 sr K)");
  CHECK(band.radiance_per_kelvin(300.0) == doctest::Approx(slope).epsilon(1e-5));
}

TEST_CASE("vehicles: emissivity 1 emits a black body and emissivity 0 only reflects the sky") {
  const ThermalBand band;
  const double sky = 250.0;
  CHECK(surface_radiance(band, {310.0, 1.0}, sky) == doctest::Approx(band.radiance(310.0)));
  CHECK(surface_radiance(band, {310.0, 0.0}, sky) == doctest::Approx(band.radiance(sky)));
  CHECK(surface_radiance(band, {400.0, 0.0}, sky) == doctest::Approx(band.radiance(sky)));
  CHECK(surface_radiance(band, {310.0, 0.0}, 0.0) == 0.0);
  // Grey mix in between; glass (0.85) at the ground temperature looks colder than the ground.
  CHECK(surface_radiance(band, {300.0, 0.85}, sky) < surface_radiance(band, {300.0, 0.95}, sky));
}

TEST_CASE("vehicles: a hotter part gives a brighter pixel") {
  TriangleMesh box;
  box.add_box({-1, -1, 0}, {1, 1, 1}, Part::Hood);
  const RayScene scene({box});
  const ThermalBand band;
  OrthoCamera cam;
  cam.width_px = cam.height_px = 16;
  cam.pixel_size_m = 0.05;
  double previous = 0.0;
  for (double t : {290.0, 300.0, 320.0, 340.0}) {
    ThermalSignature s = nominal_signature(VehicleClass::CompactSedan);
    s[Part::Hood].temperature_k = t;
    const Rendering r = render(
        cam, &scene, {part_radiances(band, s, 250.0)}, [](double, double) { return 0.0; }, 2);
    CHECK(r.radiance.at(8, 8) > previous);
    CHECK(r.radiance.at(8, 8) ==
          doctest::Approx(surface_radiance(band, s[Part::Hood], 250.0)).epsilon(1e-6));
    previous = r.radiance.at(8, 8);
  }
}

TEST_CASE("vehicles: the ground texture is seeded and bounded and textured") {
  GroundModel g;
  const GroundTexture a(g, 7), b(g, 7), c(g, 8);
  double lo = 1e9, hi = -1e9, diff = 0.0;
  GroundCache cache;
  for (int i = 0; i < 2000; ++i) {
    const double x = 0.37 * i - 100.0, y = 0.11 * i;
    CHECK(a.temperature_k(x, y) == b.temperature_k(x, y));
    CHECK(a.temperature_k(x, y, &cache) == a.temperature_k(x, y));  // the memo changes nothing
    CHECK(a.temperature_k(x + 0.01, y, &cache) == a.temperature_k(x + 0.01, y));
    lo = std::min(lo, a.temperature_k(x, y));
    hi = std::max(hi, a.temperature_k(x, y));
    diff += std::abs(a.temperature_k(x, y) - c.temperature_k(x, y));
  }
  CHECK(lo >= g.temperature_k - g.amplitude_k);
  CHECK(hi <= g.temperature_k + g.amplitude_k);
  CHECK(hi - lo > 1.0);
  CHECK(diff > 100.0);
}

TEST_CASE(
    "vehicles: zero noise gives deterministic images and the noise matches the NETD and the SNR") {
  DatasetOptions o;
  o.counts = {8, 8, 8};
  o.netd_mk = 0.0;
  const DatasetOptions clean_opts = resolve(o);
  validate(clean_opts);
  const SampleRenderer clean(clean_opts);
  const Sample a = clean.chip(0, 3), b = clean.chip(0, 3);
  CHECK(a.value.data == b.value.data);
  CHECK(a.value.data == a.clean.data);  // nothing clamped, no noise
  // Outside the vehicle a background-subtracted chip is exactly the zero level.
  CHECK(a.value.at(0, 0) == doctest::Approx(clean.value_zero()));

  o.netd_mk = 80.0;
  const SampleRenderer noisy(resolve(o));
  double sum2 = 0.0;
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    const Sample s = noisy.chip(1, i);
    CHECK(s.clean.data == clean.chip(1, i).clean.data);  // the noise does not change the scene
    for (std::size_t k = 0; k < s.value.data.size(); ++k) {
      const double d =
          (static_cast<double>(s.value.data[k]) - s.clean.data[k]) * noisy.value_scale();
      sum2 += d * d;
      ++n;
    }
  }
  const double sigma = std::sqrt(sum2 / n);
  const double expected = 0.080 * noisy.band().radiance_per_kelvin(300.0);
  MESSAGE("NETD 80 mK: noise sigma " << sigma << " W/(m^2 sr), expected " << expected);
  CHECK(sigma == doctest::Approx(expected).epsilon(0.03));
  CHECK(noisy.netd_sigma() == doctest::Approx(expected));

  o.snr_db = 10.0;
  const SampleRenderer snr(resolve(o));
  for (int c = 0; c < 3; ++c) {
    const Sample s = snr.chip(c, 2);
    const double measured = measured_snr_db(s.clean, s.value);
    MESSAGE("SNR 10 dB requested, class " << c << ": measured " << measured << " dB");
    CHECK(measured == doctest::Approx(10.0).epsilon(0.03));
  }
}

TEST_CASE("vehicles: Gaussian noise has the requested sigma and SNR on a large image") {
  Image img(256, 256, 0.0f);
  for (int r = 0; r < 256; ++r)
    for (int c = 0; c < 256; ++c)
      img.at(r, c) = 0.2f + 0.5f * static_cast<float>((r * c) % 17) / 17.0f;
  for (double snr_db : {0.0, 10.0, 20.0}) {
    Image noisy = img;
    add_gaussian_noise(noisy, snr_noise_sigma(img, snr_db), 42);
    CAPTURE(snr_db);
    CHECK(std::abs(measured_snr_db(img, noisy) - snr_db) < 0.06);  // 65536 samples: ~0.024 dB sd
  }
  Image zero(256, 256, 0.0f);
  add_gaussian_noise(zero, 0.5, 1);
  double s2 = 0.0, s1 = 0.0;
  for (float v : zero.data) {
    s1 += v;
    s2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(zero.data.size());
  CHECK(std::sqrt(s2 / n - (s1 / n) * (s1 / n)) == doctest::Approx(0.5).epsilon(0.01));
  CHECK(std::abs(s1 / n) < 0.01);
  // The fixed pattern is a function of its seed only.
  CHECK(fixed_pattern(8, 8, 1.0, 3).data == fixed_pattern(8, 8, 1.0, 3).data);
  CHECK(fixed_pattern(8, 8, 1.0, 3).data != fixed_pattern(8, 8, 1.0, 4).data);
}
