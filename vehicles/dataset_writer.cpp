#include "vehicles/dataset_writer.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "core/progress.hpp"
#include "vehicles/samples.hpp"
#include "vehicles/vehicle_mesh.hpp"

namespace hcsl::vehicles {

std::string image_relative_path(int class_index, int index, int digits) {
  const std::string name = class_name(vehicle_class(class_index));
  char number[32];
  std::snprintf(number, sizeof number, "%0*d", digits, index);
  return name + "/" + name + "_" + number + ".png";
}

DatasetSummary write_vehicle_dataset(const DatasetOptions& options,
                                     const std::filesystem::path& out_dir, bool overwrite,
                                     const std::filesystem::path& preview, int preview_columns) {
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
  // Contact sheet: which items go where (row = class, column = slot).
  const int pw = image_width_px(o), ph = image_height_px(o);
  const int columns = preview_columns > 0 ? preview_columns : (pw <= 128 ? 8 : 4);
  std::map<std::size_t, std::pair<int, int>> sheet_slot;
  if (!preview.empty()) {
    std::size_t first = 0;
    for (int c = 0; c < kVehicleClassCount; ++c) {
      const int n = o.counts[static_cast<std::size_t>(c)];
      const int shown = std::min(n, columns);
      for (int k = 0; k < shown; ++k)
        sheet_slot[first + static_cast<std::size_t>(static_cast<long>(k) * n / shown)] = {c, k};
      first += static_cast<std::size_t>(n);
    }
  }
  Image sheet(columns * (pw + 1) - 1, kVehicleClassCount * (ph + 1) - 1,
              static_cast<float>(renderer.value_zero()));
  const auto render_start = std::chrono::steady_clock::now();
  {
    Progress progress(std::string("rendering ") + kind_name(o.kind),
                      static_cast<std::int64_t>(items.size()));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, items.size()), [&](const auto& range) {
      for (std::size_t k = range.begin(); k != range.end(); ++k) {
        if (k % static_cast<std::size_t>(o.shard_count) !=
            static_cast<std::size_t>(o.shard_index - 1))
          continue;  // another shard's image
        const auto [c, i] = items[k];
        Sample s = renderer.render(c, i);
        if (const auto slot = sheet_slot.find(k); slot != sheet_slot.end()) {
          const auto [sr, sc] = slot->second;  // distinct pixels per slot: no race
          for (int row = 0; row < ph; ++row)
            for (int col = 0; col < pw; ++col)
              sheet.at(sr * (ph + 1) + row, sc * (pw + 1) + col) = s.value.at(row, col);
        }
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
  j["value_meaning"] = o.kind == DatasetKind::Chips
                           ? "band radiance minus the background estimate, W/(m^2 sr) = (png / "
                             "65535 - value_zero) * value_scale"
                           : "band radiance, W/(m^2 sr) = (png / 65535 - value_zero) * value_scale";
  j["generator"] = generator_json(o);
  if (o.shard_count > 1) {  // a partial data set: only this shard's images
    j["shard"] = std::to_string(o.shard_index) + "/" + std::to_string(o.shard_count);
    std::vector<nlohmann::json> held;
    for (auto& m : meta)
      if (!m.is_null()) held.push_back(std::move(m));
    meta = std::move(held);
  }
  j[o.kind == DatasetKind::Video ? "frames" : "images"] = meta;
  write_text_file(staged.staging() / "dataset.json", j.dump(1) + "\n");
  if (!preview.empty()) {  // before the commit: a failure here leaves no data set either
    // Stretch between the 0.5 and 99.9 percentiles (hot exhaust pixels would crush the rest),
    // and double narrow sheets (nearest neighbour) so they read well in a document.
    std::vector<float> sorted = sheet.data;
    std::sort(sorted.begin(), sorted.end());
    const float lo = sorted[sorted.size() / 200],
                hi = sorted[sorted.size() - 1 - sorted.size() / 1000];
    const int zoom = sheet.width < 600 ? 2 : 1;
    Image shown(sheet.width * zoom, sheet.height * zoom);
    for (int row = 0; row < shown.height; ++row)
      for (int col = 0; col < shown.width; ++col)
        shown.at(row, col) = sheet.at(row / zoom, col / zoom);
    write_png_normalized(preview, shown, lo, std::max(hi, lo + 1e-6f));
  }
  staged.commit();

  DatasetSummary summary;
  summary.images = static_cast<int>(meta.size());
  summary.width_px = image_width_px(o);
  summary.height_px = image_height_px(o);
  summary.render_seconds = render_s;
  summary.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace hcsl::vehicles
