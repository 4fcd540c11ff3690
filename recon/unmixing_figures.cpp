#include "recon/unmixing_figures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/errors.hpp"
#include "core/image.hpp"
#include "recon/figures.hpp"

namespace hcsl::recon {

CrosstalkTable unmixing_crosstalk(const std::vector<std::string>& materials,
                                  const std::vector<const scene::DenseGrid*>& recovered,
                                  const std::vector<const scene::DenseGrid*>& truth) {
  const std::size_t k_count = materials.size();
  if (recovered.size() != k_count || truth.size() != k_count)
    throw ValueError(fmt::format("crosstalk: {} materials, {} recovered and {} truth grids",
                                 k_count, recovered.size(), truth.size()));
  std::size_t n = 0;
  for (std::size_t k = 0; k < k_count; ++k) {
    if (k == 0) n = truth[k]->values.size();
    if (truth[k]->values.size() != n || recovered[k]->values.size() != n)
      throw ValueError("crosstalk: material '" + materials[k] + "' grids differ in size");
  }
  // Supports: truth above half its maximum.
  std::vector<std::vector<char>> support(k_count, std::vector<char>(n, 0));
  for (std::size_t k = 0; k < k_count; ++k) {
    const auto& t = truth[k]->values;
    const float peak = t.empty() ? 0.0f : *std::max_element(t.begin(), t.end());
    for (std::size_t i = 0; i < n && peak > 0.0f; ++i) support[k][i] = t[i] > 0.5f * peak;
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  CrosstalkTable out;
  out.materials = materials;
  out.of.assign(k_count, std::vector<double>(k_count, kNaN));
  for (std::size_t k = 0; k < k_count; ++k) {
    double truth_sum = 0.0;
    std::size_t own = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (support[k][i]) {
        truth_sum += truth[k]->values[i];
        ++own;
      }
    if (own == 0 || !(truth_sum > 0.0)) continue;
    const double level = truth_sum / static_cast<double>(own);
    for (std::size_t l = 0; l < k_count; ++l) {
      double sum = 0.0;
      std::size_t count = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (support[l][i] && (l == k || !support[k][i])) {
          sum += recovered[k]->values[i];
          ++count;
        }
      if (count > 0) out.of[k][l] = sum / static_cast<double>(count) / level;
    }
  }
  return out;
}

std::string crosstalk_text(const CrosstalkTable& table) {
  std::size_t width = 10;
  for (const auto& m : table.materials) width = std::max(width, m.size() + 2);
  std::string out = fmt::format("{:<{}}", "recovered", width);
  for (const auto& m : table.materials) out += fmt::format(" {:>{}}", "in " + m, width);
  out += "\n";
  for (std::size_t k = 0; k < table.materials.size(); ++k) {
    out += fmt::format("{:<{}}", table.materials[k], width);
    for (double v : table.of[k])
      out += std::isfinite(v) ? fmt::format(" {:>{}.4f}", v, width)
                              : fmt::format(" {:>{}}", "-", width);
    out += "\n";
  }
  return out;
}

void write_response_matrix_figure(const std::filesystem::path& path, const Matrix& r,
                                  const std::vector<std::string>& sets,
                                  const std::vector<std::string>& materials,
                                  double condition_number) {
  const int J = static_cast<int>(r.rows()), K = static_cast<int>(r.cols());
  if (static_cast<int>(sets.size()) != J || static_cast<int>(materials.size()) != K || J == 0 ||
      K == 0)
    throw ValueError(
        fmt::format("response matrix figure: R is {} x {}, with {} set and {} material names", J, K,
                    sets.size(), materials.size()));
  constexpr int kScale = 2, kChar = 6 * kScale, kText = 7 * kScale, kMargin = 10;
  auto width_of = [&](const std::string& s) { return static_cast<int>(s.size()) * kChar; };
  int label_w = 0;
  for (const auto& s : sets) label_w = std::max(label_w, width_of(s));
  int cell_w = width_of("0.00000") + 12;
  for (const auto& m : materials) cell_w = std::max(cell_w, width_of(m) + 12);
  const int cell_h = kText + 24;
  const std::string title = fmt::format(
      "RESPONSE R (1/MM), CONDITION NUMBER {}",
      std::isfinite(condition_number) ? fmt::format("{:.4g}", condition_number) : "INF");
  const std::string scale_line = fmt::format("GREY 0 - {:.4g} (MAX R)", r.maxCoeff());
  const int header = kMargin + 2 * (kText + 8) + kText + 8;
  const int width =
      std::max(kMargin + label_w + 12 + K * cell_w + kMargin, kMargin + width_of(title) + kMargin);
  const int height = header + J * cell_h + kMargin;
  Image image(width, height, kFigureBackground);
  draw_figure_text(image, kMargin, kMargin, title, kScale, kLabelText);
  draw_figure_text(image, kMargin + kText + 8, kMargin, scale_line, kScale, kLabelText);
  const int col0 = kMargin + label_w + 12;
  for (int k = 0; k < K; ++k)
    draw_figure_text(image, header - kText - 6, col0 + k * cell_w + 6,
                     materials[static_cast<std::size_t>(k)], kScale, kLabelText);
  const double peak = std::max(r.maxCoeff(), 0.0);
  for (int j = 0; j < J; ++j) {
    const int row = header + j * cell_h;
    draw_figure_text(image, row + (cell_h - kText) / 2, kMargin, sets[static_cast<std::size_t>(j)],
                     kScale, kLabelText);
    for (int k = 0; k < K; ++k) {
      const double v = r(j, k);
      const float grey =
          peak > 0.0 ? static_cast<float>(255.0 * std::clamp(v / peak, 0.0, 1.0)) : 0.0f;
      const int col = col0 + k * cell_w;
      for (int y = row + 1; y < row + cell_h - 1; ++y)
        for (int x = col + 1; x < col + cell_w - 1; ++x) image.at(y, x) = grey;
      const std::string text = fmt::format("{:.3g}", v);
      draw_figure_text(image, row + (cell_h - kText) / 2, col + (cell_w - width_of(text)) / 2, text,
                       kScale, grey > 128.0f ? 0.0f : 255.0f);
    }
  }
  write_png(path, image, 8);
}

}  // namespace hcsl::recon
