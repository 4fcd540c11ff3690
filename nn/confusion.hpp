// Confusion matrices: counts[true][predicted], as text and as a PNG like thesis Figs. 22/24/27
// (Matlab plotconfusion: a coloured grid, green diagonal, red off-diagonal, shaded by the share
// of the true class, with the counts written in each cell and the accuracy below).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hcsl::nn {

struct Confusion {
  std::vector<std::string> classes;
  Eigen::MatrixXi counts;  // rows: true class, columns: predicted class

  static Confusion from(const std::vector<int>& truth, const std::vector<int>& predicted,
                        const std::vector<std::string>& classes);
  long long total() const { return counts.sum(); }
  long long correct() const { return counts.trace(); }
  double accuracy() const {
    return total() ? static_cast<double>(correct()) / static_cast<double>(total()) : 0.0;
  }
  std::string text(const std::string& title) const;
  nlohmann::json json() const;
};

// 8-bit RGB PNG, written atomically. Classes are numbered 1..C on the axes (the names are in
// the text form); rows = true class, columns = predicted.
void write_confusion_png(const std::filesystem::path& path, const Confusion& confusion);

}  // namespace hcsl::nn
