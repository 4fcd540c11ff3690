// The ground under the vehicles: a seeded procedural temperature field (fractal value noise,
// a few octaves), grey emissivity, so that backgrounds are textured but reproducible.
#pragma once

#include <array>
#include <cstdint>

#include "vehicles/thermal.hpp"

namespace hcsl::vehicles {

struct GroundModel {
  double temperature_k = 300.0;  // mean (sunlit asphalt / dry soil)
  double amplitude_k = 3.0;      // the field stays within +- amplitude_k of the mean
  double feature_size_m = 4.0;   // size of the coarsest blobs
  int octaves = 4;
  double emissivity = 0.95;
};

// A caller's memo of the lattice cell last used per octave (neighbouring samples mostly share
// cells). Purely a speed-up: results are the same with or without it. One per thread.
struct GroundCache {
  static constexpr int kMaxOctaves = 12;
  std::array<std::int64_t, kMaxOctaves> iu{}, iv{};
  std::array<std::array<double, 4>, kMaxOctaves> corners{};
  std::array<bool, kMaxOctaves> valid{};
};

class GroundTexture {
 public:
  GroundTexture(const GroundModel& model, std::uint64_t seed);
  // Temperature at ground point (x, y), metres.
  double temperature_k(double x_m, double y_m, GroundCache* cache = nullptr) const;
  // Leaving radiance at (x, y) under a sky of temperature sky_k (0: no sky term).
  double radiance(const ThermalBand& band, double x_m, double y_m, double sky_k) const;
  const GroundModel& model() const { return m_model; }

 private:
  double lattice(std::int64_t ix, std::int64_t iy, int octave) const;
  GroundModel m_model;
  std::uint64_t m_seed;
  double m_norm = 1.0;
};

}  // namespace hcsl::vehicles
