// Tests of the camera's EMVA 1288 linear sensor model (optics/camera.hpp): the sample mean and
// variance of flat frames against the model's formulas, the photon transfer curve, quantisation,
// saturation and full-well clipping, the ideal noise-free camera, thread-count independence of
// the noise, and parse_camera.
//
// Tolerances are sampling statistics: for n pixels the standard error of a mean is
// sqrt(var / n) and that of a variance is about var * sqrt(2 / (n - 1)) (near-Gaussian data);
// checks allow 5 standard errors. Every random stream is seeded, so the results are fixed.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "optics/camera.hpp"

using hcsl::Image;
using hcsl::optics::CameraModel;
using hcsl::optics::expose;
using hcsl::optics::parse_camera;

namespace {

constexpr int kSide = 256;  // flat frames of 256 x 256 = 65536 pixels
constexpr double kSigmas = 5.0;

struct Moments {
  double mean = 0.0;
  double variance = 0.0;  // unbiased sample variance
  std::size_t n = 0;
};

Moments moments(const Image& image) {
  Moments m;
  m.n = image.data.size();
  double sum = 0.0;
  for (float v : image.data) sum += v;
  m.mean = sum / static_cast<double>(m.n);
  double ss = 0.0;
  for (float v : image.data) {
    double d = v - m.mean;
    ss += d * d;
  }
  m.variance = ss / static_cast<double>(m.n - 1);
  return m;
}

double variance_standard_error(double variance, std::size_t n) {
  return variance * std::sqrt(2.0 / static_cast<double>(n - 1));
}

// A camera whose noise is many DN (so the 1/12 DN^2 quantisation term is exact to far better
// than the sampling error) and whose full well and ADC range lie far above the levels used.
CameraModel noisy_camera() {
  CameraModel c;
  c.noise = true;
  c.bits = 16;
  c.gain_dn_per_electron = 0.75;  // K
  c.full_well_electrons = 1e6;
  c.dark_offset_dn = 100.0;
  c.read_noise_electrons = 12.0;  // 9 DN
  c.dark_current_electrons_per_s = 50.0;
  return c;
}

// EMVA 1288 linear model.
double model_mean_dn(const CameraModel& c, double mu_e, double exposure) {
  return c.dark_offset_dn + c.gain_dn_per_electron * (mu_e + c.dark_electrons(exposure));
}
double model_variance_dn2(const CameraModel& c, double mu_e, double exposure) {
  const double k = c.gain_dn_per_electron;
  const double sigma_d = c.read_noise_electrons;
  return k * k * (sigma_d * sigma_d + c.dark_electrons(exposure)) + 1.0 / 12.0 + k * k * mu_e;
}

bool bit_identical(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height && a.data.size() == b.data.size() &&
         std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0;
}

// A frame with a spread of means (including zero) so every branch of the sampler is used.
Image varied_scene(int width, int height) {
  Image scene(width, height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      scene.at(r, c) = static_cast<float>(((r * 37 + c * 11) % 101) * 50);
  return scene;
}

}  // namespace

TEST_CASE("camera: saturation_dn is 2^bits - 1") {
  CameraModel c;
  c.bits = 12;
  CHECK(c.saturation_dn() == 4095.0);
  c.bits = 16;
  CHECK(c.saturation_dn() == 65535.0);
  c.bits = 1;
  CHECK(c.saturation_dn() == 1.0);
  CHECK(c.dark_electrons(0.02) == doctest::Approx(c.dark_current_electrons_per_s * 0.02));
}

TEST_CASE("camera: flat frame mean and variance follow the EMVA 1288 linear model") {
  const CameraModel c = noisy_camera();
  const double exposure = 0.01;  // mu_d = 0.5 e-
  std::uint64_t frame = 0;
  for (double mu_e : {100.0, 2000.0, 20000.0}) {
    CAPTURE(mu_e);
    Image scene(kSide, kSide, static_cast<float>(mu_e));
    Image dn = expose(c, scene, exposure, 1234, frame++);
    Moments m = moments(dn);
    const double mean = model_mean_dn(c, mu_e, exposure);
    const double var = model_variance_dn2(c, mu_e, exposure);
    const double mean_se = std::sqrt(var / static_cast<double>(m.n));
    const double var_se = variance_standard_error(var, m.n);
    CAPTURE(m.mean);
    CAPTURE(mean);
    CAPTURE(m.variance);
    CAPTURE(var);
    CHECK(std::fabs(m.mean - mean) < kSigmas * mean_se);
    CHECK(std::fabs(m.variance - var) < kSigmas * var_se);
  }
}

TEST_CASE("camera: dark frame (no light) has mean offset + K mu_d and variance of the dark noise") {
  CameraModel c = noisy_camera();
  c.dark_current_electrons_per_s = 2000.0;
  const double exposure = 0.05;  // mu_d = 100 e-
  Image scene(kSide, kSide, 0.0f);
  Image dn = expose(c, scene, exposure, 99, 0);
  Moments m = moments(dn);
  const double mean = model_mean_dn(c, 0.0, exposure);
  const double var = model_variance_dn2(c, 0.0, exposure);
  CHECK(mean == doctest::Approx(100.0 + 0.75 * 100.0));
  CHECK(std::fabs(m.mean - mean) < kSigmas * std::sqrt(var / static_cast<double>(m.n)));
  CHECK(std::fabs(m.variance - var) < kSigmas * variance_standard_error(var, m.n));

  // The same call again is bit-identical (seeded streams).
  Image dn2 = expose(c, scene, exposure, 99, 0);
  CHECK(bit_identical(dn, dn2));
}

TEST_CASE("camera: photon transfer curve is linear with slope K") {
  // var_y = K (mu_y - mu_y.dark_offset) + K^2 sigma_d^2 + 1/12: slope K, intercept
  // K^2 sigma_d^2 + 1/12 (the dark-current terms cancel).
  const CameraModel c = noisy_camera();
  const double k = c.gain_dn_per_electron;
  const double exposure = 0.01;
  const std::vector<double> levels = {100.0, 1000.0, 4000.0, 10000.0, 20000.0};
  std::vector<double> x, y, y_se;
  std::uint64_t frame = 100;
  for (double mu_e : levels) {
    Image scene(kSide, kSide, static_cast<float>(mu_e));
    Moments m = moments(expose(c, scene, exposure, 4321, frame++));
    x.push_back(m.mean - c.dark_offset_dn);
    y.push_back(m.variance);
    y_se.push_back(variance_standard_error(model_variance_dn2(c, mu_e, exposure), m.n));
  }
  // Ordinary least squares y = a + b x; the x errors (~0.5 DN) are negligible against the
  // 15000 DN lever arm.
  const auto n = static_cast<double>(x.size());
  double x_bar = 0.0, y_bar = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    x_bar += x[i] / n;
    y_bar += y[i] / n;
  }
  double sxx = 0.0, sxy = 0.0, slope_var_num = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - x_bar) * (x[i] - x_bar);
    sxy += (x[i] - x_bar) * (y[i] - y_bar);
    slope_var_num += (x[i] - x_bar) * (x[i] - x_bar) * y_se[i] * y_se[i];
  }
  const double slope = sxy / sxx;
  const double slope_se = std::sqrt(slope_var_num) / sxx;
  const double intercept = y_bar - slope * x_bar;
  double intercept_var = 0.0;  // a = sum w_i y_i, w_i = 1/n - x_bar (x_i - x_bar) / sxx
  for (std::size_t i = 0; i < x.size(); ++i) {
    double w = 1.0 / n - x_bar * (x[i] - x_bar) / sxx;
    intercept_var += w * w * y_se[i] * y_se[i];
  }
  const double expected_intercept =
      k * k * c.read_noise_electrons * c.read_noise_electrons + 1.0 / 12.0;
  CAPTURE(slope);
  CAPTURE(slope_se);
  CAPTURE(intercept);
  CAPTURE(std::sqrt(intercept_var));
  CHECK(std::fabs(slope - k) < kSigmas * slope_se);
  CHECK(slope_se < 0.01);  // the test is sharp enough to tell K = 0.75 from 1 or K^2
  CHECK(std::fabs(intercept - expected_intercept) < kSigmas * std::sqrt(intercept_var));

  // Residuals from the fitted line stay within their sampling error at every level (linearity).
  // residual_i = sum_j (delta_ij - h_ij) y_j with the hat matrix
  // h_ij = 1/n + (x_i - x_bar)(x_j - x_bar) / sxx.
  for (std::size_t i = 0; i < x.size(); ++i) {
    double residual_var = 0.0;
    for (std::size_t j = 0; j < x.size(); ++j) {
      double h = 1.0 / n + (x[i] - x_bar) * (x[j] - x_bar) / sxx;
      double w = (i == j ? 1.0 : 0.0) - h;
      residual_var += w * w * y_se[j] * y_se[j];
    }
    CAPTURE(i);
    CHECK(std::fabs(y[i] - (intercept + slope * x[i])) < kSigmas * std::sqrt(residual_var));
  }
  // And the measured variances lie on the model's own line K x + K^2 sigma_d^2 + 1/12.
  for (std::size_t i = 0; i < x.size(); ++i) {
    CAPTURE(i);
    CHECK(std::fabs(y[i] - (expected_intercept + k * x[i])) < kSigmas * y_se[i]);
  }
}

TEST_CASE("camera: output values are integer DN") {
  const CameraModel c = noisy_camera();
  Image dn = expose(c, varied_scene(128, 64), 0.01, 7, 3);
  bool all_integer = true;
  for (float v : dn.data) all_integer = all_integer && std::floor(v) == v;
  CHECK(all_integer);
}

TEST_CASE(
    "camera: with no read noise, no dark current and no signal the frame is the rounded offset") {
  CameraModel c;
  c.noise = true;
  c.read_noise_electrons = 0.0;
  c.dark_current_electrons_per_s = 0.0;
  c.gain_dn_per_electron =
      0.1;  // one stray electron moves the value by 0.1 DN: still rounds the same
  for (double offset : {16.3, 16.7, 0.2, 250.0}) {
    CAPTURE(offset);
    c.dark_offset_dn = offset;
    const float expected = static_cast<float>(std::nearbyint(offset));
    for (float signal : {0.0f, 1e-12f, -5.0f}) {  // negative means are treated as zero
      CAPTURE(signal);
      Image dn = expose(c, Image(kSide, 16, signal), 0.01, 5, 1);
      bool all_equal = true;
      for (float v : dn.data) all_equal = all_equal && v == expected;
      CHECK(all_equal);
    }
  }
}

TEST_CASE("camera: a huge mean saturates at exactly 2^bits - 1") {
  CameraModel c;
  c.noise = true;
  c.bits = 12;
  c.gain_dn_per_electron = 1.0;
  c.full_well_electrons = 1e5;  // K x full well = 1e5 DN, far beyond the 4095 DN ADC range
  // Poisson and Normal branches of the sampler, and an overflowed (infinite) mean.
  for (float mu : {1e6f, 1e9f, 1e20f, std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::infinity()}) {
    CAPTURE(mu);
    Image dn = expose(c, Image(64, 64, mu), 0.01, 11, 0);
    bool all_saturated = true;
    for (float v : dn.data) all_saturated = all_saturated && v == 4095.0f;
    CHECK(all_saturated);
  }
}

TEST_CASE("camera: values stay within [0, 2^bits - 1] for any input") {
  CameraModel c;
  c.noise = true;
  c.bits = 10;
  c.gain_dn_per_electron = 1.0;
  c.dark_offset_dn = 0.0;
  c.read_noise_electrons = 50.0;  // half the dark pixels would go negative without clipping
  c.full_well_electrons = 1e5;
  Image scene(200, 100);
  for (int r = 0; r < scene.height; ++r)
    for (int col = 0; col < scene.width; ++col)
      scene.at(r, col) = r < 50 ? 0.0f : std::pow(10.0f, static_cast<float>(col % 12) - 2.0f);
  Image dn = expose(c, scene, 0.01, 21, 2);
  float lo = dn.data[0], hi = dn.data[0];
  std::size_t zeros = 0, saturated = 0;
  for (float v : dn.data) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    zeros += v == 0.0f;
    saturated += v == 1023.0f;
  }
  CHECK(lo == 0.0f);
  CHECK(hi == 1023.0f);
  CHECK(zeros > 3000);      // of the 10000 dark pixels, about half are clipped at 0
  CHECK(saturated > 4000);  // the 5000 pixels of means >= 1e4 e- saturate
}

TEST_CASE("camera: the full well clips electrons before the ADC") {
  CameraModel c;
  c.noise = true;
  c.bits = 16;
  c.gain_dn_per_electron = 0.5;
  c.full_well_electrons = 30000.0;
  c.dark_offset_dn = 16.0;
  c.read_noise_electrons = 12.0;  // 6 DN after the clip
  const double k = c.gain_dn_per_electron;
  const double mean = c.dark_offset_dn + k * c.full_well_electrons;  // 15016 DN
  const double var = k * k * c.read_noise_electrons * c.read_noise_electrons + 1.0 / 12.0;
  std::uint64_t frame = 0;
  for (float mu : {31000.0f, 1e6f, 1e8f}) {  // just above, well above, Normal branch
    CAPTURE(mu);
    Image dn = expose(c, Image(kSide, kSide, mu), 0.01, 77, frame++);
    Moments m = moments(dn);
    CHECK(std::fabs(m.mean - mean) < kSigmas * std::sqrt(var / static_cast<double>(m.n)));
    CHECK(std::fabs(m.variance - var) < kSigmas * variance_standard_error(var, m.n));
    float hi = 0.0f;
    for (float v : dn.data) hi = std::max(hi, v);
    CHECK(hi < mean + 10.0 * std::sqrt(var));  // no shot noise beyond the full well
    CHECK(hi < c.saturation_dn());
  }
}

TEST_CASE(
    "camera: with noise off the camera is ideal: y = K mu_e, no offset, rounding or clipping") {
  CameraModel c;
  c.noise = false;
  c.bits = 8;
  c.gain_dn_per_electron = 0.37;
  c.dark_offset_dn = 16.0;
  c.dark_current_electrons_per_s = 1e6;
  c.full_well_electrons = 100.0;
  Image scene(7, 5);
  for (int r = 0; r < scene.height; ++r)
    for (int col = 0; col < scene.width; ++col)
      scene.at(r, col) = static_cast<float>(r * 1234.5 + col * 0.125);
  scene.at(0, 0) = 0.0f;
  scene.at(4, 6) = 1e9f;  // far beyond full well and 2^8 - 1
  Image dn = expose(c, scene, 0.01, 1, 0);
  REQUIRE(dn.width == scene.width);
  REQUIRE(dn.height == scene.height);
  for (std::size_t i = 0; i < dn.data.size(); ++i) {
    CAPTURE(i);
    CHECK(dn.data[i] == static_cast<float>(0.37 * static_cast<double>(scene.data[i])));
  }
  CHECK(dn.at(0, 0) == 0.0f);
  CHECK(dn.at(4, 6) == static_cast<float>(0.37e9));

  // Linear: scaling the input by 2 scales the output by 2, exactly; the seed is irrelevant.
  Image doubled = scene;
  for (float& v : doubled.data) v *= 2.0f;
  Image dn2 = expose(c, doubled, 0.01, 999, 5);
  for (std::size_t i = 0; i < dn.data.size(); ++i) {
    CAPTURE(i);
    CHECK(dn2.data[i] == 2.0f * dn.data[i]);
  }
}

TEST_CASE("camera: noise is reproducible and independent of the TBB thread count") {
  const CameraModel c = noisy_camera();
  const Image scene = varied_scene(96, 200);
  Image one_thread, two_threads, again;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one_thread = expose(c, scene, 0.01, 42, 7);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two_threads = expose(c, scene, 0.01, 42, 7);
    again = expose(c, scene, 0.01, 42, 7);
  }
  CHECK(bit_identical(one_thread, two_threads));
  CHECK(bit_identical(two_threads, again));

  Image other_frame = expose(c, scene, 0.01, 42, 8);
  Image other_seed = expose(c, scene, 0.01, 43, 7);
  CHECK_FALSE(bit_identical(one_thread, other_frame));
  CHECK_FALSE(bit_identical(one_thread, other_seed));
  // Not just a few pixels: independent streams differ almost everywhere.
  std::size_t same = 0;
  for (std::size_t i = 0; i < one_thread.data.size(); ++i)
    same += one_thread.data[i] == other_frame.data[i];
  CHECK(same < one_thread.data.size() / 4);
  // Rows get distinct streams: two rows of equal means are not copies of each other.
  Image flat(64, 2, 5000.0f);
  Image flat_dn = expose(c, flat, 0.01, 42, 7);
  bool rows_equal = true;
  for (int col = 0; col < flat.width; ++col)
    rows_equal = rows_equal && flat_dn.at(0, col) == flat_dn.at(1, col);
  CHECK_FALSE(rows_equal);
}

TEST_CASE("camera: parse_camera gives the defaults when keys are absent") {
  auto root = hcsl::ConfigNode::parse("{}", "camera.json");
  CameraModel c = parse_camera(root);
  const CameraModel d;
  CHECK(c.binning == d.binning);
  CHECK(c.noise == d.noise);
  CHECK(c.bits == d.bits);
  CHECK(c.quantum_efficiency == d.quantum_efficiency);
  CHECK(c.gain_dn_per_electron == d.gain_dn_per_electron);
  CHECK(c.full_well_electrons == d.full_well_electrons);
  CHECK(c.dark_offset_dn == d.dark_offset_dn);
  CHECK(c.read_noise_electrons == d.read_noise_electrons);
  CHECK(c.dark_current_electrons_per_s == d.dark_current_electrons_per_s);
  CHECK(c.collection_solid_angle_sr == d.collection_solid_angle_sr);
  CHECK_NOTHROW(root.reject_unknown_keys());
}

TEST_CASE("camera: parse_camera reads every key") {
  auto root = hcsl::ConfigNode::parse(R"({
    "binning": 4, "noise": false, "bits": 14, "quantum_efficiency": 0.8,
    "gain_dn_per_electron": 0.25, "full_well_electrons": 50000, "dark_offset_dn": 64,
    "read_noise_electrons": 3.5, "dark_current_electrons_per_s": 10,
    "collection_solid_angle_sr": 0.002
  })",
                                      "camera.json");
  CameraModel c = parse_camera(root);
  CHECK(c.binning == 4);
  CHECK(c.noise == false);
  CHECK(c.bits == 14);
  CHECK(c.quantum_efficiency == 0.8);
  CHECK(c.gain_dn_per_electron == 0.25);
  CHECK(c.full_well_electrons == 50000.0);
  CHECK(c.dark_offset_dn == 64.0);
  CHECK(c.read_noise_electrons == 3.5);
  CHECK(c.dark_current_electrons_per_s == 10.0);
  CHECK(c.collection_solid_angle_sr == 0.002);
  CHECK_NOTHROW(root.reject_unknown_keys());
}

TEST_CASE("camera: parse_camera rejects out-of-range values naming the key") {
  const std::vector<std::string> bad = {
      R"({"binning": 0})",
      R"({"binning": 65})",
      R"({"bits": 0})",
      R"({"bits": 25})",
      R"({"quantum_efficiency": 1.5})",
      R"({"quantum_efficiency": -0.1})",
      R"({"gain_dn_per_electron": 0})",
      R"({"full_well_electrons": 0.5})",
      R"({"dark_offset_dn": -1})",
      R"({"read_noise_electrons": -2})",
      R"({"dark_current_electrons_per_s": -1})",
      R"({"collection_solid_angle_sr": 13})",
  };
  for (const auto& text : bad) {
    CAPTURE(text);
    const std::string key = text.substr(2, text.find('"', 2) - 2);
    auto root = hcsl::ConfigNode::parse(text, "cam.json");
    bool threw = false;
    try {
      parse_camera(root);
    } catch (const hcsl::ConfigError& e) {
      threw = true;
      const std::string what = e.what();
      CAPTURE(what);
      CHECK(e.key_path() == key);
      CHECK(e.file() == "cam.json");
      CHECK(e.line() == 1);
      CHECK(what.find(key) != std::string::npos);
      CHECK(what.find("cam.json:1:") == 0);
    }
    CHECK(threw);
  }
  // A wrong type is a ConfigError too.
  auto root = hcsl::ConfigNode::parse(R"({"noise": "yes"})", "cam.json");
  CHECK_THROWS_AS(parse_camera(root), hcsl::ConfigError);
}
