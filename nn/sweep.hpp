// Accuracy versus measurement fraction M/N, hidden-layer size and test SNR, for the network and
// the smashed filter side by side (thesis Figs. 24/27). For each fraction and seed: one
// measurement operator and split; the network is trained on clean training measurements once
// per hidden size; the test split is measured clean and at each SNR (trained clean, tested
// noisy, as in the thesis' noise study).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/classifier.hpp"

namespace hcsl::nn {

struct SweepConfig {
  ClassifierConfig base;  // measurements/fraction ignored
  std::vector<double> fractions;
  std::vector<int> hidden;
  std::vector<double> snr_db;  // the clean test (infinity) is always included
  NoiseDomain noise_domain = NoiseDomain::image;
  int repeats = 1;  // seeds base.seed, base.seed + 1, ...
  // One shard K/N (--shard): only the points i = repeat * fractions.size() + fraction index
  // with i mod N = K - 1 run; each point's rows are those of the whole sweep.
  int shard_index = 1;  // K, 1 <= K <= N
  int shard_count = 1;  // N >= 1
};

struct SweepRow {
  double fraction = 0.0;
  std::int64_t measurements = 0;
  std::string method;   // "network" or "smashed_filter"
  int hidden = 0;       // 0 for the smashed filter
  double snr_db = 0.0;  // infinity = clean
  std::uint64_t seed = 0;
  long long correct = 0, total = 0;
  double accuracy() const {
    return total ? static_cast<double>(correct) / static_cast<double>(total) : 0.0;
  }
};

std::vector<SweepRow> run_sweep(const Dataset& data, const SweepConfig& config,
                                const std::function<void(const std::string&)>& on_point = {});
std::string sweep_csv(const std::vector<SweepRow>& rows);
// sweep.json: the trainer, measurement kind and noise domain, the point grid ("points":
// fractions, repeats, first_seed; and "shard": "K/N" for one shard of several) and the rows.
nlohmann::json sweep_json(const std::vector<SweepRow>& rows, const SweepConfig& config);
// One entry of sweep.json's "rows" back (a finite snr_db or "inf"). Throws
// nlohmann::json::exception for a missing or mistyped field, ValueError for a bad value.
SweepRow sweep_row_from_json(const nlohmann::json& row);
// Mean accuracy over seeds, one line per (method, hidden, fraction, snr): a readable table.
std::string sweep_table(const std::vector<SweepRow>& rows);

}  // namespace hcsl::nn
