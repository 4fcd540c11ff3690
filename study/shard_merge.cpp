#include "study/shard_merge.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <tuple>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/errors.hpp"
#include "nn/classifier.hpp"
#include "nn/measurement.hpp"
#include "nn/sweep.hpp"
#include "study/shard.hpp"

namespace hcsl::study {

namespace fs = std::filesystem;

std::string_view to_string(ShardOutputKind kind) {
  switch (kind) {
    case ShardOutputKind::kStudy:
      return "study";
    case ShardOutputKind::kDataset:
      return "dataset";
    case ShardOutputKind::kClassifySweep:
      return "classify sweep";
  }
  return "?";
}

ShardOutputKind shard_output_kind(const fs::path& dir) {
  if (fs::is_regular_file(dir / "manifest.json")) return ShardOutputKind::kStudy;
  if (fs::is_regular_file(dir / "dataset.json")) return ShardOutputKind::kDataset;
  if (fs::is_regular_file(dir / "sweep.json")) return ShardOutputKind::kClassifySweep;
  throw IoError(dir.string(),
                "not a shard output: expected manifest.json (hcsl study), dataset.json (hcsl "
                "dataset vehicles) or sweep.json (hcsl classify sweep)");
}

namespace {

// One shard's JSON file split into what every shard of the run shares (the header), its
// shard and its items.
struct ShardFile {
  fs::path dir;
  nlohmann::json header;
  Shard shard;
  nlohmann::json items;
};

ShardFile read_shard_file(const fs::path& dir, const char* name, const char* format,
                          const std::vector<std::string>& item_keys) {
  const fs::path file = dir / name;
  ShardFile s;
  s.dir = dir;
  s.header = ConfigNode::load_file(file).json();
  if (!s.header.is_object() || s.header.value("format", std::string()) != format)
    throw ConfigError(file.string(), 0, "format", std::string("expected \"") + format + "\"");
  if (auto it = s.header.find("shard"); it != s.header.end()) {
    if (!it->is_string()) throw ConfigError(file.string(), 0, "shard", "expected a \"K/N\" string");
    try {
      s.shard = parse_shard(it->get<std::string>());
    } catch (const ValueError& e) {
      throw ConfigError(file.string(), 0, "shard", e.what());
    }
    s.header.erase(it);
  }
  for (const auto& key : item_keys)
    if (auto it = s.header.find(key); it != s.header.end()) {
      if (!it->is_array()) throw ConfigError(file.string(), 0, key, "expected an array");
      s.items = std::move(*it);
      s.header.erase(it);
    }
  if (s.items.is_null())
    throw ConfigError(file.string(), 0, item_keys.front(), "missing (expected an array)");
  return s;
}

// Every shard of one run, each once: throws naming the directory otherwise. Returns the files
// in shard order.
std::vector<ShardFile> check_shards(std::vector<ShardFile> files, const char* name) {
  if (files.empty()) throw ValueError("merge: no shard directories given");
  const ShardFile& first = files.front();
  std::map<int, const ShardFile*> by_index;
  for (const auto& f : files) {
    const std::string file = (f.dir / name).string();
    if (f.header != first.header) {
      std::string key = "?";
      for (const auto& [k, v] : f.header.items())
        if (!first.header.contains(k) || first.header.at(k) != v) key = k;
      for (const auto& [k, v] : first.header.items())
        if (!f.header.contains(k)) key = k;
      throw ConfigError(file, 0, key,
                        "differs from " + (first.dir / name).string() +
                            ": the directories are not shards of one run");
    }
    if (f.shard.count != first.shard.count)
      throw ConfigError(
          file, 0, "shard",
          fmt::format("{} where {} has {}: shards of different splits", to_string(f.shard),
                      (first.dir / name).string(), to_string(first.shard)));
    auto [it, inserted] = by_index.emplace(f.shard.index, &f);
    if (!inserted)
      throw ConfigError(file, 0, "shard",
                        fmt::format("shard {} is given twice (also as {})", to_string(f.shard),
                                    it->second->dir.string()));
  }
  for (int k = 1; k <= first.shard.count; ++k)
    if (!by_index.count(k))
      throw ValueError(fmt::format("merge: shard {}/{} is missing (given: {} directories)", k,
                                   first.shard.count, files.size()));
  std::sort(files.begin(), files.end(),
            [](const ShardFile& a, const ShardFile& b) { return a.shard.index < b.shard.index; });
  return files;
}

}  // namespace

std::size_t merge_dataset_shards(const std::vector<fs::path>& shard_dirs, const fs::path& out,
                                 bool overwrite) {
  std::vector<ShardFile> files;
  for (const auto& dir : shard_dirs)
    files.push_back(read_shard_file(dir, "dataset.json", "hcsl-dataset", {"images", "frames"}));
  files = check_shards(std::move(files), "dataset.json");
  const nlohmann::json& header = files.front().header;
  const std::string file0 = (files.front().dir / "dataset.json").string();
  // The whole set's order: class by class (the "classes" order), then by file name (the
  // numbers are zero-padded to one width, so names sort as numbers).
  std::map<std::string, std::size_t> class_index;
  const auto& classes = header.at("classes");
  for (std::size_t c = 0; c < classes.size(); ++c) class_index[classes[c].get<std::string>()] = c;
  struct Item {
    std::size_t class_index;
    std::string file;
    const fs::path* dir;
    nlohmann::json meta;
  };
  std::vector<Item> items;
  for (const auto& f : files)
    for (const auto& meta : f.items) {
      const std::string where = (f.dir / "dataset.json").string();
      if (!meta.is_object() || !meta.contains("file") || !meta.at("file").is_string())
        throw ConfigError(where, 0, "images[].file", "expected a string on every image");
      const std::string rel = meta.at("file").get<std::string>();
      const auto slash = rel.find('/');
      const auto c = class_index.find(rel.substr(0, slash));
      if (slash == std::string::npos || c == class_index.end() || rel.find("..") != rel.npos)
        throw ConfigError(where, 0, "images[].file",
                          "\"" + rel + "\": expected <class>/<name>.png with a listed class");
      if (!fs::is_regular_file(f.dir / rel))
        throw IoError((f.dir / rel).string(), "listed in " + where + " but missing");
      items.push_back({c->second, rel, &f.dir, meta});
    }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    return std::tie(a.class_index, a.file) < std::tie(b.class_index, b.file);
  });
  for (std::size_t i = 1; i < items.size(); ++i)
    if (items[i].file == items[i - 1].file)
      throw ConfigError((*items[i].dir / "dataset.json").string(), 0, "images",
                        "\"" + items[i].file + "\" is also listed by " +
                            (*items[i - 1].dir / "dataset.json").string());
  std::size_t expected = 0;
  for (const auto& n : header.at("count_per_class")) expected += n.get<std::size_t>();
  if (items.size() != expected)
    throw ConfigError(
        file0, 0, "count_per_class",
        fmt::format("the shards list {} images, the data set has {}", items.size(), expected));

  StagedDirectory staged(out, overwrite);
  for (const auto& name : classes) fs::create_directory(staged.staging() / name.get<std::string>());
  nlohmann::json merged = header;
  nlohmann::json list = nlohmann::json::array();
  for (auto& item : items) {
    fs::copy_file(*item.dir / item.file, staged.staging() / item.file);
    list.push_back(std::move(item.meta));
  }
  merged[header.value("kind", std::string()) == "video" ? "frames" : "images"] = std::move(list);
  write_text_file(staged.staging() / "dataset.json", merged.dump(1) + "\n");
  staged.commit();
  return items.size();
}

std::size_t merge_sweep_shards(const std::vector<fs::path>& shard_dirs, const fs::path& out,
                               bool overwrite) {
  std::vector<ShardFile> files;
  for (const auto& dir : shard_dirs)
    files.push_back(read_shard_file(dir, "sweep.json", "hcsl-classify-sweep", {"rows"}));
  files = check_shards(std::move(files), "sweep.json");
  const nlohmann::json& header = files.front().header;
  const std::string file0 = (files.front().dir / "sweep.json").string();
  if (!header.contains("points"))
    throw ConfigError(file0, 0, "points",
                      "missing: written by an hcsl older than shard merging (rerun the sweep)");
  nn::SweepConfig config;
  std::vector<std::pair<std::size_t, nn::SweepRow>> rows;  // (point, row)
  try {
    const auto& points = header.at("points");
    config.fractions = points.at("fractions").get<std::vector<double>>();
    config.repeats = points.at("repeats").get<int>();
    config.base.seed = points.at("first_seed").get<std::uint64_t>();
    config.base.trainer = nn::trainer_from_string(header.at("trainer").get<std::string>());
    config.base.kind =
        nn::measurement_kind_from_string(header.at("measurement_kind").get<std::string>());
    config.noise_domain =
        nn::noise_domain_from_string(header.at("noise_domain").get<std::string>());
    for (const auto& f : files)
      for (const auto& j : f.items) {
        nn::SweepRow r = nn::sweep_row_from_json(j);
        const auto fraction =
            std::find(config.fractions.begin(), config.fractions.end(), r.fraction);
        if (fraction == config.fractions.end() || r.seed < config.base.seed ||
            r.seed - config.base.seed >= static_cast<std::uint64_t>(config.repeats))
          throw ConfigError((f.dir / "sweep.json").string(), 0, "rows",
                            fmt::format("a row (M/N {}, seed {}) outside the sweep's points",
                                        r.fraction, r.seed));
        const std::size_t point =
            static_cast<std::size_t>(r.seed - config.base.seed) * config.fractions.size() +
            static_cast<std::size_t>(fraction - config.fractions.begin());
        if (!Shard{f.shard.index, f.shard.count}.holds(point))
          throw ConfigError((f.dir / "sweep.json").string(), 0, "rows",
                            fmt::format("point {} belongs to shard {}/{}, not {}", point,
                                        point % static_cast<std::size_t>(f.shard.count) + 1,
                                        f.shard.count, to_string(f.shard)));
        rows.emplace_back(point, std::move(r));
      }
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file0, 0, "points/rows", std::string("malformed: ") + e.what());
  }
  // Each point's rows stay in their order (one shard wrote them); points in the whole order.
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t points = static_cast<std::size_t>(config.repeats) * config.fractions.size();
  std::vector<bool> seen(points, false);
  for (const auto& [point, row] : rows) seen[point] = true;
  for (std::size_t p = 0; p < points; ++p)
    if (!seen[p])
      throw ValueError(
          fmt::format("merge: no rows for point {} (shard {}/{}); was that shard "
                      "complete?",
                      p, p % static_cast<std::size_t>(files.front().shard.count) + 1,
                      files.front().shard.count));
  std::vector<nn::SweepRow> merged;
  for (auto& entry : rows) merged.push_back(std::move(entry.second));

  StagedDirectory staged(out, overwrite);
  write_text_file(staged.staging() / "sweep.csv", nn::sweep_csv(merged));
  write_text_file(staged.staging() / "sweep.json", nn::sweep_json(merged, config).dump(1) + "\n");
  write_text_file(staged.staging() / "sweep.txt", nn::sweep_table(merged));
  staged.commit();
  return merged.size();
}

ShardMergeReport merge_shard_outputs(const std::vector<fs::path>& shard_dirs, const fs::path& out,
                                     bool overwrite) {
  if (shard_dirs.empty()) throw ValueError("merge: no shard directories given");
  ShardMergeReport report;
  report.kind = shard_output_kind(shard_dirs.front());
  report.shards = shard_dirs.size();
  for (const auto& dir : shard_dirs)
    if (shard_output_kind(dir) != report.kind)
      throw IoError(dir.string(), "is a " + std::string(to_string(shard_output_kind(dir))) +
                                      " output, " + shard_dirs.front().string() + " a " +
                                      std::string(to_string(report.kind)) + " output");
  switch (report.kind) {
    case ShardOutputKind::kStudy:
      report.study = merge_study_shards(shard_dirs, out, overwrite);
      report.items = report.study->rows;
      break;
    case ShardOutputKind::kDataset:
      report.items = merge_dataset_shards(shard_dirs, out, overwrite);
      break;
    case ShardOutputKind::kClassifySweep:
      report.items = merge_sweep_shards(shard_dirs, out, overwrite);
      break;
  }
  return report;
}

}  // namespace hcsl::study
