// A voxel grid placed in the world, and the walk of a ray through its voxels.
//
// Volume frame: mm, voxel (i, j, k) covers [i h, (i+1) h] x [j h, (j+1) h] x [k h, (k+1) h]
// (h = voxel size), the grid spans [0, n h] on each axis; the pose maps it to the world
// (world <- volume). The aligned geometry of capture v1 is the identity pose.
//
// The walk is Amanatides & Woo's 3-D DDA (OpenVDB's math::DDA) in voxel index space, on two
// levels: blocks of 8^3 voxels first, and only inside blocks marked occupied voxel by voxel
// (hierarchical DDA: empty space costs one step per block). Segments are exact: t is the world
// distance in mm along the ray at which it enters and leaves each voxel.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "geometry/pose.hpp"

namespace hcsl::geometry {

struct VolumePlacement {
  std::array<int, 3> voxels{0, 0, 0};
  double voxel_size_mm = 1.0;
  RigidTransform pose;  // world <- volume frame (mm)

  Box local_box_mm() const;
  // Ray in the volume frame; t keeps its meaning (world mm).
  Ray to_local(const Ray& world) const;
  Vec3 to_world(const Vec3& local_mm) const { return pose.point(local_mm); }
  // The 8 corners of the grid in the world.
  std::array<Vec3, 8> world_corners() const;
};

// Which 8^3 blocks hold any non-zero voxel.
class BlockMask {
 public:
  static constexpr int kLog2 = 3;
  static constexpr int kSize = 1 << kLog2;
  BlockMask() = default;
  // `occupied(i, j, k)` is called once per voxel.
  template <typename Occupied>
  BlockMask(const std::array<int, 3>& voxels, Occupied&& occupied);
  bool occupied_block(int bi, int bj, int bk) const {
    return m_bits[static_cast<std::size_t>(bi) +
                  static_cast<std::size_t>(m_blocks[0]) *
                      (static_cast<std::size_t>(bj) +
                       static_cast<std::size_t>(m_blocks[1]) * bk)] != 0;
  }
  bool empty() const { return m_bits.empty(); }

 private:
  std::array<int, 3> m_blocks{0, 0, 0};
  std::vector<std::uint8_t> m_bits;
};

struct VoxelSegment {
  int i, j, k;
  double t0, t1;  // world mm along the ray, t1 > t0
};

// Appends, in order along the ray, the voxels the ray crosses for t in [t_min, t_max] (world
// mm). With a mask, voxels of empty blocks are skipped (they would contribute nothing).
void walk_voxels(const VolumePlacement& volume, const BlockMask* mask, const Ray& world_ray,
                 double t_min, double t_max, std::vector<VoxelSegment>& out);

template <typename Occupied>
BlockMask::BlockMask(const std::array<int, 3>& voxels, Occupied&& occupied) {
  for (int a = 0; a < 3; ++a) m_blocks[a] = (voxels[a] + kSize - 1) / kSize;
  m_bits.assign(static_cast<std::size_t>(m_blocks[0]) * m_blocks[1] * m_blocks[2], 0);
  for (int k = 0; k < voxels[2]; ++k)
    for (int j = 0; j < voxels[1]; ++j)
      for (int i = 0; i < voxels[0]; ++i)
        if (occupied(i, j, k))
          m_bits[static_cast<std::size_t>(i >> kLog2) +
                 static_cast<std::size_t>(m_blocks[0]) *
                     (static_cast<std::size_t>(j >> kLog2) +
                      static_cast<std::size_t>(m_blocks[1]) * (k >> kLog2))] = 1;
}

}  // namespace hcsl::geometry
