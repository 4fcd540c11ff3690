// What a scene file asks of the simulation: the integrator, the model switches and the knobs
// that trade accuracy for time (their measured error and cost: docs/twin.md).
#pragma once

#include <cstdint>
#include <optional>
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

// How the ray-marcher finds the stripe lighting an opaque surface over a sub-pixel ray's share
// of the footprint (twin/ray_march.hpp, twin/stripe_filter.hpp): point = the stripe at the hit
// point; box = each stripe's exact share of the square, the stripe coordinate linearised.
enum class StripeFilter { point, box };
const char* to_string(StripeFilter f);
StripeFilter stripe_filter_from_string(const std::string& text);  // ValueError

// Every scattering order by the Monte Carlo path tracer (twin/path_tracer.hpp) instead of the
// single-scattering integrators: "simulation": { "multiple_scattering": { ... } }. A reference
// for small grey scenes (no spectral materials; surfaces included): minutes where the integrators
// take seconds (docs/fidelity.md). The names are twin/path_tracer.hpp's to_string values.
struct MultipleScatteringOptions {
  int paths_per_superpixel = 256;
  std::optional<int> max_scattering_order;       // empty: every order
  std::string phase = "isotropic";               // or "henyey-greenstein"
  double anisotropy_g = 0.0;                     // Henyey-Greenstein g, in (-1, 1)
  std::string free_flight = "forced-collision";  // or "delta-tracking"
  std::string shadow = "voxel-walk";             // or "ratio-tracking"
};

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
  // Point: every existing scene's frames bit for bit; box: milk-in-tank-64 at S = 1 within
  // ... of box S = 8 (docs/fidelity.md). Only opaque surfaces are filtered.
  StripeFilter stripe_filter = StripeFilter::point;
  std::optional<MultipleScatteringOptions> multiple_scattering;  // set: the path tracer
};

}  // namespace hcsl::scene
