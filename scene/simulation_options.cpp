#include "scene/simulation_options.hpp"

#include "core/errors.hpp"

namespace hcsl::scene {

const char* to_string(Integrator i) {
  return i == Integrator::ray_march ? "ray-march" : "aligned";
}

Integrator integrator_from_string(const std::string& text) {
  if (text == "aligned") return Integrator::aligned;
  if (text == "ray-march") return Integrator::ray_march;
  throw ValueError("integrator '" + text + "': expected 'aligned' or 'ray-march'");
}

const char* to_string(LightTransmittance t) {
  return t == LightTransmittance::shadow_ray ? "shadow-ray" : "cached-grid";
}

LightTransmittance light_transmittance_from_string(const std::string& text) {
  if (text == "cached-grid") return LightTransmittance::cached_grid;
  if (text == "shadow-ray") return LightTransmittance::shadow_ray;
  throw ValueError("light transmittance '" + text + "': expected 'cached-grid' or 'shadow-ray'");
}

const char* to_string(StripeFilter f) {
  return f == StripeFilter::box ? "box" : "point";
}

StripeFilter stripe_filter_from_string(const std::string& text) {
  if (text == "point") return StripeFilter::point;
  if (text == "box") return StripeFilter::box;
  throw ValueError("stripe filter '" + text + "': expected 'point' or 'box'");
}

}  // namespace hcsl::scene
