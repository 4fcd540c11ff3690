// Writing a reconstruction: volume.vdb (one float grid per pattern set, scattering depth per
// voxel, plus "<set>_density" when the material's sigma_s is known), reconstruction.json
// (solver, settings, iterations, residuals, timing) and the figures of recon/figures.hpp.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "recon/problem.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

// Column r = k * ny + j of x (nx x R) -> voxel (i, j, k).
scene::DenseGrid to_grid(const Matrix& x, int nx, int ny, int nz);
Matrix from_grid(const scene::DenseGrid& grid);

struct ReconstructedSet {
  std::string name;
  scene::DenseGrid scattering_depth;   // sigma_s h per voxel
  scene::DenseGrid density;            // empty when sigma_s is unknown
  nlohmann::json report;               // solver settings and results
};

}  // namespace hcsl::recon
