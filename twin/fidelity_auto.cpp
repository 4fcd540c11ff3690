#include "twin/fidelity_auto.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <array>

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

// A superpixel's footprint at the volume's centre: the world vectors between the points where
// neighbouring superpixels' central rays pass the centre (the camera's image axes, scaled).
struct Footprint {
  double size_mm = 0.0, voxels = 0.0, stripes = 0.0;
  // Every superpixel sees exactly one voxel column: an orthographic camera looking along a
  // volume axis, its superpixels one voxel wide along volume axes and their edges on voxel
  // faces (the aligned layout's camera at any position along its axis).
  bool on_voxel_grid = false;
};

// Whether v is parallel to one of the volume's axes (world directions of its local x, y, z).
bool along_volume_axis(const geometry::RigidTransform& pose, const geometry::Vec3& v) {
  const double n = glm::length(v);
  if (!(n > 0.0)) return false;
  for (int a = 0; a < 3; ++a) {
    geometry::Vec3 axis(0.0);
    axis[a] = 1.0;
    if (std::abs(std::abs(glm::dot(pose.vector(axis), v)) / n - 1.0) < 1e-9) return true;
  }
  return false;
}

// Collimated light travelling along one of the volume's axes.
bool rig_light_along_axis(const scene::Scene& scene) {
  const auto& rig = scene.rig;
  if (rig.projector.model != geometry::StripeModel::collimated) return false;
  const auto box = rig.volume.local_box_mm();
  const geometry::Vec3 centre = rig.volume.to_world(0.5 * (box.lo + box.hi));
  return along_volume_axis(rig.volume.pose, rig.projector.light_direction(centre));
}

// The sigma_s-weighted RMS over scattering voxels of the largest optical-depth jump to a face
// neighbour, |sigma_t(v') - sigma_t(v)| h: how much the upstream light path of points across
// one voxel can differ (the cached grid keeps one value per voxel).
double light_jump_rms(const VoxelCoefficients& c, const std::array<int, 3>& n, double h,
                      double extinction_scale_factor) {
  double num = 0.0, den = 0.0;
  const auto index = [&](int i, int j, int k) {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  };
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const std::size_t v = index(i, j, k);
        const double w = c.scattering_per_mm[v];
        if (!(w > 0.0)) continue;
        const double e = c.extinction_per_mm[v];
        double jump = 0.0;
        const int p[3] = {i, j, k};
        for (int a = 0; a < 3; ++a)
          for (int d : {-1, 1}) {
            int q[3] = {p[0], p[1], p[2]};
            q[a] += d;
            const double neighbour =
                q[a] < 0 || q[a] >= n[a] ? 0.0 : c.extinction_per_mm[index(q[0], q[1], q[2])];
            jump = std::max(jump, std::abs(neighbour - e));
          }
        jump *= h * extinction_scale_factor;
        num += w * jump * jump;
        den += w;
      }
  return den > 0.0 ? std::sqrt(num / den) : 0.0;
}

bool near_integer(double x) {
  return std::abs(x - std::round(x)) < 1e-6;
}

Footprint superpixel_footprint(const scene::Scene& scene) {
  Footprint f;
  const auto& rig = scene.rig;
  const auto box = rig.volume.local_box_mm();
  const geometry::Vec3 centre = rig.volume.to_world(0.5 * (box.lo + box.hi));
  const auto uv = rig.camera.project(centre);
  if (!uv) return f;
  const double b = rig.camera.binning;
  auto at_centre_depth = [&](double u, double v) {
    const geometry::Ray r = rig.camera.ray(u, v);
    return r.at(glm::dot(centre - r.origin, r.direction));
  };
  const geometry::Vec3 p0 = at_centre_depth(uv->x, uv->y);
  const geometry::Vec3 du = at_centre_depth(uv->x + b, uv->y) - p0;
  const geometry::Vec3 dv = at_centre_depth(uv->x, uv->y + b) - p0;
  f.size_mm = std::max(glm::length(du), glm::length(dv));
  f.voxels = f.size_mm / scene.volume.voxel_size_mm;
  const auto s0 = rig.projector.stripe_coordinate(p0);
  const auto su = rig.projector.stripe_coordinate(p0 + du);
  const auto sv = rig.projector.stripe_coordinate(p0 + dv);
  if (s0 && su && sv) f.stripes = std::max(std::abs(*su - *s0), std::abs(*sv - *s0));
  const double h = scene.volume.voxel_size_mm;
  const auto corner = rig.camera.project(rig.volume.to_world(box.lo));
  f.on_voxel_grid =
      rig.camera.projection == geometry::CameraProjection::orthographic &&
      along_volume_axis(rig.volume.pose, rig.camera.ray(uv->x, uv->y).direction) &&
      along_volume_axis(rig.volume.pose, du) && along_volume_axis(rig.volume.pose, dv) &&
      std::abs(glm::length(du) - h) < 1e-9 * h && std::abs(glm::length(dv) - h) < 1e-9 * h &&
      corner && near_integer(corner->x / b) && near_integer(corner->y / b);
  return f;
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
    const Footprint fp = superpixel_footprint(scene);
    c.footprint_mm = fp.size_mm;
    c.footprint_voxels = fp.voxels;
    c.footprint_stripes = fp.stripes;
    // Collimated light along a volume axis: the cached grid's per-voxel decay is exact (the
    // aligned integrator's T1 E(a), twin/ray_march.hpp); surfaces' shadow edges would cut voxels.
    const bool axis_light =
        rig_light_along_axis(scene) && scene.surfaces.empty() && c.simulation.attenuation;
    c.light_jump_rms = light_jump_rms(coefficients, n, h, extinction_scale(scene));
    const double cached_error = kCachedGridErrorPerJump * c.light_jump_rms;
    // Exact enough by the old rules (no transmittance, tau <= TOL, axis light), else by the
    // predicted error of the cached grid, which then leaves TOL - its error to the sub-pixels.
    const bool exact_cached = !c.simulation.attenuation || tau <= tolerance || axis_light;
    const bool jump_ok = cached_error <= tolerance;
    const bool cached = exact_cached || jump_ok;
    const double budget =
        tolerance - (exact_cached ? (c.simulation.attenuation && !axis_light ? tau : 0.0)
                                  : (cached ? cached_error : 0.0));
    c.simulation.light_transmittance =
        cached ? scene::LightTransmittance::cached_grid : scene::LightTransmittance::shadow_ray;
    c.decisions.push_back(
        {Knob::light_transmittance, scene::to_string(c.simulation.light_transmittance),
         !c.simulation.attenuation
             ? "attenuation is off: no transmittance to find"
             : (tau <= tolerance
                    ? fmt::format("tau = {:.3g} <= {:.3g}: any transmittance in [exp(-tau), "
                                  "1] errs by <= tau",
                                  tau, tolerance)
                    : (axis_light
                           ? "collimated light along a volume axis and no surfaces: the "
                             "cached grid's per-voxel decay is exact (3.1e-6 from R on "
                             "dove-45-32)"
                           : fmt::format("the optical-depth jump across a voxel (RMS over "
                                         "the scattering voxels) is {:.3g}: predicted "
                                         "cached-grid error {:.3g} x {:.3g} = {:.3g} {} "
                                         "TOL",
                                         c.light_jump_rms, kCachedGridErrorPerJump,
                                         c.light_jump_rms, cached_error, jump_ok ? "<=" : ">")))});
    // Sub-pixel rays: they differ only where a footprint holds an edge (a voxel face, a
    // stripe edge, a surface's outline). None does when every superpixel sees one voxel column
    // with the stripe coordinate constant across it, and the light's decay is the same for
    // every ray through a voxel (the cached grid): then S = 1 is exact. Otherwise the
    // predicted error k (footprint in voxels + in stripes) / S (boards' stripes filtered, their
    // outlines at kEdgeSamples): the smallest S in 1, 2, 4 within the budget, else R's 8.
    const bool one_column =
        fp.on_voxel_grid && fp.stripes < 1e-9 && scene.surfaces.empty() &&
        c.simulation.light_transmittance == scene::LightTransmittance::cached_grid;
    const double per_s = kSubpixelErrorPerFootprint * (fp.voxels + fp.stripes);
    int S = 8;
    if (one_column) {
      S = 1;
    } else {
      for (int candidate : {4, 2, 1})
        if (per_s / candidate <= budget) S = candidate;
    }
    c.simulation.subpixel_samples = S;
    c.decisions.push_back(
        {Knob::subpixel_samples, std::to_string(S),
         one_column
             ? "every superpixel sees one voxel column (orthographic camera along a volume axis, "
               "superpixels on the voxel grid), the stripe coordinate is constant across it and "
               "the light's decay is per voxel: every sub-pixel ray sees the same (3.1e-6 from R "
               "on dove-45-32)"
             : fmt::format(
                   "a footprint of {:.3g} voxels and {:.3g} stripes: predicted sub-pixel error "
                   "{:.3g} x ({:.3g} + {:.3g}) / S = {:.3g} / S against a budget of {:.3g}{}",
                   fp.voxels, fp.stripes, kSubpixelErrorPerFootprint, fp.voxels, fp.stripes, per_s,
                   budget, S == 8 ? " (S = 8: the reference)" : "")});
    if (!scene.surfaces.empty()) {
      c.simulation.stripe_filter = scene::StripeFilter::box;
      c.decisions.push_back(
          {Knob::stripe_filter, "box",
           "opaque surfaces: each stripe's exact share of a sub-pixel ray's square (the "
           "reference's; point sampling the boards' stripes erred by 5.3 % at S = 8 on "
           "milk-in-tank-64)"});
    }
  }
  c.extras.double_accumulation = tolerance < 1e-5;
  c.decisions.push_back(
      {Knob::accumulation, c.extras.double_accumulation ? "double" : "float",
       c.extras.double_accumulation
           ? "TOL < 1e-5: float rounding (~6e-8 of the frames, measured) gets too close"
           : "float rounding is ~6e-8 of the frames (measured), far below TOL"});
  c.decisions.push_back({Knob::scattering_order, "1", "the twin's model (the reference's)"});
  c.decisions.push_back(
      {Knob::surfaces, scene.surfaces.empty() ? "none" : "on",
       scene.surfaces.empty()
           ? "the scene has no surfaces"
           : fmt::format("{} surface(s): a board's or a wall's light is part of the frames (off "
                         "changes them by O(1), docs/fidelity.md)",
                         scene.surfaces.list.size())});
  bool full_projector = false;
  for (const auto& set : scene.projector.pattern_sets)
    full_projector = full_projector || !set.stripe_irradiance_relative.empty();
  if (full_projector)
    c.decisions.push_back(
        {Knob::spectral_bins, "design",
         "the band-effective values were integrated at the design file's wavelength step while "
         "the scene loaded (a coarser step saves no simulation time)"});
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
  s.simulation.stripe_filter = scene::StripeFilter::box;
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
