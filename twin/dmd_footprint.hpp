// Where an image on the DMD goes when a pattern is shown: the footprint matrix E (N x P) of a
// w x h logical pattern (N = w h pixels) over an image of W x H pixels (P = W H) stretched over
// the same area,
//   E_lj = sum_{mirrors m of logical pixel l} area(mirror m  intersect  image pixel j) / area(j),
// the fraction of image pixel j's light that the mirrors of logical pixel l reflect. Then the
// light a pattern sends to the photodiode is  sum_l P_kl (E phi)_l,  phi_j the photons image
// pixel j carries, so  z = E phi  is the image as the logical pattern pixels see it.
// Geometry, in units of the mirror line spacing s = p / sqrt 2 (optics/dmd.hpp), x to the right
// along the rows, y down: the pattern covers [0, w L) x [0, h L), L = lines_per_pixel.
//   square:  logical pixel (r, c) is the square [c L, (c + 1) L) x [r L, (r + 1) L) with
//            fill_factor of its area reflecting: E_lj = fill x area(square_l and j) / area(j).
//   diamond: mirror centres at (i + 1/2, j + 1/2), i + j even (line i = 2 column + (row mod 2),
//            j = row: the DLP4500 lattice), each a diamond |x - cx| + |y - cy| <= sqrt(fill)
//            (diagonal sqrt(fill) sqrt 2 p); a mirror belongs to the logical pixel holding its
//            centre, (floor(i / L), floor(j / L)). Its diamond reaches up to one line spacing
//            beyond the square, so edges in the image are seen through a zigzag of diamonds.
// Areas are exact (Sutherland-Hodgman clipping of the diamond by the pixel rectangle).
#pragma once

#include <Eigen/SparseCore>

#include "twin/spc_scene.hpp"

namespace hcsl::twin {

struct DmdFootprintGeometry {
  DmdLayout layout = DmdLayout::kDiamond;
  int pattern_width_px = 0, pattern_height_px = 0;  // w, h
  int image_width_px = 0, image_height_px = 0;      // W, H
  int lines_per_pixel = 4;                          // L (diamond)
  double fill_factor = 0.92;
};

// E as a sparse N x P matrix (row-major pixel indices on both sides). ValueError for sizes < 1.
Eigen::SparseMatrix<double, Eigen::RowMajor> dmd_footprint(const DmdFootprintGeometry& g);

// Area of the intersection of the diamond |x - cx| + |y - cy| <= a with the rectangle
// [x0, x1] x [y0, y1] (exact).
double diamond_rectangle_overlap(double cx, double cy, double a, double x0, double y0, double x1,
                                 double y1);

}  // namespace hcsl::twin
