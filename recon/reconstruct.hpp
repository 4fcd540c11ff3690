// hcsl reconstruct: a capture directory -> volumes (one per pattern set), a JSON report and
// figures. The same path serves captures from the real instrument and from the twin.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.hpp"
#include "recon/attenuation.hpp"
#include "recon/output.hpp"
#include "recon/solvers.hpp"

namespace hcsl::recon {

struct ReconstructOptions {
  std::string solver = "l1";  // l1 | ls | nnls | tv | tv3d
  double epsilon = -1.0;      // data-fit radius per row; < 0: sigma sqrt(M) from the camera model
  // Attenuation correction: -1 auto (on unless the capture's provenance says the data were
  // simulated without attenuation), 0 off, 1 on.
  int attenuation_correction = -1;
  double extinction_per_scattering = -1.0;  // < 0: from ground_truth (one material), else 1
  std::vector<std::string> sets;            // empty: every pattern set
  SolveOptions solve;
  PreprocessOptions preprocess;
  AttenuationOptions attenuation;
};

struct Reconstruction {
  std::vector<ReconstructedSet> sets;
  nlohmann::json report;  // everything that goes into reconstruction.json
};

Reconstruction reconstruct_capture(const Capture& capture, const ReconstructOptions& options);

// Writes OUT (atomically): volume.vdb, reconstruction.json, figures per set, and, when the
// capture has a ground truth, evaluation.json. Returns the evaluation table text (empty if none).
std::string write_reconstruction(const std::filesystem::path& out, const Capture& capture,
                                 const Reconstruction& reconstruction, bool overwrite);

}  // namespace hcsl::recon
