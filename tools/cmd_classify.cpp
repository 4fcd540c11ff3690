// hcsl classify train|test|sweep: compressive classification (thesis ch. 5) - a 2-layer network
// trained by SCG (or Adam) on double-permuted Walsh-Hadamard measurements, with the smashed
// filter (1-NN in the measurement domain) beside it. docs/classification.md has the details.
#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/errors.hpp"
#include "core/log.hpp"
#include "nn/classifier.hpp"
#include "nn/confusion.hpp"
#include "nn/dataset.hpp"
#include "nn/model_io.hpp"
#include "nn/sweep.hpp"
#include "spc/spc_dataset.hpp"
#include "study/shard.hpp"
#include "tools/cli_options.hpp"
#include "tools/commands.hpp"
#include "tools/global_scope.hpp"
#include "tools/shard_option.hpp"

namespace fs = std::filesystem;

namespace hcsl::tools {

namespace {

// Options shared by train and sweep.
struct CommonArgs {
  std::string dataset, labels;
  std::string kind = "hadamard";
  bool keep_dc = false, pad = false, stratified = false;
  std::string trainer = "scg";
  std::uint64_t seed = 1;
  int epochs = 1000, batch_size = 32;
  std::optional<int> max_fail;  // absent: 6 for scg, 20 for adam
  double min_grad = 1e-6, learning_rate = 0.01;
  std::string out;
  bool overwrite = false;
};

struct TrainArgs : CommonArgs {
  std::int64_t measurements = 0;
  double fraction = 0.0;
  int hidden = 10;
  std::string export_csv;
};

struct TestArgs {
  std::string model, dataset, labels, split = "auto", noise_domain = "image", out;
  double snr_db = std::numeric_limits<double>::infinity();
  std::uint64_t noise_seed = 1;
  bool overwrite = false;
};

struct SweepArgs : CommonArgs {
  std::vector<double> fractions{0.05, 0.1, 0.2};
  std::vector<int> hidden{10};
  std::vector<double> snr_db;
  std::string noise_domain = "image";
  int repeats = 1;
  std::string shard = "1/1";
};

void add_common(CLI::App* cmd, CommonArgs& a) {
  cmd->add_option("dataset", a.dataset,
                  "a folder DIR/<class>/*.png (optional DIR/dataset.json), a folder of SPC "
                  "captures DIR/<class>/<capture>/ (classified from their readings), an IDX "
                  "images file (with --labels), or a .csv/.csv.gz (pixels..., label)")
      ->required();
  cmd->add_option("--labels", a.labels, "IDX labels file (for an IDX images dataset)");
  with_range(cmd->add_option("--kind", a.kind,
                             "measurement: hadamard (+-1 rows), binary (0/1 DMD rows), "
                             "complementary (B and 1-B frames, differenced)"),
             one_of({"hadamard", "binary", "complementary"}))
      ->capture_default_str();
  cmd->add_flag("--keep-dc", a.keep_dc, "allow the all-ones (DC) Hadamard row among the picks");
  cmd->add_flag("--pad", a.pad, "zero-pad images whose pixel count is not a power of two");
  cmd->add_flag("--stratified", a.stratified, "split 70/15/15 within each class");
  with_range(cmd->add_option("--trainer", a.trainer, "scg (Matlab trainscg) or adam (minibatch)"),
             one_of({"scg", "adam"}))
      ->capture_default_str();
  with_range(cmd->add_option("--seed", a.seed, "seed of the measurement, split, initial weights"),
             integer_at_least<std::uint64_t>(0))
      ->capture_default_str();
  with_range(cmd->add_option("--epochs", a.epochs, "maximum training epochs"),
             integer_at_least<int>(1))
      ->capture_default_str();
  with_range(
      cmd->add_option("--max-fail", a.max_fail,
                      "validation failures in a row before stopping (default 6 scg, 20 adam)"),
      integer_at_least<int>(1));
  with_range(cmd->add_option("--min-grad", a.min_grad, "stop when |grad| <= this"),
             number_at_least(0.0))
      ->capture_default_str();
  with_range(cmd->add_option("--batch-size", a.batch_size, "adam minibatch size"),
             integer_at_least<int>(1))
      ->capture_default_str();
  with_range(cmd->add_option("--learning-rate", a.learning_rate, "adam step size"),
             number_above(0.0))
      ->capture_default_str();
  cmd->add_flag("--overwrite", a.overwrite, "replace the output directory if it exists");
}

nn::ClassifierConfig config_of(const CommonArgs& a) {
  nn::ClassifierConfig c;
  c.kind = nn::measurement_kind_from_string(a.kind);
  c.exclude_dc = !a.keep_dc;
  c.zero_pad = a.pad;
  c.trainer = nn::trainer_from_string(a.trainer);
  c.seed = a.seed;
  c.split.stratified = a.stratified;
  c.scg.epochs = c.adam.epochs = a.epochs;
  c.scg.min_grad = c.adam.min_grad = a.min_grad;
  if (a.max_fail) c.scg.max_fail = c.adam.max_fail = *a.max_fail;
  c.adam.batch_size = a.batch_size;
  c.adam.learning_rate = a.learning_rate;
  return c;
}

nn::Dataset load(const std::string& path, const std::string& labels) {
  nn::Dataset d = nn::read_dataset(path, labels);
  log_info(fmt::format("{}: {} samples of {} x {} pixels, {} classes", path, d.size(), d.width,
                       d.height, d.classes()));
  return d;
}

// Measurements of every sample with its split, for an independent check (sklearn).
std::string measurements_csv(const nn::TrainOutput& out, const std::vector<int>& labels) {
  const auto samples = static_cast<std::int64_t>(labels.size());
  std::vector<std::string> split(static_cast<std::size_t>(samples), "unused");
  for (auto i : out.model.split.train) split[static_cast<std::size_t>(i)] = "train";
  for (auto i : out.model.split.validation) split[static_cast<std::size_t>(i)] = "validation";
  for (auto i : out.model.split.test) split[static_cast<std::size_t>(i)] = "test";
  std::string csv = "index,split,label";
  for (Eigen::Index k = 0; k < out.measurements.rows(); ++k) csv += fmt::format(",y{}", k);
  csv += "\n";
  for (std::int64_t j = 0; j < samples; ++j) {
    csv += fmt::format("{},{},{}", j, split[static_cast<std::size_t>(j)],
                       labels[static_cast<std::size_t>(j)]);
    for (Eigen::Index k = 0; k < out.measurements.rows(); ++k)
      csv += fmt::format(",{:.17g}", out.measurements(k, j));
    csv += "\n";
  }
  return csv;
}

void write_confusions(const fs::path& dir, const nn::Confusion& net, const nn::Confusion& sf,
                      const std::string& what) {
  write_text_file(dir / "confusion.txt",
                  net.text("network, " + what) + "\n" + sf.text("smashed filter, " + what));
  nn::write_confusion_png(dir / "confusion_network.png", net);
  nn::write_confusion_png(dir / "confusion_smashed_filter.png", sf);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// "N = 64 pixels, M = 16 (M/N = 0.25, hadamard)". With zero padding M/N is taken of the
// transform length and both counts are named: "N = 784 pixels zero-padded to 1024, M = 32
// (M/N = 32/1024 = 0.03125, hadamard)".
std::string measurement_summary(const nn::MeasurementSpec& spec) {
  const std::int64_t n = nn::Measurement(spec).n();
  const double ratio = static_cast<double>(spec.measurements) / static_cast<double>(n);
  if (n == spec.pixels)
    return fmt::format("N = {} pixels, M = {} (M/N = {:.4g}, {})", spec.pixels, spec.measurements,
                       ratio, nn::to_string(spec.kind));
  return fmt::format("N = {} pixels zero-padded to {}, M = {} (M/N = {}/{} = {:.4g}, {})",
                     spec.pixels, n, spec.measurements, spec.measurements, n, ratio,
                     nn::to_string(spec.kind));
}

// A folder of SPC captures (spc/spc_dataset.hpp), its readings as the features.
nn::FeatureSet load_spc(const std::string& path) {
  nn::FeatureSet f = spc::read_spc_dataset(path);
  log_info(
      fmt::format("{}: {} SPC captures of {} x {} pattern pixels, {} features each, {} classes",
                  path, f.size(), f.width, f.height, f.features.rows(), f.classes()));
  return f;
}

void run_train(const TrainArgs& a, const GlobalOptions& global, bool m_or_f_given) {
  GlobalScope scope(global);
  const bool spc_input = spc::is_spc_dataset(a.dataset);
  if (spc_input && m_or_f_given)
    throw UsageError("--measurements",
                     "the SPC captures fix their patterns (M); drop --measurements/--fraction");
  if (!spc_input && !m_or_f_given)
    throw UsageError("--measurements", "give --measurements M or --fraction F");
  const auto start = std::chrono::steady_clock::now();
  nn::Dataset d;
  nn::FeatureSet f;
  if (spc_input)
    f = load_spc(a.dataset);
  else
    d = load(a.dataset, a.labels);
  const double read_s = seconds_since(start);
  nn::ClassifierConfig c = config_of(a);
  c.measurements = a.measurements;
  c.fraction = a.fraction;
  c.hidden = a.hidden;
  StagedDirectory staged(a.out, a.overwrite);  // before the work: an existing OUT fails fast
  const auto train_start = std::chrono::steady_clock::now();
  nn::TrainOutput out = spc_input ? nn::train_classifier(f, c) : nn::train_classifier(d, c);
  const double train_total_s = seconds_since(train_start);
  const auto write_start = std::chrono::steady_clock::now();
  nn::write_model(staged.staging(), out.model);
  write_confusions(staged.staging(), out.network_test, out.smashed_test, "test split");
  if (!a.export_csv.empty())
    write_text_file(a.export_csv, measurements_csv(out, spc_input ? f.labels : d.labels));
  staged.commit();
  const auto& m = out.model.metrics;
  const double measure_s = m["training"]["measure_seconds"].get<double>();
  const double fit_s = m["training"]["train_seconds"].get<double>();
  log_info(fmt::format(
      "timings: reading {:.3f} s, measuring {:.3f} s, training {:.3f} s, smashed filter and "
      "test {:.3f} s, writing {:.3f} s",
      read_s, measure_s, fit_s, std::max(0.0, train_total_s - measure_s - fit_s),
      seconds_since(write_start)));
  std::printf("%s: %lld %s, %s\n", a.dataset.c_str(),
              static_cast<long long>(spc_input ? f.size() : d.size()),
              spc_input ? "SPC captures (their readings)" : "samples",
              measurement_summary(out.model.measurement).c_str());
  std::printf("network %d-%d-%d trained by %s: %d epochs, stop: %s (best epoch %d)\n",
              out.model.fit.network.shape.inputs, out.model.fit.network.shape.hidden,
              out.model.fit.network.shape.outputs, nn::to_string(c.trainer).c_str(),
              m["training"]["epochs"].get<int>(),
              m["training"]["stop_reason"].get<std::string>().c_str(),
              m["training"]["best_epoch"].get<int>());
  std::printf("test accuracy: network %.2f %%, smashed filter %.2f %% (%zu test samples) -> %s\n",
              100.0 * out.network_test.accuracy(), 100.0 * out.smashed_test.accuracy(),
              out.model.split.test.size(), a.out.c_str());
}

void run_test(const TestArgs& a, const GlobalOptions& global) {
  GlobalScope scope(global);
  const auto start = std::chrono::steady_clock::now();
  nn::Classifier model = nn::read_model(a.model);
  const bool spc_input = model.input == nn::ClassifierInput::kSpcReadings;
  if (spc_input && a.snr_db < std::numeric_limits<double>::infinity())
    throw UsageError("--snr-db",
                     "an SPC capture's noise is in its readings (simulate noisy captures)");
  nn::Dataset d;
  nn::FeatureSet f;
  if (spc_input) {
    if (!spc::is_spc_dataset(a.dataset))
      throw ValueError(a.dataset +
                       ": the model was trained on SPC readings; expected a folder "
                       "of SPC captures (DIR/<class>/<capture>/capture.json)");
    f = load_spc(a.dataset);
  } else {
    d = load(a.dataset, a.labels);
    nn::check_compatible(model, d);
  }
  const std::int64_t samples = spc_input ? f.size() : d.size();
  const double read_s = seconds_since(start);
  std::size_t split_total =
      model.split.train.size() + model.split.validation.size() + model.split.test.size();
  std::string split = a.split;
  if (split == "auto") {
    std::error_code ec;
    bool same = fs::equivalent(a.dataset, model.dataset, ec) &&
                static_cast<std::size_t>(samples) == split_total;
    split = same ? "test" : "all";
  }
  std::vector<std::int64_t> idx;
  if (split != "all") {
    if (static_cast<std::size_t>(samples) != split_total)
      throw ValueError(
          a.dataset + ": --split " + split + " needs the dataset the model was trained on (" +
          std::to_string(split_total) + " samples), this one has " + std::to_string(samples));
    idx = split == "test"         ? model.split.test
          : split == "validation" ? model.split.validation
                                  : model.split.train;
  }
  nn::NoiseOptions noise;
  noise.snr_db = a.snr_db;
  noise.domain = nn::noise_domain_from_string(a.noise_domain);
  noise.seed = a.noise_seed;
  std::unique_ptr<StagedDirectory> staged;
  if (!a.out.empty()) staged = std::make_unique<StagedDirectory>(a.out, a.overwrite);
  const auto test_start = std::chrono::steady_clock::now();
  nn::TestOutput r =
      spc_input ? nn::test_classifier(model, f, idx) : nn::test_classifier(model, d, idx, noise);
  log_info(fmt::format("timings: reading the model and dataset {:.3f} s, classifying {:.3f} s",
                       read_s, seconds_since(test_start)));
  std::string what =
      (split == "all" ? "all samples" : split + " split") +
      (noise.enabled() ? fmt::format(", {} noise at {:g} dB", a.noise_domain, a.snr_db)
                       : std::string(", clean"));
  std::printf("%s\n%s", r.network.text("network, " + what).c_str(),
              r.smashed.text("smashed filter, " + what).c_str());
  if (staged) {
    write_confusions(staged->staging(), r.network, r.smashed, what);
    nlohmann::json j = {
        {"model", a.model},
        {"dataset", a.dataset},
        {"samples", split},
        {"snr_db", noise.enabled() ? nlohmann::json(a.snr_db) : nlohmann::json("inf")},
        {"noise_domain", a.noise_domain},
        {"network", r.network.json()},
        {"smashed_filter", r.smashed.json()}};
    write_text_file(staged->staging() / "results.json", j.dump(1) + "\n");
    staged->commit();
  }
}

void run_sweep_cmd(const SweepArgs& a, const GlobalOptions& global) {
  GlobalScope scope(global);
  const study::Shard shard = study::parse_shard(a.shard);  // before anything is read
  if (spc::is_spc_dataset(a.dataset))
    throw ValueError(a.dataset +
                     ": classify sweep measures images itself; for SPC captures use "
                     "classify train and classify test");
  const auto start = std::chrono::steady_clock::now();
  nn::Dataset d = load(a.dataset, a.labels);
  const double read_s = seconds_since(start);
  nn::SweepConfig s;
  s.base = config_of(a);
  s.fractions = a.fractions;
  s.hidden = a.hidden;
  s.snr_db = a.snr_db;
  s.noise_domain = nn::noise_domain_from_string(a.noise_domain);
  s.repeats = a.repeats;
  s.shard_index = shard.index;
  s.shard_count = shard.count;
  for (double f : s.fractions)
    nn::measurement_spec(
        [&] {
          auto c = s.base;
          c.fraction = f;
          return c;
        }(),
        d.pixels());
  StagedDirectory staged(a.out, a.overwrite);
  const auto sweep_start = std::chrono::steady_clock::now();
  auto rows = nn::run_sweep(d, s, [&](const std::string& line) {
    if (!global.quiet) std::fprintf(stderr, "%s\n", line.c_str());
  });
  log_info(fmt::format("timings: reading {:.3f} s, sweep {:.3f} s ({} rows)", read_s,
                       seconds_since(sweep_start), rows.size()));
  write_text_file(staged.staging() / "sweep.csv", nn::sweep_csv(rows));
  write_text_file(staged.staging() / "sweep.json", nn::sweep_json(rows, s).dump(1) + "\n");
  std::string table = nn::sweep_table(rows);
  write_text_file(staged.staging() / "sweep.txt", table);
  staged.commit();
  std::printf("%s-> %s (plot: /usr/bin/python3 tools/classify_plot.py %s/sweep.csv)\n",
              table.c_str(), a.out.c_str(), a.out.c_str());
}

}  // namespace

void add_classify_command(CLI::App& app, const GlobalOptions& global) {
  CLI::App* cmd = app.add_subcommand(
      "classify",
      "classify images from compressive (Walsh-Hadamard) measurements: network vs smashed filter");
  cmd->require_subcommand(1);
  cmd->footer(
      "Datasets: DIR/<class>/*.png (class order from DIR/dataset.json or sorted names), IDX\n"
      "(MNIST style, --labels), CSV or CSV.GZ rows (pixels..., label). See "
      "docs/classification.md.");

  auto ta = std::make_shared<TrainArgs>();
  CLI::App* train = cmd->add_subcommand(
      "train", "measure, split 70/15/15, train the network and the smashed filter");
  add_common(train, *ta);
  auto* m_opt = with_range(
      train->add_option("-m,--measurements", ta->measurements, "number of measurements M"),
      integer_at_least<std::int64_t>(1));
  auto* f_opt = with_range(
      train->add_option("-f,--fraction", ta->fraction, "measurement fraction M/N (M = round(F N))"),
      number_in({0.0, 1.0, true, false}));
  m_opt->excludes(f_opt);
  with_range(train->add_option("--hidden", ta->hidden, "hidden tansig neurons"),
             integer_at_least<int>(1))
      ->capture_default_str();
  train->add_option("-o,--output", ta->out, "model directory to write")->required();
  train->add_option(
      "--export-measurements", ta->export_csv,
      "also write every sample's measurements with its split (index,split,label,y0..)");
  train->footer(
      "Writes MODEL_DIR: model.json (measurement definition, normalisation, weights, split,\n"
      "metrics), smashed_filter.csv, confusion.txt, confusion_network.png,\n"
      "confusion_smashed_filter.png.\n"
      "Example: hcsl classify train digits.csv.gz -m 32 --hidden 10 --seed 1 -o out/digits-m32");
  train->callback([ta, m_opt, f_opt, &global] {
    run_train(*ta, global, m_opt->count() > 0 || f_opt->count() > 0);
  });

  auto te = std::make_shared<TestArgs>();
  CLI::App* test = cmd->add_subcommand(
      "test", "classify a dataset with a trained model (optionally with noise)");
  test->add_option("model", te->model, "model directory written by 'classify train'")->required();
  test->add_option("dataset", te->dataset, "dataset (same formats as train)")->required();
  test->add_option("--labels", te->labels, "IDX labels file");
  with_range(test->add_option("--split", te->split,
                              "which samples: all, test, validation, train (the model's split; "
                              "needs the training dataset), auto = test on the training dataset, "
                              "else all"),
             one_of({"auto", "all", "test", "validation", "train"}))
      ->capture_default_str();
  with_range(test->add_option("--snr-db", te->snr_db,
                              "add Gaussian noise at this SNR, 10 log10(mean(s^2)/sigma^2) "
                              "(default: none)"),
             finite_number());
  with_range(test->add_option("--noise-domain", te->noise_domain, "image (thesis) or detector"),
             one_of({"image", "detector"}))
      ->capture_default_str();
  with_range(test->add_option("--noise-seed", te->noise_seed, "seed of the noise"),
             integer_at_least<std::uint64_t>(0))
      ->capture_default_str();
  test->add_option("-o,--output", te->out, "also write results.json and confusion matrices here");
  test->add_flag("--overwrite", te->overwrite, "replace the output directory if it exists");
  test->callback([te, &global] { run_test(*te, global); });

  auto sa = std::make_shared<SweepArgs>();
  CLI::App* sweep = cmd->add_subcommand(
      "sweep", "accuracy vs M/N, hidden size and test SNR, network and smashed filter");
  add_common(sweep, *sa);
  with_range(sweep->add_option("--fractions", sa->fractions, "measurement fractions M/N"),
             number_in({0.0, 1.0, true, false}))
      ->delimiter(',')
      ->capture_default_str();
  with_range(sweep->add_option("--hidden", sa->hidden, "hidden sizes"), integer_at_least<int>(1))
      ->delimiter(',')
      ->capture_default_str();
  with_range(
      sweep->add_option("--snr-db", sa->snr_db, "test SNRs in dB (clean is always included)"),
      finite_number())
      ->delimiter(',');
  with_range(sweep->add_option("--noise-domain", sa->noise_domain, "image (thesis) or detector"),
             one_of({"image", "detector"}))
      ->capture_default_str();
  with_range(sweep->add_option("--repeats", sa->repeats,
                               "seeds seed, seed+1, ... (new measurement, split, weights each)"),
             integer_at_least<int>(1))
      ->capture_default_str();
  with_range(sweep->add_option("--shard", sa->shard,
                               "K/N: run only the points (seed, fraction) i with i mod N = K - 1, "
                               "i = repeat x fractions + fraction index"),
             shard_range())
      ->capture_default_str();
  sweep->add_option("-o,--output", sa->out, "output directory (sweep.csv, sweep.json, sweep.txt)")
      ->required();
  sweep->footer(
      "Example: hcsl classify sweep chips/ --fractions 0.01,0.05,0.1 --hidden 5,10,20 "
      "--snr-db 10,20 -o out/sweep");
  sweep->callback([sa, &global] { run_sweep_cmd(*sa, global); });
}

}  // namespace hcsl::tools
