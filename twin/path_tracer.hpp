// The multiple-scattering reference: a Monte Carlo volumetric path tracer for small scenes.
//
// It estimates the same per-stripe basis B(s, p) as the single-scattering integrators
// (twin/stripe_basis.hpp), so frames combine stripes exactly as they do, but with every
// scattering order: superpixel p sees, per unit stripe irradiance,
//   B(s, p) = 4 pi L_s(p),   L_s = the camera radiance when only stripe s is lit,
// the radiance solving the volume rendering equation with no emission inside the box and no
// light entering it except the stripes. The factor 4 pi makes order 1 with an isotropic phase
// function equal the single-scattering basis (which carries p = 1/(4 pi) in the radiometry),
//   B_1(s, p) = (1/A_p) int_p du dv int sigma_s(x) T2(x) T1(x) E_rel(x) [s(x) = s] dt.
//
// Estimator, per superpixel p and sample n (N samples): a camera ray through a uniformly random
// point of p's footprint (pixel units, as the ray-marcher's S x S rays in the limit S -> inf);
//   free flight by delta tracking (Woodcock): tentative collisions at exponential steps of the
//     majorant sigma_bar = max over the grid of sigma_t (1/mm); a tentative collision at x is
//     real with probability sigma_t(x) / sigma_bar, so real collisions have the density
//     sigma_t T along the ray; or by forced collision (for thin media, where most delta-tracked
//     paths leave without a collision): the voxel walk gives the optical depth tau_box to the
//     box's exit, the collision is drawn from sigma_t T / (1 - exp(-tau_box)) exactly (inverse
//     of the piecewise-linear optical depth) and beta *= 1 - exp(-tau_box): no path escapes,
//     the escaping share is carried by the weight (no light comes back from outside);
//   at the n-th real collision x, with path throughput beta (product of the albedos
//     sigma_s / sigma_t of the vertices before), next-event estimation to the projector adds
//       beta (sigma_s / sigma_t)(x) 4 pi p(cos theta) E_rel(x) T1(x)   to stripe floor(s(x)),
//     theta the angle between the light's direction at x and the direction towards the
//     previous vertex; T1 towards the source either exactly by the voxel walk (piecewise-
//     constant voxels: exp of the summed sigma_t l, no variance) or by ratio tracking (the
//     product of 1 - sigma_t / sigma_bar over tentative collisions: unbiased, noisier);
//   then beta *= sigma_s / sigma_t, a new direction from the phase function (importance sampled
//     exactly, so the weight is 1), and Russian roulette once beta < roulette_threshold
//     (survive with probability beta / roulette_threshold, beta /= that probability: unbiased).
// Without surfaces the walk ends when the path leaves the volume's box (outside is vacuum, no
// background), at the scattering-order cap, or by roulette. Every estimate is unbiased; the
// error of the mean is reported from the sample variance of the all-lit value per superpixel.
//
// Surfaces (PathTracerOptions::surfaces, scene/surfaces.hpp; the models of the ray-marcher,
// twin/ray_march.hpp, one Embree scene shared by every call). A path is a chain of straight
// flights in world mm; each flight asks Embree for the nearest surface and samples the medium
// only up to it (delta tracking up to there; forced collision: the collision is forced with
// probability q = max(1 - T, 1/2) and weight (1 - T) / q, else the flight reaches the surface
// with weight T / (1 - q), T the medium's transmittance to the surface: unbiased, and at least
// half the flights still sample the medium). At the surface:
//   thin glass: beta *= the wall's Fresnel transmission T_wall and the flight goes on from the
//     wall's far face, shifted sideways (twin/surface_optics.hpp cross_thin_plate; no
//     reflection, as in the ray-marcher; at most kMaxSurfaceEvents walls per flight);
//   opaque Lambertian of albedo rho (the set's band-effective value, scene::surfaces_for_set):
//     a path vertex (it counts towards the scattering order). Next-event estimation adds
//       beta 4 rho |N . l| E_rel(x') T1(x)          to stripe floor(s(x')),
//     lit only when the light and the arriving path are on the same side of the surface (the
//     ray-marcher's board term, 4 pi L with L = rho / pi E cos theta_i); then beta *= rho and
//     the path goes on in a cosine-weighted direction on the side it came from (the BRDF
//     rho / pi times cos over the density cos / pi), with Russian roulette as in the medium.
// Every next-event estimate (medium or surface vertex) follows the ray-marcher's light path
// (twin/surface_optics.hpp trace_light_path): T1 = the walls' product x the medium's
// transmittance along each straight piece (voxel walk or ratio tracking), 0 behind an opaque
// surface, and the projector sees x at x' = x + offset (its stripe and E_rel). Light reflected
// by a board into the medium or onto another board (board -> medium -> camera, board -> board
// -> camera), which the single-scattering integrators leave out, is in the estimate from order
// 2 on. With no surfaces (null or empty) the walk is the one above, bit for bit.
//
// Phase functions: isotropic p = 1/(4 pi); Henyey-Greenstein
//   p(cos theta) = (1 - g^2) / (4 pi (1 + g^2 - 2 g cos theta)^(3/2)),  <cos theta> = g.
//
// Voxels are piecewise constant (the box model of scene/volume.hpp). Deterministic per seed:
// superpixel p draws from its own stream Rng(seed, p, kPathStream), so every thread count gives
// the same bits. Lengths in mm, coefficients in 1/mm, B dimensionless (scattering depth).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geometry/pose.hpp"
#include "geometry/rig.hpp"
#include "scene/surfaces.hpp"
#include "scene/volume.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::twin {

enum class PhaseFunction { isotropic, henyey_greenstein };
const char* to_string(PhaseFunction p);
PhaseFunction phase_function_from_string(const std::string& text);  // ValueError

// How next-event estimation finds the light's transmittance.
enum class ShadowTransmittance { voxel_walk, ratio_tracking };
const char* to_string(ShadowTransmittance t);
ShadowTransmittance shadow_transmittance_from_string(const std::string& text);  // ValueError

// How paths find their next collision (camera paths; trace_photons always delta-tracks).
enum class FreeFlight { delta_tracking, forced_collision };
const char* to_string(FreeFlight f);
FreeFlight free_flight_from_string(const std::string& text);  // ValueError

struct PathTracerOptions {
  int samples_per_superpixel = 64;  // N paths per superpixel, >= 1
  // Cap on the number of vertices per path (real scattering events in the medium and
  // Lambertian reflections); empty = no cap (all orders). 1 = single scattering (the light
  // of one medium scattering or one board reflection: the ray-marcher's model).
  std::optional<int> max_scattering_order;
  PhaseFunction phase = PhaseFunction::isotropic;
  double anisotropy_g = 0.0;  // Henyey-Greenstein g, in (-1, 1)
  FreeFlight free_flight = FreeFlight::delta_tracking;
  ShadowTransmittance shadow = ShadowTransmittance::voxel_walk;
  double roulette_threshold = 0.25;  // throughput below which Russian roulette plays, in (0, 1]
  std::uint64_t seed = 1;
  // Per material (volume order): factor on its scattering coefficient (what is not scattered
  // is absorbed); empty = 1 for every material.
  std::vector<double> scattering_scale;
  // Surfaces the paths meet (null or empty: none). trace_photons ignores them.
  const scene::Surfaces* surfaces = nullptr;
};

struct PathTracerStats {
  std::uint64_t paths = 0;
  std::uint64_t real_collisions = 0;
  // Delta tracking: tentative collisions of the camera paths that were not real; forced
  // collision: voxel segments walked.
  std::uint64_t null_collisions = 0;
  std::uint64_t shadow_rays = 0;   // next-event estimates
  std::uint64_t shadow_steps = 0;  // tentative collisions of the ratio tracking
  std::uint64_t roulette_kills = 0;
  std::uint64_t surface_queries = 0;  // Embree ray queries (flights and light paths)
  std::uint64_t surface_bounces = 0;  // Lambertian vertices
  std::uint64_t glass_crossings = 0;  // thin glass walls crossed by the paths
  // Paths with n vertices (medium collisions and Lambertian reflections; n = 0 .. 15; the
  // last bin counts 15 and more).
  std::array<std::uint64_t, 16> scattering_orders{};

  // Every count summed (the passes of one simulation).
  PathTracerStats& operator+=(const PathTracerStats& other);
};

struct PathTracedBasis {
  StripeBasis basis;  // the mean estimate of B(s, p)
  // Per superpixel: the variance of the mean of the all-lit value sum_s B(s, p), from the
  // sample variance of the N per-path values (divided by N).
  std::vector<double> all_lit_variance;
  PathTracerStats stats;
  double seconds = 0.0;
};

// Checks the options (ValueError naming the field): samples >= 1, order cap >= 1, |g| < 1,
// roulette threshold in (0, 1], one scattering scale per material; every surface's optics
// (naming the surface): a Lambertian albedo in [0, 1], a glass index >= 1 and a finite,
// non-negative thickness.
void validate(const PathTracerOptions& options, const scene::Volume& volume);

// The basis over the camera's superpixels of `rig` (check_rig of twin/ray_march.hpp applies).
PathTracedBasis build_path_traced_basis(const scene::Volume& volume, const geometry::Rig& rig,
                                        const PathTracerOptions& options);

// Photon tracing for slab and energy-balance checks: `photons` photons start at `origin_mm`
// (volume frame, on or inside the box) travelling along `direction` (volume frame, any
// length), and walk the same way as the camera paths (delta tracking, phase sampling, albedo
// weights, roulette, order cap) until they leave the box. A photon whose next collision would
// exceed the order cap is dropped (its energy is in `beyond_order`).
// Faces in order -x, +x, -y, +y, -z, +z. fraction[f] = mean escaping weight through face f;
// standard_error[f] its standard error from the sample variance.
struct PhotonEscape {
  std::array<double, 6> fraction{};
  std::array<double, 6> standard_error{};
  double absorbed = 0.0;      // weight lost to absorption (1 - albedo at each collision)
  double beyond_order = 0.0;  // weight of photons stopped at the order cap
  std::uint64_t photons = 0;
  std::uint64_t real_collisions = 0;
};
PhotonEscape trace_photons(const scene::Volume& volume, const geometry::Vec3& origin_mm,
                           const geometry::Vec3& direction, std::uint64_t photons,
                           const PathTracerOptions& options);

// The phase function's density (1/sr) at cos theta, and a direction drawn from it around the
// unit vector `forward` given two uniform numbers in [0, 1).
double phase_density(PhaseFunction phase, double g, double cos_theta);
geometry::Vec3 sample_phase(PhaseFunction phase, double g, const geometry::Vec3& forward, double u1,
                            double u2);
// A direction on the hemisphere around the unit normal `up` drawn with density cos(theta) / pi
// (Malley's method: a uniform point of the unit disc lifted to the hemisphere).
geometry::Vec3 sample_cosine_hemisphere(const geometry::Vec3& up, double u1, double u2);

}  // namespace hcsl::twin
