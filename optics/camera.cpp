#include "optics/camera.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/random.hpp"

namespace hcsl::optics {

double CameraModel::saturation_dn() const {
  return std::ldexp(1.0, bits) - 1.0;
}

CameraModel parse_camera(const ConfigNode& node) {
  CameraModel c;
  c.binning = static_cast<int>(node.integer_in("binning", 1, 64, c.binning));
  c.noise = node.boolean("noise", c.noise);
  c.bits = static_cast<int>(node.integer_in("bits", 1, 24, c.bits));
  c.quantum_efficiency = node.number_in("quantum_efficiency", 0.0, 1.0, c.quantum_efficiency);
  c.gain_dn_per_electron =
      node.number_in("gain_dn_per_electron", 1e-9, 1e6, c.gain_dn_per_electron);
  c.full_well_electrons = node.number_in("full_well_electrons", 1.0, 1e12, c.full_well_electrons);
  c.dark_offset_dn = node.number_in("dark_offset_dn", 0.0, 1e9, c.dark_offset_dn);
  c.read_noise_electrons = node.number_in("read_noise_electrons", 0.0, 1e9, c.read_noise_electrons);
  c.dark_current_electrons_per_s =
      node.number_in("dark_current_electrons_per_s", 0.0, 1e12, c.dark_current_electrons_per_s);
  c.collection_solid_angle_sr =
      node.number_in("collection_solid_angle_sr", 0.0, 4.0 * M_PI, c.collection_solid_angle_sr);
  return c;
}

Image expose(const CameraModel& camera, Image mean_electrons, double exposure_s, std::uint64_t seed,
             std::uint64_t frame_id) {
  const double k = camera.gain_dn_per_electron;
  if (!camera.noise) {
    for (float& v : mean_electrons.data) v = static_cast<float>(k * v);
    return mean_electrons;
  }
  Image out(mean_electrons.width, mean_electrons.height);
  const double dark = camera.dark_electrons(exposure_s);
  const double max_dn = camera.saturation_dn();
  tbb::parallel_for(0, out.height, [&](int row) {
    Rng rng(seed, frame_id, static_cast<std::uint64_t>(row));
    // std::normal_distribution requires stddev > 0 (and poisson_distribution mean > 0), so a
    // zero read noise gets a placeholder stddev; it is then never sampled.
    std::normal_distribution<double> read_noise(
        0.0, camera.read_noise_electrons > 0.0 ? camera.read_noise_electrons : 1.0);
    for (int col = 0; col < out.width; ++col) {
      double mean = std::max(0.0, static_cast<double>(mean_electrons.at(row, col))) + dark;
      // Poisson of a huge mean is Normal to far better than the DN rounding; it also keeps
      // the sampler in its fast, exact regime for every mean we meet.
      double electrons = 0.0;
      if (mean < 1e7) {
        if (mean > 0.0) {
          std::poisson_distribution<std::int64_t> shot(mean);
          electrons = static_cast<double>(shot(rng));
        }
      } else {
        const double z = std::normal_distribution<double>(0.0, 1.0)(rng);
        // A mean beyond 4 full wells (an infinite one too: a float irradiance that overflowed)
        // saturates whatever the draw; inf + inf z would be NaN. The draw is still made, so
        // the row's later pixels keep their noise.
        electrons = mean > 4.0 * camera.full_well_electrons ? camera.full_well_electrons
                                                            : mean + std::sqrt(mean) * z;
      }
      electrons = std::min(electrons, camera.full_well_electrons);
      if (camera.read_noise_electrons > 0.0) electrons += read_noise(rng);
      double dn = std::nearbyint(camera.dark_offset_dn + k * electrons);
      out.at(row, col) = static_cast<float>(std::clamp(dn, 0.0, max_dn));
    }
  });
  return out;
}

}  // namespace hcsl::optics
