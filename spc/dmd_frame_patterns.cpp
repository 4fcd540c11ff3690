#include "spc/dmd_frame_patterns.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "core/image.hpp"

namespace hcsl::spc {

std::vector<std::string> read_frame_list(const std::filesystem::path& list) {
  std::ifstream in(list);
  if (!in) throw IoError(list.string(), "cannot read the DMD frame list");
  std::vector<std::string> files;
  std::string line;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string file;
    if (words >> file) files.push_back(file);
  }
  if (files.empty()) throw IoError(list.string(), "the DMD frame list names no frame");
  return files;
}

Eigen::MatrixXd read_dmd_frame_patterns(const std::filesystem::path& list, int width, int height) {
  const std::vector<std::string> files = read_frame_list(list);
  const std::filesystem::path dir = list.parent_path();
  Eigen::MatrixXd a(static_cast<Eigen::Index>(files.size()), Eigen::Index{width} * height);
  int rows = 0, cols = 0;
  for (std::size_t k = 0; k < files.size(); ++k) {
    const std::filesystem::path file = dir / files[k];
    int bits = 0;
    const Image f = read_png(file, &bits);
    if (bits != 8)
      throw IoError(file.string(), fmt::format("a {}-bit PNG; expected an 8-bit DMD frame (as "
                                               "hcsl patterns writes)",
                                               bits));
    if (k == 0) {
      rows = f.height;
      cols = f.width;
      if (rows % height != 0 || cols % width != 0)
        throw IoError(file.string(),
                      fmt::format("a {} x {} (columns x rows) frame cannot be binned onto the {} x "
                                  "{} image (expected multiples of the image shape)",
                                  cols, rows, width, height));
    } else if (f.height != rows || f.width != cols) {
      throw IoError(file.string(), fmt::format("a {} x {} frame; the first frame ({}) is {} x {}",
                                               f.width, f.height, files[0], cols, rows));
    }
    const int by = rows / height, bx = cols / width;
    const double scale = 1.0 / (255.0 * by * bx);
    for (int r = 0; r < height; ++r)
      for (int c = 0; c < width; ++c) {
        double sum = 0.0;
        for (int i = r * by; i < (r + 1) * by; ++i)
          for (int j = c * bx; j < (c + 1) * bx; ++j) sum += f.at(i, j);
        a(static_cast<Eigen::Index>(k), Eigen::Index{r} * width + c) = sum * scale;
      }
  }
  return a;
}

}  // namespace hcsl::spc
