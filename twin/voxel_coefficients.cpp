#include "twin/voxel_coefficients.hpp"

#include "core/errors.hpp"

namespace hcsl::twin {

VoxelCoefficients voxel_coefficients(const scene::Volume& volume,
                                     const std::vector<double>& scattering_scale,
                                     const std::vector<double>& extinction_per_mm) {
  if (!scattering_scale.empty() && scattering_scale.size() != volume.materials.size())
    throw ValueError("scattering_scale needs one factor per material");
  if (!extinction_per_mm.empty() && extinction_per_mm.size() != volume.materials.size())
    throw ValueError("extinction_per_mm needs one coefficient per material");
  const std::size_t count = volume.voxel_count();
  VoxelCoefficients c;
  c.scattering_per_mm.assign(count, 0.0f);
  c.extinction_per_mm.assign(count, 0.0f);
  for (std::size_t g = 0; g < volume.materials.size(); ++g) {
    const auto& mat = volume.materials[g];
    const double s =
        mat.material.scattering_per_mm * (scattering_scale.empty() ? 1.0 : scattering_scale[g]);
    const double t =
        extinction_per_mm.empty() ? mat.material.extinction_per_mm() : extinction_per_mm[g];
    const float* rho = mat.density.values.data();
    for (std::size_t v = 0; v < count; ++v) {
      c.scattering_per_mm[v] += static_cast<float>(rho[v] * s);
      c.extinction_per_mm[v] += static_cast<float>(rho[v] * t);
    }
  }
  return c;
}

}  // namespace hcsl::twin
