// Light in a homogeneous (piecewise-constant) voxel of optical depth a = sigma_t h: the average
// of exp(-sigma_t s) over the voxel's extent, E(a) = (1 - exp(-a)) / a. Shared by the twin's
// aligned integrator and the reconstruction's attenuation correction (docs/twin.md).
//
// Per-voxel transmittance grids (shared by the ray-march twin's cached light grid and the
// reconstruction's attenuation correction on calibrated rigs): for voxel v with centre c_v and a
// ray from c_v towards a source (the projector's light source, or the camera),
//   T(v) = exp(-tau_v) E(sigma_t,v chord_v),
// tau_v = the optical depth (sigma_t in 1/mm times mm) of every other voxel the ray crosses,
// chord_v = the full chord of v along the ray through its centre (twice the half chord from
// c_v to the face the ray leaves by: a box is symmetric about its centre). Exact for rays along
// a volume axis (then T is the aligned integrator's T1 E(a) or T2 E(a)); for oblique rays E of
// the central chord approximates the voxel-average decay (docs/twin.md measures it).
// InVoxelDecay::box_average replaces E(sigma_t chord) by the exact average over the voxel (a
// cube of side h) of exp(-sigma_t s(p)), s(p) the distance from p to the face the ray leaves by
// along the ray's direction d (in the volume frame): with u = |d| componentwise,
//   P(s > t) = prod_i (1 - t u_i / h) on [0, h / max u],  E_box = 1 - sigma_t int e^(-sigma_t t) P
// (integration by parts; 16-point Gauss-Legendre, the integrand is a cubic times an
// exponential). Along an axis it is E(a); at 45 deg in a face plane the mean depth is
// sqrt(2) h / 3 = 0.47 h where the central chord's E uses 0.71 h, so the central chord
// overstates the decay of oblique light (the twin's shadow rays see the exact one per piece).
// The twin's cached light grid keeps central_chord; recon's attenuation correction uses
// box_average (recon/attenuation.hpp).
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "geometry/camera.hpp"
#include "geometry/projector.hpp"
#include "geometry/voxel_grid.hpp"

namespace hcsl::geometry {

// Stable for a -> 0 (E -> 1, series below 1e-8) and finite for any a >= 0.
inline double decay_average(double a) {
  if (a < 1e-8) return 1.0 - 0.5 * a;
  return -std::expm1(-a) / a;
}

enum class InVoxelDecay { central_chord, box_average };

// E_box above: sigma_t in 1/mm, h in mm, direction any non-zero vector in the volume frame.
// In (0, 1], 1 for sigma_t h = 0; finite for any sigma_t >= 0.
double box_decay_average(double sigma_t_per_mm, double h_mm, const Vec3& direction);

// The ray from a world point towards the source, and how far the source is (infinity: none).
using TowardsSource = std::function<Ray(const Vec3& world, double* max_distance_mm)>;
TowardsSource towards_light(const ProjectorGeometry& projector);
TowardsSource towards_camera(const CameraGeometry& camera);

// T(v) above for every voxel v (index i + nx (j + ny k)) with wanted(v); 0 elsewhere.
// extinction: sigma_t per voxel (1/mm, the same index); mask: the blocks holding any non-zero
// extinction (empty blocks are skipped by the walk). Counts the rays and voxel steps walked.
// Parallel over k slices, each voxel computed on its own: bit-identical for any thread count.
// Instantiated for float (the twin's grids) and double.
template <typename Real>
std::vector<Real> voxel_transmittance_grid(const VolumePlacement& volume, const BlockMask& mask,
                                           const std::vector<Real>& extinction_per_mm,
                                           const TowardsSource& towards,
                                           const std::function<bool(std::size_t)>& wanted,
                                           std::atomic<std::uint64_t>& rays,
                                           std::atomic<std::uint64_t>& steps,
                                           InVoxelDecay decay = InVoxelDecay::central_chord);

}  // namespace hcsl::geometry
