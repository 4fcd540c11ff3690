#include "study/study_run.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <system_error>

#include <fmt/format.h>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/progress.hpp"

namespace hcsl::study {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = "manifest.json";

StudyLayout read_manifest(const fs::path& dir) {
  const fs::path file = dir / kManifest;
  if (!fs::exists(file))
    throw IoError(dir.string(), "not a study output (no manifest.json; run hcsl study first)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file.string(), 0, "", std::string("not valid JSON: ") + e.what());
  }
  return layout_from_json(j, file.string());
}

std::optional<PointResult> read_point(const fs::path& dir, const StudyLayout& layout,
                                      std::size_t point, std::uint64_t seed) {
  const fs::path file = dir / point_file_name(point, seed);
  if (!fs::exists(file)) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(file.string(), 0, "", std::string("not valid JSON: ") + e.what());
  }
  PointResult r = point_from_json(j, layout, file.string());
  if (r.point != point || r.seed != seed)
    throw ConfigError(
        file.string(), 0, "point",
        fmt::format("holds point {} seed {}, not point {} seed {}", r.point, r.seed, point, seed));
  return r;
}

void write_point(const fs::path& dir, const StudyLayout& layout, const PointResult& r) {
  write_text_file(dir / point_file_name(r.point, r.seed), to_json(r, layout).dump(1) + "\n");
}

// Creates OUT or checks that it holds this study's results.
void open_output(const fs::path& out, const StudyLayout& layout) {
  if (fs::is_symlink(out))
    throw IoError(out.string(), "is a symbolic link; refusing to write there");
  check_not_an_input(out, true);  // before this run reads its own manifest and points
  if (fs::exists(out)) {
    if (!fs::is_directory(out)) throw IoError(out.string(), "exists and is not a directory");
    if (!fs::exists(out / kManifest)) {
      if (!fs::is_empty(out))
        throw IoError(out.string(),
                      "exists and is not a study output (no manifest.json): use a new directory");
    } else {
      const StudyLayout have = read_manifest(out);
      if (have.study_fnv1a64 != layout.study_fnv1a64)
        throw IoError(out.string(), "holds the results of another study (" + have.study_file +
                                        ", file hash " + have.study_fnv1a64 + ", not " +
                                        layout.study_fnv1a64 + "): use a new directory");
    }
  }
  fs::create_directories(out / "points");
  if (!fs::exists(out / kOutputMarker)) write_text_file(out / kOutputMarker, "hcsl study output\n");
  // A resumed OUT keeps its manifest (the same study: the same layout).
  if (!fs::exists(out / kManifest))
    write_text_file(out / kManifest, to_json(layout).dump(1) + "\n");
}

}  // namespace

StudyRunReport run_study(const StudySpec& spec, const fs::path& out,
                         const StudyRunOptions& options) {
  auto start = std::chrono::steady_clock::now();
  const StudyLayout layout = study_layout(spec);
  open_output(out, layout);
  std::error_code ec;
  fs::remove_all(out / ".scratch", ec);  // left by a killed run
  fs::create_directories(out / ".scratch");

  struct Row {
    std::size_t point;
    std::uint64_t seed;
  };
  std::vector<Row> pending;
  StudyRunReport report;
  for (std::size_t p = 0; p < spec.point_count(); ++p) {
    if (!options.shard.holds(p)) continue;
    for (auto seed : spec.seeds) {
      ++report.rows;
      if (read_point(out, layout, p, seed))
        ++report.reused;
      else
        pending.push_back({p, seed});
    }
  }
  if (options.max_new_rows && pending.size() > *options.max_new_rows)
    pending.resize(*options.max_new_rows);
  log_info(fmt::format("study {}: shard {}, {} rows, {} finished before, {} to compute",
                       spec.file.string(), to_string(options.shard), report.rows, report.reused,
                       pending.size()));
  {
    Progress progress("study points",
                      static_cast<std::int64_t>(std::max<std::size_t>(pending.size(), 1)));
    tbb::parallel_for(
        std::size_t{0}, pending.size(),
        [&](std::size_t i) {
          const Row& row = pending[i];
          const std::string name = fmt::format("p{:06d}-s{}", row.point, row.seed);
          std::optional<fs::path> keep;
          if (spec.keep) keep = out / "kept" / name;
          PointResult r = run_point(spec, row.point, row.seed, out / ".scratch" / name, keep);
          write_point(out, layout, r);
          progress.step();
        },
        tbb::simple_partitioner());
    progress.finish();
  }
  fs::remove_all(out / ".scratch", ec);
  report.computed = pending.size();
  for (std::size_t p = 0; p < spec.point_count(); ++p) {
    if (!options.shard.holds(p)) continue;
    for (auto seed : spec.seeds)
      if (auto r = read_point(out, layout, p, seed)) report.results.push_back(std::move(*r));
  }
  report.complete = report.results.size() == report.rows;
  write_study_tables(layout, report.results, out);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

MergeReport merge_study_shards(const std::vector<fs::path>& shard_dirs, const fs::path& out,
                               bool overwrite) {
  if (shard_dirs.empty()) throw ValueError("study merge: expected at least one shard output");
  MergeReport report;
  report.shards = shard_dirs.size();
  report.layout = read_manifest(shard_dirs.front());
  for (const auto& dir : shard_dirs) {
    const StudyLayout l = read_manifest(dir);
    if (l.study_fnv1a64 != report.layout.study_fnv1a64)
      throw IoError(dir.string(),
                    "holds the results of another study (" + l.study_file + ", file hash " +
                        l.study_fnv1a64 + ") than " + shard_dirs.front().string() + " (" +
                        report.layout.study_file + ", " + report.layout.study_fnv1a64 + ")");
  }
  const auto& layout = report.layout;
  for (std::size_t p = 0; p < layout.points; ++p)
    for (auto seed : layout.seeds) {
      std::optional<PointResult> found;
      std::string found_in;
      for (const auto& dir : shard_dirs) {
        auto r = read_point(dir, layout, p, seed);
        if (!r) continue;
        if (found && to_json(*found, layout) != to_json(*r, layout))
          throw IoError(
              dir.string(),
              fmt::format("point {} seed {} differs from the same row in {}", p, seed, found_in));
        if (!found) {
          found = std::move(r);
          found_in = dir.string();
        }
      }
      if (!found)
        throw IoError(shard_dirs.front().string(),
                      fmt::format("point {} seed {} is in none of the {} shard outputs (it belongs "
                                  "to shard K/N with K = {} mod N + 1; run that shard, it resumes)",
                                  p, seed, shard_dirs.size(), p));
      report.results.push_back(std::move(*found));
    }
  report.rows = report.results.size();
  StagedDirectory staged(out, overwrite);
  const fs::path& dir = staged.staging();
  fs::create_directories(dir / "points");
  write_text_file(dir / kManifest, to_json(layout).dump(1) + "\n");
  for (const auto& r : report.results) write_point(dir, layout, r);
  write_study_tables(layout, report.results, dir);
  staged.commit();
  return report;
}

StudyOutput read_study_output(const fs::path& dir) {
  StudyOutput o;
  o.layout = read_manifest(dir);
  for (std::size_t p = 0; p < o.layout.points; ++p)
    for (auto seed : o.layout.seeds)
      if (auto r = read_point(dir, o.layout, p, seed)) o.results.push_back(std::move(*r));
  return o;
}

}  // namespace hcsl::study
