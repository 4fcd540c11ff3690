// Joining the outputs of the three sharded commands into the files one unsharded run writes,
// byte for byte:
//   hcsl study --shard K/N             OUT/manifest.json + OUT/points/  (merge_study_shards)
//   hcsl dataset vehicles --shard K/N  OUT/dataset.json ("shard": "K/N") + OUT/<class>/*.png
//   hcsl classify sweep --shard K/N    OUT/sweep.json ("shard": "K/N") + sweep.csv, sweep.txt
// The kind is told by the first directory's files. Every directory must be of that kind and
// of the same run (everything equal but the shard and its items), and each shard 1..N must
// appear exactly once: anything else is one ConfigError naming the directory. The output is
// staged and renamed into place (nothing half-written); an existing hcsl output is replaced
// only with `overwrite`.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "study/study_run.hpp"

namespace hcsl::study {

enum class ShardOutputKind { kStudy, kDataset, kClassifySweep };
std::string_view to_string(ShardOutputKind kind);  // "study", "dataset", "classify sweep"

// Throws IoError naming the directory when it holds none of the three outputs.
ShardOutputKind shard_output_kind(const std::filesystem::path& dir);

struct ShardMergeReport {
  ShardOutputKind kind = ShardOutputKind::kStudy;
  std::size_t shards = 0;
  std::size_t items = 0;             // study rows, images (or video frames), or sweep rows
  std::optional<MergeReport> study;  // the study's layout and rows (kStudy only)
};

ShardMergeReport merge_shard_outputs(const std::vector<std::filesystem::path>& shard_dirs,
                                     const std::filesystem::path& out, bool overwrite);

// The two kinds merge_study_shards does not cover (their items: images, sweep rows).
std::size_t merge_dataset_shards(const std::vector<std::filesystem::path>& shard_dirs,
                                 const std::filesystem::path& out, bool overwrite);
std::size_t merge_sweep_shards(const std::vector<std::filesystem::path>& shard_dirs,
                               const std::filesystem::path& out, bool overwrite);

}  // namespace hcsl::study
