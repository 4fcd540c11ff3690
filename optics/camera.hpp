// The camera: an orthographic view of the volume, binning of pixels into superpixels, and the
// EMVA 1288 linear sensor model (release 4.0, eqs. for the linear model):
//   mu_e  = eta mu_p                              (mean photo-electrons)
//   mu_y  = mu_y.dark + K (mu_e + mu_d)           (mean DN; mu_d = dark current x t)
//   var_y = K^2 (sigma_d^2 + mu_d) + sigma_q^2 + K^2 mu_e,  sigma_q^2 = 1/12 DN^2
// Each pixel: n ~ Poisson(mu_e + mu_d), clipped to the full well, plus Normal(0, sigma_d) read
// noise; y = round(mu_y.dark + K n), clipped to [0, 2^bits - 1] (saturation).
// With noise off the camera is ideal and linear: y = K mu_e exactly (no offset, no rounding,
// no clipping), so noise-free reconstructions can be exact.
#pragma once

#include <cstdint>

#include "core/config.hpp"
#include "core/image.hpp"

namespace hcsl::optics {

struct CameraModel {
  int binning = 1;  // camera pixels per superpixel side
  bool noise = true;
  int bits = 12;
  double quantum_efficiency = 0.5;    // eta, electrons per photon
  double gain_dn_per_electron = 0.1;  // K
  double full_well_electrons = 30000.0;
  double dark_offset_dn = 16.0;        // mu_y.dark
  double read_noise_electrons = 12.0;  // sigma_d
  double dark_current_electrons_per_s = 50.0;
  // Solid angle the lens collects from each scattering point (sr), for an orthographic
  // (telecentric) camera; sets the absolute signal level.
  double collection_solid_angle_sr = 1e-3;

  double saturation_dn() const;
  // Mean electrons over the exposure from dark current.
  double dark_electrons(double exposure) const { return dark_current_electrons_per_s * exposure; }
};

// Reads the "camera" block of a scene file (every key optional, defaults above).
CameraModel parse_camera(const ConfigNode& node);

// Turns an image of mean photo-electrons per pixel (eta mu_p) into DN. Row r of frame f draws
// from the stream Rng(seed, f, r) (core/random.hpp), so the result does not depend on the thread
// count; the Poisson and normal samplers are the standard library's.
// Takes the image by value: pass it with std::move to convert in place.
Image expose(const CameraModel& camera, Image mean_electrons, double exposure_s, std::uint64_t seed,
             std::uint64_t frame_id);

}  // namespace hcsl::optics
