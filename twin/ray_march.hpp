// The ray-march integrator: single scattering at any pose (a pinhole or orthographic camera, a
// collimated or divergent projector with Dove-rotated stripes, a volume with any rigid pose).
//
// A superpixel p averages, over S x S rays r spread evenly over its footprint, the radiance
//   I(p) = (1/S^2) sum_r int sigma_s(x) E_rel(x) L(s(x)) T1(x) T2(x) dt,   x = x_r(t),
// in units of a stripe's nominal irradiance: E_rel is the projector's relative irradiance
// (1 collimated, inverse square divergent), T2 the transmittance from x back to the camera, T1
// the transmittance from the light source to x. For piecewise-constant voxels the walk is exact
// voxel by voxel (OpenVDB's DDA, empty 8^3 blocks skipped): a segment of length l in a voxel
// of extinction sigma_t is cut where the stripe coordinate crosses a stripe edge (in closed form,
// geometry/projector.hpp), and a piece [t', t' + l'] of stripe s adds
//   sigma_s T2(t_in) exp(-sigma_t (t' - t_in)) l' E(sigma_t l') T1 E_rel(mid)     (E(a) =
//   (1-e^-a)/a)
// to B(s, p): the camera-side decay is integrated exactly. T1 comes from one of
//   cached-grid: per scattering voxel, once: exp(-tau) of everything upstream of the voxel
//                (a shadow ray from its centre) times E(sigma_t c), c = the voxel's chord
//                along the light through its centre: the voxel-average of the light's decay,
//                exact for light along a volume axis (then this is the aligned integrator's
//                T1 E(a)); an approximation otherwise (measured in docs/twin.md);
//   shadow-ray:  a shadow ray from each piece's midpoint (exact at that point; O(l'^2) along
//                the piece).
// The phase function is isotropic (1/4pi, applied with the radiometry), as in the aligned
// integrator; the camera's etendue sets the absolute scale (twin/simulate.cpp).
//
// Spectral extinction: sigma_t per voxel is sum_m rho_m sigma_t,m with sigma_t,m the basis's
// band-effective extinction per material (RayMarchOptions::extinction_per_mm, one basis per
// pattern set); the same medium serves the camera rays, the cached grid and the shadow rays.
//
// Surfaces (scene/surfaces.hpp, one Embree scene per simulation; none: the walk above, bit for
// bit). A camera ray is a chain of straight pieces: it walks the medium up to the nearest
// surface; a thin glass wall multiplies T2 by the wall's Fresnel transmission and shifts the ray
// sideways (twin/surface_optics.hpp), and the walk goes on from the wall's far face; an opaque
// Lambertian surface of albedo rho ends the ray and adds, at its hit point x (normal N),
//   4 rho cos(theta_i) E_rel(x') T1(x) T2 / S^2        to B(s(x'), p),
// cos(theta_i) = |N . l| (l the light's direction), lit only when the light and the camera are
// on the same side of the surface. In the basis' units (radiance = B E / (4 pi), E a lit
// stripe's irradiance) this is the Lambertian radiance L = rho / pi * E E_rel cos(theta_i) T1
// seen through T2: the camera records a board with the same radiometry (etendue, exposure, QE)
// as the medium. The light's path from any point x to the projector is traced through the
// surfaces too: T1 = (product of the walls' T) x exp(-tau along the bent path), 0 behind an
// opaque surface, and the projector sees x at x' = x + offset (its stripe and E_rel). The
// cached grid stores, per scattering voxel, that T1 and the offset (3 floats more per voxel);
// shadow-ray traces the bent path per piece. Surfaces themselves are not in the medium (a wall
// crossing a scattering voxel is an error of the scene, not detected), glass walls reflect
// nothing into the camera, and no light bounces off a board into the medium.
//
// Stripe filter on opaque surfaces (RayMarchOptions::stripe_filter). point: the board's term
// goes to the stripe floor(s(x')) of the hit alone. box: the sub-pixel ray stands for its
// square of the superpixel, (x, y) in [-1/2, 1/2]^2 of side b / S pixels, and the stripe
// coordinate is linearised over it on the hit's tangent plane,
//   s(x, y) ~ s0 + a x + b y,   a = s(+x side) - s(-x side),  b likewise in y,
// where s(side) is the stripe coordinate (seen through the central ray's light offset) of the
// point where the ray through that side's midpoint, shifted sideways as the central ray was
// by the glass walls, meets the tangent plane; s0 = s(x') + (sum over both sides of
// s(+) + s(-) - 2 s(x')) / 6, the square's mean of s to second order. The term is then shared
// among the stripes by their exact coverage of the square (twin/stripe_filter.hpp):
//   w_k = F(k + 1 - s0) - F(k - s0),  F the piecewise-quadratic CDF of the trapezoid (the
//   convolution of U[-|a|/2, |a|/2] and U[-|b|/2, |b|/2]),  sum_k w_k = 1 (inside [0, N)).
// Only the stripe index is filtered (albedo, cos, E_rel, T1, T2 are the central ray's); the
// medium's pieces keep the exact per-ray stripe coverage above. Without surfaces box = point,
// bit for bit. Measured: docs/ray-march.md ("Stripe filter"), docs/fidelity.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/rig.hpp"
#include "scene/simulation_options.hpp"
#include "scene/surfaces.hpp"
#include "scene/volume.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::twin {

// Box stripe filter with surfaces: rays per side of a superpixel that holds an edge the filter
// does not linearise (its corners' and centre's surface signatures differ).
inline constexpr int kEdgeSamples = 8;

struct RayMarchOptions {
  bool attenuation = true;
  int subpixel_samples = 1;  // S: S x S rays per superpixel
  scene::LightTransmittance light = scene::LightTransmittance::cached_grid;
  // The stripe lighting an opaque surface: at the hit point (point), or each stripe's exact
  // share of the sub-pixel ray's square (box; the filter above). No effect without surfaces.
  scene::StripeFilter stripe_filter = scene::StripeFilter::point;
  // Per material (volume order): factor on its scattering coefficient; empty = 1 each.
  std::vector<double> scattering_scale;
  // Per material (volume order): the extinction sigma_t at unit density (1/mm) this basis's
  // band sees (spectral extinction: the pattern set's band-effective, photon-weighted value,
  // optics/white_projector.hpp material_extinction_per_mm, as in AlignedOptions). It is the
  // medium's sigma_t everywhere: camera rays, shadow rays and the cached light grid, through
  // surfaces too. Empty = each material's grey scattering_per_mm + absorption_per_mm (bit for
  // bit what a grey scene always got).
  std::vector<double> extinction_per_mm;
  // Surfaces seen and crossed by camera and light rays (null or empty: none).
  const scene::Surfaces* surfaces = nullptr;
  // Whether opaque surfaces add their own reflected light (false: they only occlude; used for
  // a medium-only basis when a spectral scene renders surfaces in their own basis).
  bool surface_radiance = true;
};

struct RayMarchStats {
  std::uint64_t camera_rays = 0;
  std::uint64_t voxel_steps = 0;   // voxel segments visited by camera rays
  std::uint64_t shadow_steps = 0;  // voxel segments visited by shadow rays
  std::uint64_t shadow_rays = 0;
  std::uint64_t surface_queries = 0;  // Embree ray queries (camera and light paths)
};

// Refuses rigs the integrator cannot simulate, naming what is wrong (ValueError): a camera
// that sees no voxel, a projector that lights none, a camera or divergent projector inside the
// volume, stripe counts that disagree.
void check_rig(const scene::Volume& volume, const geometry::Rig& rig);

// The basis over the camera's superpixels (width x height = superpixel columns x rows).
// Deterministic for any thread count: every superpixel is computed on its own.
StripeBasis build_ray_march_basis(const scene::Volume& volume, const geometry::Rig& rig,
                                  const RayMarchOptions& options, RayMarchStats* stats = nullptr);

}  // namespace hcsl::twin
