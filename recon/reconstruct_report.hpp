// What a reconstruction reports, per pattern set and for the whole capture, as plain structs;
// to_json turns them into reconstruction.json at the edge (recon/reconstruct.cpp's writer and the
// CLI), with the keys listed in docs/reconstruction.md.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "recon/attenuation.hpp"
#include "recon/solve_options.hpp"
#include "recon/solver.hpp"

namespace hcsl::recon {

struct SetReport {
  std::string set;
  int patterns = 0;
  std::array<int, 3> voxels{};
  double epsilon = 0.0;      // data-fit radius per row (scattering depth)
  double noise_sigma = 0.0;  // one measurement, scattering depth
  double tolerance = 0.0;
  SolveReport solve;         // the last solve (the final weighted one when correcting)
  double extinction_per_scattering = 1.0;
  AttenuationReport attenuation;
  std::vector<std::string> warnings;
  double seconds = 0.0;
};

struct ReconstructionReport {
  std::string capture;  // the capture directory
  Solver solver = Solver::kNonnegL1;
  bool attenuation_correction = false;  // the decision taken (auto resolved)
  std::string attenuation_decision;     // why (e.g. "auto: provenance says not attenuated")
  std::vector<SetReport> sets;
};

nlohmann::json to_json(const SolveReport& report);
nlohmann::json to_json(const SetReport& report);
nlohmann::json to_json(const ReconstructionReport& report);

}  // namespace hcsl::recon
