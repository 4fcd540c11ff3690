#include "recon/pixel_footprint.hpp"

#include <algorithm>
#include <cmath>

namespace hcsl::recon::footprint {

using geometry::Ray;

namespace {

std::uint32_t voxel_index(const std::array<int, 3>& n, int i, int j, int k) {
  return static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(i) +
      static_cast<std::uint64_t>(n[0]) *
          (static_cast<std::uint64_t>(j) + static_cast<std::uint64_t>(n[1]) * k));
}

// The ray through continuous superpixel sample (sx, sy) of S x S in superpixel (col, row).
Ray sample_ray(const geometry::Rig& rig, int col, int row, int sx, int sy, int S) {
  const double b = rig.camera.binning;
  return rig.camera.ray(b * (col + (sx + 0.5) / S), b * (row + (sy + 0.5) / S));
}

// Cuts `whole` at the planes normal . x = (i + 1) step for i in [first, last) into the parts
// [i step, (i + 1) step] and calls f(i, part) for each non-empty one.
template <typename F>
void slice(const geometry::ConvexPolyhedron& whole, const Vec3& normal, double step, int first,
           int last, double tolerance, geometry::ConvexPolyhedron& part,
           geometry::ConvexPolyhedron& rest, geometry::ConvexPolyhedron& tmp, Scratch& s, F&& f) {
  if (first == last) {
    f(first, whole);
    return;
  }
  const geometry::ConvexPolyhedron* current = &whole;
  for (int i = first; i < last; ++i) {
    geometry::split(*current, {normal, (i + 1) * step}, tolerance, &part, &tmp, s.distances, s.cap);
    std::swap(rest, tmp);
    if (!part.empty()) f(i, part);
    current = &rest;
    if (rest.empty()) return;
  }
  f(last, rest);
}

}  // namespace

// The pieces of superpixel (col, row): S x S rays walked through the grid, cut at stripe edges,
// then stably sorted by (stripe, voxel) (equal keys stay in ray order). Returns how many of the
// rays hit the volume's box; adds the voxel segments visited to `segments`.
std::uint64_t pixel_pieces(const geometry::Rig& rig, int col, int row, int S, Scratch& s,
                           std::uint64_t& segments) {
  const auto n = rig.volume.voxels;
  const double inv_h = 1.0 / rig.volume.voxel_size_mm;
  const double per_ray = 1.0 / (static_cast<double>(S) * S);
  const geometry::Box box = rig.volume.local_box_mm();
  std::uint64_t hits = 0;
  s.entries.clear();
  for (int sy = 0; sy < S; ++sy)
    for (int sx = 0; sx < S; ++sx) {
      const Ray ray = sample_ray(rig, col, row, sx, sy, S);
      if (box.intersect(rig.volume.to_local(ray))) ++hits;
      s.segments.clear();
      geometry::walk_voxels(rig.volume, nullptr, ray, 0.0, HUGE_VAL, s.segments);
      segments += s.segments.size();
      for (const auto& seg : s.segments) {
        const double length = seg.t1 - seg.t0;
        s.pieces.clear();
        rig.projector.segment_coverage(ray.at(seg.t0), ray.at(seg.t1), s.pieces);
        const std::uint32_t v = voxel_index(n, seg.i, seg.j, seg.k);
        for (const auto& piece : s.pieces) {
          const double l = (piece.t1 - piece.t0) * length;
          const Vec3 mid = ray.at(seg.t0 + 0.5 * (piece.t0 + piece.t1) * length);
          const double w = l * inv_h * rig.projector.relative_irradiance(mid) * per_ray;
          if (w > 0.0) s.entries.push_back({static_cast<std::uint32_t>(piece.stripe), v, w});
        }
      }
    }
  // Merge equal (stripe, voxel) keys: stable, so the sums run in ray order.
  std::stable_sort(s.entries.begin(), s.entries.end(), [](const Piece& a, const Piece& b) {
    return a.stripe != b.stripe ? a.stripe < b.stripe : a.voxel < b.voxel;
  });
  return hits;
}

FrustumContext::FrustumContext(const geometry::Rig& r) : rig(&r) {
  const auto& vol = r.volume;
  h = vol.voxel_size_mm;
  n = vol.voxels;
  tolerance = 1e-9 * h;
  box = geometry::ConvexPolyhedron::box(vol.local_box_mm());
  const geometry::RigidTransform to_local = vol.pose.inverse();
  pinhole = r.camera.projection == geometry::CameraProjection::pinhole;
  camera_origin = to_local.point(r.camera.pose.translation);
  camera_axis = to_local.vector(r.camera.pose.vector(Vec3(0.0, 0.0, 1.0)));
  const auto& pr = r.projector;
  stripes = pr.stripes;
  divergent = pr.model == geometry::StripeModel::divergent;
  throw_mm = pr.throw_distance_mm;
  source = to_local.point(pr.pose.translation);
  // coeff . p (p projector frame) as an affine function of the local x:
  // p = Rp^T (Rv x + tv - tp).
  auto affine = [&](const Vec3& coeff) {
    const Vec3 world = pr.pose.rotation * coeff;
    return Affine{glm::transpose(vol.pose.rotation) * world,
                  glm::dot(world, vol.pose.translation - pr.pose.translation)};
  };
  const double c = std::cos(2.0 * pr.dove_angle_deg * M_PI / 180.0);
  const double sn = std::sin(2.0 * pr.dove_angle_deg * M_PI / 180.0);
  const double scale = divergent ? pr.throw_distance_mm : 1.0;
  num = affine(Vec3(c, sn, 0.0) * (scale / pr.stripe_pitch_mm));
  along = affine(Vec3(sn, -c, 0.0) * scale);
  den = divergent ? affine(Vec3(0.0, 0.0, 1.0)) : Affine{Vec3(0.0), 1.0};
}

// The pieces of superpixel (col, row) under the frustum model, sorted by (stripe, voxel).
// Returns 1 when its frustum meets the volume; adds the pieces to `count`.
std::uint64_t frustum_pixel_pieces(const FrustumContext& ctx, int col, int row, Scratch& s,
                                   std::uint64_t& count) {
  const geometry::Rig& rig = *ctx.rig;
  const double b = rig.camera.binning;
  const geometry::RigidTransform to_local = rig.volume.pose.inverse();
  s.entries.clear();
  // The four corner rays, in cyclic order, in the volume frame.
  const double us[4] = {b * col, b * (col + 1), b * (col + 1), b * col};
  const double vs[4] = {b * row, b * row, b * (row + 1), b * (row + 1)};
  Vec3 origin[4], dir[4];
  for (int c = 0; c < 4; ++c) {
    const Ray r = rig.camera.ray(us[c], vs[c]);
    origin[c] = to_local.point(r.origin);
    dir[c] = to_local.vector(r.direction);
  }
  geometry::Plane planes[6];
  int plane_count = 0;
  double area = 0.0;
  const Vec3 axis = ctx.camera_axis;
  if (ctx.pinhole) {
    const Vec3 centre = dir[0] + dir[1] + dir[2] + dir[3];
    for (int c = 0; c < 4; ++c) {
      Vec3 nrm = glm::cross(dir[c], dir[(c + 1) % 4]);
      if (glm::dot(nrm, centre) > 0.0) nrm = -nrm;
      planes[plane_count++] = {nrm, glm::dot(nrm, ctx.camera_origin)};
    }
    planes[plane_count++] = {-axis, -glm::dot(axis, ctx.camera_origin)};  // in front
    // The footprint's area in normalised image coordinates (d / (d . axis), in the plane
    // at unit depth): half the cross product of the diagonals.
    Vec3 q[4];
    for (int c = 0; c < 4; ++c) q[c] = dir[c] / glm::dot(dir[c], axis);
    area = 0.5 * glm::length(glm::cross(q[2] - q[0], q[3] - q[1]));
  } else {
    const Vec3 centre = 0.25 * (origin[0] + origin[1] + origin[2] + origin[3]);
    for (int c = 0; c < 4; ++c) {
      Vec3 nrm = glm::cross(origin[(c + 1) % 4] - origin[c], axis);
      if (glm::dot(nrm, centre - origin[c]) > 0.0) nrm = -nrm;
      planes[plane_count++] = {nrm, glm::dot(nrm, origin[c])};
    }
    planes[plane_count++] = {-axis, -glm::dot(axis, origin[0])};  // in front of the camera
    area = 0.5 * glm::length(glm::cross(origin[2] - origin[0], origin[3] - origin[1]));
  }
  if (!(area > 0.0)) return 0;
  const double tol = ctx.tolerance;
  geometry::ConvexPolyhedron* cur = &s.footprint;
  *cur = ctx.box;
  auto clip = [&](const geometry::Plane& p) {
    geometry::split(*cur, p, tol, &s.tmp, nullptr, s.distances, s.cap);
    std::swap(*cur, s.tmp);
  };
  for (int k = 0; k < plane_count && !cur->empty(); ++k) clip(planes[k]);
  if (cur->empty()) return 0;
  const std::uint64_t hit = 1;
  // Only what the projector lights: in front of a divergent source, within the stripe length,
  // stripe coordinates in [0, N).
  const auto& pr = rig.projector;
  if (ctx.divergent) clip({-ctx.den.f, ctx.den.f0 - tol});
  if (pr.stripe_length_mm && !cur->empty()) {
    const double half = 0.5 * *pr.stripe_length_mm;
    clip({ctx.along.f - half * ctx.den.f, -(ctx.along.f0 - half * ctx.den.f0)});
    if (!cur->empty()) clip({-ctx.along.f - half * ctx.den.f, ctx.along.f0 + half * ctx.den.f0});
  }
  if (!cur->empty()) {
    const geometry::Plane low = ctx.stripe_plane(0.0);
    clip({-low.normal, -low.offset});
  }
  if (!cur->empty()) clip(ctx.stripe_plane(static_cast<double>(ctx.stripes)));
  if (cur->empty()) return hit;

  const double h = ctx.h;
  const double inv_norm = 1.0 / (area * h);
  auto index_range = [&](const geometry::ConvexPolyhedron& p, int axis_index, int& first,
                         int& last) {
    Vec3 e(0.0);
    e[axis_index] = 1.0;
    const auto r = p.range(e);
    first = std::clamp(static_cast<int>(std::floor(r.first / h)), 0, ctx.n[axis_index] - 1);
    last = std::clamp(static_cast<int>(std::floor(r.second / h)), 0, ctx.n[axis_index] - 1);
  };
  auto emit = [&](int stripe, std::uint32_t voxel, const geometry::ConvexPolyhedron& p) {
    Vec3 c;
    const double volume = p.moments(c);
    ++count;
    const double w = volume * ctx.density(c) * inv_norm;
    if (w > 0.0) s.entries.push_back({static_cast<std::uint32_t>(stripe), voxel, w});
  };
  int i0, i1;
  index_range(*cur, 0, i0, i1);
  slice(*cur, Vec3(1, 0, 0), h, i0, i1, tol, s.slab, s.rest_x, s.tmp, s,
        [&](int i, const geometry::ConvexPolyhedron& slab) {
          int j0, j1;
          index_range(slab, 1, j0, j1);
          // Each level has its own buffers: `slab` may be s.slab or s.rest_x.
          slice(slab, Vec3(0, 1, 0), h, j0, j1, tol, s.column, s.rest_y, s.tmp_y, s,
                [&](int j, const geometry::ConvexPolyhedron& column) {
                  int k0, k1;
                  index_range(column, 2, k0, k1);
                  slice(column, Vec3(0, 0, 1), h, k0, k1, tol, s.cell, s.rest_z, s.tmp_z, s,
                        [&](int k, const geometry::ConvexPolyhedron& cell) {
                          const std::uint32_t v = voxel_index(ctx.n, i, j, k);
                          double lo = HUGE_VAL, hi = -HUGE_VAL;
                          for (const Vec3& x : cell.face_vertices()) {
                            const double u = ctx.stripe_at(x);
                            lo = std::min(lo, u);
                            hi = std::max(hi, u);
                          }
                          const int s0 =
                              std::clamp(static_cast<int>(std::floor(lo)), 0, ctx.stripes - 1);
                          const int s1 =
                              std::clamp(static_cast<int>(std::floor(hi)), 0, ctx.stripes - 1);
                          if (s0 == s1) {
                            emit(s0, v, cell);
                            return;
                          }
                          const geometry::ConvexPolyhedron* rest = &cell;
                          for (int st = s0; st < s1; ++st) {
                            geometry::split(*rest, ctx.stripe_plane(st + 1.0), tol, &s.piece,
                                            &s.tmp, s.distances, s.cap);
                            std::swap(s.rest_s, s.tmp);
                            if (!s.piece.empty()) emit(st, v, s.piece);
                            rest = &s.rest_s;
                            if (rest->empty()) return;
                          }
                          emit(s1, v, *rest);
                        });
                });
        });
  std::sort(s.entries.begin(), s.entries.end(), [](const Piece& x, const Piece& y) {
    return x.stripe != y.stripe ? x.stripe < y.stripe : x.voxel < y.voxel;
  });
  return hit;
}

// The pieces of superpixel (col, row) under the chosen model.
std::uint64_t model_pixel_pieces(const geometry::Rig& rig, const FrustumContext* frustum, int col,
                                 int row, int S, Scratch& s, std::uint64_t& segments) {
  return frustum ? frustum_pixel_pieces(*frustum, col, row, s, segments)
                 : pixel_pieces(rig, col, row, S, s, segments);
}

}  // namespace hcsl::recon::footprint
