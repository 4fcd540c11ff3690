#include "nn/confusion.hpp"

#include <png.h>

#include <fmt/format.h>
#include <array>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/bitmap_font.hpp"
#include "core/errors.hpp"

namespace hcsl::nn {

Confusion Confusion::from(const std::vector<int>& truth, const std::vector<int>& predicted,
                          const std::vector<std::string>& classes) {
  if (truth.size() != predicted.size())
    throw ValueError("confusion: truth and prediction counts differ");
  Confusion c;
  c.classes = classes;
  auto k = static_cast<Eigen::Index>(classes.size());
  c.counts = Eigen::MatrixXi::Zero(k, k);
  for (std::size_t i = 0; i < truth.size(); ++i) ++c.counts(truth[i], predicted[i]);
  return c;
}

std::string Confusion::text(const std::string& title) const {
  std::string out = title + fmt::format(": {} of {} correct, accuracy {:.2f} %\n", correct(),
                                        total(), 100.0 * accuracy());
  std::size_t wname = 4, wcol = 6;
  for (const auto& n : classes) {
    wname = std::max(wname, n.size());
    wcol = std::max(wcol, n.size());
  }
  out += fmt::format("{:>{}} | predicted\n", "true", wname);
  out += fmt::format("{:>{}} |", "", wname);
  for (const auto& n : classes) out += fmt::format(" {:>{}}", n, wcol);
  out += "  correct\n";
  for (Eigen::Index r = 0; r < counts.rows(); ++r) {
    out += fmt::format("{:>{}} |", classes[static_cast<std::size_t>(r)], wname);
    for (Eigen::Index c = 0; c < counts.cols(); ++c)
      out += fmt::format(" {:>{}}", counts(r, c), wcol);
    int row = counts.row(r).sum();
    out += row ? fmt::format("  {:6.2f} %\n", 100.0 * counts(r, r) / row) : "       -\n";
  }
  return out;
}

nlohmann::json Confusion::json() const {
  nlohmann::json j;
  j["classes"] = classes;
  j["counts"] = nlohmann::json::array();
  for (Eigen::Index r = 0; r < counts.rows(); ++r) {
    std::vector<int> row(static_cast<std::size_t>(counts.cols()));
    for (Eigen::Index c = 0; c < counts.cols(); ++c)
      row[static_cast<std::size_t>(c)] = counts(r, c);
    j["counts"].push_back(row);
  }
  j["correct"] = correct();
  j["total"] = total();
  j["accuracy"] = accuracy();
  return j;
}

namespace {

struct Canvas {
  int width, height;
  std::vector<unsigned char> rgb;
  Canvas(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 255) {}
  void fill(int x0, int y0, int w, int h, std::array<int, 3> c) {
    for (int y = std::max(0, y0); y < std::min(height, y0 + h); ++y)
      for (int x = std::max(0, x0); x < std::min(width, x0 + w); ++x)
        for (int k = 0; k < 3; ++k)
          rgb[(static_cast<std::size_t>(y) * width + x) * 3 + k] = static_cast<unsigned char>(c[k]);
  }
  // Text in the built-in 5 x 7 font (core/bitmap_font.hpp) centred at (cx, cy), each dot
  // `scale` x `scale` px.
  void text(const std::string& s, int cx, int cy, int scale) {
    const int advance = (kGlyphColumns + 1) * scale;
    int x = cx - (static_cast<int>(s.size()) * advance - scale) / 2;
    const int y = cy - kGlyphRows * scale / 2;
    for (char ch : s) {
      for (int r = 0; r < kGlyphRows; ++r)
        for (int b = 0; b < kGlyphColumns; ++b)
          if (glyph_dot(ch, b, r)) fill(x + b * scale, y + r * scale, scale, scale, {0, 0, 0});
      x += advance;
    }
  }
};

std::array<int, 3> shade(std::array<int, 3> full, double t) {
  std::array<int, 3> c{};
  for (int k = 0; k < 3; ++k)
    c[static_cast<std::size_t>(k)] =
        static_cast<int>(255.0 + (full[static_cast<std::size_t>(k)] - 255.0) * (0.15 + 0.85 * t));
  return c;
}

}  // namespace

void write_confusion_png(const std::filesystem::path& path, const Confusion& conf) {
  const int k = static_cast<int>(conf.classes.size());
  const int cell = 64, margin = 40, bottom = 48;
  Canvas canvas(margin + k * cell + 8, margin + k * cell + bottom);
  for (int r = 0; r < k; ++r) {
    int row_total = conf.counts.row(r).sum();
    canvas.text(std::to_string(r + 1), margin / 2, margin + r * cell + cell / 2, 2);
    canvas.text(std::to_string(r + 1), margin + r * cell + cell / 2, margin / 2, 2);
    for (int c = 0; c < k; ++c) {
      int n = conf.counts(r, c);
      double share = row_total ? static_cast<double>(n) / row_total : 0.0;
      std::array<int, 3> colour = n == 0   ? std::array<int, 3>{245, 245, 245}
                                  : r == c ? shade({60, 180, 75}, share)
                                           : shade({220, 80, 70}, share);
      canvas.fill(margin + c * cell + 1, margin + r * cell + 1, cell - 2, cell - 2, colour);
      canvas.text(std::to_string(n), margin + c * cell + cell / 2, margin + r * cell + cell / 2, 2);
    }
  }
  canvas.text(fmt::format("{:.1f}%", 100.0 * conf.accuracy()), canvas.width / 2,
              margin + k * cell + bottom / 2, 3);
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw IoError(path.string(), "cannot open for writing");
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info || setjmp(png_jmpbuf(png))) {
      png_destroy_write_struct(&png, &info);
      std::fclose(f);
      throw IoError(path.string(), "PNG encoding failed");
    }
    png_init_io(png, f);
    png_set_IHDR(png, info, static_cast<png_uint_32>(canvas.width),
                 static_cast<png_uint_32>(canvas.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < canvas.height; ++y)
      png_write_row(png, canvas.rgb.data() + static_cast<std::size_t>(y) * canvas.width * 3);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    if (std::fclose(f) != 0) throw IoError(path.string(), "write failed");
  });
}

}  // namespace hcsl::nn
