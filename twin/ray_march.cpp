#include "twin/ray_march.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>

#include "core/errors.hpp"
#include "geometry/voxel_transmittance.hpp"
#include "twin/stripe_filter.hpp"
#include "twin/surface_optics.hpp"
#include "twin/voxel_coefficients.hpp"

namespace hcsl::twin {

using geometry::Ray;
using geometry::Vec3;

namespace {

// Per-voxel coefficients (1/mm), x fastest, and the occupancy of 8^3 blocks.
struct Medium {
  std::array<int, 3> n{0, 0, 0};
  std::vector<float> scattering, extinction;
  geometry::BlockMask mask;
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  }
};

Medium make_medium(const scene::Volume& volume, const RayMarchOptions& options) {
  Medium m;
  m.n = volume.voxels;
  VoxelCoefficients c =
      voxel_coefficients(volume, options.scattering_scale, options.extinction_per_mm);
  m.scattering = std::move(c.scattering_per_mm);
  m.extinction = std::move(c.extinction_per_mm);
  m.mask = geometry::BlockMask(m.n, [&](int i, int j, int k) {
    const std::size_t v = m.index(i, j, k);
    return m.scattering[v] != 0.0f || m.extinction[v] != 0.0f;
  });
  return m;
}

// Optical depth along a ray from t_min to t_max (empty blocks skipped).
double optical_depth(const Medium& medium, const geometry::VolumePlacement& placement,
                     const Ray& ray, double t_min, double t_max,
                     std::vector<geometry::VoxelSegment>& buffer, std::uint64_t& steps) {
  buffer.clear();
  geometry::walk_voxels(placement, &medium.mask, ray, t_min, t_max, buffer);
  steps += buffer.size();
  double tau = 0.0;
  for (const auto& s : buffer)
    tau += medium.extinction[medium.index(s.i, s.j, s.k)] * (s.t1 - s.t0);
  return tau;
}

// The cached light transmittance: per scattering voxel, exp(-tau upstream) E(sigma_t chord)
// (geometry/voxel_transmittance.hpp, shared with recon's attenuation correction).
std::vector<float> light_transmittance_grid(const Medium& medium, const geometry::Rig& rig,
                                            std::atomic<std::uint64_t>& rays,
                                            std::atomic<std::uint64_t>& steps) {
  return geometry::voxel_transmittance_grid(
      rig.volume, medium.mask, medium.extinction, geometry::towards_light(rig.projector),
      [&](std::size_t v) { return medium.scattering[v] != 0.0f; }, rays, steps);
}

// The light's transmittance along a traced path (twin/surface_optics.hpp) from x: the walls'
// factor times exp(-tau) of the medium along every piece (tau only with attenuation).
double path_transmittance(const Medium& medium, const geometry::VolumePlacement& placement,
                          const LightPath& path, bool attenuation,
                          std::vector<geometry::VoxelSegment>& buffer, std::uint64_t& steps) {
  if (!(path.factor > 0.0) || !attenuation) return path.factor;
  double tau = 0.0;
  for (int q = 0; q < path.count; ++q) {
    const auto& piece = path.pieces[static_cast<std::size_t>(q)];
    tau += optical_depth(medium, placement, piece.ray, 0.0, piece.length, buffer, steps);
  }
  return path.factor * std::exp(-tau);
}

// With surfaces: per scattering voxel, the light path's wall factor times (with attenuation)
// exp(-tau upstream) E(sigma_t chord), and where the projector sees the voxel's centre.
struct SurfaceLightGrid {
  std::vector<float> t1;
  std::vector<glm::vec3> offset;
};

SurfaceLightGrid surface_light_grid(const Medium& medium, const geometry::Rig& rig,
                                    const scene::Surfaces& surfaces, bool attenuation,
                                    std::atomic<std::uint64_t>& rays,
                                    std::atomic<std::uint64_t>& steps,
                                    std::atomic<std::uint64_t>& queries) {
  SurfaceLightGrid grid;
  grid.t1.assign(medium.scattering.size(), 0.0f);
  grid.offset.assign(medium.scattering.size(), glm::vec3(0.0f));
  const double h = rig.volume.voxel_size_mm;
  tbb::enumerable_thread_specific<std::vector<geometry::VoxelSegment>> buffers;
  tbb::parallel_for(0, medium.n[2], [&](int k) {
    auto& buffer = buffers.local();
    std::uint64_t local_steps = 0, local_rays = 0, local_queries = 0;
    for (int j = 0; j < medium.n[1]; ++j)
      for (int i = 0; i < medium.n[0]; ++i) {
        const std::size_t v = medium.index(i, j, k);
        if (medium.scattering[v] == 0.0f) continue;
        const Vec3 centre = rig.volume.to_world(Vec3(i + 0.5, j + 0.5, k + 0.5) * h);
        const LightPath path = trace_light_path(surfaces, rig.projector, centre, 0.0);
        local_queries += static_cast<std::uint64_t>(path.count);
        grid.offset[v] = glm::vec3(path.offset);
        if (!(path.factor > 0.0)) continue;
        if (!attenuation) {
          grid.t1[v] = static_cast<float>(path.factor);
          continue;
        }
        double tau = 0.0, chord = 0.0;
        for (int q = 0; q < path.count; ++q) {
          const auto& piece = path.pieces[static_cast<std::size_t>(q)];
          buffer.clear();
          geometry::walk_voxels(rig.volume, &medium.mask, piece.ray, 0.0, piece.length, buffer);
          ++local_rays;
          local_steps += buffer.size();
          for (const auto& s : buffer) {
            if (q == 0 && s.i == i && s.j == j && s.k == k) {
              chord += s.t1 - s.t0;  // the half chord from the centre to the upstream face
              continue;
            }
            tau += medium.extinction[medium.index(s.i, s.j, s.k)] * (s.t1 - s.t0);
          }
        }
        grid.t1[v] =
            static_cast<float>(path.factor * std::exp(-tau) *
                               geometry::decay_average(medium.extinction[v] * 2.0 * chord));
      }
    rays += local_rays;
    steps += local_steps;
    queries += local_queries;
  });
  return grid;
}

// What a camera ray meets among the surfaces, as a hash: the surfaces it crosses up to the
// first opaque one and, there, the light's path (how many walls it crosses, blocked or not,
// lit on the side seen). Two rays with different signatures see a surface outline, a shadow's
// edge or a wall's edge between them: the linearised stripe filter does not hold across that.
std::uint64_t surface_signature(const scene::Surfaces& surfaces,
                                const geometry::ProjectorGeometry& projector, Ray piece) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over small integers
  auto mix = [&](std::int64_t x) {
    h ^= static_cast<std::uint64_t>(x);
    h *= 1099511628211ull;
  };
  for (int event = 0; event <= kMaxSurfaceEvents; ++event) {
    const auto hit =
        surfaces.scene->intersect(piece, event == 0 ? 0.0 : kSurfaceEpsilonMm, HUGE_VAL);
    if (!hit.hit()) {
      mix(-1);
      return h;
    }
    mix(hit.mesh);
    const scene::Surface& surface = surfaces.list[static_cast<std::size_t>(hit.mesh)];
    if (surface.material.type == scene::SurfaceMaterialType::lambertian) {
      const LightPath path =
          trace_light_path(surfaces, projector, piece.at(hit.t), kSurfaceEpsilonMm);
      mix(path.count);
      mix(path.factor > 0.0);
      mix(glm::dot(hit.normal, piece.direction) * glm::dot(hit.normal, path.light_direction) > 0.0);
      return h;
    }
    const PlateCrossing c =
        cross_thin_plate(piece.at(hit.t), piece.direction, hit.normal,
                         surface.material.thickness_mm, surface.material.refractive_index);
    piece.origin = c.exit;
  }
  return h;
}

struct PixelEntries {
  std::vector<std::uint32_t> stripe;
  std::vector<double> weight;
};

}  // namespace

void check_rig(const scene::Volume& volume, const geometry::Rig& rig) {
  if (rig.volume.voxels != volume.voxels)
    throw ValueError("the rig's volume has a different voxel count from the scene's");
  rig.camera.validate();
  rig.projector.validate();
  const geometry::Box box = rig.volume.local_box_mm();
  const auto corners = rig.volume.world_corners();
  const geometry::RigidTransform camera_from_world = rig.camera.pose.inverse();
  if (rig.camera.projection == geometry::CameraProjection::pinhole) {
    if (box.contains(rig.volume.pose.inverse().point(rig.camera.pose.translation)))
      throw ValueError(
          "the camera (camera.pose.position_mm) is inside the volume: place it outside");
  } else {
    int behind = 0;
    for (const Vec3& c : corners) behind += camera_from_world.point(c).z < 0.0;
    if (behind == 8)
      throw ValueError("the camera sees none of the volume: it lies behind the camera");
    if (behind > 0)
      throw ValueError(
          "the orthographic camera's plane (camera.pose.position_mm) cuts the volume: "
          "move the camera back along its viewing direction");
  }
  const auto& p = rig.projector;
  if (p.model == geometry::StripeModel::divergent) {
    if (box.contains(rig.volume.pose.inverse().point(p.pose.translation)))
      throw ValueError(
          "the divergent projector (its pose's position_mm) is inside the volume: place it "
          "outside");
    const geometry::RigidTransform projector_from_world = p.pose.inverse();
    for (const Vec3& c : corners)
      if (!(projector_from_world.point(c).z > 0.0))
        throw ValueError(
            "part of the volume is behind the divergent projector: it must lie entirely in front");
  }
  // Some voxel must be lit: probe a 33^3 lattice of points spanning the volume.
  const int n = 33;
  bool lit = false;
  for (int a = 0; a < n && !lit; ++a)
    for (int b = 0; b < n && !lit; ++b)
      for (int c = 0; c < n && !lit; ++c) {
        const Vec3 f(a / (n - 1.0), b / (n - 1.0), c / (n - 1.0));
        lit = p.stripe_coordinate(rig.volume.to_world(box.lo + f * (box.hi - box.lo))).has_value();
      }
  if (!lit)
    throw ValueError(
        "the projector lights none of the volume: check its pose, stripe pitch and stripe count");
}

StripeBasis build_ray_march_basis(const scene::Volume& volume, const geometry::Rig& rig,
                                  const RayMarchOptions& options, RayMarchStats* stats) {
  check_rig(volume, rig);
  if (options.subpixel_samples < 1 || options.subpixel_samples > 64)
    throw ValueError("subpixel_samples must be in [1, 64]");
  const Medium medium = make_medium(volume, options);
  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  const int stripes = rig.projector.stripes;
  const int S = options.subpixel_samples;
  const double b = rig.camera.binning;
  const bool attenuation = options.attenuation;
  const bool cached = options.light == scene::LightTransmittance::cached_grid;
  const scene::Surfaces* surfaces =
      options.surfaces && !options.surfaces->empty() ? options.surfaces : nullptr;
  const bool box_filter = options.stripe_filter == scene::StripeFilter::box;
  // The part of v across the unit direction d.
  auto sideways = [](const Vec3& v, const Vec3& d) { return v - glm::dot(v, d) * d; };

  std::atomic<std::uint64_t> shadow_rays{0}, shadow_steps{0}, voxel_steps{0}, hits{0}, queries{0};
  std::vector<float> t1_grid;
  SurfaceLightGrid surface_grid;
  if (surfaces)
    surface_grid = surface_light_grid(medium, rig, *surfaces, attenuation && cached, shadow_rays,
                                      shadow_steps, queries);
  else if (attenuation && cached)
    t1_grid = light_transmittance_grid(medium, rig, shadow_rays, shadow_steps);

  // Box filter with surfaces: the signatures of the superpixels' corners; a superpixel whose
  // corners and centre disagree holds an outline or a shadow edge and gets kEdgeSamples^2 rays.
  const bool refine = box_filter && surfaces && S < kEdgeSamples;
  std::vector<std::uint64_t> corners;
  if (refine) {
    corners.resize(static_cast<std::size_t>(width + 1) * (height + 1));
    tbb::parallel_for(0, height + 1, [&](int row) {
      for (int col = 0; col <= width; ++col)
        corners[static_cast<std::size_t>(row) * (width + 1) + col] =
            surface_signature(*surfaces, rig.projector, rig.camera.ray(b * col, b * row));
    });
    queries += static_cast<std::uint64_t>(corners.size());
  }
  std::atomic<std::uint64_t> camera_rays{0};

  std::vector<PixelEntries> pixels(static_cast<std::size_t>(width) * height);
  struct Scratch {
    std::vector<geometry::VoxelSegment> segments, shadow;
    std::vector<geometry::StripePiece> pieces;
    std::vector<double> per_stripe;
    std::vector<int> touched;
    std::vector<StripeShare> shares;
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(0, height, [&](int row) {
    Scratch& s = scratch.local();
    s.per_stripe.resize(static_cast<std::size_t>(stripes), 0.0);
    std::uint64_t local_steps = 0, local_shadow_steps = 0, local_shadow_rays = 0, local_hits = 0,
                  local_queries = 0, local_rays = 0;
    int sp = S;  // this superpixel's rays per side
    auto add = [&](int stripe, double w) {
      const auto st = static_cast<std::size_t>(stripe);
      if (s.per_stripe[st] == 0.0) s.touched.push_back(stripe);
      s.per_stripe[st] += w;
    };
    // Walks the medium along one straight piece of a camera ray for t in [0, t_max], adding
    // every lit piece's scattering to the superpixel; t2 is the transmittance back to the
    // camera (updated). False when no light comes back from beyond.
    auto march = [&](const Ray& ray, double t_max, double& t2) {
      s.segments.clear();
      geometry::walk_voxels(rig.volume, &medium.mask, ray, 0.0, t_max, s.segments);
      local_steps += s.segments.size();
      for (const auto& seg : s.segments) {
        const std::size_t vox = medium.index(seg.i, seg.j, seg.k);
        const double sigma_s = medium.scattering[vox];
        const double sigma_t = attenuation ? medium.extinction[vox] : 0.0;
        const double length = seg.t1 - seg.t0;
        if (sigma_s > 0.0 && t2 > 0.0 && (!surfaces || surface_grid.t1[vox] > 0.0f || !cached)) {
          const Vec3 offset = surfaces ? Vec3(surface_grid.offset[vox]) : Vec3(0.0);
          s.pieces.clear();
          if (surfaces)
            rig.projector.segment_coverage(ray.at(seg.t0) + offset, ray.at(seg.t1) + offset,
                                           s.pieces);
          else
            rig.projector.segment_coverage(ray.at(seg.t0), ray.at(seg.t1), s.pieces);
          for (const auto& piece : s.pieces) {
            const double start = piece.t0 * length, l = (piece.t1 - piece.t0) * length;
            const Vec3 mid = ray.at(seg.t0 + start + 0.5 * l);
            double t1 = 1.0;
            if (surfaces && cached) {
              t1 = surface_grid.t1[vox];
            } else if (surfaces) {
              const LightPath path = trace_light_path(*surfaces, rig.projector, mid, 0.0);
              local_queries += static_cast<std::uint64_t>(path.count);
              local_shadow_rays += static_cast<std::uint64_t>(path.count);
              t1 = path_transmittance(medium, rig.volume, path, attenuation, s.shadow,
                                      local_shadow_steps);
            } else if (attenuation && cached) {
              t1 = t1_grid[vox];
            } else if (attenuation) {
              double max_t = 0.0;
              const Ray shadow = rig.projector.towards_source(mid, &max_t);
              t1 = std::exp(-optical_depth(medium, rig.volume, shadow, 0.0, max_t, s.shadow,
                                           local_shadow_steps));
              ++local_shadow_rays;
            }
            const double camera_side = sigma_t > 0.0 ? std::exp(-sigma_t * start) * l *
                                                           geometry::decay_average(sigma_t * l)
                                                     : l;
            const double e_rel = surfaces ? rig.projector.relative_irradiance(mid + offset)
                                          : rig.projector.relative_irradiance(mid);
            const double w = sigma_s * t2 * camera_side * t1 * e_rel / (sp * sp);
            if (!(w > 0.0)) continue;
            add(piece.stripe, w);
          }
        }
        if (sigma_t > 0.0) {
          t2 *= std::exp(-sigma_t * length);
          if (t2 < 1e-300) return false;  // no light comes back from beyond
        }
      }
      return true;
    };
    // The change of the stripe coordinate across a sub-pixel ray's square of the footprint on
    // the tangent plane of a surface hit at x (normal n): the rays through the square's side
    // midpoints (u +- side/2, v +- side/2), shifted sideways as the central ray was by the glass
    // walls it crossed (`shift`: thin plates keep a ray's direction), meet the plane at x';
    // the projector sees them at x' + offset (the central point's light path). Where a side's
    // point is unlit the derivative is taken closer in (1e-3 of the side), one-sided if need
    // be; 0 where nothing near is lit.
    auto stripe_slopes = [&](double u, double v, const Vec3& shift, const Vec3& x, const Vec3& n,
                             const Vec3& offset, double& s0, double& a, double& b_out) {
      const double side = b / sp;
      auto coordinate = [&](double du, double dv) -> std::optional<double> {
        const Ray r = rig.camera.ray(u + du, v + dv);
        const double dn = glm::dot(r.direction, n);
        if (!(std::abs(dn) > 1e-12)) return std::nullopt;
        const Vec3 origin = r.origin + shift;
        const double t = glm::dot(x - origin, n) / dn;
        if (!std::isfinite(t)) return std::nullopt;
        return rig.projector.unbounded_stripe_coordinate(origin + t * r.direction + offset);
      };
      const double centre = s0;
      double mean_shift = 0.0;
      auto slope = [&](double ex, double ey) {
        const auto plus = coordinate(0.5 * side * ex, 0.5 * side * ey);
        const auto minus = coordinate(-0.5 * side * ex, -0.5 * side * ey);
        if (plus && minus) {
          // s = s0 + a x + c x^2 along this side: plus + minus - 2 s0 = c / 2, and the
          // square's mean of c x^2 is c / 12.
          mean_shift += (*plus + *minus - 2.0 * centre) / 6.0;
          return *plus - *minus;
        }
        const double near = 1e-3 * side;
        const auto p = coordinate(near * ex, near * ey), m = coordinate(-near * ex, -near * ey);
        if (p && m) return (*p - *m) * side / (2.0 * near);
        if (p) return (*p - centre) * side / near;
        if (m) return (centre - *m) * side / near;
        return 0.0;
      };
      a = slope(1.0, 0.0);
      b_out = slope(0.0, 1.0);
      if (!std::isfinite(a) || !std::isfinite(b_out) || !std::isfinite(mean_shift)) {
        a = b_out = 0.0;
        return;
      }
      s0 = centre + mean_shift;
    };
    // An opaque Lambertian surface hit at x (unit normal n) by a camera ray of direction d;
    // (u, v) the sub-pixel ray's pixel coordinates and `shift` its sideways shift by glass.
    auto reflect = [&](const Vec3& x, const Vec3& d, const Vec3& n, double albedo, double t2,
                       double u, double v, const Vec3& shift) {
      if (!(albedo > 0.0) || !(t2 > 0.0)) return;
      const LightPath path = trace_light_path(*surfaces, rig.projector, x, kSurfaceEpsilonMm);
      local_queries += static_cast<std::uint64_t>(path.count);
      if (!(path.factor > 0.0)) return;
      const double facing_camera = glm::dot(n, d), facing_light = glm::dot(n, path.light_direction);
      if (!(facing_camera * facing_light > 0.0)) return;  // lit from the side the camera sees
      const Vec3 seen = x + path.offset;
      // box: the stripes' line continued past the pattern (a square may overlap its edge).
      const auto coordinate = box_filter ? rig.projector.unbounded_stripe_coordinate(seen)
                                         : rig.projector.stripe_coordinate(seen);
      if (!coordinate) return;
      double mean = *coordinate, a = 0.0, bb = 0.0;
      if (box_filter) {
        stripe_slopes(u, v, shift, x, n, path.offset, mean, a, bb);
        const double half = 0.5 * (std::abs(a) + std::abs(bb));
        if (!(mean + half > 0.0 && mean - half < stripes)) return;  // the square lies off it
      }
      ++local_shadow_rays;
      const double t1 =
          path_transmittance(medium, rig.volume, path, attenuation, s.shadow, local_shadow_steps);
      const double w = 4.0 * albedo * std::abs(facing_light) *
                       rig.projector.relative_irradiance(seen) * t1 * t2 / (sp * sp);
      if (!(w > 0.0)) return;
      if (!box_filter) {
        add(std::min(stripes - 1, static_cast<int>(std::floor(*coordinate))), w);
        return;
      }
      s.shares.clear();
      box_filtered_stripes(mean, a, bb, stripes, s.shares);
      for (const StripeShare& share : s.shares) add(share.stripe, w * share.weight);
    };
    for (int col = 0; col < width; ++col) {
      sp = S;
      if (refine) {
        const std::size_t c = static_cast<std::size_t>(row) * (width + 1) + col;
        const std::uint64_t centre = surface_signature(
            *surfaces, rig.projector, rig.camera.ray(b * (col + 0.5), b * (row + 0.5)));
        ++local_queries;
        if (corners[c] != centre || corners[c + 1] != centre || corners[c + width + 1] != centre ||
            corners[c + width + 2] != centre)
          sp = kEdgeSamples;
      }
      local_rays += static_cast<std::uint64_t>(sp) * sp;
      for (int sy = 0; sy < sp; ++sy)
        for (int sx = 0; sx < sp; ++sx) {
          const double u = b * (col + (sx + 0.5) / sp), v = b * (row + (sy + 0.5) / sp);
          const Ray ray = rig.camera.ray(u, v);
          if (sx == sp / 2 && sy == sp / 2 &&
              rig.volume.local_box_mm().intersect(rig.volume.to_local(ray)))
            ++local_hits;
          double t2 = 1.0;  // transmittance from the segment's entry back to the camera
          if (!surfaces) {
            march(ray, HUGE_VAL, t2);
            continue;
          }
          Ray piece = ray;
          for (int event = 0; event <= kMaxSurfaceEvents; ++event) {
            // Past the wall just left (a wall of zero thickness leaves the ray on it).
            const auto hit =
                surfaces->scene->intersect(piece, event == 0 ? 0.0 : kSurfaceEpsilonMm, HUGE_VAL);
            ++local_queries;
            if (!hit.hit()) {
              march(piece, HUGE_VAL, t2);
              break;
            }
            const scene::Surface& surface = surfaces->list[static_cast<std::size_t>(hit.mesh)];
            if (surface.material.type == scene::SurfaceMaterialType::lambertian) {
              if (march(piece, hit.t, t2) && options.surface_radiance)
                reflect(piece.at(hit.t), piece.direction, hit.normal, surface.material.albedo, t2,
                        u, v, sideways(piece.origin - ray.origin, ray.direction));
              break;
            }
            const PlateCrossing c =
                cross_thin_plate(piece.at(hit.t), piece.direction, hit.normal,
                                 surface.material.thickness_mm, surface.material.refractive_index);
            const double entry_t = std::max(0.0, glm::dot(c.entry - piece.origin, piece.direction));
            if (!march(piece, entry_t, t2)) break;
            t2 *= c.transmittance;
            if (!(t2 > 0.0) || event == kMaxSurfaceEvents) break;
            piece.origin = c.exit;
          }
        }
      PixelEntries& out = pixels[static_cast<std::size_t>(row) * width + col];
      std::sort(s.touched.begin(), s.touched.end());
      for (int st : s.touched) {
        const double w = s.per_stripe[static_cast<std::size_t>(st)];
        if (w > 0.0) {
          out.stripe.push_back(static_cast<std::uint32_t>(st));
          out.weight.push_back(w);
        }
        s.per_stripe[static_cast<std::size_t>(st)] = 0.0;
      }
      s.touched.clear();
    }
    voxel_steps += local_steps;
    shadow_steps += local_shadow_steps;
    shadow_rays += local_shadow_rays;
    hits += local_hits;
    queries += local_queries;
    camera_rays += local_rays;
  });
  if (hits.load() == 0)
    throw ValueError("the camera sees none of the volume: check camera.pose and the volume's pose");

  StripeBasis basis;
  basis.stripes = stripes;
  basis.width = width;
  basis.height = height;
  basis.row_start.resize(basis.pixels() + 1);
  std::size_t total = 0;
  for (std::size_t p = 0; p < pixels.size(); ++p) {
    basis.row_start[p] = static_cast<std::uint32_t>(total);
    total += pixels[p].stripe.size();
    if (total > UINT32_MAX) throw ValueError("stripe basis too large (more than 2^32 entries)");
  }
  basis.row_start[pixels.size()] = static_cast<std::uint32_t>(total);
  basis.stripe.reserve(total);
  basis.weight.reserve(total);
  for (auto& p : pixels) {
    basis.stripe.insert(basis.stripe.end(), p.stripe.begin(), p.stripe.end());
    basis.weight.insert(basis.weight.end(), p.weight.begin(), p.weight.end());
    p = PixelEntries();
  }
  if (stats) {
    stats->camera_rays = camera_rays;
    stats->voxel_steps = voxel_steps;
    stats->shadow_rays = shadow_rays;
    stats->shadow_steps = shadow_steps;
    stats->surface_queries = queries;
  }
  return basis;
}

}  // namespace hcsl::twin
