// A labelled image folder (DIR/<class>/*.png, nn/dataset.hpp; e.g. `hcsl dataset vehicles`)
// through the twin's single-pixel camera: one SPC capture per image, the layout
// spc/spc_dataset.hpp reads for classification from the readings,
//   OUT/<class>/<image stem>/capture.json (+ truth.exr, effective_photons.exr)
//   OUT/dataset.json  {"format": "hcsl-spc-dataset", "version": 1, "classes": [...],
//                      "images": the source folder, "scene": the scene file and its hash}
// Image j (in the folder's order: classes, then file names) has value v = stored / (2^bits - 1)
// and draws its detector noise from sample stream j (twin/spc_simulate.hpp), so the result does
// not depend on the thread count. Staged and renamed into place: a failure leaves nothing.
#pragma once

#include <filesystem>

#include "twin/spc_scene.hpp"

namespace hcsl::twin {

struct SpcDatasetSummary {
  int captures = 0;
  int classes = 0;
  int width_px = 0, height_px = 0;  // pattern size
  std::int64_t readings_per_capture = 0;
};

SpcDatasetSummary simulate_spc_dataset(const SpcScene& scene,
                                       const std::filesystem::path& images_dir,
                                       const std::filesystem::path& out, bool overwrite);

}  // namespace hcsl::twin
