#include "spc/spc_problem.hpp"

#include <cmath>
#include <numeric>

#include "core/errors.hpp"
#include "nn/measurement.hpp"
#include "spc/dense_pattern_operator.hpp"
#include "spc/dmd_frame_patterns.hpp"
#include "spc/hadamard_pattern_operator.hpp"
#include "spc/npy_file.hpp"

namespace hcsl::spc {

std::int64_t row_major_index(std::int64_t j, PixelOrder order, int width, int height) {
  if (order == PixelOrder::kRowMajor) return j;
  const std::int64_t c = j / height, r = j % height;  // column-major: j = c * height + r
  return r * width + c;
}

SpcProblem build_spc_problem(const SpcCapture& c) {
  SpcProblem pr;
  pr.width = c.width_px;
  pr.height = c.height_px;
  const std::int64_t n = c.pixels();
  const auto k_total = static_cast<Eigen::Index>(c.readings.size());
  Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(c.readings.data(), k_total);
  double offset = c.detector.offset_dn;
  if (!c.dark_readings.empty())
    offset = std::accumulate(c.dark_readings.begin(), c.dark_readings.end(), 0.0) /
             static_cast<double>(c.dark_readings.size());
  bool pairs = false;
  bool nonnegative_patterns = true;
  if (c.patterns.source != PatternSource::kWalshHadamard) {
    const bool frames = c.patterns.source == PatternSource::kDmdFrames;
    const Eigen::MatrixXd p = frames ? read_dmd_frame_patterns(c.directory / c.patterns.frame_list,
                                                               c.width_px, c.height_px)
                                     : read_npy(c.directory / c.patterns.file);
    if (p.cols() != n || p.rows() != k_total)
      throw ConfigError((c.directory / "capture.json").string(), 0,
                        frames ? "patterns.frame_list" : "patterns.file",
                        "the pattern matrix does not match the image shape and readings");
    nonnegative_patterns = p.minCoeff() >= 0.0;
    pairs = c.patterns.complementary_pairs;
    Eigen::MatrixXd a(pairs ? k_total / 2 : k_total, n);
    for (std::int64_t j = 0; j < n; ++j) {
      const auto col = row_major_index(j, c.pixel_order, c.width_px, c.height_px);
      if (pairs)
        for (Eigen::Index k = 0; k < a.rows(); ++k) a(k, col) = p(2 * k, j) - p(2 * k + 1, j);
      else
        a.col(col) = p.col(j);
    }
    pr.op = std::make_unique<DensePatternOperator>(std::move(a));
    pr.operator_name = "dense";
  } else {
    nn::MeasurementSpec spec;
    spec.pixels = n;
    spec.measurements = c.patterns.measurements;
    spec.seed = c.patterns.seed;
    spec.exclude_dc = c.patterns.exclude_dc;
    nn::Measurement m(spec);
    std::vector<std::int64_t> map(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < map.size(); ++i)
      map[i] = row_major_index(m.column_permutation()[i], c.pixel_order, c.width_px, c.height_px);
    const HadamardForm form = c.patterns.form;
    pairs = form == HadamardForm::kComplementary;
    nonnegative_patterns = form != HadamardForm::kPlusMinusOne;
    pr.op = std::make_unique<HadamardPatternOperator>(std::move(map), m.rows(),
                                                      form == HadamardForm::kZeroOne
                                                          ? HadamardWeights::kZeroOne
                                                          : HadamardWeights::kPlusMinusOne);
    pr.operator_name = "walsh-hadamard";
  }
  if (!nonnegative_patterns) offset = 0.0;
  pr.offset_dn = offset;
  const SpcDetector& d = c.detector;
  auto variance = [&](double reading) {
    const double kk = d.gain_dn_per_electron;
    return kk * kk * d.read_noise_electrons * d.read_noise_electrons +
           kk * std::max(reading - offset, 0.0) + (d.bits > 0 ? 1.0 / 12.0 : 0.0);
  };
  if (pairs) {
    pr.y.resize(k_total / 2);
    if (d.noise_stated) pr.sigma.resize(k_total / 2);
    for (Eigen::Index k = 0; k < pr.y.size(); ++k) {
      pr.y[k] = r[2 * k] - r[2 * k + 1];
      if (d.noise_stated) pr.sigma[k] = std::sqrt(variance(r[2 * k]) + variance(r[2 * k + 1]));
    }
  } else {
    pr.y = r.array() - offset;
    if (d.noise_stated) {
      pr.sigma.resize(k_total);
      for (Eigen::Index k = 0; k < k_total; ++k) pr.sigma[k] = std::sqrt(variance(r[k]));
    }
  }
  return pr;
}

}  // namespace hcsl::spc
