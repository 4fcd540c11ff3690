// Surfaces in the ray-march twin (scene/surfaces.hpp, twin/surface_optics.hpp): a thin glass
// plate against the Fresnel equations in their sine/tangent form and the lateral offset
// t sin(i - r) / cos r, a glass wall's effect on the image, a Lambertian board's radiance against
// rho / pi E cos(theta), an occluder's shadow, bit identity without surfaces met by any ray,
// and thread-count determinism.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "core/errors.hpp"
#include "scene/scene_file.hpp"
#include "scene/surfaces.hpp"
#include "tests/twin/surface_fixtures.hpp"
#include "tests/twin/twin_fixtures.hpp"
#include "twin/ray_march.hpp"
#include "twin/simulate.hpp"
#include "twin/surface_optics.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

using hcsl::test::all_lit;
using hcsl::test::at;
using hcsl::test::glass;
using hcsl::test::lambertian;
using hcsl::test::make_volume;
using hcsl::test::surface;
using hcsl::test::translation;

namespace {

// Fresnel power reflectances in the sine/tangent form (Born & Wolf 1.5.3), independent of
// optics/glass.cpp's cosine form.
double rs(double i, double r) {
  return std::pow(std::sin(i - r) / std::sin(i + r), 2);
}
double rp(double i, double r) {
  return std::pow(std::tan(i - r) / std::tan(i + r), 2);
}

// A thin dilute sheet (one voxel layer at i = 1) of a 4 x 32 x 32 volume in the aligned rig:
// camera on -x looking along +x, collimated light along +z.
scene::Volume sheet() {
  scene::Volume v = make_volume({4, 32, 32}, 0.5, 0.2, 0.0);
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 32; ++j) v.materials[0].density.at(1, j, k) = 1.0f;
  return v;
}

}  // namespace

TEST_CASE("surfaces: a thin glass plate transmits the Fresnel closed form") {
  const double n = 1.5;
  // Normal incidence: (1 - R)^2, R = ((n - 1) / (n + 1))^2 = 0.04.
  CHECK(twin::thin_plate_transmittance(0.0, n) == doctest::Approx(0.9216).epsilon(1e-12));
  for (double deg : {20.0, 45.0, 56.309932474, 70.0, 85.0}) {
    const double i = deg * M_PI / 180.0, r = std::asin(std::sin(i) / n);
    const double expected = 0.5 * (std::pow(1 - rs(i, r), 2) + std::pow(1 - rp(i, r), 2));
    CAPTURE(deg);
    CHECK(twin::thin_plate_transmittance(i, n) == doctest::Approx(expected).epsilon(1e-12));
  }
  // Brewster's angle (atan 1.5): p passes unreflected, s keeps (1 - sin^2(i - r))^2.
  const double brewster = std::atan(n), r = std::asin(std::sin(brewster) / n);
  CHECK(twin::thin_plate_transmittance(brewster, n) ==
        doctest::Approx(0.5 * (1.0 + std::pow(1.0 - std::pow(std::sin(brewster - r), 2), 2)))
            .epsilon(1e-12));
  CHECK(twin::thin_plate_transmittance(brewster, n) == doctest::Approx(0.86304).epsilon(1e-4));
  // n = 1 is no plate at all; grazing incidence transmits nothing.
  CHECK(twin::thin_plate_transmittance(0.7, 1.0) == doctest::Approx(1.0).epsilon(1e-15));
  CHECK(twin::thin_plate_transmittance(0.5 * M_PI - 1e-9, n) < 1e-6);
}

TEST_CASE("surfaces: a thin glass plate offsets the ray by t sin(i - r) / cos r") {
  const double t = 3.0, n = 1.52;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (double deg : {0.0, 10.0, 30.0, 60.0, 80.0}) {
    const Vec3 normal = glm::normalize(Vec3(gauss(rng), gauss(rng), gauss(rng)));
    Vec3 side = glm::normalize(glm::cross(normal, Vec3(gauss(rng), gauss(rng), gauss(rng))));
    const double i = deg * M_PI / 180.0;
    // Either side of the plate: the normal's orientation must not matter.
    const double sign = deg == 30.0 ? -1.0 : 1.0;
    const Vec3 d = sign * std::cos(i) * normal + std::sin(i) * side;
    const Vec3 hit(1.0, -2.0, 3.0);
    const twin::PlateCrossing c = twin::cross_thin_plate(hit, d, normal, t, n);
    const double r = std::asin(std::sin(i) / n);
    CAPTURE(deg);
    CHECK(c.refraction_rad == doctest::Approx(r).epsilon(1e-12));
    // Entry and exit on the faces +-t/2 about the mid-plane.
    CHECK(std::abs(glm::dot(c.entry - hit, normal)) == doctest::Approx(0.5 * t).epsilon(1e-12));
    CHECK(std::abs(glm::dot(c.exit - hit, normal)) == doctest::Approx(0.5 * t).epsilon(1e-12));
    CHECK(glm::dot(c.exit - c.entry, d) > 0.0);
    // Distance of the exit point from the unrefracted line through the hit.
    const Vec3 e = c.exit - hit;
    const double offset = glm::length(e - glm::dot(e, d) * d);
    CHECK(std::abs(offset - t * std::sin(i - r) / std::cos(r)) <= 1e-12 * t);
  }
}

TEST_CASE(
    "surfaces: a glass wall between camera and medium scales the image by its transmittance") {
  const scene::Volume v = sheet();
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 16, 1, 1e-3);
  rig.camera.pose.translation.x = -20.0;  // room for the wall (changes nothing else)
  const auto reference = all_lit(twin::build_ray_march_basis(v, rig, {}));
  for (const auto& [deg, thickness] : {std::pair{0.0, 4.0}, {35.0, 4.0}, {0.0, 0.0}}) {
    // A wall at x = -8 mm, turned by deg about z: the camera's rays meet it at deg. Zero
    // thickness: the two interfaces at one place, crossed once.
    const double a = deg * M_PI / 180.0;
    const Vec3 normal(std::cos(a), std::sin(a), 0.0);
    const scene::Surfaces surfaces =
        scene::make_surfaces({surface("wall", scene::rectangle_mesh(200, 200),
                                      at(Vec3(-8, 8, 8), normal), glass(thickness, 1.5))});
    twin::RayMarchOptions o;
    o.surfaces = &surfaces;
    const auto lit = all_lit(twin::build_ray_march_basis(v, rig, o));
    const double r = std::asin(std::sin(a) / 1.5);
    const double expected = 0.5 * (std::pow(1 - (a > 0 ? rs(a, r) : 0.04), 2) +
                                   std::pow(1 - (a > 0 ? rp(a, r) : 0.04), 2));
    // A uniform sheet: the sideways shift moves nothing visible except at its edges (row and
    // column 0 and 31 may gain or lose part of a superpixel).
    CAPTURE(deg);
    CAPTURE(thickness);
    for (int k = 2; k < 30; ++k)
      for (int j = 2; j < 30; ++j) {
        const std::size_t p = static_cast<std::size_t>(k) * 32 + j;
        CHECK(lit[p] / reference[p] == doctest::Approx(expected).epsilon(1e-6));
      }
  }
}

TEST_CASE("surfaces: a glass wall on the light's path shifts the stripes by its offset") {
  // A 6 mm wall turned 40 deg in the light's path (collimated along +z, stripe index along x).
  // Traced back from the sheet (along -z) the light's path bends towards the wall's normal and
  // leaves it shifted by t sin(i - r) / cos r along -x: the sheet at x is lit by the stripe
  // that would light x - offset, through the wall's T. The camera's rays run along x through
  // the sheet's voxel [0.5, 1] mm, so each superpixel splits its sigma_s h between stripes:
  // expected weights by sampling x finely (attenuation off).
  const scene::Volume v = sheet();
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 16, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  rig.projector.stripe_pitch_mm = 1.0;
  const double a = 40.0 * M_PI / 180.0, t = 6.0, n = 1.5;
  const Vec3 normal(std::sin(a), 0.0, std::cos(a));
  const scene::Surfaces surfaces = scene::make_surfaces(
      {surface("wall", scene::rectangle_mesh(200, 200), at(Vec3(1, 8, -10), normal), glass(t, n))});
  twin::RayMarchOptions o;
  o.attenuation = false;
  o.surfaces = &surfaces;
  const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, o);
  const double r = std::asin(std::sin(a) / n), offset = t * std::sin(a - r) / std::cos(r);
  const double transmittance = 0.5 * (std::pow(1 - rs(a, r), 2) + std::pow(1 - rp(a, r), 2));
  MESSAGE("offset " << offset << " mm, T " << transmittance);
  std::vector<double> expected(16, 0.0);
  const int samples = 200000;
  for (int q = 0; q < samples; ++q) {
    const double x = 0.5 + 0.5 * (q + 0.5) / samples;
    const auto s = rig.projector.stripe_coordinate(Vec3(x - offset, 8.0, 8.0));
    REQUIRE(s);
    expected[static_cast<std::size_t>(*s)] += 0.2 * 0.5 / samples * transmittance;
  }
  int stripes_lit = 0;
  for (double e : expected) stripes_lit += e > 0.0;
  CHECK(stripes_lit == 2);  // the shift moves a stripe edge into the sheet's voxel
  for (std::size_t p = 0; p < b.pixels(); ++p) {
    std::vector<double> got(16, 0.0);
    for (std::uint32_t e = b.row_start[p]; e < b.row_start[p + 1]; ++e)
      got[b.stripe[e]] += b.weight[e];
    for (int s = 0; s < 16; ++s)
      CHECK(got[static_cast<std::size_t>(s)] ==
            doctest::Approx(expected[static_cast<std::size_t>(s)]).epsilon(1e-4).scale(1e-9));
  }
}

TEST_CASE("surfaces: a Lambertian board shows the stripes with radiance albedo / pi E cos") {
  // An empty volume (the camera must see it) in front of a board facing the camera (-x), lit by
  // collimated light 40 deg off the board's normal. Each superpixel sees one stripe:
  //   B = 4 rho cos(theta)  (scattering-depth units: radiance = B E / (4 pi)).
  scene::Volume v = make_volume({4, 32, 32}, 0.5, 0.2, 0.0);
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 32, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  rig.projector.stripe_pitch_mm = 1.0;
  const double theta = 40.0 * M_PI / 180.0, rho = 0.8;
  const Vec3 centre(10.0, 8.0, 8.0);
  rig.projector.pose = g::look_at(centre - 100.0 * Vec3(std::cos(theta), 0.0, std::sin(theta)),
                                  centre, Vec3(0, 1, 0));
  const scene::Surfaces surfaces = scene::make_surfaces({surface(
      "board", scene::rectangle_mesh(100, 100), at(centre, Vec3(-1, 0, 0)), lambertian(rho))});
  twin::RayMarchOptions o;
  o.surfaces = &surfaces;
  o.subpixel_samples = 1;
  const twin::StripeBasis b = twin::build_ray_march_basis(v, rig, o);
  for (int k = 0; k < b.height; ++k)
    for (int j = 0; j < b.width; ++j) {
      const std::size_t p = static_cast<std::size_t>(k) * b.width + j;
      REQUIRE(b.row_start[p + 1] == b.row_start[p] + 1);
      const std::uint32_t e = b.row_start[p];
      CHECK(b.weight[e] == doctest::Approx(4.0 * rho * std::cos(theta)).epsilon(1e-6));
      // The stripe lighting the board where the pixel's ray meets it.
      const g::Ray ray = rig.camera.ray(j + 0.5, k + 0.5);
      const double t_hit = (centre.x - ray.origin.x) / ray.direction.x;
      const auto s = rig.projector.stripe_coordinate(ray.at(t_hit));
      REQUIRE(s);
      CHECK(b.stripe[e] == static_cast<std::uint32_t>(std::floor(*s)));
    }
  // Through the camera model: DN = K eta (rho / pi) E cos(theta) G t_exp, G the etendue.
  scene::Scene sc;
  sc.rig = rig;
  sc.projector.stripe_irradiance_photons_per_s_mm2 = 3e12;
  const double exposure = 0.02;
  const double dn = b.weight[0] * twin::dn_per_unit_scattering_depth(sc, exposure);
  const double expected = sc.camera.gain_dn_per_electron * sc.camera.quantum_efficiency * rho /
                          M_PI * 3e12 * std::cos(theta) * rig.camera.etendue_mm2_sr() * exposure;
  CHECK(dn == doctest::Approx(expected).epsilon(1e-6));
  // Lit from behind (light on the far side of the board): the camera sees it dark.
  g::Rig behind = rig;
  behind.projector.pose = g::look_at(centre + 100.0 * Vec3(std::cos(theta), 0.0, -std::sin(theta)),
                                     centre, Vec3(0, 1, 0));
  CHECK(twin::build_ray_march_basis(v, behind, o).nonzeros() == 0);
}

TEST_CASE("surfaces: an opaque box between projector and medium removes the light") {
  // A homogeneous slab lit along +z; a box covering y < 8 mm between the projector and it.
  scene::Volume v = make_volume({8, 32, 16}, 0.5, 0.3, 0.1);
  for (int k = 4; k < 12; ++k)
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 8; ++i) v.materials[0].density.at(i, j, k) = 1.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 16, 1, 1e-3);
  rig.projector.stripe_length_mm = 1e4;
  const scene::Surfaces surfaces = scene::make_surfaces({surface(
      "blocker", scene::box_mesh(Vec3(40, 16, 2)), translation(Vec3(2, 0, -5)), lambertian(0.5))});
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions o;
    o.light = light;
    const auto free = all_lit(twin::build_ray_march_basis(v, rig, o));
    o.surfaces = &surfaces;
    const auto shadowed = all_lit(twin::build_ray_march_basis(v, rig, o));
    for (int k = 0; k < 16; ++k)
      for (int j = 0; j < 32; ++j) {
        const std::size_t p = static_cast<std::size_t>(k) * 32 + j;
        if (k < 4 || k >= 12) continue;  // no medium on these rows
        CAPTURE(j);
        CHECK(free[p] > 0.0);
        if (j < 16)
          CHECK(shadowed[p] == 0.0);  // the unlit value: no light at all
        else
          CHECK(shadowed[p] == free[p]);  // bit for bit: nothing in the way
      }
  }
}

TEST_CASE("surfaces: surfaces no ray meets leave the basis bit-identical") {
  std::mt19937_64 rng(17);
  scene::Volume v = make_volume({20, 20, 20}, 0.5, 0.5, 0.2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& d : v.materials[0].density.values) d = u(rng) < 0.3f ? u(rng) : 0.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 20, 1, 1e-3);
  rig.camera.pose = g::look_at(Vec3(-30, 20, -10), Vec3(5, 5, 5), Vec3(0, 0, 1));
  rig.camera.width_px = 40;
  rig.camera.height_px = 32;
  rig.camera.pixel_pitch_at_object_um = 400.0;
  // A box behind the camera and off the light's way.
  const scene::Surfaces far =
      scene::make_surfaces({surface("far", scene::box_mesh(Vec3(5, 5, 5)),
                                    at(Vec3(-200, 300, 400), Vec3(0, 0, 1)), lambertian(0.9))});
  const scene::Surfaces none;
  for (auto light : {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray})
    for (bool attenuation : {true, false}) {
      twin::RayMarchOptions o;
      o.light = light;
      o.attenuation = attenuation;
      o.subpixel_samples = 2;
      const twin::StripeBasis reference = twin::build_ray_march_basis(v, rig, o);
      o.surfaces = &none;
      const twin::StripeBasis empty = twin::build_ray_march_basis(v, rig, o);
      o.surfaces = &far;
      twin::RayMarchStats stats;
      const twin::StripeBasis unseen = twin::build_ray_march_basis(v, rig, o, &stats);
      CHECK(stats.surface_queries > 0);  // the surface path was taken
      for (const auto* b : {&empty, &unseen}) {
        CHECK(b->row_start == reference.row_start);
        CHECK(b->stripe == reference.stripe);
        CHECK(b->weight == reference.weight);
      }
    }
}

TEST_CASE("surfaces: bit-identical for 1 and 2 threads with glass, a board and an occluder") {
  std::mt19937_64 rng(23);
  scene::Volume v = make_volume({16, 16, 16}, 0.5, 0.4, 0.2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float& d : v.materials[0].density.values) d = u(rng) < 0.3f ? u(rng) : 0.0f;
  g::Rig rig = g::aligned_rig(v.voxels, 0.5, 16, 1, 1e-3);
  rig.camera.width_px = 24;
  rig.camera.height_px = 24;
  rig.camera.pixel_pitch_at_object_um = 500.0;
  rig.camera.pose = g::look_at(Vec3(-40, 4, 4), Vec3(4, 4, 4), Vec3(0, 0, -1));
  rig.projector.stripe_length_mm = 1e4;
  const scene::Surfaces surfaces =
      scene::make_surfaces({surface("tank", scene::box_mesh(Vec3(12, 12, 12), {"+z"}),
                                    at(Vec3(4, 4, 4), Vec3(0, 0, 1)), glass(1.0, 1.5)),
                            surface("board", scene::rectangle_mesh(40, 40),
                                    at(Vec3(14, 4, 4), Vec3(-1, 0, 0)), lambertian(0.9)),
                            surface("blocker", scene::box_mesh(Vec3(3, 3, 1)),
                                    at(Vec3(4, 4, -6), Vec3(0, 0, 1)), lambertian(0.2))});
  for (auto light :
       {scene::LightTransmittance::cached_grid, scene::LightTransmittance::shadow_ray}) {
    twin::RayMarchOptions o;
    o.light = light;
    o.subpixel_samples = 2;
    o.surfaces = &surfaces;
    twin::StripeBasis one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = twin::build_ray_march_basis(v, rig, o);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = twin::build_ray_march_basis(v, rig, o);
    }
    CHECK(one.nonzeros() > 0);
    CHECK(one.row_start == two.row_start);
    CHECK(one.stripe == two.stripe);
    CHECK(one.weight == two.weight);
  }
}

TEST_CASE(
    "surfaces: the shipped milk-in-tank scene's backdrop matches the Lambertian closed form") {
  // scenes/bench/milk-in-tank-64.json: where the perspective camera sees the backdrop (x = 45
  // mm, albedo 0.9) beside the tank (|y| > 25 mm: the light's way to the divergent projector
  // passes beside the tank and above the table, through air), each superpixel's all-lit value
  // is the mean over its S x S rays of 4 rho |N . l| E_rel(x), x the ray's hit on the backdrop,
  // l the direction from the pinhole, E_rel = d^2 r / z^3 (geometry/projector.hpp).
  scene::SceneOverrides overrides;
  overrides.noise = false;
  const scene::Scene s = scene::load_scene(
      std::string(HCSL_SOURCE_DIR) + "/scenes/bench/milk-in-tank-64.json", overrides);
  REQUIRE(s.surfaces.list.size() == 3);
  twin::RayMarchOptions o;
  o.subpixel_samples = s.simulation.subpixel_samples;
  o.surfaces = &s.surfaces;
  const auto lit = all_lit(twin::build_ray_march_basis(s.volume, s.rig, o));
  const auto& cam = s.rig.camera;
  const auto& pro = s.rig.projector;
  const int S = o.subpixel_samples, b = cam.binning;
  int checked = 0;
  for (int row = 0; row < cam.superpixel_rows(); ++row)
    for (int col = 0; col < cam.superpixel_columns(); ++col) {
      double expected = 0.0;
      bool usable = true;
      for (int sy = 0; sy < S && usable; ++sy)
        for (int sx = 0; sx < S && usable; ++sx) {
          const g::Ray ray = cam.ray(b * (col + (sx + 0.5) / S), b * (row + (sy + 0.5) / S));
          const double t = (45.0 - ray.origin.x) / ray.direction.x;
          const Vec3 x = ray.at(t);
          usable = std::abs(x.y) > 25.0 && x.z < 15.0 && std::abs(x.z) < 150.0 &&
                   pro.stripe_coordinate(x).has_value();
          const Vec3 l = glm::normalize(x - pro.pose.translation);
          const Vec3 q = pro.pose.inverse().point(x);
          const double e_rel = 300.0 * 300.0 * glm::length(q) / (q.z * q.z * q.z);
          expected += 4.0 * 0.9 * std::abs(l.x) * e_rel / (S * S);
        }
      if (!usable) continue;
      const std::size_t p = static_cast<std::size_t>(row) * cam.superpixel_columns() + col;
      CHECK(lit[p] == doctest::Approx(expected).epsilon(1e-5));
      ++checked;
    }
  MESSAGE(checked << " backdrop superpixels checked");
  CHECK(checked > 100);
}
