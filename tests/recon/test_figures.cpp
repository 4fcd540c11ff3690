#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"
#include "core/image.hpp"
#include "recon/figures.hpp"
#include "tests/test_support.hpp"

using hcsl::Image;
using hcsl::read_png;
using hcsl::ValueError;
using hcsl::scene::DenseGrid;
namespace recon = hcsl::recon;
namespace fs = std::filesystem;

namespace {

// The thesis target in outline: planes at x = 10 and x = 21 of a 32^3 grid, each with a hole.
DenseGrid two_planes() {
  DenseGrid grid({32, 32, 32});
  for (int k = 2; k < 30; ++k) {
    for (int j = 2; j < 30; ++j) {
      const bool hole = j > 10 && j < 20 && k > 10 && k < 20;
      if (!hole) {
        grid.at(10, j, k) = 1.0f;
        grid.at(21, j, k) = 0.6f;
      }
    }
  }
  return grid;
}

// The 8-bit grey level a value gets on the figures' common 0..max scale.
float expected_grey(float value, float max_value) {
  return std::round(255.0f * std::clamp(value / max_value, 0.0f, 1.0f));
}

}  // namespace

TEST_CASE("figures: write_reconstruction_figures writes five 8-bit PNGs of the laid-out sizes") {
  hcsl::test::TempDir dir("hcsl-figures");
  const DenseGrid grid = two_planes();
  const auto files = recon::write_reconstruction_figures(dir.path / "figs", grid);
  REQUIRE(files.size() == 5);
  CHECK(files[0].filename() == "slices_x.png");
  CHECK(files[1].filename() == "slices_y.png");
  CHECK(files[2].filename() == "slices_z.png");
  CHECK(files[3].filename() == "mip_x.png");
  CHECK(files[4].filename() == "view3d.png");
  for (int axis = 0; axis < 3; ++axis) {
    int bits = 0;
    const Image image = read_png(files[static_cast<std::size_t>(axis)], &bits);
    const auto layout = recon::slice_montage_layout(grid.size, axis, 16, 1.0f);
    CHECK(bits == 8);
    CHECK(image.width == layout.width);
    CHECK(image.height == layout.height);
    CHECK(layout.scale == 4);  // 32 voxels -> 128 px tiles
    CHECK(layout.image_width == 128);
    CHECK(layout.tiles.size() == 16);
  }
  const Image mip = read_png(files[3]);
  const auto mip_lay = recon::mip_layout(grid.size, 0, 1.0f);
  CHECK(mip.width == mip_lay.width);
  CHECK(mip.height == mip_lay.height);
  CHECK(mip_lay.image_width == 256);
  const Image view = read_png(files[4]);
  CHECK(view.width == 512);
  CHECK(view.height == 256);
  // Nothing but the five figures (atomic writes leave no temporaries).
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path / "figs")) names.insert(e.path().filename());
  CHECK(names == std::set<std::string>{"mip_x.png", "slices_x.png", "slices_y.png", "slices_z.png",
                                       "view3d.png"});
}

TEST_CASE("figures: slice orientation follows the documented axes") {
  DenseGrid grid({4, 3, 2});
  for (std::size_t n = 0; n < grid.values.size(); ++n) grid.values[n] = static_cast<float>(n);
  // axis 0: column y, row z.
  const Image sx = recon::volume_slice(grid, 0, 2);
  CHECK(sx.width == 3);
  CHECK(sx.height == 2);
  CHECK(sx.at(1, 2) == grid.at(2, 2, 1));
  // axis 1: column x, row z.
  const Image sy = recon::volume_slice(grid, 1, 1);
  CHECK(sy.width == 4);
  CHECK(sy.height == 2);
  CHECK(sy.at(1, 3) == grid.at(3, 1, 1));
  // axis 2: column x, row y.
  const Image sz = recon::volume_slice(grid, 2, 1);
  CHECK(sz.width == 4);
  CHECK(sz.height == 3);
  CHECK(sz.at(2, 1) == grid.at(1, 2, 1));
  CHECK_THROWS_AS(recon::volume_slice(grid, 0, 4), ValueError);
  CHECK_THROWS_AS(recon::volume_slice(grid, 3, 0), ValueError);
}

TEST_CASE("figures: montage slices and upscaling factors") {
  const auto s32 = recon::montage_slices(32, 16);
  REQUIRE(s32.size() == 16);
  CHECK(s32.front() == 0);
  CHECK(s32.back() == 31);
  CHECK(std::adjacent_find(s32.begin(), s32.end(), std::greater_equal<int>()) == s32.end());
  CHECK(std::find(s32.begin(), s32.end(), 10) != s32.end());  // the thesis planes
  CHECK(std::find(s32.begin(), s32.end(), 21) != s32.end());
  CHECK(recon::montage_slices(5, 16) == std::vector<int>{0, 1, 2, 3, 4});
  CHECK(recon::montage_slices(9, 1) == std::vector<int>{4});
  CHECK(recon::upscale_factor(32, 32, 128) == 4);
  CHECK(recon::upscale_factor(32, 20, 128) == 4);
  CHECK(recon::upscale_factor(128, 128, 128) == 1);
  CHECK(recon::upscale_factor(512, 512, 128) == 1);
  CHECK(recon::upscale_factor(7, 3, 128) == 18);
}

TEST_CASE("figures: a single bright voxel appears in exactly the tile of its slice") {
  hcsl::test::TempDir dir("hcsl-figures");
  DenseGrid grid({32, 32, 32});
  const std::array<int, 3> voxel = {10, 4, 21};  // each index is a montage slice of its axis
  grid.at(voxel[0], voxel[1], voxel[2]) = 2.0f;
  for (int axis = 0; axis < 3; ++axis) {
    CAPTURE(axis);
    const fs::path path = dir.path / (std::to_string(axis) + "-montage.png");
    recon::write_slice_montage(path, grid, axis);
    const Image image = read_png(path);
    const auto layout = recon::slice_montage_layout(grid.size, axis, 16, 2.0f);
    // Column and row of the voxel in its slice image.
    const int col = axis == 0 ? voxel[1] : voxel[0];
    const int row = axis == 2 ? voxel[1] : voxel[2];
    int tiles_lit = 0;
    for (const auto& tile : layout.tiles) {
      int lit = 0;
      bool lit_where_expected = true;
      for (int r = 0; r < layout.image_height; ++r) {
        for (int c = 0; c < layout.image_width; ++c) {
          const float v = image.at(tile.image_row + r, tile.image_col + c);
          const bool in_voxel = r / layout.scale == row && c / layout.scale == col;
          if (v != 0.0f) {
            ++lit;
            if (!in_voxel || v != 255.0f) lit_where_expected = false;
          }
        }
      }
      if (lit > 0) {
        ++tiles_lit;
        CHECK(tile.slice == voxel[static_cast<std::size_t>(axis)]);
        CHECK(lit == layout.scale * layout.scale);
        CHECK(lit_where_expected);
      }
    }
    CHECK(tiles_lit == 1);
  }
}

TEST_CASE("figures: tile labels are drawn in white on a dark strip") {
  hcsl::test::TempDir dir("hcsl-figures");
  const DenseGrid grid = two_planes();
  const fs::path path = dir.path / "slices_y.png";
  recon::write_slice_montage(path, grid, 1, 9);
  const Image image = read_png(path);
  const auto layout = recon::slice_montage_layout(grid.size, 1, 9, 1.0f);
  REQUIRE(layout.tiles.size() == 9);
  CHECK(layout.tiles[0].label == "Y = 0");
  CHECK(layout.tiles[8].label == "Y = 31");
  const int ls = layout.label_scale;
  for (const auto& tile : layout.tiles) {
    CAPTURE(tile.label);
    int white = 0, mismatches = 0;
    for (int r = 0; r < layout.strip_height; ++r) {
      for (int c = 0; c < layout.cell_width; ++c) {
        const int row = tile.strip_row + r, col = tile.strip_col + c;
        const double u = (col - tile.label_col + 0.5) / ls, v = (row - tile.label_row + 0.5) / ls;
        const bool dot = hcsl::text_covers(tile.label, u, v);
        const float want = dot ? recon::kLabelText : recon::kLabelStrip;
        if (image.at(row, col) != want) ++mismatches;
        if (dot) ++white;
      }
    }
    CHECK(white > 20);
    CHECK(mismatches == 0);
  }
  // The canvas between tiles is the background grey, and the title is drawn.
  CHECK(image.at(0, 0) == recon::kFigureBackground);
  int title_white = 0;
  for (int r = layout.title_row; r < layout.title_row + 14; ++r) {
    for (int c = 0; c < image.width; ++c) title_white += image.at(r, c) == 255.0f ? 1 : 0;
  }
  CHECK(title_white > 100);
}

TEST_CASE("figures: the MIP is the maximum along the axis on the common grey scale") {
  hcsl::test::TempDir dir("hcsl-figures");
  DenseGrid grid({7, 6, 5});
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uniform(-0.2f, 1.0f);
  for (float& v : grid.values) v = uniform(rng);
  const float max_value = *std::max_element(grid.values.begin(), grid.values.end());

  for (int axis = 0; axis < 3; ++axis) {
    CAPTURE(axis);
    const Image mip = recon::max_projection(grid, axis);
    // Against a brute-force maximum at a few pixels.
    for (const auto& [row, col] :
         std::vector<std::pair<int, int>>{{0, 0}, {2, 3}, {mip.height - 1, mip.width - 1}}) {
      float want = -std::numeric_limits<float>::infinity();
      for (int s = 0; s < grid.size[static_cast<std::size_t>(axis)]; ++s) {
        want = std::max(want, recon::volume_slice(grid, axis, s).at(row, col));
      }
      CHECK(mip.at(row, col) == want);
    }
    const fs::path path = dir.path / (std::to_string(axis) + "-mip.png");
    recon::write_mip(path, grid, axis);
    const Image png = read_png(path);
    const auto layout = recon::mip_layout(grid.size, axis, max_value);
    CHECK(png.width == layout.width);
    CHECK(png.height == layout.height);
    CHECK(layout.image_width == mip.width * layout.scale);
    for (int row = 0; row < mip.height; ++row) {
      for (int col = 0; col < mip.width; ++col) {
        const int r = layout.image_row + row * layout.scale + layout.scale / 2;
        const int c = layout.image_col + col * layout.scale + layout.scale / 2;
        CHECK(png.at(r, c) == expected_grey(mip.at(row, col), max_value));
      }
    }
  }
}

TEST_CASE("figures: the 3-D view is not blank and depends on the volume") {
  hcsl::test::TempDir dir("hcsl-figures");
  const DenseGrid empty({32, 32, 32});
  const DenseGrid planes = two_planes();
  DenseGrid box({32, 32, 32});
  for (int k = 8; k < 24; ++k) {
    for (int j = 8; j < 24; ++j) {
      for (int i = 8; i < 24; ++i) box.at(i, j, k) = 1.0f;
    }
  }
  recon::write_3d_view(dir.path / "empty.png", empty, 0.5);
  recon::write_3d_view(dir.path / "planes.png", planes);
  recon::write_3d_view(dir.path / "box.png", box);
  const Image e = read_png(dir.path / "empty.png");
  const Image p = read_png(dir.path / "planes.png");
  const Image b = read_png(dir.path / "box.png");
  REQUIRE(p.width == 512);
  REQUIRE(p.height == 256);
  // Pixels brighter than the outline and labels (only voxels are), per panel.
  auto bright = [](const Image& image, int panel) {
    int n = 0;
    for (int r = 0; r < image.height; ++r) {
      for (int c = panel * 256; c < (panel + 1) * 256; ++c) n += image.at(r, c) > 0.0f ? 1 : 0;
    }
    return n;
  };
  for (int panel = 0; panel < 2; ++panel) {
    CAPTURE(panel);
    CHECK(bright(p, panel) > bright(e, panel) + 2000);
    CHECK(bright(b, panel) > bright(e, panel) + 2000);
  }
  int differing = 0;
  for (std::size_t n = 0; n < p.data.size(); ++n) differing += p.data[n] != b.data[n] ? 1 : 0;
  CHECK(differing > 1000);
  // The two views show different sides of the same volume.
  int left_right = 0;
  for (int r = 0; r < 256; ++r) {
    for (int c = 0; c < 256; ++c) left_right += p.at(r, c) != p.at(r, c + 256) ? 1 : 0;
  }
  CHECK(left_right > 1000);
  // Brightness follows density: the dense front plane reaches near white (255 times a depth
  // shade of at least 0.55); halving the density at the same geometry darkens the brightest pixel.
  const float brightest = *std::max_element(p.data.begin(), p.data.end());
  CHECK(brightest > 200.0f);
  DenseGrid fainter = planes;
  for (float& v : fainter.values) v *= 0.5f;
  fainter.at(0, 0, 0) = 1.0f;  // keeps the maximum at 1, so the planes sit at half of it
  recon::write_3d_view(dir.path / "fainter.png", fainter, 0.1);
  const Image f = read_png(dir.path / "fainter.png");
  // Same planes, same geometry: wherever the first rendering shows the front plane brightly, the
  // half-density rendering is clearly darker (all but the few pixels of the marker voxel).
  // Rows 16-211 hold the volume only (captions above, counts and the axis triad below).
  int front_pixels = 0, darker = 0;
  for (int r = 16; r < 212; ++r) {
    for (int c = 0; c < p.width; ++c) {
      if (p.at(r, c) > 150.0f) {
        ++front_pixels;
        darker += f.at(r, c) < p.at(r, c) - 40.0f ? 1 : 0;
      }
    }
  }
  CHECK(front_pixels > 2000);
  CHECK(darker > 0.95 * front_pixels);
}

TEST_CASE("figures: bad arguments are ValueErrors") {
  hcsl::test::TempDir dir("hcsl-figures");
  const DenseGrid grid = two_planes();
  CHECK_THROWS_AS(recon::write_slice_montage(dir.path / "a.png", grid, 3), ValueError);
  CHECK_THROWS_AS(recon::write_slice_montage(dir.path / "a.png", grid, -1), ValueError);
  CHECK_THROWS_AS(recon::write_slice_montage(dir.path / "a.png", grid, 0, 0), ValueError);
  CHECK_THROWS_AS(recon::write_mip(dir.path / "a.png", grid, 5), ValueError);
  CHECK_THROWS_AS(recon::write_mip(dir.path / "a.png", DenseGrid(), 0), ValueError);
  DenseGrid nan_grid = grid;
  nan_grid.at(1, 2, 3) = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_AS(recon::write_3d_view(dir.path / "a.png", nan_grid), ValueError);
  CHECK_THROWS_AS(recon::write_3d_view(dir.path / "a.png", grid, std::nan("")), ValueError);
  CHECK(dir.entries().empty());
}
