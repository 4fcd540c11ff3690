#include "scene/vehicles/dataset_writer.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/progress.hpp"
#include "scene/vehicles/samples.hpp"
#include "scene/vehicles/vehicle_mesh.hpp"

namespace hcsl::scene::vehicles {

std::string image_relative_path(int class_index, int index, int digits) {
  const std::string name = class_name(vehicle_class(class_index));
  char number[32];
  std::snprintf(number, sizeof number, "%0*d", digits, index);
  return name + "/" + name + "_" + number + ".png";
}

DatasetSummary write_vehicle_dataset(const DatasetOptions& options, const std::filesystem::path& out_dir,
                                     bool overwrite) {
  const auto start = std::chrono::steady_clock::now();
  const DatasetOptions o = resolve(options);
  validate(o);
  const SampleRenderer renderer(o);

  // Flat list of (class, index) in class order.
  std::vector<std::pair<int, int>> items;
  int max_count = 0;
  for (int c = 0; c < kVehicleClassCount; ++c) {
    for (int i = 0; i < o.counts[static_cast<std::size_t>(c)]; ++i) items.emplace_back(c, i);
    max_count = std::max(max_count, o.counts[static_cast<std::size_t>(c)]);
  }
  int digits = 4;
  while (max_count > 1 && std::pow(10.0, digits) < max_count) ++digits;

  StagedDirectory staged(out_dir, overwrite);
  for (int c = 0; c < kVehicleClassCount; ++c)
    std::filesystem::create_directory(staged.staging() / class_name(vehicle_class(c)));

  std::vector<nlohmann::json> meta(items.size());
  const auto render_start = std::chrono::steady_clock::now();
  {
    Progress progress(std::string("rendering ") + kind_name(o.kind), static_cast<std::int64_t>(items.size()));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items.size()), [&](const auto& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k) {
        const auto [c, i] = items[k];
        Sample s = renderer.render(c, i);
        for (float& v : s.value.data) v *= 65535.0f;
        const std::string rel = image_relative_path(c, i, digits);
        write_png(staged.staging() / rel, s.value, 16);
        s.meta["file"] = rel;
        meta[k] = std::move(s.meta);
        progress.step();
      }
    });
    progress.finish();
  }
  const double render_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();

  nlohmann::json j;
  j["format"] = "hcsl-dataset";
  j["version"] = 1;
  j["kind"] = kind_name(o.kind);
  nlohmann::json classes = nlohmann::json::array();
  for (int c = 0; c < kVehicleClassCount; ++c) classes.push_back(class_name(vehicle_class(c)));
  j["classes"] = classes;
  j["image_size"] = {image_height_px(o), image_width_px(o)};
  j["count_per_class"] = o.counts;
  j["bits"] = 16;
  j["value_scale"] = renderer.value_scale();
  j["value_zero"] = renderer.value_zero();
  j["value_meaning"] =
      o.kind == DatasetKind::Chips
          ? "band radiance minus the background estimate, W/(m^2 sr) = (png / 65535 - value_zero) * value_scale"
          : "band radiance, W/(m^2 sr) = (png / 65535 - value_zero) * value_scale";
  j["generator"] = generator_json(o);
  j[o.kind == DatasetKind::Video ? "frames" : "images"] = meta;
  write_text_file(staged.staging() / "dataset.json", j.dump(1) + "\n");
  staged.commit();

  DatasetSummary summary;
  summary.images = static_cast<int>(items.size());
  summary.width_px = image_width_px(o);
  summary.height_px = image_height_px(o);
  summary.render_seconds = render_s;
  summary.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hcsl::scene::vehicles
