// Sensor noise of the LWIR camera: temporal Gaussian noise given either as a noise-equivalent
// temperature difference (NETD: sigma_L = NETD * dL/dT at a reference temperature) or as an SNR
// in dB in the thesis' (Matlab awgn 'measured') sense: sigma^2 = mean(x^2) / 10^(SNR/10); and an
// optional fixed-pattern offset per pixel that is the same for every frame of a sensor.
#pragma once

#include <cstdint>

#include "core/image.hpp"

namespace hcsl::vehicles {

// Adds N(0, sigma^2) to every pixel, from one seeded stream (row-major order).
void add_gaussian_noise(Image& image, double sigma, std::uint64_t seed);
// The noise sigma that gives `snr_db` for this clean image: sqrt(mean(x^2) / 10^(snr_db / 10)).
double snr_noise_sigma(const Image& clean, double snr_db);
// 10 log10(mean(clean^2) / mean((noisy - clean)^2)).
double measured_snr_db(const Image& clean, const Image& noisy);
// A fixed-pattern offset image: N(0, sigma^2) per pixel from `seed`.
Image fixed_pattern(int width_px, int height_px, double sigma, std::uint64_t seed);

}  // namespace hcsl::vehicles
