// What a scene file asks of the simulation: the integrator, the model switches and the knobs
// that trade accuracy for time (their measured error and cost: docs/twin.md).
#pragma once

#include <cstdint>
#include <string>

namespace hcsl::scene {

// aligned: the closed form for the aligned layout (fast, exact there); ray-march: any pose.
enum class Integrator { aligned, ray_march };
const char* to_string(Integrator i);
Integrator integrator_from_string(const std::string& text);  // ValueError

// How the ray-marcher finds the light's transmittance to a scattering point (twin/ray_march.hpp).
enum class LightTransmittance { cached_grid, shadow_ray };
const char* to_string(LightTransmittance t);
LightTransmittance light_transmittance_from_string(const std::string& text);  // ValueError

struct SimulationOptions {
  Integrator integrator = Integrator::aligned;
  bool attenuation = true;  // false: dilute approximation (thesis eq. 8)
  std::uint64_t seed = 1;
  int dark_frames = 1;  // dark frames written when the camera is noisy
  // Ray-march only.
  // S x S camera rays per superpixel. 2: the all-lit image of the perspective bench scene is
  // within 0.7 % of S = 8 at 1.5x the cost of S = 1 (2.3 %); docs/ray-march.md.
  int subpixel_samples = 2;
  LightTransmittance light_transmittance = LightTransmittance::cached_grid;
};

}  // namespace hcsl::scene
