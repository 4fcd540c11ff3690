// Figures of merit a study records per point and seed, and which way is better.
//   relative_l2     ||v - t||_2 / ||t||_2 per pattern set (recon/evaluate.hpp), and their mean
//   psnr_db         20 log10(max t / RMSE) per set, and the mean
//   iou             occupancy intersection over union per set, and the mean
//   structures      per set and structure N (recon/evaluate.hpp's planes_along_x):
//                   fraction_recovered and mass_ratio
//   acquisition_s   simulated acquisition time: sum over sets of exposure_s x patterns (s;
//                   dark frames and DMD switching not counted)
//   twin_seconds    wall time of building the point's scene and simulating it (s; varies)
//   recon_seconds   wall time of reading the capture and reconstructing it (s; varies)
//   unmixing_error  mean over materials of the relative L2 of each unmixed density against its
//                   truth grid (the per-material columns are "<material>.relative_l2" etc.)
//   response_condition  condition number of the unit-column response matrix R (J x K)
// The last two are recorded by the points that unmix (solver "unmix": true and a scene whose
// capture carries responses for K materials in J >= K sets) and refused when no point does;
// classification_accuracy belongs to a set-up a study of a scene (simulate -> reconstruct)
// does not have. Both refusals come before any point runs.
#pragma once

#include <string>
#include <string_view>

namespace hcsl::study {

enum class Figure {
  kRelativeL2,
  kPsnrDb,
  kIou,
  kStructures,
  kAcquisitionSeconds,
  kTwinSeconds,
  kReconSeconds,
  kUnmixingError,
  kResponseCondition,
  kClassificationAccuracy,
};

std::string_view to_string(Figure figure);
// Throws ValueError naming the text and the known names.
Figure figure_from_string(std::string_view text);
// Whether a scene study (simulate -> reconstruct -> evaluate) produces the figure.
bool scene_study_produces(Figure figure);

// How a column of the results table compares: kLower for errors and times, kHigher for PSNR,
// IoU and recovered fractions, kCloserToOne for mass ratios. Decided by the column name's last
// segment ("red.relative_l2" -> relative_l2).
enum class Better { kLower, kHigher, kCloserToOne };
Better better_direction(std::string_view column);
std::string_view to_string(Better better);

}  // namespace hcsl::study
