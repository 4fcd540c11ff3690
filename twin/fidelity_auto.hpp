// `hcsl simulate --fidelity auto[:TOL]`: the cheapest setting of the twin's knobs
// (twin/tradeoff.hpp) predicted, from cheap scene statistics, to keep the frames within TOL
// (relative L2 over every pixel of every frame, default 1e-3) of the reference setting R
// (ray-march, attenuation on, shadow rays, S = 8, double accumulation, single scattering, the
// box stripe filter; the aligned closed form where the ray-marcher does not apply, e.g.
// spectral extinction).
//
// Statistics: tau = sigma_t,max L, with sigma_t,max the largest voxel extinction (1/mm) and L
// the volume's diagonal (mm), bounds the optical depth of any straight light or view path
// through the volume; J = the sigma_s-weighted RMS over scattering voxels of the largest
// optical-depth jump to a face neighbour, max |sigma_t(v') - sigma_t(v)| h; f_v, f_s = a
// superpixel's footprint at the volume's centre in voxels and in stripes. The rules, with the
// measurements behind them (docs/fidelity.md):
//   integrator          aligned when the rig is the aligned layout and there are no surfaces
//                       (the closed form is exact there: 3.2e-6 from ray-march S = 8 on the
//                       thesis target, ~12x faster), else ray-march
//   attenuation         off when 2 tau <= TOL (dropping exp(-tau_light - tau_view) changes a
//                       frame by at most 1 - exp(-2 tau) <= 2 tau), else on
//   light-transmittance ray-march: cached-grid when attenuation is off or tau <= TOL (any
//                       approximation of a transmittance in [exp(-tau), 1] errs by <= tau), when
//                       the light is collimated along a volume axis and there are no surfaces
//                       (the cached grid's per-voxel decay is exact there), or when its
//                       predicted error kCachedGridErrorPerJump x J <= TOL (the grid
//                       interpolates T1 inside voxels with sharp density; measured error / J
//                       0.04 to 0.197 on four scenes); else shadow-ray (exact)
//   subpixel-samples    ray-march: 1 when every superpixel sees exactly one voxel column (an
//                       orthographic camera along a volume axis, superpixels one voxel wide with
//                       their edges on voxel faces), the stripe coordinate is constant across the
//                       footprint, there are no surfaces and the light is the cached grid: every
//                       sub-pixel ray then sees the same voxels, stripes and light. Else the
//                       smallest S in 1, 2, 4 with kSubpixelErrorPerFootprint (f_v + f_s) / S
//                       within TOL less the light's predicted error (measured e(S) S / (f_v +
//                       f_s) <= 0.092 on three pinhole scenes), else 8, the reference
//   stripe-filter       box when the scene has surfaces (R's: point sampling the boards'
//                       stripes erred by 5.3 % at S = 8 on milk-in-tank-64)
//   surfaces            on when the scene has any (a board's light is part of the frames)
//   spectral-bins       the design file's wavelength step (it costs load time only)
//   accumulation        float when TOL >= 1e-5 (float rounding: 6.1e-8 measured), else double
//   scattering-order    1, the twin's model (R's); a note gives single scattering's own error
//                       at this optical depth (the path tracer is its reference)
#pragma once

#include <string>
#include <vector>

#include "scene/scene_file.hpp"
#include "twin/simulate.hpp"
#include "twin/tradeoff.hpp"

namespace hcsl::twin {

inline constexpr double kDefaultFidelityTolerance = 1e-3;
// Calibrations of the predicted errors (docs/fidelity.md, measured on the shipped scenes):
// cached-grid frame error per unit RMS optical-depth jump across a voxel, and sub-pixel error
// per (footprint voxels + footprint stripes) at S = 1.
inline constexpr double kCachedGridErrorPerJump = 0.2;
inline constexpr double kSubpixelErrorPerFootprint = 0.1;

struct FidelityDecision {
  Knob knob = Knob::integrator;
  std::string value;
  std::string reason;
};

struct FidelityChoice {
  double tolerance = kDefaultFidelityTolerance;
  double max_extinction_per_mm = 0.0;  // sigma_t,max
  double diagonal_mm = 0.0;            // L
  double optical_depth_bound = 0.0;    // tau = sigma_t,max L
  // Ray-march: a superpixel's footprint at the volume's centre (its larger side, mm), in
  // voxels (footprint / h) and in stripes (the stripe coordinate's change across it).
  double footprint_mm = 0.0;
  double footprint_voxels = 0.0;
  double footprint_stripes = 0.0;
  // RMS over the scattering voxels (sigma_s weighted) of the largest optical-depth jump to a
  // face neighbour, max |sigma_t(v') - sigma_t(v)| h.
  double light_jump_rms = 0.0;
  scene::SimulationOptions simulation;  // the scene's, with the chosen knobs
  SimulateExtras extras;                // double accumulation when chosen
  std::vector<FidelityDecision> decisions;
  std::vector<std::string> notes;
};

// "auto" -> kDefaultFidelityTolerance, "auto:TOL" -> TOL (0 < TOL < 1). ValueError otherwise.
double parse_fidelity(const std::string& text);

FidelityChoice choose_fidelity(const scene::Scene& scene, double tolerance);

// The scene with the choice's simulation options (the scene's seed and dark frames kept).
scene::Scene with_fidelity(const scene::Scene& scene, const FidelityChoice& choice);

// The reference setting R for the scene, as the tradeoff ladder defines it.
scene::Scene with_reference_fidelity(const scene::Scene& scene, SimulateExtras* extras);

// One line per knob: "integrator = aligned: the rig is ...".
std::string fidelity_summary(const FidelityChoice& choice);
// The provenance record: "auto:TOL knob=value ...".
std::string fidelity_provenance(const FidelityChoice& choice);

// Chooses, simulates with the choice and records it in the capture's provenance. A scene that
// asks for the path tracer (simulation.multiple_scattering) is refused: auto picks among the
// single-scattering settings. `choice_out` (optional) receives the choice.
SimulatedFrames simulate_frames_auto(const scene::Scene& scene, double tolerance,
                                     FidelityChoice* choice_out = nullptr);

}  // namespace hcsl::twin
