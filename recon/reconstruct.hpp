// hcsl reconstruct: a capture directory -> volumes (one per pattern set), a report and figures.
// The same path serves captures from the real instrument and from the twin. Every choice left
// open (std::nullopt) is resolved here and recorded in the report:
//   epsilon                    sigma sqrt(M) from the camera model (recon/problem.hpp)
//   tolerance                  default_tolerance(solver) (recon/solver.hpp)
//   tv_weight                  from the noise level (recon/tv.hpp)
//   attenuation_correction     auto: see ReconstructOptions
//   extinction_per_scattering  from the capture's ground truth (one material), else 1
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/capture.hpp"
#include "recon/attenuation.hpp"
#include "recon/light_transport.hpp"
#include "recon/problem.hpp"
#include "recon/reconstruct_report.hpp"
#include "recon/solve_options.hpp"
#include "recon/solver.hpp"
#include "recon/unmixing.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

struct ReconstructOptions {
  Solver solver = Solver::kNonnegL1;
  std::optional<double> epsilon;    // data-fit radius per row, >= 0
  std::optional<double> tolerance;  // relative solver tolerance, > 0
  std::optional<double> tv_weight;  // TV lambda, > 0
  int max_iterations = 5000;
  // nullopt = auto: as the capture's provenance says when it has one (simulated with or without
  // attenuation); without provenance (a real or foreign capture) on only when the optical depth
  // estimated from the uncorrected solution, max_optical_depth (recon/attenuation.hpp), is at
  // least kNegligibleOpticalDepth (below it the correction changes values by < 1 %). The
  // decision is logged and recorded per set.
  std::optional<bool> attenuation_correction;
  std::optional<double> extinction_per_scattering;  // (sigma_s + sigma_a) / sigma_s, >= 1
  std::vector<std::string> sets;                    // empty: every pattern set
  // Calibrated (v2) captures: the light-transport operator's footprint model
  // (recon/light_transport.hpp); nullopt = auto = frustum (exact footprints), and S x S rays per
  // superpixel, 1..16, for the point-samples model.
  std::optional<FootprintModel> light_transport_footprint;
  int light_transport_samples = 1;
  PreprocessOptions preprocess;
  AttenuationOptions attenuation;  // its extinction_per_scattering is set per set
  std::function<void(double fraction_done)> progress;  // empty: a progress bar on a terminal
  // Joint spectral unmixing (recon/unmixing.hpp): nullopt = auto, on when the capture carries
  // material responses for K materials and J >= K of the chosen sets (attenuated or not: the
  // joint problem corrects attenuation as attenuation_correction says); true = required
  // (refused with the reason otherwise); false = per-set volumes.
  std::optional<bool> unmix;
};

// "auto" -> nullopt, "on" -> true, "off" -> false; throws ValueError naming the text otherwise.
std::optional<bool> attenuation_mode_from_string(std::string_view text);
std::string_view attenuation_mode_to_string(const std::optional<bool>& mode);

// The extinction ratio (sigma_s + sigma_a) / sigma_s of a set's attenuation correction: the
// option when given, else from the capture's ground truth (a spectral set: the material its
// band sees most; one material: its own), else 1.
double extinction_ratio(const Capture& capture, const ReconstructOptions& options,
                        const std::string& set_name);

// Throws ValueError naming the option and the expected range for a value out of range (NaN
// included): epsilon >= 0, tolerance > 0, tv_weight > 0, extinction ratio >= 1, finite.
void validate(const ReconstructOptions& options);

struct ReconstructedSet {
  std::string name;
  scene::DenseGrid scattering_depth;  // sigma_s h per voxel
  scene::DenseGrid density;           // empty when sigma_s is unknown
};

// Sets set.density from set.scattering_depth when the capture's ground truth states a single
// sigma_s (density = depth / (sigma_s h)); leaves it empty otherwise.
void fill_density(const Capture& capture, double voxel_size_mm, ReconstructedSet& set);

struct Reconstruction {
  std::vector<ReconstructedSet> sets;      // empty when unmixed
  std::optional<UnmixingResult> unmixing;  // one density per material instead of sets
  ReconstructionReport report;             // to_json(report) is reconstruction.json
};

// Bytes the reconstruction of one set needs at its peak (Y, X and the solver's working copies;
// an estimate within ~2x; a calibrated capture: estimate_calibrated_memory_bytes, the
// light-transport operator included). reconstruct_capture refuses a set whose estimate exceeds the
// memory available (scene::available_memory_bytes), naming both.
double estimate_memory_bytes(const Capture& capture, const ReconstructOptions& options,
                             const std::string& set_name);

Reconstruction reconstruct_capture(const Capture& capture, const ReconstructOptions& options);

// Writes OUT (atomically): volume.vdb (one float grid per set, scattering depth per voxel, plus
// "<set>_density" when the material's sigma_s is known; unmixed: one density grid per material,
// named after it), reconstruction.json, the figures of
// recon/figures.hpp per set, and, when the capture has a ground truth, evaluation.json. Returns
// the evaluation table text (empty if none).
std::string write_reconstruction(const std::filesystem::path& out, const Capture& capture,
                                 const Reconstruction& reconstruction, bool overwrite);

}  // namespace hcsl::recon
