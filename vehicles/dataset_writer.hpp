// Writes a synthetic vehicle data set as a directory (the layout hcsl classify reads):
//   OUT/<class>/<class>_NNNN.png   16-bit grayscale, all the same size
//   OUT/dataset.json               format "hcsl-dataset" version 1: classes (index order),
//                                  image_size [h, w], count_per_class, value_scale/value_zero,
//                                  generator (every option, seed, hcsl version), and one entry
//                                  per image ("images"; "frames" for video) with its pose.
// Staged under a temporary sibling and renamed into place: a failed run leaves nothing. The
// bytes depend only on the options and seed, never on the thread count.
#pragma once

#include <filesystem>
#include <string>

#include "vehicles/dataset_options.hpp"

namespace hcsl::vehicles {

struct DatasetSummary {
  int images = 0;
  int width_px = 0, height_px = 0;
  double render_seconds = 0.0;  // rendering and writing the images
  double total_seconds = 0.0;
};

// `options` need not be resolved; they are resolved and validated before anything is written.
// preview (optional): also write an 8-bit contact sheet there, one row per class with up to
// preview_columns images evenly spread over the class (0: 8 for images up to 128 px wide, else
// 4), 1 px gaps, stretched between the 0.5 and 99.9 percentiles.
// Throws ValueError / IoError.
DatasetSummary write_vehicle_dataset(const DatasetOptions& options,
                                     const std::filesystem::path& out_dir, bool overwrite,
                                     const std::filesystem::path& preview = {},
                                     int preview_columns = 0);

// Name of image `index` of class `class_index` relative to OUT
// ("compact_sedan/compact_sedan_0007.png").
std::string image_relative_path(int class_index, int index, int digits = 4);

}  // namespace hcsl::vehicles
