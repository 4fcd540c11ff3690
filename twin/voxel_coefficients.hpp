// The per-voxel coefficients both ray-based integrators march through: for voxel v,
//   sigma_s(v) = sum_g rho_g(v) sigma_s,g c_g,   sigma_t(v) = sum_g rho_g(v) sigma_t,g    (1/mm)
// with rho_g the density grid of material g, sigma_s,g / sigma_t,g its scattering and extinction
// per mm at unit density and c_g the basis' scattering scale (empty = 1 for every material;
// twin/simulate.cpp's per-material bases). With spectral extinction sigma_t,g is the pattern
// set's band-effective extinction (optics/white_projector.hpp PatternSetSpec::
// material_extinction_per_mm, the values the aligned integrator uses); empty = each material's
// grey sigma_s + sigma_a. Float storage, summed in material order: the ray-march and
// path-tracer media are bit-identical for the same volume.
#pragma once

#include <vector>

#include "scene/volume.hpp"

namespace hcsl::twin {

struct VoxelCoefficients {
  std::vector<float> scattering_per_mm;  // voxel_count(), index i + nx (j + ny k)
  std::vector<float> extinction_per_mm;
};

// scattering_scale, extinction_per_mm: empty or one value per material (ValueError otherwise).
VoxelCoefficients voxel_coefficients(const scene::Volume& volume,
                                     const std::vector<double>& scattering_scale,
                                     const std::vector<double>& extinction_per_mm = {});

}  // namespace hcsl::twin
