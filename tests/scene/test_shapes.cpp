// Procedural shapes: voxelised volumes against exact areas and volumes, glyph orientation, and
// the OpenVDB round trip.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include "core/bitmap_font.hpp"
#include "core/errors.hpp"
#include "scene/shapes.hpp"
#include "scene/vdb_io.hpp"

namespace scene = hcsl::scene;

namespace {

double total(const scene::DenseGrid& g) {
  double s = 0.0;
  for (float v : g.values) s += v;
  return s;
}

int dots_in(char c) {
  int n = 0;
  for (int r = 0; r < hcsl::kGlyphRows; ++r)
    for (int col = 0; col < hcsl::kGlyphColumns; ++col) n += hcsl::glyph_dot(c, col, r);
  return n;
}

}  // namespace

TEST_CASE("shapes: an axis-aligned plane fills exactly its voxels") {
  const double h = 0.5;
  scene::DenseGrid g({16, 10, 12});
  scene::Plane p;
  p.normal_axis = 0;
  p.position_mm = 3.0;  // slab [2.5, 3.5] mm = voxels 5 and 6
  p.thickness_mm = 1.0;
  p.density = 0.8;
  scene::add_plane(g, h, p, 4);
  for (int k = 0; k < 12; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 16; ++i)
        CHECK(g.at(i, j, k) == doctest::Approx((i == 5 || i == 6) ? 0.8 : 0.0));
}

TEST_CASE("shapes: density x voxel volume equals slab volume x density (conservation)") {
  const double h = 1.0;
  scene::DenseGrid g({24, 20, 20});
  scene::Plane p;
  p.normal_axis = 0;
  p.position_mm = 11.125;  // boundaries on the 1/4-voxel sample grid
  p.thickness_mm = 1.75;
  p.density = 1.0;
  scene::add_plane(g, h, p, 4);
  CHECK(total(g) * h * h * h == doctest::Approx(1.75 * 20 * 20).epsilon(1e-9));

  // Tilted by 20 degrees about z inside a bounded rectangle well inside the volume: volume is
  // thickness x area; sampling error is a fraction of a sub-sample layer.
  scene::DenseGrid t({24, 24, 24});
  scene::Plane q;
  q.normal_axis = 0;
  q.position_mm = 12.0;
  q.thickness_mm = 2.0;
  q.tilt_deg = 20.0;
  q.tilt_axis = 2;
  q.size_mm = {12.0, 14.0};
  scene::add_plane(t, h, q, 6);
  CHECK(total(t) == doctest::Approx(2.0 * 12.0 * 14.0).epsilon(0.02));
}

TEST_CASE("shapes: cut and filled glyphs remove or keep exactly the glyph's dots") {
  // 1 mm dots on a 0.5 mm grid, glyph box aligned with voxel faces: exact.
  const double h = 0.5;
  for (std::string mode : {"cut", "fill"}) {
    scene::DenseGrid g({8, 32, 32});
    scene::Plane p;
    p.normal_axis = 0;
    p.position_mm = 2.0;  // voxels 3 and 4 along x: 1 mm thick
    p.thickness_mm = 1.0;
    p.glyph_mode = mode;
    scene::Glyphs c;
    c.text = "C";
    c.height_mm = 7.0;
    p.glyphs.push_back(c);
    scene::add_plane(g, h, p, 4);
    double glyph_volume = dots_in('C') * 1.0 * 1.0 * 1.0;
    double slab_volume = 1.0 * 16.0 * 16.0;
    double expected = mode == "cut" ? slab_volume - glyph_volume : glyph_volume;
    CAPTURE(mode);
    CHECK(total(g) * h * h * h == doctest::Approx(expected).epsilon(1e-9));
  }
}

TEST_CASE("shapes: glyph rotation turns the C's opening as documented") {
  // The C opens to the right (+u). Rotated +90 deg (counter-clockwise on screen, v down), the
  // opening points up (-v): a U shape; -90 deg: an arch. The plane centre is at u = v = 0.
  const double h = 0.5;
  auto density_at = [&](double rotation, double u_mm, double v_mm) {
    scene::DenseGrid g({4, 32, 32});
    scene::Plane p;
    p.normal_axis = 0;
    p.position_mm = 1.0;
    p.thickness_mm = 1.0;
    scene::Glyphs c;
    c.text = "C";
    c.height_mm = 7.0;
    c.rotation_deg = rotation;
    p.glyphs.push_back(c);
    scene::add_plane(g, h, p, 2);
    // x-facing plane: u = +y, v = +z, centred in the 16 mm volume.
    int j = static_cast<int>((8.0 + u_mm) / h), k = static_cast<int>((8.0 + v_mm) / h);
    return g.at(2, j, k);
  };
  // Unrotated: left bar (u = -2 dots) cut, opening (u = +2, v = 0) intact.
  CHECK(density_at(0, -2.0 + 0.25, 0.25) == 0.0f);
  CHECK(density_at(0, 2.0 + 0.25, 0.25) == doctest::Approx(1.0));
  // +90: opening moves up (v = -2), the bar moves down (v = +2).
  CHECK(density_at(90, 0.25, -2.0 + 0.25) == doctest::Approx(1.0));
  CHECK(density_at(90, 0.25, 2.0 + 0.25) == 0.0f);
  // -90: the arch.
  CHECK(density_at(-90, 0.25, 2.0 + 0.25) == doctest::Approx(1.0));
  CHECK(density_at(-90, 0.25, -2.0 + 0.25) == 0.0f);
}

TEST_CASE("shapes: a box gets its exact volume") {
  scene::DenseGrid g({10, 10, 10});
  scene::Box b;
  b.min_mm = {1.0, 2.5, 0.0};
  b.max_mm = {4.0, 6.0, 10.0};
  b.density = 2.0;
  scene::add_box(g, 1.0, b, 2);
  CHECK(total(g) == doctest::Approx(2.0 * 3.0 * 3.5 * 10.0));
}

TEST_CASE("vdb: write and read back a grid, missing grid and voxel size are errors") {
  auto dir = std::filesystem::temp_directory_path() / "hcsl-test-vdb";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  scene::DenseGrid a({5, 6, 7}), b({5, 6, 7});
  for (std::size_t n = 0; n < a.values.size(); ++n) {
    a.values[n] = (n % 3 == 0) ? 0.0f : static_cast<float>(n) * 0.25f;
    b.values[n] = static_cast<float>(n % 5);
  }
  auto file = dir / "two.vdb";
  scene::write_vdb(file, {{"alpha", &a}, {"beta", &b}}, 0.25);
  auto names = scene::vdb_grid_names(file);
  REQUIRE(names.size() == 2);
  CHECK(names[0] == "alpha");
  CHECK(names[1] == "beta");
  CHECK(scene::read_vdb_grid(file, "alpha", {5, 6, 7}, 0.25).values == a.values);
  CHECK(scene::read_vdb_grid(file, "beta", {5, 6, 7}, 0.25).values == b.values);
  CHECK_THROWS_WITH_AS(scene::read_vdb_grid(file, "gamma", {5, 6, 7}, 0.25),
                       doctest::Contains("no float grid named 'gamma' (the file has 'alpha'"),
                       hcsl::ValueError);
  CHECK_THROWS_WITH_AS(scene::read_vdb_grid(file, "alpha", {5, 6, 7}, 0.5),
                       doctest::Contains("voxel size 0.25"), hcsl::ValueError);
  CHECK_THROWS_AS(scene::read_vdb_grid(dir / "none.vdb", "alpha", {5, 6, 7}, 0.25), hcsl::IoError);
  // A smaller target volume keeps the voxels inside it.
  auto cropped = scene::read_vdb_grid(file, "beta", {3, 3, 3}, 0.25);
  CHECK(cropped.at(2, 2, 2) == b.at(2, 2, 2));
  std::filesystem::remove_all(dir);
}
