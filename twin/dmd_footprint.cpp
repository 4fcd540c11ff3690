#include "twin/dmd_footprint.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/errors.hpp"

namespace hcsl::twin {

namespace {

struct Point {
  double x, y;
};

// Clips a convex polygon by the half-plane sign * (coordinate axis of p - value) <= 0.
std::vector<Point> clip(const std::vector<Point>& poly, int axis, double value, double sign) {
  std::vector<Point> out;
  if (poly.empty()) return out;
  auto coord = [&](const Point& p) { return axis == 0 ? p.x : p.y; };
  auto inside = [&](const Point& p) { return sign * (coord(p) - value) <= 0.0; };
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    const bool ia = inside(a), ib = inside(b);
    if (ia) out.push_back(a);
    if (ia != ib) {
      const double t = (value - coord(a)) / (coord(b) - coord(a));
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  return out;
}

double area(const std::vector<Point>& poly) {
  double twice = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point& a = poly[i];
    const Point& b = poly[(i + 1) % poly.size()];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * std::abs(twice);
}

}  // namespace

double diamond_rectangle_overlap(double cx, double cy, double a, double x0, double y0, double x1,
                                 double y1) {
  if (x1 <= cx - a || x0 >= cx + a || y1 <= cy - a || y0 >= cy + a) return 0.0;
  std::vector<Point> poly{{cx + a, cy}, {cx, cy + a}, {cx - a, cy}, {cx, cy - a}};
  poly = clip(poly, 0, x0, -1.0);
  poly = clip(poly, 0, x1, 1.0);
  poly = clip(poly, 1, y0, -1.0);
  poly = clip(poly, 1, y1, 1.0);
  return poly.size() < 3 ? 0.0 : area(poly);
}

Eigen::SparseMatrix<double, Eigen::RowMajor> dmd_footprint(const DmdFootprintGeometry& g) {
  const int w = g.pattern_width_px, h = g.pattern_height_px;
  const int iw = g.image_width_px, ih = g.image_height_px;
  if (w < 1 || h < 1 || iw < 1 || ih < 1)
    throw ValueError("dmd_footprint: pattern and image need at least one pixel");
  if (g.lines_per_pixel < 1) throw ValueError("dmd_footprint: lines_per_pixel must be >= 1");
  if (!(g.fill_factor > 0.0 && g.fill_factor <= 1.0))
    throw ValueError("dmd_footprint: fill_factor must be in (0, 1]");
  const double l = g.lines_per_pixel;
  // Image pixel (r, c) covers [c dx, (c + 1) dx) x [r dy, (r + 1) dy) in line units.
  const double dx = w * l / iw, dy = h * l / ih;
  const double image_pixel_area = dx * dy;
  std::vector<Eigen::Triplet<double>> t;
  auto add_rect = [&](int logical, double x0, double y0, double x1, double y1, double weight) {
    const int c0 = std::max(0, static_cast<int>(std::floor(x0 / dx)));
    const int c1 = std::min(iw - 1, static_cast<int>(std::ceil(x1 / dx)) - 1);
    const int r0 = std::max(0, static_cast<int>(std::floor(y0 / dy)));
    const int r1 = std::min(ih - 1, static_cast<int>(std::ceil(y1 / dy)) - 1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const double ox = std::min(x1, (c + 1) * dx) - std::max(x0, c * dx);
        const double oy = std::min(y1, (r + 1) * dy) - std::max(y0, r * dy);
        if (ox > 0.0 && oy > 0.0)
          t.emplace_back(logical, r * iw + c, weight * ox * oy / image_pixel_area);
      }
  };
  if (g.layout == DmdLayout::kSquare) {
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        add_rect(r * w + c, c * l, r * l, (c + 1) * l, (r + 1) * l, g.fill_factor);
  } else {
    const double a = std::sqrt(g.fill_factor);
    const int lines_x = w * g.lines_per_pixel, lines_y = h * g.lines_per_pixel;
    for (int j = 0; j < lines_y; ++j)
      for (int i = j & 1; i < lines_x; i += 2) {
        const int logical = (j / g.lines_per_pixel) * w + i / g.lines_per_pixel;
        const double cx = i + 0.5, cy = j + 0.5;
        const int c0 = std::max(0, static_cast<int>(std::floor((cx - a) / dx)));
        const int c1 = std::min(iw - 1, static_cast<int>(std::floor((cx + a) / dx)));
        const int r0 = std::max(0, static_cast<int>(std::floor((cy - a) / dy)));
        const int r1 = std::min(ih - 1, static_cast<int>(std::floor((cy + a) / dy)));
        for (int r = r0; r <= r1; ++r)
          for (int c = c0; c <= c1; ++c) {
            const double o =
                diamond_rectangle_overlap(cx, cy, a, c * dx, r * dy, (c + 1) * dx, (r + 1) * dy);
            if (o > 0.0) t.emplace_back(logical, r * iw + c, o / image_pixel_area);
          }
      }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> e(static_cast<Eigen::Index>(w) * h,
                                                 static_cast<Eigen::Index>(iw) * ih);
  e.setFromTriplets(t.begin(), t.end());  // duplicates (several mirrors, same pixel) are summed
  return e;
}

}  // namespace hcsl::twin
