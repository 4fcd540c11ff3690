#include "recon/response_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/errors.hpp"

namespace hcsl::recon {

std::optional<ResponseMatrix> read_response_matrix(const Capture& capture,
                                                   const std::vector<std::string>& sets) {
  std::vector<std::string> names = sets;
  if (names.empty())
    for (const auto& s : capture.pattern_sets) names.push_back(s.name);
  if (names.empty()) return std::nullopt;
  const PatternSet& first = capture.pattern_set(names[0]);
  if (first.material_responses.empty()) return std::nullopt;
  ResponseMatrix r;
  r.sets = names;
  for (const auto& m : first.material_responses) r.materials.push_back(m.material);
  const auto j_count = static_cast<Eigen::Index>(names.size());
  const auto k_count = static_cast<Eigen::Index>(r.materials.size());
  r.scattering_per_mm.resize(j_count, k_count);
  r.extinction_per_mm.resize(j_count, k_count);
  for (Eigen::Index j = 0; j < j_count; ++j) {
    const PatternSet& set = capture.pattern_set(names[static_cast<std::size_t>(j)]);
    // validate_capture guarantees the same materials in the same order in every set.
    if (static_cast<Eigen::Index>(set.material_responses.size()) != k_count)
      throw ValueError((capture.directory / "capture.json").string() + ": pattern set '" +
                       set.name + "' has responses for " +
                       std::to_string(set.material_responses.size()) + " materials, expected " +
                       std::to_string(k_count));
    for (Eigen::Index k = 0; k < k_count; ++k) {
      r.scattering_per_mm(j, k) =
          set.material_responses[static_cast<std::size_t>(k)].scattering_per_mm;
      r.extinction_per_mm(j, k) =
          set.material_responses[static_cast<std::size_t>(k)].extinction_per_mm;
    }
  }
  return r;
}

Separability analyse_separability(const ResponseMatrix& r, double max_condition,
                                  const std::vector<double>& noise_sigma_per_set,
                                  const std::vector<double>& patterns_per_set) {
  Separability out;
  Matrix a = r.scattering_per_mm;
  const Eigen::Index j_count = a.rows(), k_count = a.cols();
  const bool whiten = static_cast<Eigen::Index>(noise_sigma_per_set.size()) == j_count &&
                      static_cast<Eigen::Index>(patterns_per_set.size()) == j_count &&
                      std::all_of(noise_sigma_per_set.begin(), noise_sigma_per_set.end(),
                                  [](double s) { return std::isfinite(s) && s > 0.0; }) &&
                      std::all_of(patterns_per_set.begin(), patterns_per_set.end(),
                                  [](double m) { return std::isfinite(m) && m > 0.0; });
  if (whiten)
    for (Eigen::Index j = 0; j < j_count; ++j)
      a.row(j) *= std::sqrt(patterns_per_set[static_cast<std::size_t>(j)]) /
                  noise_sigma_per_set[static_cast<std::size_t>(j)];
  if (j_count < k_count) {
    out.reason = std::to_string(j_count) + " pattern sets cannot separate " +
                 std::to_string(k_count) +
                 " materials: unmixing needs at least as many bands as materials (J >= K)";
    return out;
  }
  Matrix unit = a;
  for (Eigen::Index k = 0; k < k_count; ++k) {
    const double n = a.col(k).norm();
    if (!(n > 0.0)) {
      out.reason = "no pattern set sees material '" + r.materials[static_cast<std::size_t>(k)] +
                   "' (its responses are all 0)";
      return out;
    }
    unit.col(k) /= n;
  }
  Eigen::JacobiSVD<Matrix> svd(unit);
  const auto& s = svd.singularValues();
  const double s_max = s[0], s_min = s[s.size() - 1];
  out.condition_number =
      s_min > 1e-12 * s_max ? s_max / s_min : std::numeric_limits<double>::infinity();
  if (std::isfinite(out.condition_number)) {
    const Matrix inverse_gram = (unit.transpose() * unit).inverse();
    out.noise_amplification = std::sqrt(inverse_gram.diagonal().maxCoeff());
  }
  out.separable = out.condition_number <= max_condition;
  if (out.separable) return out;
  // Name the pair whose responses are closest to parallel.
  double best = -1.0;
  Eigen::Index p = 0, q = 1;
  for (Eigen::Index k = 0; k < k_count; ++k)
    for (Eigen::Index l = k + 1; l < k_count; ++l) {
      const double c = unit.col(k).dot(unit.col(l));
      if (c > best) {
        best = c;
        p = k;
        q = l;
      }
    }
  char text[400];
  std::snprintf(text, sizeof text,
                "the bands cannot separate the materials: condition number %.3g > %g; the "
                "responses of '%s' and '%s' across the %d sets are nearly parallel (cosine %.6f: "
                "the bands see them in almost the same proportion)",
                out.condition_number, max_condition,
                r.materials[static_cast<std::size_t>(p)].c_str(),
                r.materials[static_cast<std::size_t>(q)].c_str(), static_cast<int>(j_count), best);
  out.reason = text;
  return out;
}

}  // namespace hcsl::recon
