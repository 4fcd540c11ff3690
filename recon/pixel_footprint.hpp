// The footprint of one camera superpixel in the volume (the build step of
// recon/light_transport.hpp, whose header gives the equations): the (stripe, voxel, weight) pieces
// through which the superpixel's rays cross the lit voxels, under either footprint model.
//   point samples: S x S rays walked through the grid and cut at stripe edges, weight
//                  (1 / S^2) (l' / h) E_rel(mid);
//   frustum:       the superpixel's frustum clipped to the volume and split at every voxel and
//                  stripe boundary, weight V_P E_rel t / (A_n z^3 h) per convex piece (pinhole).
// Weights are dimensionless (path length in voxel sizes, footprint-averaged); stripe and voxel
// are indices (voxel = i + nx (j + ny k)). Pieces come sorted by (stripe, voxel), equal keys
// unmerged (the caller sums them in this order).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "geometry/convex_polyhedron.hpp"
#include "geometry/rig.hpp"
#include "geometry/voxel_grid.hpp"

namespace hcsl::recon::footprint {

using geometry::Vec3;

// One lit crossing: stripe index, voxel index, weight (above).
struct Piece {
  std::uint32_t stripe, voxel;
  double weight;
};

// Per-thread buffers reused from superpixel to superpixel (no allocation per superpixel).
struct Scratch {
  std::vector<geometry::VoxelSegment> segments;
  std::vector<geometry::StripePiece> pieces;
  std::vector<Piece> entries;
  // Frustum model: the polyhedra of each level (footprint, x slab, y column, voxel, stripe).
  geometry::ConvexPolyhedron footprint, rest_x, slab, rest_y, column, rest_z, cell, rest_s, piece,
      tmp, tmp_y, tmp_z;
  std::vector<double> distances;
  std::vector<geometry::Vec3> cap;
};

// The pieces of superpixel (col, row): S x S rays walked through the grid, cut at stripe edges,
// then stably sorted by (stripe, voxel) (equal keys stay in ray order). Returns how many of the
// rays hit the volume's box; adds the voxel segments visited to `segments`.
std::uint64_t pixel_pieces(const geometry::Rig& rig, int col, int row, int S, Scratch& s,
                           std::uint64_t& segments);

// An affine function f . x + f0 of the volume frame's x (mm).
struct Affine {
  Vec3 f{0.0};
  double f0 = 0.0;
  double at(const Vec3& x) const { return glm::dot(f, x) + f0; }
};

// The rig seen from the volume frame, for the frustum model: camera, stripe coordinate
// s(x) = num(x) / den(x) + N / 2 (den = 1 collimated, the projector-frame depth divergent),
// the along-stripe coordinate (the same denominator) and the divergent source position.
struct FrustumContext {
  const geometry::Rig* rig = nullptr;
  double h = 1.0, tolerance = 1e-9;
  std::array<int, 3> n{0, 0, 0};
  geometry::ConvexPolyhedron box;
  bool pinhole = true;
  Vec3 camera_origin{0.0}, camera_axis{0.0};  // local frame
  Affine num, den, along;
  bool divergent = false;
  Vec3 source{0.0};  // local frame
  double throw_mm = 0.0;
  int stripes = 0;

  explicit FrustumContext(const geometry::Rig& r);
  // The plane s(x) = k, below: s <= k (den > 0).
  geometry::Plane stripe_plane(double k) const {
    const double a = k - 0.5 * stripes;
    return {num.f - a * den.f, -(num.f0 - a * den.f0)};
  }
  double stripe_at(const Vec3& x) const { return num.at(x) / den.at(x) + 0.5 * stripes; }
  // E_rel t / z^3 (pinhole) or E_rel (orthographic) at a local point.
  double density(const Vec3& x) const {
    double e = 1.0;
    if (divergent) {
      const double z = den.at(x);
      e = z > 0.0 ? throw_mm * throw_mm * glm::length(x - source) / (z * z * z) : 0.0;
    }
    if (!pinhole) return e;
    const Vec3 d = x - camera_origin;
    const double z = glm::dot(d, camera_axis);
    return z > 0.0 ? e * glm::length(d) / (z * z * z) : 0.0;
  }
};

// The pieces of superpixel (col, row) under the frustum model, sorted by (stripe, voxel).
// Returns 1 when its frustum meets the volume; adds the pieces to `count`.
std::uint64_t frustum_pixel_pieces(const FrustumContext& ctx, int col, int row, Scratch& s,
                                   std::uint64_t& count);

// The pieces of superpixel (col, row) under the chosen model: the frustum one when `frustum`
// is given, else S x S point samples.
std::uint64_t model_pixel_pieces(const geometry::Rig& rig, const FrustumContext* frustum, int col,
                                 int row, int S, Scratch& s, std::uint64_t& segments);

}  // namespace hcsl::recon::footprint
