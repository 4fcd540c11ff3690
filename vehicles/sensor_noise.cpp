#include "vehicles/sensor_noise.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/random.hpp"

namespace hcsl::vehicles {

void add_gaussian_noise(Image& image, double sigma, std::uint64_t seed) {
  if (!(sigma > 0.0)) return;
  Rng rng(seed);
  for (float& v : image.data) v = static_cast<float>(v + sigma * rng.normal());
}

double snr_noise_sigma(const Image& clean, double snr_db) {
  if (clean.data.empty()) throw ValueError("cannot set an SNR for an empty image");
  double power = 0.0;
  for (float v : clean.data) power += static_cast<double>(v) * v;
  power /= static_cast<double>(clean.data.size());
  return std::sqrt(power / std::pow(10.0, snr_db / 10.0));
}

double measured_snr_db(const Image& clean, const Image& noisy) {
  if (clean.data.size() != noisy.data.size() || clean.data.empty())
    throw ValueError("measured_snr_db needs two images of the same, non-zero size");
  double signal = 0.0, noise = 0.0;
  for (std::size_t i = 0; i < clean.data.size(); ++i) {
    signal += static_cast<double>(clean.data[i]) * clean.data[i];
    const double d = static_cast<double>(noisy.data[i]) - clean.data[i];
    noise += d * d;
  }
  return 10.0 * std::log10(signal / noise);
}

Image fixed_pattern(int width_px, int height_px, double sigma, std::uint64_t seed) {
  Image image(width_px, height_px, 0.0f);
  add_gaussian_noise(image, sigma, seed);
  return image;
}

}  // namespace hcsl::vehicles
