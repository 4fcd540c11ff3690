#include "recon/reconstruct_report.hpp"

namespace hcsl::recon {

nlohmann::json to_json(const SolveReport& r) {
  return {{"solver", r.solver},
          {"iterations", r.iterations},
          {"seconds", r.seconds},
          {"max_residual", r.max_residual},
          {"objective", r.objective},
          {"rows", r.rows},
          {"rows_converged", r.rows_converged},
          {"rows_certified_unique", r.rows_certified_unique},
          {"rows_noisy", r.rows_noisy},
          {"rows_exact_lp", r.rows_exact_lp},
          {"stopping_measure", r.stopping_measure},
          {"stop_reason", r.stop_reason},
          {"lambda", r.lambda}};
}

nlohmann::json to_json(const SetReport& r) {
  return {{"set", r.set},
          {"patterns", r.patterns},
          {"voxels", r.voxels},
          {"epsilon", r.epsilon},
          {"noise_sigma", r.noise_sigma},
          {"tolerance", r.tolerance},
          {"solve", to_json(r.solve)},
          {"extinction_per_scattering", r.extinction_per_scattering},
          {"attenuation_iterations", r.attenuation.iterations},
          {"attenuation_converged", r.attenuation.converged},
          {"attenuation_stop_reason", r.attenuation.stop_reason},
          {"attenuation_decision", r.attenuation_decision},
          {"attenuation_max_optical_depth", r.attenuation.max_optical_depth},
          {"attenuation_weighted_solves", r.attenuation.solves},
          {"attenuation_relative_change", r.attenuation.relative_change},
          {"saturated_pixels", r.saturated_pixels},
          {"non_finite_pixels", r.non_finite_pixels},
          {"dead_pixels", r.dead_pixels},
          {"missing_measurements", r.missing_measurements},
          {"warnings", r.warnings},
          {"seconds", r.seconds},
          {"operator_bytes", r.operator_bytes},
          {"operator_estimated_bytes", r.operator_estimated_bytes},
          {"operator_build_seconds", r.operator_build_seconds},
          {"operator_footprint", r.operator_footprint},
          {"operator_subpixel_samples", r.operator_subpixel_samples}};
}

nlohmann::json to_json(const ReconstructionReport& r) {
  nlohmann::json sets = nlohmann::json::array();
  for (const auto& s : r.sets) sets.push_back(to_json(s));
  return {{"capture", r.capture},
          {"solver", std::string(to_string(r.solver))},
          {"attenuation_correction", r.attenuation_correction},
          {"sets", sets}};
}

}  // namespace hcsl::recon
