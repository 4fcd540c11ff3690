// The detector of a compressive measurement: a single photodiode (or the feature a classifier
// reads) behind an ADC. Two noise models, both seeded by the caller's Rng stream:
//   physical (EMVA 1288 linear model, release 4.0):
//     mu_e = eta mu_p                                  (mean photo-electrons of one reading)
//     n ~ Poisson(mu_e) (Normal above 1e7 electrons), clipped to the full well (0: none),
//     n += Normal(0, sigma_d)                          (read noise, electrons)
//     y = round(mu_y.dark + K n), clipped to [0, 2^bits - 1]   (bits = 0: no rounding, no clip)
//     var_y = K^2 sigma_d^2 + K^2 mu_e + q^2/12,  q = 1 DN when bits > 0
//   snr (the thesis' "Gaussian noise added in the fashion of SNR", Matlab awgn(s, snr,
//   'measured')): y = K eta mu_p + sigma N(0, 1) per reading, sigma^2 = mean(s^2) / 10^(SNR/10)
//   with s = K eta mu_p the ideal readings of one sample (SNR in dB).
// With noise off the detector is ideal and linear: y = K eta mu_p exactly (no offset, rounding or
// clipping), as optics/camera.hpp's camera. Readings are in DN; photons in, per reading.
#pragma once

#include <cstddef>
#include <string>

#include "core/random.hpp"

namespace hcsl::nn {

enum class DetectorNoise { kNone, kPhysical, kSnr };
std::string to_string(DetectorNoise noise);                    // "none", "physical", "snr"
DetectorNoise detector_noise_from_string(const std::string&);  // ValueError naming the choices

struct DetectorModel {
  DetectorNoise noise = DetectorNoise::kPhysical;
  double quantum_efficiency = 0.8;       // eta, electrons per photon
  double gain_dn_per_electron = 0.001;   // K
  double offset_dn = 100.0;              // mu_y.dark (physical noise only)
  double read_noise_electrons = 1000.0;  // sigma_d
  double full_well_electrons = 0.0;      // 0: no saturation of the electron count
  int bits = 16;                         // ADC bits (physical noise only); 0: not quantised
  double snr_db = 20.0;                  // kSnr only

  double saturation_dn() const;  // 2^bits - 1 (infinity when bits = 0)
};

// Checks the model's numbers (ValueError naming the field and the expected range).
void validate(const DetectorModel& model);

// White Gaussian noise at a measured SNR: s[k] += sigma N(0, 1), k = 0 .. n-1 in order, sigma^2 =
// mean(s^2) / 10^(snr_db / 10) (nothing when all s are 0). The one SNR-noise routine of hcsl's
// compressive measurements (nn/measurement.hpp's detector domain uses it).
void add_noise_at_snr(double* s, std::size_t n, double snr_db, Rng& rng);

// Turns the mean photons of n readings into DN in place, drawing from `rng` in reading order.
void expose_readings(const DetectorModel& model, double* photons_to_dn, std::size_t n, Rng& rng);

}  // namespace hcsl::nn
