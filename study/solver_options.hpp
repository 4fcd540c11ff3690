// A study's reconstruction options: the "solver" object of a study file, after its point's
// solver.K changes, as recon::ReconstructOptions. Keys (all optional; docs/studies.md):
//   name                    "l1" (default), "ls", "nnls", "tv", "tv3d", "l1-constrained"
//                           (recon/solver.hpp)
//   epsilon                 data-fit radius per row (scattering depth, >= 0) or "auto"
//   tolerance               relative solver tolerance (> 0; default recon::default_tolerance)
//   tv_weight               TV lambda (> 0; default from the noise level)
//   max_iterations          >= 1 (default 5000)
//   attenuation_correction  "auto" (default), "on", "off"
//   extinction_ratio        (sigma_s + sigma_a) / sigma_s >= 1 (default from the ground truth)
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "recon/reconstruct.hpp"

namespace hcsl::study {

// Throws ConfigError naming `source_name` and the key for an unknown key or a bad value.
recon::ReconstructOptions parse_solver_options(const nlohmann::json& solver,
                                               const std::string& source_name);

}  // namespace hcsl::study
