#include "twin/fidelity_auto.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/errors.hpp"
#include "twin/voxel_coefficients.hpp"

namespace hcsl::twin {

namespace {

// The largest band-effective extinction factor over the sets (1 for grey scenes): spectral
// extinction can exceed the grey sigma_t in one band.
double extinction_scale(const scene::Scene& scene) {
  double scale = 1.0;
  for (const auto& set : scene.projector.pattern_sets)
    for (std::size_t m = 0;
         m < set.material_extinction_per_mm.size() && m < scene.volume.materials.size(); ++m) {
      const double grey = scene.volume.materials[m].material.extinction_per_mm();
      if (grey > 0.0) scale = std::max(scale, set.material_extinction_per_mm[m] / grey);
    }
  return scale;
}

}  // namespace

double parse_fidelity(const std::string& text) {
  if (text == "auto") return kDefaultFidelityTolerance;
  if (text.rfind("auto:", 0) == 0) {
    const std::string number = text.substr(5);
    char* end = nullptr;
    const double tol = std::strtod(number.c_str(), &end);
    if (!number.empty() && end && *end == '\0' && tol > 0.0 && tol < 1.0) return tol;
  }
  throw ValueError(
      "--fidelity: expected auto or auto:TOL with 0 < TOL < 1 (e.g. auto:1e-3), got '" + text +
      "'");
}

FidelityChoice choose_fidelity(const scene::Scene& scene, double tolerance) {
  if (!(tolerance > 0.0 && tolerance < 1.0))
    throw ValueError(fmt::format("fidelity tolerance {} is not in (0, 1)", tolerance));
  FidelityChoice c;
  c.tolerance = tolerance;
  c.simulation = scene.simulation;
  const auto coefficients = voxel_coefficients(scene.volume, {});
  float max_extinction = 0.0f;
  for (float e : coefficients.extinction_per_mm) max_extinction = std::max(max_extinction, e);
  c.max_extinction_per_mm = static_cast<double>(max_extinction) * extinction_scale(scene);
  const auto& n = scene.volume.voxels;
  const double h = scene.volume.voxel_size_mm;
  c.diagonal_mm =
      h * std::sqrt(static_cast<double>(n[0]) * n[0] + static_cast<double>(n[1]) * n[1] +
                    static_cast<double>(n[2]) * n[2]);
  const double tau = c.max_extinction_per_mm * c.diagonal_mm;
  c.optical_depth_bound = tau;

  // Integrator.
  const bool aligned = scene.aligned_layout && scene.surfaces.empty();
  c.simulation.integrator = aligned ? scene::Integrator::aligned : scene::Integrator::ray_march;
  c.decisions.push_back(
      {Knob::integrator, scene::to_string(c.simulation.integrator),
       aligned ? "the rig is the aligned layout: the closed form is exact there (3.2e-6 from "
                 "ray-march S = 8 on the thesis target) and ~12x faster"
               : (!scene.surfaces.empty() ? "the scene has surfaces (ray-march only)"
                                          : "the rig is not the aligned layout")});
  // Attenuation.
  c.simulation.attenuation = scene.simulation.attenuation && 2.0 * tau > tolerance;
  c.decisions.push_back(
      {Knob::attenuation, c.simulation.attenuation ? "on" : "off",
       !scene.simulation.attenuation
           ? "the scene turns it off"
           : fmt::format("optical depth bound tau = sigma_t,max x diagonal = {:.3g} x {:.3g} mm = "
                         "{:.3g}; dropping attenuation errs by <= 2 tau = {:.3g} {} {:.3g}",
                         c.max_extinction_per_mm, c.diagonal_mm, tau, 2.0 * tau,
                         c.simulation.attenuation ? ">" : "<=", tolerance)});
  if (!aligned) {
    const bool cached = !c.simulation.attenuation || tau <= tolerance;
    c.simulation.light_transmittance =
        cached ? scene::LightTransmittance::cached_grid : scene::LightTransmittance::shadow_ray;
    c.decisions.push_back(
        {Knob::light_transmittance, scene::to_string(c.simulation.light_transmittance),
         !c.simulation.attenuation
             ? "attenuation is off: no transmittance to find"
             : (cached
                    ? fmt::format("tau = {:.3g} <= {:.3g}: any transmittance in [exp(-tau), "
                                  "1] errs by <= tau",
                                  tau, tolerance)
                    : fmt::format("tau = {:.3g} > {:.3g}: shadow rays (exact)", tau, tolerance))});
    c.simulation.subpixel_samples = 8;
    c.decisions.push_back(
        {Knob::subpixel_samples, "8",
         "the reference: the sub-pixel error depends on the edges inside each footprint (2.3 % "
         "at S = 1 on the perspective bench) and no cheap statistic bounds it"});
  }
  c.extras.double_accumulation = tolerance < 1e-5;
  c.decisions.push_back(
      {Knob::accumulation, c.extras.double_accumulation ? "double" : "float",
       c.extras.double_accumulation
           ? "TOL < 1e-5: float rounding (~6e-8 of the frames, measured) gets too close"
           : "float rounding is ~6e-8 of the frames (measured), far below TOL"});
  c.decisions.push_back({Knob::scattering_order, "1", "the twin's model (the reference's)"});
  if (tau > 0.05)
    c.notes.push_back(fmt::format(
        "at optical depths up to {:.3g} single scattering itself misses light that multiple "
        "scattering adds (1.5-4 % of the frames at tau 0.1, 10-33 % at tau 1: docs/fidelity.md); "
        "simulation.multiple_scattering runs the path tracer",
        tau));
  return c;
}

scene::Scene with_fidelity(const scene::Scene& scene, const FidelityChoice& choice) {
  scene::Scene s = scene;
  s.simulation = choice.simulation;
  return s;
}

scene::Scene with_reference_fidelity(const scene::Scene& scene, SimulateExtras* extras) {
  scene::Scene s = scene;
  const bool ray_march = !(scene.aligned_layout && has_spectral_extinction(scene));
  s.simulation.integrator = ray_march ? scene::Integrator::ray_march : scene::Integrator::aligned;
  s.simulation.light_transmittance = scene::LightTransmittance::shadow_ray;
  s.simulation.subpixel_samples = 8;
  if (extras) extras->double_accumulation = true;
  return s;
}

std::string fidelity_summary(const FidelityChoice& choice) {
  std::string out = fmt::format("fidelity auto:{:g}\n", choice.tolerance);
  for (const auto& d : choice.decisions)
    out += fmt::format("  {} = {}: {}\n", to_string(d.knob), d.value, d.reason);
  for (const auto& n : choice.notes) out += "  note: " + n + "\n";
  return out;
}

SimulatedFrames simulate_frames_auto(const scene::Scene& scene, double tolerance,
                                     FidelityChoice* choice_out) {
  if (scene.simulation.multiple_scattering)
    throw ValueError(scene.file.string() +
                     ": --fidelity auto picks among the single-scattering settings, and this "
                     "scene asks for the path tracer (simulation.multiple_scattering)");
  const FidelityChoice choice = choose_fidelity(scene, tolerance);
  SimulatedFrames sim = simulate_frames(with_fidelity(scene, choice), choice.extras);
  if (sim.capture.provenance) sim.capture.provenance->fidelity = fidelity_provenance(choice);
  if (choice_out) *choice_out = choice;
  return sim;
}

std::string fidelity_provenance(const FidelityChoice& choice) {
  std::string out = fmt::format("auto:{:g}", choice.tolerance);
  for (const auto& d : choice.decisions) out += fmt::format(" {}={}", to_string(d.knob), d.value);
  return out;
}

}  // namespace hcsl::twin
