// PNG figures of a volume (a DenseGrid of per-voxel values: a reconstruction or the truth), as in
// thesis Figs. 14-15: slices along the three axes with slice indices, the camera's projection and
// a 3-D view of the thresholded volume. All figures are 8-bit grayscale PNGs written atomically
// (core/image.hpp: write_png), labels drawn with the built-in 5 x 7 font (core/bitmap_font.hpp).
//
// Axis conventions (docs/twin.md):
//  - voxel (i, j, k) of the grid is (x, y, z);
//  - the projector's light travels along +z from the z = 0 face: z is drawn DOWNWARDS (image
//    row = z), so the light enters at the top of every picture that shows z;
//  - the camera looks along +x from the x = 0 side: the projection along x, with column = y and
//    row = z, is what the camera sees with every stripe lit.
// Slice / projection images along each axis (before upscaling):
//  - axis 0 (x): column = y, row = z   (the camera's view)
//  - axis 1 (y): column = x, row = z   (side view, camera at the left)
//  - axis 2 (z): column = x, row = y   (seen from the projector, looking down along +z)
// Grey scale: a common linear scale from 0 (black) to the volume's maximum (white); negative
// values (e.g. least-squares reconstructions) are shown black. Every figure states its scale.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/image.hpp"
#include "scene/volume.hpp"

namespace hcsl::recon {

// Raw (not upscaled, not rescaled) slice `index` of the grid along `axis`, in the orientation
// above: width x height = (ny, nz), (nx, nz) or (nx, ny). Throws ValueError for a bad axis or
// index.
Image volume_slice(const scene::DenseGrid& grid, int axis, int index);
// Raw maximum-intensity projection along `axis` (same orientation as volume_slice).
Image max_projection(const scene::DenseGrid& grid, int axis);

// Integer upscaling factor so that a w x h picture is about `target_px` on its longer side
// (at least 1: larger pictures are never shrunk).
int upscale_factor(int width, int height, int target_px);

// The slices a montage shows: all of them when n <= max_slices, else max_slices evenly spaced
// indices from 0 to n - 1 (first and last included), ascending.
std::vector<int> montage_slices(int n, int max_slices);

// Where everything lies in a slice montage (pixels of the PNG, row and column from the top
// left). Exposed so tests and callers can find a slice's tile.
struct MontageTile {
  int slice = 0;
  std::string label;  // e.g. "X = 10"
  int strip_row = 0;  // the dark label strip above the tile's image
  int strip_col = 0;
  int label_row = 0;  // top left of the label's text box (drawn at label_scale)
  int label_col = 0;
  int image_row = 0;  // top left of the upscaled slice image
  int image_col = 0;
};
struct MontageLayout {
  int axis = 0;
  int scale = 1;              // upscaling factor of each slice image (~128 px tiles)
  int image_width = 0;        // upscaled slice width, px
  int image_height = 0;       // upscaled slice height, px
  int strip_height = 0;       // label strip, px
  int cell_width = 0;         // strip width: the image width, or the widest label's
  int label_scale = 2;        // font dot size of tile labels, px
  int columns = 0, rows = 0;  // tiles per row, rows of tiles
  int width = 0, height = 0;  // the whole PNG
  std::string title;          // drawn at the top left, at title_row / title_col
  int title_row = 0, title_col = 0, title_scale = 2;
  std::vector<MontageTile> tiles;
};
MontageLayout slice_montage_layout(const std::array<int, 3>& size, int axis, int max_slices,
                                   float max_value);

// Layout of a MIP figure: a title strip on top, then the upscaled projection.
struct MipLayout {
  int axis = 0;
  int scale = 1;  // upscaling factor (~256 px)
  int image_row = 0, image_col = 0, image_width = 0, image_height = 0;
  int width = 0, height = 0;
  std::vector<std::string> title_lines;
};
MipLayout mip_layout(const std::array<int, 3>& size, int axis, float max_value);

// Draws text in the built-in font with its text box's top left at (row, col), each font dot
// scale x scale pixels of `value`; pixels outside the image are skipped. Characters the font
// lacks (lowercase is drawn uppercase) are drawn as '-'.
void draw_figure_text(Image& image, int row, int col, const std::string& text, int scale,
                      float value);

// Pixel values used for the figure furniture.
inline constexpr float kFigureBackground = 72.0f;  // canvas between tiles
inline constexpr float kLabelStrip = 24.0f;        // dark strip under labels
inline constexpr float kLabelText = 255.0f;        // label text

// Evenly spaced slices along `axis` (0 = x, 1 = y, 2 = z) tiled in a grid, each tile labelled
// with its slice index ("X = 10") in white on a dark strip, a common grey scale 0 .. max of the
// whole volume, tiles upscaled by an integer factor (~128 px). Throws ValueError for an empty or
// non-finite grid, a bad axis or max_slices < 1; IoError when the file cannot be written.
void write_slice_montage(const std::filesystem::path& path, const scene::DenseGrid& grid, int axis,
                         int max_slices = 16);

// Maximum-intensity projection along `axis`, grey 0 .. max, upscaled (~256 px), with a title.
void write_mip(const std::filesystem::path& path, const scene::DenseGrid& grid, int axis);

// 3-D view of the voxels > threshold (threshold < 0: 0.5 max of the grid), from two directions
// side by side (512 x 256 px): orthographic square splats of the voxels, z-buffered (the nearest
// voxel wins each pixel: the painter's algorithm without the sort), each view turned about the
// vertical (z) axis (30 deg and -60 deg from the camera's direction) and raised 20 deg (looking
// down on the top face where the light enters; z still points down the picture). Brightness
// rises linearly with density from 64 (at the threshold) to 255 (at the maximum), times a depth
// shade from 1 (nearest) to 0.55 (farthest); a thin grey outline of the volume's bounding box
// with its x, y, z edges labelled at the origin corner.
void write_3d_view(const std::filesystem::path& path, const scene::DenseGrid& grid,
                   double threshold = -1.0);

// Writes slices_x.png, slices_y.png, slices_z.png, mip_x.png and view3d.png into dir (created
// when missing) and returns their paths in that order.
std::vector<std::filesystem::path> write_reconstruction_figures(const std::filesystem::path& dir,
                                                                const scene::DenseGrid& grid,
                                                                double threshold = -1.0);

}  // namespace hcsl::recon
