// Running a study into an output directory OUT, resumably, and joining shard outputs.
//   OUT/manifest.json   the study's layout (study/study_tables.hpp) and its file's hash
//   OUT/points/*.json   one file per finished point and seed, written atomically
//   OUT/results.*, summary.txt, pareto.csv   rebuilt from the point files at the end
// A run into an OUT that holds points of the same study (same file hash) computes only the
// rows (point, seed) without a point file: a killed study restarted finishes with the same
// files as an uninterrupted run. An OUT of another study, or a non-empty directory that is
// not a study output, is refused. Shard K/N runs the points i with i mod N = K - 1 (every seed
// of a point in the same shard); merge_study_shards joins shard outputs into the files a
// single run writes, byte for byte.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "study/shard.hpp"
#include "study/study_spec.hpp"
#include "study/study_tables.hpp"

namespace hcsl::study {

struct StudyRunOptions {
  Shard shard;
  // Compute at most this many new rows, then write the tables of what is finished and stop
  // (a time-boxed job; the next run resumes).
  std::optional<std::size_t> max_new_rows;
};

struct StudyRunReport {
  std::size_t rows = 0;      // rows (point, seed) the shard holds
  std::size_t computed = 0;  // computed by this run
  std::size_t reused = 0;    // found finished in OUT
  bool complete = false;     // every row of the shard is finished
  double seconds = 0.0;
  std::vector<PointResult> results;  // the finished rows, sorted by (point, seed)
};

StudyRunReport run_study(const StudySpec& spec, const std::filesystem::path& out,
                         const StudyRunOptions& options = {});

struct MergeReport {
  std::size_t shards = 0;
  std::size_t rows = 0;
  StudyLayout layout;
  std::vector<PointResult> results;
};

// Joins the outputs of the shards of one study into `out` (written as a whole, atomically; an
// existing hcsl output is replaced with `overwrite`). Throws ConfigError/IoError naming the
// directory for outputs of different studies, two different results for one row, and a row
// that no shard finished (naming the point, the seed and the shard that holds it).
MergeReport merge_study_shards(const std::vector<std::filesystem::path>& shard_dirs,
                               const std::filesystem::path& out, bool overwrite);

// The layout and finished points of a study output (for baselines and checks). Throws
// IoError/ConfigError naming the directory when it is not one.
struct StudyOutput {
  StudyLayout layout;
  std::vector<PointResult> results;  // sorted by (point, seed)
};
StudyOutput read_study_output(const std::filesystem::path& dir);

}  // namespace hcsl::study
