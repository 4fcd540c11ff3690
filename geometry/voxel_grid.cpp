#include "geometry/voxel_grid.hpp"

#include <openvdb/math/DDA.h>
#include <openvdb/math/Ray.h>

#include <algorithm>
#include <cmath>

namespace hcsl::geometry {

Box VolumePlacement::local_box_mm() const {
  return Box{Vec3(0.0), Vec3(voxels[0], voxels[1], voxels[2]) * voxel_size_mm};
}

Ray VolumePlacement::to_local(const Ray& world) const {
  const RigidTransform inv = pose.inverse();
  return Ray{inv.point(world.origin), inv.vector(world.direction)};
}

std::array<Vec3, 8> VolumePlacement::world_corners() const {
  std::array<Vec3, 8> c;
  const Vec3 hi = local_box_mm().hi;
  for (int n = 0; n < 8; ++n)
    c[static_cast<std::size_t>(n)] =
        to_world(Vec3(n & 1 ? hi.x : 0.0, n & 2 ? hi.y : 0.0, n & 4 ? hi.z : 0.0));
  return c;
}

namespace {

using VdbRay = openvdb::math::Ray<double>;

// Voxel index space: p_index = p_local / h; with the direction scaled the same way, t stays
// the world distance.
VdbRay index_ray(const Ray& local, double h, double t0, double t1) {
  const openvdb::Vec3d eye(local.origin.x / h, local.origin.y / h, local.origin.z / h);
  const openvdb::Vec3d dir(local.direction.x / h, local.direction.y / h, local.direction.z / h);
  return VdbRay(eye, dir, t0, t1);
}

// Voxels in [lo, hi) only: at a block's entry the rounded entry point may fall in the previous
// block, whose voxels that block's own walk has already covered up to this time.
void walk_fine(const VdbRay& ray, double t0, double t1, const std::array<int, 3>& lo,
               const std::array<int, 3>& hi, std::vector<VoxelSegment>& out) {
  openvdb::math::DDA<VdbRay, 0> dda(ray, t0, t1);
  do {
    const double a = dda.time(), b = std::min(dda.next(), t1);
    const openvdb::Coord& c = dda.voxel();
    if (b > a && c[0] >= lo[0] && c[1] >= lo[1] && c[2] >= lo[2] && c[0] < hi[0] && c[1] < hi[1] &&
        c[2] < hi[2])
      out.push_back({c[0], c[1], c[2], a, b});
  } while (dda.step());
}

}  // namespace

void walk_voxels(const VolumePlacement& volume, const BlockMask* mask, const Ray& world_ray,
                 double t_min, double t_max, std::vector<VoxelSegment>& out) {
  const Ray local = volume.to_local(world_ray);
  auto hit = volume.local_box_mm().intersect(local, t_min);
  if (!hit) return;
  const double t0 = hit->first, t1 = std::min(hit->second, t_max);
  if (!(t1 > t0)) return;
  const VdbRay ray = index_ray(local, volume.voxel_size_mm, t0, t1);
  if (!mask || mask->empty()) {
    walk_fine(ray, t0, t1, {0, 0, 0}, volume.voxels, out);
    return;
  }
  const std::array<int, 3> blocks{(volume.voxels[0] + BlockMask::kSize - 1) / BlockMask::kSize,
                                  (volume.voxels[1] + BlockMask::kSize - 1) / BlockMask::kSize,
                                  (volume.voxels[2] + BlockMask::kSize - 1) / BlockMask::kSize};
  openvdb::math::DDA<VdbRay, BlockMask::kLog2> coarse(ray, t0, t1);
  do {
    const double a = coarse.time(), b = std::min(coarse.next(), t1);
    const openvdb::Coord& c = coarse.voxel();  // the block's first voxel
    const int bi = c[0] >> BlockMask::kLog2, bj = c[1] >> BlockMask::kLog2,
              bk = c[2] >> BlockMask::kLog2;
    if (b > a && c[0] >= 0 && c[1] >= 0 && c[2] >= 0 && bi < blocks[0] && bj < blocks[1] &&
        bk < blocks[2] && mask->occupied_block(bi, bj, bk)) {
      const std::array<int, 3> lo{c[0], c[1], c[2]};
      const std::array<int, 3> hi{std::min(c[0] + BlockMask::kSize, volume.voxels[0]),
                                  std::min(c[1] + BlockMask::kSize, volume.voxels[1]),
                                  std::min(c[2] + BlockMask::kSize, volume.voxels[2])};
      walk_fine(ray, a, b, lo, hi, out);
    }
  } while (coarse.step());
}

}  // namespace hcsl::geometry
