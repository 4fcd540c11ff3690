#include "recon/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"

namespace hcsl::recon {
namespace fs = std::filesystem;
using scene::DenseGrid;

namespace {

constexpr int kMargin = 6;          // canvas margin and gap between tiles, px
constexpr int kTileTargetPx = 128;  // montage tiles
constexpr int kMipTargetPx = 256;   // the single MIP picture
constexpr int kStripPad = 3;        // label strip padding around the text, px
constexpr int kViewPanel = 256;     // each 3-D view panel is kViewPanel x kViewPanel px
constexpr float kBoxOutline = 110.0f;
constexpr float kAxisLabel = 200.0f;
constexpr float kCaption = 180.0f;
constexpr double kTriadPx = 16.0;  // length of an unforeshortened axis of the 3-D view's triad

const char* axis_name(int axis) {
  return axis == 0 ? "X" : axis == 1 ? "Y" : "Z";
}

void check_axis(int axis, const char* where) {
  if (axis < 0 || axis > 2) {
    throw ValueError(std::string(where) + ": axis must be 0 (x), 1 (y) or 2 (z), got " +
                     std::to_string(axis));
  }
}

// Throws ValueError for an empty grid, a value count that does not match the size, or a
// non-finite value; returns the maximum value.
float checked_max(const DenseGrid& grid, const char* where) {
  const auto& s = grid.size;
  if (s[0] <= 0 || s[1] <= 0 || s[2] <= 0) {
    throw ValueError(std::string(where) + ": the grid is empty (" + std::to_string(s[0]) + " x " +
                     std::to_string(s[1]) + " x " + std::to_string(s[2]) + " voxels)");
  }
  const std::size_t count = static_cast<std::size_t>(s[0]) * static_cast<std::size_t>(s[1]) *
                            static_cast<std::size_t>(s[2]);
  if (grid.values.size() != count) {
    throw ValueError(std::string(where) + ": the grid is " + std::to_string(s[0]) + " x " +
                     std::to_string(s[1]) + " x " + std::to_string(s[2]) + " voxels but holds " +
                     std::to_string(grid.values.size()) + " values");
  }
  float max_value = -std::numeric_limits<float>::infinity();
  for (std::size_t n = 0; n < count; ++n) {
    const float v = grid.values[n];
    if (!std::isfinite(v)) {
      const auto nx = static_cast<std::size_t>(s[0]), ny = static_cast<std::size_t>(s[1]);
      throw ValueError(std::string(where) + ": voxel (" + std::to_string(n % nx) + ", " +
                       std::to_string((n / nx) % ny) + ", " + std::to_string(n / (nx * ny)) +
                       ") is not finite");
    }
    max_value = std::max(max_value, v);
  }
  return max_value;
}

// Width x height of a slice along axis (before upscaling).
std::array<int, 2> slice_dims(const std::array<int, 3>& size, int axis) {
  if (axis == 0) return {size[1], size[2]};
  if (axis == 1) return {size[0], size[2]};
  return {size[0], size[1]};
}

// Voxel value at (row, col) of slice `index` along axis.
float slice_value(const DenseGrid& grid, int axis, int index, int row, int col) {
  if (axis == 0) return grid.at(index, col, row);
  if (axis == 1) return grid.at(col, index, row);
  return grid.at(col, row, index);
}

std::string format_value(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return buffer;
}

int text_width(const std::string& text, int scale) {
  return text.empty() ? 0
                      : (hcsl::kGlyphColumns + 1) * static_cast<int>(text.size()) * scale - scale;
}
int text_height(int scale) {
  return hcsl::kGlyphRows * scale;
}

// Draws text with its text box's top left at (row, col), each font dot scale x scale pixels.
// Pixels outside the image are skipped.
void draw_text(Image& image, int row, int col, const std::string& text, int scale, float value) {
  const int w = text_width(text, scale), h = text_height(scale);
  for (int y = 0; y < h; ++y) {
    const int r = row + y;
    if (r < 0 || r >= image.height) continue;
    for (int x = 0; x < w; ++x) {
      const int c = col + x;
      if (c < 0 || c >= image.width) continue;
      if (hcsl::text_covers(text, (x + 0.5) / scale, (y + 0.5) / scale)) image.at(r, c) = value;
    }
  }
}

void fill_rect(Image& image, int row, int col, int height, int width, float value) {
  for (int r = std::max(row, 0); r < std::min(row + height, image.height); ++r) {
    for (int c = std::max(col, 0); c < std::min(col + width, image.width); ++c)
      image.at(r, c) = value;
  }
}

// Grey level 0..255 of a value on the common scale 0..max (negative -> 0).
float grey(float value, float max_value) {
  if (!(max_value > 0.0f)) return 0.0f;
  return 255.0f * std::clamp(value / max_value, 0.0f, 1.0f);
}

// Draws a raw picture (values on the 0..max scale) upscaled by `scale` at (row, col).
void blit_scaled(Image& canvas, const Image& picture, int row, int col, int scale,
                 float max_value) {
  for (int r = 0; r < picture.height; ++r) {
    for (int c = 0; c < picture.width; ++c) {
      fill_rect(canvas, row + r * scale, col + c * scale, scale, scale,
                grey(picture.at(r, c), max_value));
    }
  }
}

std::string view_description(int axis) {
  if (axis == 0) return "CAMERA VIEW";
  if (axis == 1) return "SIDE VIEW";
  return "PROJECTOR VIEW";
}

std::string columns_rows(int axis) {
  if (axis == 0) return "COLUMN Y, ROW Z";
  if (axis == 1) return "COLUMN X, ROW Z";
  return "COLUMN X, ROW Y";
}

}  // namespace

Image volume_slice(const DenseGrid& grid, int axis, int index) {
  check_axis(axis, "volume_slice");
  if (index < 0 || index >= grid.size[static_cast<std::size_t>(axis)]) {
    throw ValueError("volume_slice: slice " + std::to_string(index) + " along " + axis_name(axis) +
                     " is outside 0.." +
                     std::to_string(grid.size[static_cast<std::size_t>(axis)] - 1));
  }
  const auto [w, h] = slice_dims(grid.size, axis);
  Image image(w, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) image.at(r, c) = slice_value(grid, axis, index, r, c);
  }
  return image;
}

Image max_projection(const DenseGrid& grid, int axis) {
  check_axis(axis, "max_projection");
  const auto [w, h] = slice_dims(grid.size, axis);
  const int n = grid.size[static_cast<std::size_t>(axis)];
  Image image(w, h, n > 0 ? -std::numeric_limits<float>::infinity() : 0.0f);
  for (int s = 0; s < n; ++s) {
    for (int r = 0; r < h; ++r) {
      for (int c = 0; c < w; ++c)
        image.at(r, c) = std::max(image.at(r, c), slice_value(grid, axis, s, r, c));
    }
  }
  return image;
}

int upscale_factor(int width, int height, int target_px) {
  const int longer = std::max({width, height, 1});
  return std::max(1, target_px / longer);
}

std::vector<int> montage_slices(int n, int max_slices) {
  std::vector<int> slices;
  if (n <= 0) return slices;
  if (n <= max_slices) {
    for (int s = 0; s < n; ++s) slices.push_back(s);
    return slices;
  }
  if (max_slices == 1) return {(n - 1) / 2};
  for (int t = 0; t < max_slices; ++t) {
    slices.push_back(
        static_cast<int>(std::lround(static_cast<double>(t) * (n - 1) / (max_slices - 1))));
  }
  return slices;
}

MontageLayout slice_montage_layout(const std::array<int, 3>& size, int axis, int max_slices,
                                   float max_value) {
  check_axis(axis, "slice montage");
  if (max_slices < 1) {
    throw ValueError("slice montage: max_slices must be at least 1, got " +
                     std::to_string(max_slices));
  }
  MontageLayout layout;
  layout.axis = axis;
  const auto [w, h] = slice_dims(size, axis);
  layout.scale = upscale_factor(w, h, kTileTargetPx);
  layout.image_width = w * layout.scale;
  layout.image_height = h * layout.scale;
  layout.label_scale = 2;
  layout.strip_height = text_height(layout.label_scale) + 2 * kStripPad;
  layout.title_scale = 2;
  layout.title = std::string(axis_name(axis)) + " SLICES: " + columns_rows(axis) + ", GREY 0 TO " +
                 format_value(std::max(max_value, 0.0f));
  layout.title_row = kMargin;
  layout.title_col = kMargin;

  const std::vector<int> slices = montage_slices(size[static_cast<std::size_t>(axis)], max_slices);
  const int count = static_cast<int>(slices.size());
  layout.columns = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)))));
  layout.rows = (count + layout.columns - 1) / layout.columns;

  int label_width = 0;
  for (const int s : slices) {
    label_width = std::max(
        label_width,
        text_width(std::string(axis_name(axis)) + " = " + std::to_string(s), layout.label_scale));
  }
  layout.cell_width = std::max(layout.image_width, label_width + 2 * kStripPad);
  const int cell_width = layout.cell_width;
  const int cell_height = layout.strip_height + layout.image_height;
  const int top = layout.title_row + text_height(layout.title_scale) + kMargin;
  for (int t = 0; t < count; ++t) {
    MontageTile tile;
    tile.slice = slices[static_cast<std::size_t>(t)];
    tile.label = std::string(axis_name(axis)) + " = " + std::to_string(tile.slice);
    tile.strip_row = top + (t / layout.columns) * (cell_height + kMargin);
    tile.strip_col = kMargin + (t % layout.columns) * (cell_width + kMargin);
    tile.label_row = tile.strip_row + kStripPad;
    tile.label_col = tile.strip_col + kStripPad;
    tile.image_row = tile.strip_row + layout.strip_height;
    tile.image_col = tile.strip_col;
    layout.tiles.push_back(tile);
  }
  layout.width = std::max(kMargin + layout.columns * (cell_width + kMargin),
                          text_width(layout.title, layout.title_scale) + 2 * kMargin);
  layout.height = top + layout.rows * (cell_height + kMargin);
  return layout;
}

MipLayout mip_layout(const std::array<int, 3>& size, int axis, float max_value) {
  check_axis(axis, "MIP");
  MipLayout layout;
  layout.axis = axis;
  const auto [w, h] = slice_dims(size, axis);
  layout.scale = upscale_factor(w, h, kMipTargetPx);
  layout.image_width = w * layout.scale;
  layout.image_height = h * layout.scale;
  layout.title_lines = {
      "MIP ALONG " + std::string(axis_name(axis)) + " (" + view_description(axis) + ")",
      columns_rows(axis), "GREY 0 TO " + format_value(std::max(max_value, 0.0f))};
  int title_width = 0;
  for (const std::string& line : layout.title_lines)
    title_width = std::max(title_width, text_width(line, 2));
  const int line_height = text_height(2) + 4;
  layout.image_row =
      kMargin + static_cast<int>(layout.title_lines.size()) * line_height + kMargin - 4;
  layout.image_col = kMargin;
  layout.width = std::max(layout.image_width, title_width) + 2 * kMargin;
  layout.height = layout.image_row + layout.image_height + kMargin;
  return layout;
}

void write_slice_montage(const fs::path& path, const DenseGrid& grid, int axis, int max_slices) {
  const float max_value = checked_max(grid, "write_slice_montage");
  const MontageLayout layout = slice_montage_layout(grid.size, axis, max_slices, max_value);
  Image canvas(layout.width, layout.height, kFigureBackground);
  draw_text(canvas, layout.title_row, layout.title_col, layout.title, layout.title_scale,
            kLabelText);
  for (const MontageTile& tile : layout.tiles) {
    fill_rect(canvas, tile.strip_row, tile.strip_col, layout.strip_height, layout.cell_width,
              kLabelStrip);
    draw_text(canvas, tile.label_row, tile.label_col, tile.label, layout.label_scale, kLabelText);
    blit_scaled(canvas, volume_slice(grid, axis, tile.slice), tile.image_row, tile.image_col,
                layout.scale, max_value);
  }
  write_png(path, canvas, 8);
}

void write_mip(const fs::path& path, const DenseGrid& grid, int axis) {
  const float max_value = checked_max(grid, "write_mip");
  const MipLayout layout = mip_layout(grid.size, axis, max_value);
  Image canvas(layout.width, layout.height, kFigureBackground);
  const int line_height = text_height(2) + 4;
  for (std::size_t n = 0; n < layout.title_lines.size(); ++n) {
    draw_text(canvas, kMargin + static_cast<int>(n) * line_height, kMargin, layout.title_lines[n],
              2, kLabelText);
  }
  blit_scaled(canvas, max_projection(grid, axis), layout.image_row, layout.image_col, layout.scale,
              max_value);
  write_png(path, canvas, 8);
}

namespace {

// Voxel-unit points and directions (GLM, the project's vector kit).
using Vec3 = glm::dvec3;

// Orthographic view: screen right, screen down, and forward (depth, away from the viewer).
struct View {
  Vec3 right, down, forward;
  double azimuth_deg, elevation_deg;
};

// Turned by azimuth about the vertical z axis from the camera's direction (+x), raised by
// elevation so that the viewer looks down (+z is down) onto the top face.
View make_view(double azimuth_deg, double elevation_deg) {
  const double a = azimuth_deg * std::numbers::pi / 180.0;
  const double e = elevation_deg * std::numbers::pi / 180.0;
  View view;
  view.forward = {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  view.right = {-std::sin(a), std::cos(a), 0.0};
  view.down = glm::cross(view.forward, view.right);
  view.azimuth_deg = azimuth_deg;
  view.elevation_deg = elevation_deg;
  return view;
}

// One panel of the 3-D figure: a z-buffered canvas region.
struct Panel {
  Image* image;
  std::vector<double>* depth;  // per pixel of the whole image
  int col0;                    // panel's left column in the image
  double scale;                // px per voxel
  double centre_u, centre_v;   // screen point (voxel units) drawn at the panel's drawing centre
  double centre_col, centre_row;
  View view;

  double col_of(const Vec3& p) const {
    return centre_col + (glm::dot(p, view.right) - centre_u) * scale;
  }
  double row_of(const Vec3& p) const {
    return centre_row + (glm::dot(p, view.down) - centre_v) * scale;
  }
  // Writes value at (row, col) when depth d is nearer than what is there (and inside the panel).
  void plot(int row, int col, double d, float value) const {
    if (row < 0 || row >= image->height || col < col0 || col >= col0 + kViewPanel) return;
    const std::size_t n = static_cast<std::size_t>(row) * static_cast<std::size_t>(image->width) +
                          static_cast<std::size_t>(col);
    if (d < (*depth)[n]) {
      (*depth)[n] = d;
      image->data[n] = value;
    }
  }
};

}  // namespace

void write_3d_view(const fs::path& path, const DenseGrid& grid, double threshold) {
  const float max_value = checked_max(grid, "write_3d_view");
  if (std::isnan(threshold)) throw ValueError("write_3d_view: the threshold is NaN");
  const double thr =
      threshold < 0.0 ? 0.5 * std::max(static_cast<double>(max_value), 0.0) : threshold;
  const int nx = grid.size[0], ny = grid.size[1], nz = grid.size[2];
  // Voxel coordinates centred on the volume's centre (voxel units).
  const Vec3 half(0.5 * nx, 0.5 * ny, 0.5 * nz);
  std::array<Vec3, 8> corners;
  for (int n = 0; n < 8; ++n) {
    corners[static_cast<std::size_t>(n)] = {
        ((n & 1) ? nx : 0) - half.x, ((n & 2) ? ny : 0) - half.y, ((n & 4) ? nz : 0) - half.z};
  }

  const std::array<View, 2> views = {make_view(30.0, 20.0), make_view(-60.0, 20.0)};
  constexpr int kCaptionTop = 4 + 7 + 4;  // caption line at row 4, then a gap
  constexpr int kBottom = 44;             // the count line and the axis triad
  constexpr int kSide = 8;
  const double draw_w = kViewPanel - 2.0 * kSide;
  const double draw_h = kViewPanel - kCaptionTop - kBottom - 2.0 * kSide;
  // A common scale for both views so they compare directly.
  double scale = std::numeric_limits<double>::infinity();
  std::array<std::array<double, 4>, 2> extents{};  // u min, u max, v min, v max
  for (std::size_t v = 0; v < views.size(); ++v) {
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    for (const Vec3& c : corners) {
      umin = std::min(umin, glm::dot(c, views[v].right));
      umax = std::max(umax, glm::dot(c, views[v].right));
      vmin = std::min(vmin, glm::dot(c, views[v].down));
      vmax = std::max(vmax, glm::dot(c, views[v].down));
    }
    extents[v] = {umin, umax, vmin, vmax};
    scale = std::min(
        {scale, draw_w / std::max(umax - umin, 1e-9), draw_h / std::max(vmax - vmin, 1e-9)});
  }

  Image image(2 * kViewPanel, kViewPanel, 0.0f);
  std::vector<double> depth(image.data.size(), std::numeric_limits<double>::infinity());
  const int splat = std::max(1, static_cast<int>(std::ceil(scale * 1.1)));
  const int splat_lo = splat / 2;
  const double value_span = static_cast<double>(max_value) - thr;
  std::size_t shown = 0;

  for (std::size_t v = 0; v < views.size(); ++v) {
    Panel panel{&image,
                &depth,
                static_cast<int>(v) * kViewPanel,
                scale,
                0.5 * (extents[v][0] + extents[v][1]),
                0.5 * (extents[v][2] + extents[v][3]),
                static_cast<int>(v) * kViewPanel + 0.5 * kViewPanel,
                kCaptionTop + kSide + 0.5 * draw_h,
                views[v]};
    double dmin = 1e300, dmax = -1e300;
    for (const Vec3& c : corners) {
      dmin = std::min(dmin, glm::dot(c, views[v].forward));
      dmax = std::max(dmax, glm::dot(c, views[v].forward));
    }
    const double dspan = std::max(dmax - dmin, 1e-9);
    auto shade = [&](double d) { return 1.0 - 0.45 * std::clamp((d - dmin) / dspan, 0.0, 1.0); };

    // Voxel splats.
    std::size_t count = 0;
    for (int k = 0; k < nz; ++k) {
      for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
          const double value = grid.at(i, j, k);
          if (!(value > thr)) continue;
          ++count;
          const Vec3 p{i + 0.5 - half.x, j + 0.5 - half.y, k + 0.5 - half.z};
          const double d = glm::dot(p, views[v].forward);
          const double level = value_span > 0.0
                                   ? 64.0 + 191.0 * std::clamp((value - thr) / value_span, 0.0, 1.0)
                                   : 255.0;
          const float fill = static_cast<float>(level * shade(d));
          const float edge = static_cast<float>(0.7 * level * shade(d));
          const int c0 = static_cast<int>(std::lround(panel.col_of(p))) - splat_lo;
          const int r0 = static_cast<int>(std::lround(panel.row_of(p))) - splat_lo;
          for (int dr = 0; dr < splat; ++dr) {
            for (int dc = 0; dc < splat; ++dc) {
              const bool border =
                  splat >= 4 && (dr == 0 || dc == 0 || dr == splat - 1 || dc == splat - 1);
              panel.plot(r0 + dr, c0 + dc, d, border ? edge : fill);
            }
          }
        }
      }
    }
    shown = count;

    // Bounding box edges, z-buffered like the voxels (nearer voxels hide the back edges).
    for (int a = 0; a < 8; ++a) {
      for (int bit = 1; bit < 8; bit <<= 1) {
        if (a & bit) continue;
        const Vec3& p = corners[static_cast<std::size_t>(a)];
        const Vec3& q = corners[static_cast<std::size_t>(a | bit)];
        const double c_p = panel.col_of(p), r_p = panel.row_of(p);
        const double c_q = panel.col_of(q), r_q = panel.row_of(q);
        const int steps = std::max(
            1, static_cast<int>(std::ceil(std::max(std::abs(c_q - c_p), std::abs(r_q - r_p)))));
        for (int s = 0; s <= steps; ++s) {
          const double t = static_cast<double>(s) / steps;
          const double d =
              (1 - t) * glm::dot(p, views[v].forward) + t * glm::dot(q, views[v].forward);
          panel.plot(static_cast<int>(std::lround(r_p + t * (r_q - r_p))),
                     static_cast<int>(std::lround(c_p + t * (c_q - c_p))), d - 0.5, kBoxOutline);
        }
      }
    }

    // An axis triad at the bottom right of the panel: the projected unit directions of x, y, z
    // (foreshortened as the volume's edges are), each labelled beyond its tip.
    const double triad_col = panel.col0 + kViewPanel - 40.0, triad_row = kViewPanel - 28.0;
    for (int axis = 0; axis < 3; ++axis) {
      const Vec3 unit{axis == 0 ? 1.0 : 0.0, axis == 1 ? 1.0 : 0.0, axis == 2 ? 1.0 : 0.0};
      const double dc = glm::dot(unit, views[v].right), dr = glm::dot(unit, views[v].down);
      const double len = std::hypot(dc, dr);
      const int steps = static_cast<int>(std::ceil(kTriadPx * len));
      for (int s = 0; s <= steps; ++s) {
        const double t = kTriadPx * s / std::max(steps, 1);
        fill_rect(image, static_cast<int>(std::lround(triad_row + t * dr)),
                  static_cast<int>(std::lround(triad_col + t * dc)), 1, 1, kAxisLabel);
      }
      const double reach = kTriadPx * len + 6.0;
      const double uc = len > 1e-9 ? dc / len : 0.0, ur = len > 1e-9 ? dr / len : 0.0;
      draw_text(image, static_cast<int>(std::lround(triad_row + reach * ur)) - 3,
                static_cast<int>(std::lround(triad_col + reach * uc)) - 2, axis_name(axis), 1,
                kAxisLabel);
    }

    char caption[64];
    std::snprintf(caption, sizeof caption, "AZIMUTH %+.0f, ELEVATION %.0f", views[v].azimuth_deg,
                  views[v].elevation_deg);
    draw_text(image, 4, panel.col0 + 4, caption, 1, kCaption);
  }

  const std::string count_line = shown > 0
                                     ? std::to_string(shown) + " VOXELS ABOVE " +
                                           format_value(thr) + ", MAX " + format_value(max_value)
                                     : "NO VOXEL ABOVE " + format_value(thr);
  draw_text(image, kViewPanel - 4 - 7, 4, count_line, 1, kCaption);
  draw_text(image, kViewPanel - 4 - 7, kViewPanel + 4, "LIGHT ENTERS AT THE TOP (Z = 0)", 1,
            kCaption);
  // A one-pixel divider between the two views.
  fill_rect(image, 0, kViewPanel - 1, kViewPanel, 1, kFigureBackground);
  write_png(path, image, 8);
}

std::vector<fs::path> write_reconstruction_figures(const fs::path& dir, const DenseGrid& grid,
                                                   double threshold) {
  checked_max(grid, "write_reconstruction_figures");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string(), "cannot create the directory: " + ec.message());
  std::vector<fs::path> files = {dir / "slices_x.png", dir / "slices_y.png", dir / "slices_z.png",
                                 dir / "mip_x.png", dir / "view3d.png"};
  write_slice_montage(files[0], grid, 0);
  write_slice_montage(files[1], grid, 1);
  write_slice_montage(files[2], grid, 2);
  write_mip(files[3], grid, 0);
  write_3d_view(files[4], grid, threshold);
  return files;
}

void draw_figure_text(Image& image, int row, int col, const std::string& text, int scale,
                      float value) {
  std::string shown = text;
  for (char& c : shown)
    if (!hcsl::font_has_glyph(c)) c = '-';
  draw_text(image, row, col, shown, scale, value);
}

}  // namespace hcsl::recon
