// nn_bench: measured figures for the compressive classification module (not a test).
//  1. Time per 256 x 256 image (N = 65536) of the in-place FWHT (double and float) and of the
//     whole measurement (permute + FWHT + pick M rows), single thread, median of repetitions;
//     against a dense Phi x product (Eigen, single thread) at N = 4096 and 8192, and the memory
//     a dense 65536^2 matrix would need.
//  2. Training time on a 364-image 64 x 64 set (class counts 196/86/82 as the thesis' chips) at
//     M/N = 0.1 with 10 hidden units, SCG and Adam. Without an argument the images are
//     synthetic (a class-specific blob at a random position and size, plus noise); with a
//     dataset folder (e.g. one written by `hcsl dataset vehicles`) that is used instead.
// Usage: nn_bench [DATASET_DIR]; --help prints it. Exit status 0 ok, 1 a dataset that cannot be
// read (one "nn_bench: error: ..." line, before any timing starts), 2 a usage error.
#include <tbb/global_control.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "nn/classifier.hpp"
#include "nn/dataset.hpp"
#include "nn/fwht.hpp"
#include "nn/measurement.hpp"

using namespace hcsl::nn;
using Clock = std::chrono::steady_clock;

namespace {

template <typename F>
double median_seconds(F&& f, int reps) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

Dataset synthetic_chips(std::uint64_t seed) {
  Dataset d;
  d.source = "synthetic";
  d.width = d.height = 64;
  d.class_names = {"ram", "corolla", "frontier"};
  const int counts[3] = {196, 86, 82};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> nd(0.0, 1.0);
  d.images.resize(4096, 364);
  int j = 0;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < counts[c]; ++k, ++j) {
      // an elongated blob: class sets the length/width ratio; random angle, position, scale
      double angle = u(rng) * M_PI, scale = 0.8 + 0.4 * u(rng);
      double len = (10.0 + 4.0 * c) * scale, wid = (6.0 - 1.5 * c) * scale;
      double cx = 32 + 6 * (u(rng) - 0.5), cy = 32 + 6 * (u(rng) - 0.5);
      for (int r = 0; r < 64; ++r)
        for (int q = 0; q < 64; ++q) {
          double dx = q - cx, dy = r - cy;
          double a = dx * std::cos(angle) + dy * std::sin(angle);
          double b = -dx * std::sin(angle) + dy * std::cos(angle);
          double v = std::exp(-0.5 * ((a * a) / (len * len) + (b * b) / (wid * wid))) * 200.0;
          d.images(r * 64 + q, j) = static_cast<float>(v + 10.0 * nd(rng));
        }
      d.labels.push_back(c);
      d.sample_names.push_back("synthetic " + std::to_string(j));
    }
  return d;
}

constexpr const char* kUsage =
    "usage: nn_bench [DATASET_DIR]\n"
    "Measured figures of the compressive classification module: FWHT and measurement time per\n"
    "256 x 256 image, dense matrix comparison, SCG and Adam training time on a 364-image 64 x 64\n"
    "set (synthetic, or DATASET_DIR: a folder DIR/<class>/*.png, IDX or CSV dataset).\n";

int run(const Dataset& d);

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    std::fprintf(stderr,
                 "nn_bench: error: unexpected argument '%s' (usage: nn_bench [DATASET_DIR])\n",
                 argv[argc > 2 ? 2 : 1]);
    return 2;
  }
  try {
    // Read the dataset first: a bad path fails at once, not after the measurement timings.
    const Dataset d = argc > 1 ? read_dataset(argv[1]) : synthetic_chips(7);
    return run(d);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nn_bench: error: %s\n", e.what());
    return 1;
  }
}

namespace {

int run(const Dataset& d) {
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    std::printf("== Measurement, one thread ==\n");
    const std::size_t n = 65536;
    std::vector<double> xd(n);
    std::vector<float> xf(n);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) xf[i] = static_cast<float>(xd[i] = u(rng));
    const int reps = 400;
    double t_double = median_seconds([&] { fwht(xd.data(), n); }, reps);
    double t_float = median_seconds([&] { fwht(xf.data(), n); }, reps);
    std::printf("FWHT N = 65536 (256 x 256), double: %.3f ms per image (median of %d)\n",
                1e3 * t_double, reps);
    std::printf("FWHT N = 65536 (256 x 256), float:  %.3f ms per image\n", 1e3 * t_float);
    for (double fraction : {0.01, 0.1}) {
      MeasurementSpec s;
      s.pixels = 65536;
      s.measurements = measurements_from_fraction(fraction, 65536);
      Measurement op(s);
      std::vector<double> y(static_cast<std::size_t>(s.measurements)), work;
      double t = median_seconds([&] { op.apply(xf.data(), y.data(), work); }, reps);
      std::printf(
          "measurement (permute + FWHT + pick) N = 65536, M = %lld (M/N = %g): %.3f ms per image\n",
          static_cast<long long>(s.measurements), fraction, 1e3 * t);
    }
    for (int dn : {4096, 8192}) {
      Eigen::MatrixXd phi = Eigen::MatrixXd::Random(dn, dn);
      Eigen::VectorXd x = Eigen::VectorXd::Random(dn), y(dn);
      double t_dense = median_seconds([&] { y.noalias() = phi * x; }, 30);
      Eigen::MatrixXd phi10 = phi.topRows(dn / 10);
      Eigen::VectorXd y10(dn / 10);
      double t_dense10 = median_seconds([&] { y10.noalias() = phi10 * x; }, 30);
      std::vector<double> v(static_cast<std::size_t>(dn));
      double t_fast = median_seconds([&] { fwht(v.data(), static_cast<std::size_t>(dn)); }, reps);
      std::printf(
          "N = %d: dense N x N matrix-vector %.3f ms (M = N/10 rows: %.3f ms, %.0f MB), FWHT "
          "%.4f ms: %.0fx faster than the full dense product\n",
          dn, 1e3 * t_dense, 1e3 * t_dense10, 8.0 * dn * dn / 1e6, 1e3 * t_fast, t_dense / t_fast);
    }
    std::printf(
        "a dense 65536 x 65536 matrix would need %.1f GB as double (%.1f GB as float); "
        "M = N/10 rows: %.1f GB\n",
        65536.0 * 65536.0 * 8 / 1e9, 65536.0 * 65536.0 * 4 / 1e9, 6554.0 * 65536.0 * 8 / 1e9);
  }
  std::printf("\n== Training: 364 images of 64 x 64, M/N = 0.1, 10 hidden ==\n");
  std::printf("data: %s, %lld samples, %d classes\n", d.source.c_str(),
              static_cast<long long>(d.size()), d.classes());
  for (int threads : {1, 0}) {
    std::unique_ptr<tbb::global_control> limit;
    if (threads)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    threads);
    for (std::string trainer : {"scg", "adam"}) {
      ClassifierConfig c;
      c.fraction = 0.1;
      c.hidden = 10;
      c.trainer = trainer_from_string(trainer);
      c.seed = 1;
      auto t0 = Clock::now();
      TrainOutput out = train_classifier(d, c);
      double total = std::chrono::duration<double>(Clock::now() - t0).count();
      const auto& tr = out.model.metrics["training"];
      std::printf(
          "%s threads, %-4s: total %.3f s (measure %.3f s, train %.3f s, %d epochs, stop %s); "
          "test accuracy network %.2f %%, smashed filter %.2f %%\n",
          threads ? "1" : "all", trainer.c_str(), total, tr["measure_seconds"].get<double>(),
          tr["train_seconds"].get<double>(), tr["epochs"].get<int>(),
          tr["stop_reason"].get<std::string>().c_str(), 100.0 * out.network_test.accuracy(),
          100.0 * out.smashed_test.accuracy());
    }
  }
  return 0;
}

}  // namespace
