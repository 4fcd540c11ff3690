#include "nn/sweep.hpp"

#include <fmt/format.h>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "core/errors.hpp"

namespace hcsl::nn {

std::vector<SweepRow> run_sweep(const Dataset& data, const SweepConfig& config,
                                const std::function<void(const std::string&)>& on_point) {
  if (config.fractions.empty()) throw ValueError("sweep: no fractions given");
  if (config.hidden.empty()) throw ValueError("sweep: no hidden sizes given");
  if (config.repeats < 1) throw ValueError("sweep: --repeats must be at least 1");
  if (config.shard_count < 1 || config.shard_index < 1 || config.shard_index > config.shard_count)
    throw ValueError("sweep: --shard must be K/N with 1 <= K <= N");
  std::vector<double> snrs{std::numeric_limits<double>::infinity()};
  for (double s : config.snr_db)
    if (std::isfinite(s)) snrs.push_back(s);
  std::vector<SweepRow> rows;
  for (int rep = 0; rep < config.repeats; ++rep) {
    for (std::size_t f = 0; f < config.fractions.size(); ++f) {
      const double fraction = config.fractions[f];
      const std::size_t point = static_cast<std::size_t>(rep) * config.fractions.size() + f;
      if (point % static_cast<std::size_t>(config.shard_count) !=
          static_cast<std::size_t>(config.shard_index - 1))
        continue;  // another shard's point
      ClassifierConfig c = config.base;
      c.seed = config.base.seed + static_cast<std::uint64_t>(rep);
      c.measurements = 0;
      c.fraction = fraction;
      MeasurementSpec spec = measurement_spec(c, data.pixels());
      Measurement op(spec);
      Eigen::MatrixXd y = op.measure(data.images);
      SplitOptions so = c.split;
      so.seed = c.seed;
      Split split = split_dataset(data.labels, data.classes(), so);
      if (split.test.empty()) throw ValueError(data.source + ": the test split is empty");
      std::vector<int> truth = pick(data.labels, split.test);
      // Test measurements at each SNR (noise seeded from the run seed and the sample index).
      std::vector<Eigen::MatrixXd> y_test;
      Eigen::MatrixXf test_images = columns(data.images, split.test);
      for (double snr : snrs) {
        NoiseOptions noise;
        noise.snr_db = snr;
        noise.domain = config.noise_domain;
        noise.seed = c.seed + 1000;
        y_test.push_back(op.measure(test_images, noise, split.test));
      }
      SmashedFilter sf(columns(y, split.train), pick(data.labels, split.train));
      auto add = [&](const std::string& method, int hidden, std::size_t s,
                     const std::vector<int>& pred) {
        SweepRow r;
        r.fraction = fraction;
        r.measurements = spec.measurements;
        r.method = method;
        r.hidden = hidden;
        r.snr_db = snrs[s];
        r.seed = c.seed;
        r.total = static_cast<long long>(truth.size());
        for (std::size_t i = 0; i < truth.size(); ++i) r.correct += truth[i] == pred[i];
        rows.push_back(r);
      };
      for (std::size_t s = 0; s < snrs.size(); ++s)
        add("smashed_filter", 0, s, sf.predict(y_test[s]));
      const double smashed_clean = rows[rows.size() - snrs.size()].accuracy();
      for (int hidden : config.hidden) {
        c.hidden = hidden;
        NetworkFit fit = fit_network(y, data.labels, data.classes(), split, c);
        for (std::size_t s = 0; s < snrs.size(); ++s)
          add("network", hidden, s, fit.network.predict(fit.normalizer.apply(y_test[s])));
        if (on_point)
          on_point(fmt::format(
              "seed {} M/N {:.4g} (M = {}) hidden {}: network {:.2f} %, smashed "
              "filter {:.2f} % (clean test)",
              c.seed, fraction, spec.measurements, hidden,
              100.0 * rows[rows.size() - snrs.size()].accuracy(), 100.0 * smashed_clean));
      }
    }
  }
  return rows;
}

namespace {

std::string snr_text(double snr) {
  return std::isfinite(snr) ? fmt::format("{:g}", snr) : "inf";
}

}  // namespace

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  std::string out = "method,hidden,fraction,measurements,snr_db,seed,correct,total,accuracy\n";
  for (const auto& r : rows)
    out +=
        fmt::format("{},{},{:.6g},{},{},{},{},{},{:.6f}\n", r.method, r.hidden, r.fraction,
                    r.measurements, snr_text(r.snr_db), r.seed, r.correct, r.total, r.accuracy());
  return out;
}

nlohmann::json sweep_json(const std::vector<SweepRow>& rows, const SweepConfig& config) {
  nlohmann::json j;
  j["format"] = "hcsl-classify-sweep";
  j["version"] = 1;
  j["trainer"] = to_string(config.base.trainer);
  j["measurement_kind"] = to_string(config.base.kind);
  j["noise_domain"] = to_string(config.noise_domain);
  j["snr_definition"] = "10 log10(mean(s^2) / sigma^2) per sample";
  // The point grid (point i = repeat x fractions + fraction index, seed first_seed + repeat),
  // so that shard outputs can be joined in the whole sweep's order.
  j["points"] = {{"fractions", config.fractions},
                 {"repeats", config.repeats},
                 {"first_seed", config.base.seed}};
  if (config.shard_count > 1)
    j["shard"] = std::to_string(config.shard_index) + "/" + std::to_string(config.shard_count);
  j["rows"] = nlohmann::json::array();
  for (const auto& r : rows)
    j["rows"].push_back(
        {{"method", r.method},
         {"hidden", r.hidden},
         {"fraction", r.fraction},
         {"measurements", r.measurements},
         {"snr_db", std::isfinite(r.snr_db) ? nlohmann::json(r.snr_db) : nlohmann::json("inf")},
         {"seed", r.seed},
         {"correct", r.correct},
         {"total", r.total},
         {"accuracy", r.accuracy()}});
  return j;
}

SweepRow sweep_row_from_json(const nlohmann::json& row) {
  SweepRow r;
  r.method = row.at("method").get<std::string>();
  r.hidden = row.at("hidden").get<int>();
  r.fraction = row.at("fraction").get<double>();
  r.measurements = row.at("measurements").get<std::int64_t>();
  const auto& snr = row.at("snr_db");
  if (snr.is_string()) {
    if (snr.get<std::string>() != "inf")
      throw ValueError("snr_db: expected a number or \"inf\", got \"" + snr.get<std::string>() +
                       "\"");
    r.snr_db = std::numeric_limits<double>::infinity();
  } else {
    r.snr_db = snr.get<double>();
  }
  r.seed = row.at("seed").get<std::uint64_t>();
  r.correct = row.at("correct").get<long long>();
  r.total = row.at("total").get<long long>();
  if (r.total < 0 || r.correct < 0 || r.correct > r.total)
    throw ValueError("correct/total: expected 0 <= correct <= total, got " +
                     std::to_string(r.correct) + "/" + std::to_string(r.total));
  return r;
}

std::string sweep_table(const std::vector<SweepRow>& rows) {
  // key: method, hidden, fraction, snr (inf sorts last via a large value)
  std::map<std::tuple<std::string, int, double, double>, std::pair<double, int>> mean;
  std::map<std::tuple<std::string, int, double, double>, std::int64_t> ms;
  for (const auto& r : rows) {
    auto key =
        std::make_tuple(r.method, r.hidden, r.fraction, std::isfinite(r.snr_db) ? r.snr_db : 1e300);
    mean[key].first += r.accuracy();
    mean[key].second += 1;
    ms[key] = r.measurements;
  }
  std::string out = fmt::format("{:<15} {:>6} {:>8} {:>7} {:>7} {:>10} {:>6}\n", "method", "hidden",
                                "M/N", "M", "SNR dB", "accuracy %", "seeds");
  for (const auto& [key, v] : mean)
    out += fmt::format("{:<15} {:>6} {:>8.4g} {:>7} {:>7} {:>10.2f} {:>6}\n", std::get<0>(key),
                       std::get<1>(key) ? std::to_string(std::get<1>(key)) : "-", std::get<2>(key),
                       ms[key],
                       std::get<3>(key) > 1e299 ? "clean" : fmt::format("{:g}", std::get<3>(key)),
                       100.0 * v.first / v.second, v.second);
  return out;
}

}  // namespace hcsl::nn
