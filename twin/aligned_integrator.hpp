// The aligned integrator (Gu et al. 2008 geometry): orthographic projector and camera along
// orthogonal volume axes. Light travels along +z from the z = 0 face, stripes are numbered along
// x, the camera looks along +x from the x = 0 side; superpixel (row k, column j) sees the voxel
// row (., j, k).
//
// Single scattering, thesis eq. 7, per superpixel averaged over its footprint:
//   I(j,k) = (1/h) int_{kh}^{(k+1)h} dz int_0^{nx h} L(x) sigma_s(x,j,z) exp(-tau1 - tau2) dx
// For piecewise-constant voxels both transmittances are exponentials inside a voxel, so the
// integral is exact voxel by voxel: with a = sigma_t h and E(a) = (1 - exp(-a)) / a,
//   w(i,j,k) = sigma_s h * T1(i,j,k) E(a) * T2(i,j,k) E(a),
// T1 = exp(-sum_{k'<k} sigma_t h) (light entering the voxel), T2 = exp(-sum_{i'<i} sigma_t h)
// (towards the camera). One E(a) is the exact path integral through the voxel along x, the other
// the exact average of the light's decay over the footprint along z. Without attenuation
// (eq. 8) w = sigma_s h. The phase function is isotropic and the scattering angle fixed
// (pi/2), so p = 1/(4 pi) is a constant factor applied with the radiometry.
//
// Spectral extinction: sigma_t is per band (AlignedOptions::extinction_per_mm), one basis per
// pattern set then; within a band it is the band-effective (photon-weighted mean) coefficient.
//
// The basis B(s, p) = sum_i f(s, i) w(i, p), f = fraction of voxel i covered by stripe s, holds
// everything that does not depend on the pattern; a pattern's image is sum_s code_s B(s, p).
#pragma once

#include <vector>

#include "scene/volume.hpp"
#include "twin/stripe_basis.hpp"

namespace hcsl::twin {

struct AlignedOptions {
  AlignedOptions(bool attenuation_on = true, std::vector<double> scale = {})
      : attenuation(attenuation_on), scattering_scale(std::move(scale)) {}
  bool attenuation = true;
  // Per material (volume order): the factor on its scattering coefficient for this basis (a
  // pattern set's band seen by a spectral material); extinction is unchanged (the dye absorbs
  // what it does not scatter). Empty = 1 for every material.
  std::vector<double> scattering_scale;
  // Per material (volume order): the extinction coefficient sigma_t at unit density (1/mm) the
  // light of this basis's band sees (spectral extinction: the material's sigma_t(lambda) weighted
  // by the band's photon spectrum, optics/white_projector.hpp material_extinction_per_mm). Empty
  // = each material's grey scattering_per_mm + absorption_per_mm (bit for bit what a grey scene
  // always got).
  std::vector<double> extinction_per_mm;
};

// The aligned integrator: the basis for the aligned layout (superpixels = ny x nz voxel rows).
StripeBasis build_aligned_basis(const scene::Volume& volume, int stripes,
                                const AlignedOptions& options);

}  // namespace hcsl::twin
