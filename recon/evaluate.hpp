// Evaluation of a reconstructed volume against the ground truth (truth.vdb of a simulated
// capture): global error metrics and the recovery of individual structures (thesis ch. 4: the
// two planes of the black-and-white target, each with a "C" cut out of it).
//
// Both grids are DenseGrids of per-voxel values in the same units (for the aligned problem the
// scattering depth sigma_s * h, or densities), voxel (i, j, k) = (x, y, z), x fastest.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "scene/volume.hpp"

namespace hcsl::recon {

using scene::DenseGrid;

// A structure of the truth: a named set of voxels (linear indices DenseGrid::index(i, j, k),
// ascending), e.g. one plane of the thesis target. 8 bytes per voxel.
struct Structure {
  std::string name;
  std::vector<std::size_t> voxels;
};

// How much of one structure a reconstruction recovered, at the evaluation threshold.
struct StructureRecovery {
  std::string name;
  std::size_t voxels = 0;            // voxels of the structure
  std::size_t occupied_voxels = 0;   // of them truly occupied: truth > threshold
  std::size_t recovered_voxels = 0;  // of the occupied ones, reconstruction > threshold
  // recovered_voxels / occupied_voxels (1 when the structure has no occupied voxel: nothing to
  // recover).
  double fraction_recovered = 1.0;
  double true_mass = 0.0;       // sum of the truth over the structure's voxels
  double recovered_mass = 0.0;  // sum of the reconstruction over the same voxels
  // recovered_mass / true_mass; when true_mass is 0 the ratio is recovered_mass itself (1 when
  // both are 0), so it stays finite (same convention as Metrics::relative_l2).
  double mass_ratio = 1.0;
};

struct Metrics {
  // ||v - t||_2 / ||t||_2. When the truth is all zero: ||v||_2 (the absolute error, so the value
  // stays finite; 0 for an all-zero reconstruction).
  double relative_l2 = 0.0;
  // 20 log10(max(t) / RMSE), RMSE over all voxels. RMSE = 0 (exact reconstruction): capped at
  // 999 dB; max(t) <= 0 with RMSE > 0: -999 dB (no signal to speak of).
  double psnr_db = 0.0;
  // |{v > thr} and {t > thr}| / |{v > thr} or {t > thr}|; 1 when the union is empty.
  double iou = 1.0;
  double threshold = 0.0;  // the occupancy threshold used (default 0.5 max(t))
  std::vector<StructureRecovery> structures;
};

// The thesis target's planes: the truth's occupied voxels (truth > 0) grouped by maximal runs
// of consecutive non-empty x-slices (an x-slice is non-empty when any of its voxels is > 0).
// Each run is one structure named "plane N (x A-B)", N = 1, 2, ... from the front (small x,
// nearest the camera, which looks along +x) to the back; A-B the run's x-slice range, inclusive.
std::vector<Structure> planes_along_x(const DenseGrid& truth);

// Structures from a labelled mask: labels holds integer labels (as floats); voxels with label 0
// are background, each positive label L is one structure named "label L", in ascending order.
// Throws ValueError for a label that is negative, not an integer or not finite.
std::vector<Structure> structures_from_labels(const DenseGrid& labels);

// Metrics of `volume` against `truth`, with the per-structure recovery of `structures`.
// threshold < 0 selects the default 0.5 max(t). Throws ValueError naming both sizes when the
// grids differ in size, for non-finite voxel values (naming the first such voxel), for a NaN
// threshold, and for a structure voxel index outside the grid.
Metrics evaluate(const DenseGrid& volume, const DenseGrid& truth,
                 const std::vector<Structure>& structures, double threshold = -1.0);
// Same, with structures = planes_along_x(truth).
Metrics evaluate(const DenseGrid& volume, const DenseGrid& truth, double threshold = -1.0);

// A reconstruction file against a ground-truth file (`hcsl evaluate`), voxel by voxel.
struct FileEvaluation {
  std::string volume_grid, truth_grid;  // the grids compared
  std::array<int, 3> voxels{0, 0, 0};   // their common size
  double voxel_size_mm = 0.0;           // and voxel size
  Metrics metrics;
};
// volume_grid empty: the volume's first "*_density" grid, else its first grid; truth_grid
// empty: the truth's first grid. Structures = planes_along_x(truth). The two grids must have
// the same size and voxel size (1e-6 relative): otherwise a ValueError naming both files, both
// grids and both sizes (a 16^3 reconstruction is never compared with a 32^3 truth). Throws
// IoError / ValueError for unreadable files and missing grids, as scene/vdb_io.hpp.
FileEvaluation evaluate_files(const std::filesystem::path& volume_path,
                              const std::string& volume_grid,
                              const std::filesystem::path& truth_path,
                              const std::string& truth_grid, double threshold = -1.0);

// Pretty-printed JSON (2-space indent): relative_l2, psnr_db, iou, threshold and structures
// (one object per structure with every StructureRecovery field).
std::string metrics_json(const Metrics& metrics);

// A short aligned text table for terminals and logs (ends with a newline).
std::string metrics_table(const Metrics& metrics);

}  // namespace hcsl::recon
