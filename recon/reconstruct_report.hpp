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
  SolveReport solve;  // the last solve (the final weighted one when correcting)
  double extinction_per_scattering = 1.0;
  AttenuationReport attenuation;
  std::string attenuation_decision;  // on/off for this set and why
  long saturated_pixels = 0;         // censored (recon/pixel_mask.hpp)
  long non_finite_pixels = 0;        // masked on request
  long dead_pixels = 0;              // marked in the capture's dead_pixel_mask (per frame)
  long missing_measurements = 0;     // superpixel measurements without a valid pixel
  std::vector<std::string> warnings;
  double seconds = 0.0;
  // The measurement operator of a calibrated (v2) capture (recon/light_transport.hpp): bytes
  // held, the up-front estimate of the build's peak, and the build time (0 on aligned captures).
  double operator_bytes = 0.0;
  double operator_estimated_bytes = 0.0;
  double operator_build_seconds = 0.0;
  // Its footprint model ("frustum" or "point-samples"; empty on aligned captures) and, for
  // point-samples, S (S x S rays per superpixel; 0 otherwise).
  std::string operator_footprint;
  int operator_subpixel_samples = 0;
};

struct ReconstructionReport {
  std::string capture;  // the capture directory
  Solver solver = Solver::kNonnegL1;
  // The mode asked for: "auto", "on" or "off" (each set's report holds the decision taken).
  std::string attenuation_correction = "auto";
  std::vector<SetReport> sets;
};

nlohmann::json to_json(const SolveReport& report);
nlohmann::json to_json(const SetReport& report);
nlohmann::json to_json(const ReconstructionReport& report);

}  // namespace hcsl::recon
