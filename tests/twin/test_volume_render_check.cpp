// An independent check of the ray-march integrator: OpenVDB's own reference volume renderer
// (tools::VolumeRender in openvdb/tools/RayTracer.h: fixed-step marching of the primary ray,
// a fixed-step shadow ray to a directional light at every sample, trilinear sampling) renders
// the same fog volume under the same collimated light with every stripe lit. Single
// scattering with an isotropic phase function in both: hcsl's radiance in scattering depth
// units, VolumeRender's luminance with unit light colour and the coefficients per voxel length,
// are the same quantity (int sigma_s T1 T2 dt).
#include <doctest/doctest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/RayTracer.h>

#include <cmath>

#include "twin/ray_march.hpp"

using namespace hcsl;
namespace g = hcsl::geometry;
using g::Vec3;

TEST_CASE(
    "ray march: agrees with OpenVDB's VolumeRender on a fog volume under a directional light") {
  openvdb::initialize();
  const int n = 32;
  const double h = 0.5, sigma_s = 0.1, sigma_a = 0.05;  // 1/mm
  scene::Volume v;
  v.voxels = {n, n, n};
  v.voxel_size_mm = h;
  scene::MaterialGrid m;
  m.material = {"fog", sigma_s, sigma_a};
  m.density = scene::DenseGrid(v.voxels, 0.0f);
  // A homogeneous block of 20^3 voxels (optical depth 1.5 across).
  auto grid = openvdb::FloatGrid::create(0.0f);
  // hcsl's voxel (i, j, k) covers [i h, (i+1) h]: its centre is OpenVDB's index point (i, j, k)
  // under a transform of voxel size h translated by h / 2.
  auto transform = openvdb::math::Transform::createLinearTransform(h);
  transform->postTranslate(openvdb::Vec3d(0.5 * h));
  grid->setTransform(transform);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  auto accessor = grid->getAccessor();
  for (int k = 6; k < 26; ++k)
    for (int j = 6; j < 26; ++j)
      for (int i = 6; i < 26; ++i) {
        m.density.at(i, j, k) = 1.0f;
        accessor.setValue(openvdb::Coord(i, j, k), 1.0f);
      }
  v.materials.push_back(std::move(m));

  // Light travelling along L (mostly +z), the camera looking along -z from above.
  const Vec3 L = glm::normalize(Vec3(0.3, -0.2, 1.0));
  const Vec3 centre(0.5 * n * h);
  g::Rig rig = g::aligned_rig(v.voxels, h, 1, 1, 1e-3);
  rig.projector.stripe_pitch_mm = 1e3;  // one stripe lighting everything
  rig.projector.pose = g::look_at(centre - 100.0 * L, centre, Vec3(1, 0, 0));
  rig.camera.width_px = n;
  rig.camera.height_px = n;
  rig.camera.pixel_pitch_at_object_um = 1e3 * h;
  // OpenVDB's camera frame: x right, y up, looking along -z; hcsl's: x right, y down, z forward.
  rig.camera.pose.rotation = g::Mat3(Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0, 0, -1));
  rig.camera.pose.translation = Vec3(centre.x, centre.y, 100.0);
  twin::RayMarchOptions o;
  o.subpixel_samples = 1;
  const twin::StripeBasis basis = twin::build_ray_march_basis(v, rig, o);

  openvdb::tools::Film film(n, n);
  openvdb::tools::OrthographicCamera camera(film, openvdb::Vec3R(0.0),
                                            openvdb::Vec3R(centre.x, centre.y, 100.0), n * h);
  openvdb::tools::VolumeRayIntersector<openvdb::FloatGrid> intersector(*grid);
  openvdb::tools::VolumeRender<openvdb::tools::VolumeRayIntersector<openvdb::FloatGrid>> renderer(
      intersector, camera);
  renderer.setLightDir(-L.x, -L.y, -L.z);  // towards the light
  renderer.setLightColor(1.0, 1.0, 1.0);
  const double step = 0.05;  // voxels
  renderer.setPrimaryStep(step);
  renderer.setShadowStep(step);
  renderer.setScattering(sigma_s * h, sigma_s * h, sigma_s * h);  // per voxel length
  renderer.setAbsorption(sigma_a * h, sigma_a * h, sigma_a * h);
  renderer.setLightGain(0.0);
  renderer.setCutOff(1e-12);
  renderer.render(true);

  // Pixels whose rays cross the block through its top and bottom faces only (away from the
  // trilinear ramp of its sides).
  double worst = 0.0, mean = 0.0;
  int count = 0;
  for (int r = 9; r < 23; ++r)
    for (int c = 9; c < 23; ++c) {
      const std::size_t p = static_cast<std::size_t>(r) * n + c;
      double ours = 0.0;
      for (std::uint32_t e = basis.row_start[p]; e < basis.row_start[p + 1]; ++e)
        ours += basis.weight[e];
      const double theirs = film.pixel(static_cast<size_t>(c), static_cast<size_t>(r)).r;
      const double rel = std::abs(ours - theirs) / theirs;
      worst = std::max(worst, rel);
      mean += rel;
      ++count;
    }
  mean /= count;
  MESSAGE("hcsl vs OpenVDB VolumeRender (step 0.05 voxel): mean relative difference "
          << mean << ", max " << worst);
  // VolumeRender's left Riemann sums along both rays and its trilinear sampling of the block's
  // faces differ from the exact piecewise-constant integral by O(step) and O(1 voxel) at the
  // faces: measured 0.21 % mean, 0.89 % max (docs/ray-march.md).
  CHECK(mean < 0.005);
  CHECK(worst < 0.02);
}
