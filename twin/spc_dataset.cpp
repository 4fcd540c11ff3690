#include "twin/spc_dataset.hpp"

#include <tbb/parallel_for.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "nn/dataset.hpp"
#include "spc/spc_dataset.hpp"
#include "twin/spc_simulate.hpp"

namespace fs = std::filesystem;

namespace hcsl::twin {

SpcDatasetSummary simulate_spc_dataset(const SpcScene& scene, const fs::path& images_dir,
                                       const fs::path& out, bool overwrite) {
  // Read (and check) the whole folder first: sizes, classes, names.
  const nn::Dataset d = nn::read_image_folder(images_dir);
  std::vector<Image> images(static_cast<std::size_t>(d.size()));
  for (std::size_t j = 0; j < images.size(); ++j) {
    int bits = 8;
    images[j] = read_png(images_dir / d.sample_names[j], &bits);
    const float scale = 1.0f / static_cast<float>((1u << bits) - 1u);
    for (float& v : images[j].data) v *= scale;
  }
  // The first capture checks the patterns against the image size before anything is written.
  SpcSimulation first;
  SpcFootprints footprints;
  if (!images.empty()) {
    first = simulate_spc(scene, images[0], 0);  // checks the scene against the image first
    footprints = spc_footprints(scene, images[0].width, images[0].height);
  }
  StagedDirectory staged(out, overwrite);
  for (const auto& c : d.class_names) fs::create_directories(staged.staging() / c);
  tbb::parallel_for(std::size_t{0}, images.size(), [&](std::size_t j) {
    const SpcSimulation sim = j == 0 ? first : simulate_spc(scene, images[j], j, &footprints);
    const fs::path name = fs::path(d.sample_names[j]);
    const fs::path dir = staged.staging() / name.parent_path() / name.stem();
    fs::create_directories(dir);
    write_spc_files(sim, dir);
  });
  SpcDatasetSummary summary;
  summary.captures = static_cast<int>(images.size());
  summary.classes = d.classes();
  if (!images.empty()) {
    summary.width_px = first.capture.width_px;
    summary.height_px = first.capture.height_px;
    summary.readings_per_capture = static_cast<std::int64_t>(first.capture.readings.size());
  }
  nlohmann::json j;
  j["format"] = spc::kSpcDatasetFormatName;
  j["version"] = 1;
  j["classes"] = d.class_names;
  j["images"] = fs::absolute(images_dir).lexically_normal().string();
  j["scene"] = {{"file", scene.file.string()}, {"fnv1a64", scene.file_fnv1a64}};
  j["captures"] = summary.captures;
  write_text_file(staged.staging() / "dataset.json", j.dump(1) + "\n");
  staged.commit();
  return summary;
}

}  // namespace hcsl::twin
