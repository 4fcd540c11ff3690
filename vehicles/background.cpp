#include "vehicles/background.hpp"

#include <cmath>

#include "core/errors.hpp"
#include "core/hash.hpp"

namespace hcsl::vehicles {

GroundTexture::GroundTexture(const GroundModel& model, std::uint64_t seed)
    : m_model(model), m_seed(mix_seed(seed, 0x6772'6f75'6e64ull)) {
  if (!(model.feature_size_m > 0.0)) throw ValueError("the ground feature size must be positive");
  if (model.octaves < 0 || model.octaves > GroundCache::kMaxOctaves)
    throw ValueError("ground octaves must be 0..12");
  double sum = 0.0;
  for (int o = 0; o < model.octaves; ++o) sum += std::ldexp(1.0, -o);
  m_norm = sum > 0.0 ? 1.0 / sum : 0.0;
}

double GroundTexture::lattice(std::int64_t ix, std::int64_t iy, int octave) const {
  // One SplitMix64 step (core/hash.hpp) of the seeded lattice coordinates (cheap: this runs
  // for every sample and octave).
  const std::uint64_t x =
      splitmix64(m_seed ^ (static_cast<std::uint64_t>(ix) * 0x9e3779b97f4a7c15ull) ^
                 (static_cast<std::uint64_t>(iy) * 0xc2b2ae3d27d4eb4full) ^
                 (static_cast<std::uint64_t>(octave) * 0x165667b19e3779f9ull));
  return static_cast<double>(x >> 11) * 0x1.0p-52 - 1.0;  // [-1, 1)
}

double GroundTexture::temperature_k(double x_m, double y_m, GroundCache* cache) const {
  double value = 0.0, f = 1.0 / m_model.feature_size_m, amplitude = 1.0;
  for (int o = 0; o < m_model.octaves; ++o, f *= 2.0, amplitude *= 0.5) {
    const double u = x_m * f, v = y_m * f;
    const double fu = std::floor(u), fv = std::floor(v);
    const auto iu = static_cast<std::int64_t>(fu), iv = static_cast<std::int64_t>(fv);
    double tu = u - fu, tv = v - fv;
    tu = tu * tu * (3.0 - 2.0 * tu);  // smoothstep
    tv = tv * tv * (3.0 - 2.0 * tv);
    double a, b, c, d;
    if (cache && cache->valid[o] && cache->iu[o] == iu && cache->iv[o] == iv) {
      a = cache->corners[o][0], b = cache->corners[o][1], c = cache->corners[o][2],
      d = cache->corners[o][3];
    } else {
      a = lattice(iu, iv, o), b = lattice(iu + 1, iv, o);
      c = lattice(iu, iv + 1, o), d = lattice(iu + 1, iv + 1, o);
      if (cache) {
        cache->valid[o] = true;
        cache->iu[o] = iu;
        cache->iv[o] = iv;
        cache->corners[o] = {a, b, c, d};
      }
    }
    const double n = (a + (b - a) * tu) + ((c + (d - c) * tu) - (a + (b - a) * tu)) * tv;
    value += amplitude * n;
  }
  return m_model.temperature_k + m_model.amplitude_k * value * m_norm;
}

double GroundTexture::radiance(const ThermalBand& band, double x_m, double y_m,
                               double sky_k) const {
  return surface_radiance(band, {temperature_k(x_m, y_m), m_model.emissivity}, sky_k);
}

}  // namespace hcsl::vehicles
