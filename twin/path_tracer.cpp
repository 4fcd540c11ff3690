#include "twin/path_tracer.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/errors.hpp"
#include "core/random.hpp"
#include "geometry/voxel_grid.hpp"
#include "twin/ray_march.hpp"
#include "twin/surface_optics.hpp"
#include "twin/voxel_coefficients.hpp"

namespace hcsl::twin {

using geometry::Ray;
using geometry::Vec3;

const char* to_string(ShadowTransmittance t) {
  return t == ShadowTransmittance::voxel_walk ? "voxel-walk" : "ratio-tracking";
}

ShadowTransmittance shadow_transmittance_from_string(const std::string& text) {
  if (text == "voxel-walk") return ShadowTransmittance::voxel_walk;
  if (text == "ratio-tracking") return ShadowTransmittance::ratio_tracking;
  throw ValueError("unknown shadow transmittance \"" + text +
                   "\" (expected \"voxel-walk\" or \"ratio-tracking\")");
}

const char* to_string(FreeFlight f) {
  return f == FreeFlight::delta_tracking ? "delta-tracking" : "forced-collision";
}

FreeFlight free_flight_from_string(const std::string& text) {
  if (text == "delta-tracking") return FreeFlight::delta_tracking;
  if (text == "forced-collision") return FreeFlight::forced_collision;
  throw ValueError("unknown free-flight sampling \"" + text +
                   "\" (expected \"delta-tracking\" or \"forced-collision\")");
}

const char* to_string(PhaseFunction p) {
  return p == PhaseFunction::isotropic ? "isotropic" : "henyey-greenstein";
}

PhaseFunction phase_function_from_string(const std::string& text) {
  if (text == "isotropic") return PhaseFunction::isotropic;
  if (text == "henyey-greenstein") return PhaseFunction::henyey_greenstein;
  throw ValueError("unknown phase function \"" + text +
                   "\" (expected \"isotropic\" or \"henyey-greenstein\")");
}

double phase_density(PhaseFunction phase, double g, double cos_theta) {
  constexpr double kInv4Pi = 0.25 / std::numbers::pi;
  if (phase == PhaseFunction::isotropic || g == 0.0) return kInv4Pi;
  const double denom = 1.0 + g * g - 2.0 * g * cos_theta;
  return kInv4Pi * (1.0 - g * g) / (denom * std::sqrt(denom));
}

namespace {

// The unit vector with components (x, y, z) in an orthonormal frame whose third axis is the
// unit vector n (Duff et al. 2017, branchless ONB).
Vec3 in_frame(const Vec3& n, double x, double y, double z) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  const Vec3 t1(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
  const Vec3 t2(b, sign + n.y * n.y * a, -n.y);
  return glm::normalize(x * t1 + y * t2 + z * n);
}

}  // namespace

Vec3 sample_phase(PhaseFunction phase, double g, const Vec3& forward, double u1, double u2) {
  double c;
  if (phase == PhaseFunction::isotropic || std::abs(g) < 1e-6) {
    c = 1.0 - 2.0 * u1;
  } else {
    const double q = (1.0 - g * g) / (1.0 - g + 2.0 * g * u1);
    c = (1.0 + g * g - q * q) / (2.0 * g);
  }
  c = std::clamp(c, -1.0, 1.0);
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = 2.0 * std::numbers::pi * u2;
  return in_frame(forward, s * std::cos(phi), s * std::sin(phi), c);
}

Vec3 sample_cosine_hemisphere(const Vec3& up, double u1, double u2) {
  const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
  const double c = std::sqrt(std::max(0.0, 1.0 - u1));
  return in_frame(up, r * std::cos(phi), r * std::sin(phi), c);
}

void validate(const PathTracerOptions& o, const scene::Volume& volume) {
  if (o.samples_per_superpixel < 1)
    throw ValueError("path tracer: samples_per_superpixel must be at least 1, got " +
                     std::to_string(o.samples_per_superpixel));
  if (o.max_scattering_order && *o.max_scattering_order < 1)
    throw ValueError(
        "path tracer: max_scattering_order must be at least 1 (1 = single "
        "scattering), got " +
        std::to_string(*o.max_scattering_order));
  if (!(std::abs(o.anisotropy_g) < 1.0))
    throw ValueError("path tracer: anisotropy_g must be in (-1, 1)");
  if (!(o.roulette_threshold > 0.0 && o.roulette_threshold <= 1.0))
    throw ValueError("path tracer: roulette_threshold must be in (0, 1]");
  if (!o.scattering_scale.empty() && o.scattering_scale.size() != volume.materials.size())
    throw ValueError("path tracer: scattering_scale needs one factor per material");
  if (!o.surfaces) return;
  for (std::size_t i = 0; i < o.surfaces->list.size(); ++i) {
    const scene::Surface& surface = o.surfaces->list[i];
    const scene::SurfaceMaterial& m = surface.material;
    const std::string where = "path tracer: surface \"" + surface.name + "\" (surfaces[" +
                              std::to_string(i) + "].material) ";
    if (m.type == scene::SurfaceMaterialType::lambertian) {
      if (!(m.albedo >= 0.0 && m.albedo <= 1.0))
        throw ValueError(where + "needs an albedo in [0, 1], got " + std::to_string(m.albedo));
    } else {
      if (!(m.refractive_index >= 1.0 && std::isfinite(m.refractive_index)))
        throw ValueError(where + "needs a refractive index of at least 1, got " +
                         std::to_string(m.refractive_index));
      if (!(m.thickness_mm >= 0.0 && std::isfinite(m.thickness_mm)))
        throw ValueError(where + "needs a finite, non-negative thickness_mm, got " +
                         std::to_string(m.thickness_mm));
    }
  }
  if (!o.surfaces->empty() && !o.surfaces->scene)
    throw ValueError("path tracer: the surfaces have no Embree scene (scene::make_surfaces)");
}

namespace {

constexpr std::uint64_t kPathStream = 0x5054'7261'6365ull;    // "PTrace"
constexpr std::uint64_t kPhotonStream = 0x5048'6f74'6f6eull;  // "PHoton"

// Per-voxel coefficients (1/mm) in the volume frame, the majorant and the occupancy mask.
struct Medium {
  std::array<int, 3> n{0, 0, 0};
  double h = 1.0;
  std::vector<float> scattering, extinction;
  double majorant = 0.0;
  geometry::Box box;
  geometry::VolumePlacement placement;  // identity pose: rays stay in the volume frame
  geometry::BlockMask mask;

  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  }
  std::size_t voxel_at(const Vec3& x) const {
    auto cell = [&](double c, int a) {
      return std::clamp(static_cast<int>(std::floor(c / h)), 0, n[a] - 1);
    };
    return static_cast<std::size_t>(cell(x.x, 0)) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(cell(x.y, 1)) +
                static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(cell(x.z, 2)));
  }
};

Medium make_medium(const scene::Volume& volume, const PathTracerOptions& options) {
  Medium m;
  m.n = volume.voxels;
  m.h = volume.voxel_size_mm;
  VoxelCoefficients c = voxel_coefficients(volume, options.scattering_scale);
  m.scattering = std::move(c.scattering_per_mm);
  m.extinction = std::move(c.extinction_per_mm);
  for (float e : m.extinction) m.majorant = std::max(m.majorant, static_cast<double>(e));
  m.placement.voxels = m.n;
  m.placement.voxel_size_mm = m.h;
  m.box = m.placement.local_box_mm();
  m.mask = geometry::BlockMask(m.n, [&](int i, int j, int k) {
    return m.extinction[static_cast<std::size_t>(i) +
                        static_cast<std::size_t>(m.n[0]) *
                            (static_cast<std::size_t>(j) + static_cast<std::size_t>(m.n[1]) * k)] !=
           0.0f;
  });
  return m;
}

// Delta tracking from t along the ray up to t_max: the next real collision's distance, or a
// negative value when the ray reaches t_max first.
double free_flight(const Medium& m, const Ray& ray, double t, double t_max, Rng& rng,
                   std::size_t& voxel, PathTracerStats& c) {
  if (!(m.majorant > 0.0)) return -1.0;
  for (;;) {
    t -= std::log1p(-rng.uniform()) / m.majorant;
    if (!(t < t_max)) return -1.0;
    const std::size_t v = m.voxel_at(ray.at(t));
    if (rng.uniform() * m.majorant < m.extinction[v]) {
      voxel = v;
      ++c.real_collisions;
      return t;
    }
    ++c.null_collisions;
  }
}

// Forced collision: the next collision along the ray inside the box (up to t_max) drawn
// exactly from the density sigma_t T / (1 - T_box) by the voxel walk and the inverse of the
// optical depth (piecewise constant per voxel); `weight` = 1 - T_box, the probability that
// there is one. Negative when nothing along the ray attenuates.
double forced_flight(const Medium& m, const Ray& ray, double t_max, Rng& rng, std::size_t& voxel,
                     double& weight, std::vector<geometry::VoxelSegment>& buffer,
                     PathTracerStats& c) {
  buffer.clear();
  geometry::walk_voxels(m.placement, &m.mask, ray, 0.0, t_max, buffer);
  c.null_collisions += buffer.size();
  double tau = 0.0;
  for (const auto& s : buffer) tau += m.extinction[m.index(s.i, s.j, s.k)] * (s.t1 - s.t0);
  if (!(tau > 0.0)) return -1.0;
  weight = -std::expm1(-tau);
  const double target = -std::log1p(-rng.uniform() * weight);
  double cum = 0.0, t = -1.0;
  for (const auto& s : buffer) {
    const std::size_t v = m.index(s.i, s.j, s.k);
    const double a = m.extinction[v] * (s.t1 - s.t0);
    if (!(a > 0.0)) continue;
    voxel = v;
    t = s.t1;  // the last attenuating voxel's exit, should rounding leave target beyond tau
    if (cum + a >= target) {
      t = std::min(s.t1, s.t0 + (target - cum) / m.extinction[v]);
      break;
    }
    cum += a;
  }
  ++c.real_collisions;
  return t;
}

// Transmittance from x along the unit direction to the box's exit (at most max_t; x may lie
// outside the box): exact for piecewise-constant voxels by the voxel walk, or the unbiased
// ratio-tracking estimate.
double transmittance(const Medium& m, ShadowTransmittance method, const Vec3& x,
                     const Vec3& direction, double max_t, Rng& rng,
                     std::vector<geometry::VoxelSegment>& buffer, PathTracerStats& c) {
  ++c.shadow_rays;
  if (method == ShadowTransmittance::ratio_tracking) {
    const auto span = m.box.intersect(Ray{x, direction}, 0.0);
    if (!span || !(m.majorant > 0.0)) return 1.0;
    const double t_end = std::min(span->second, max_t);
    double t = span->first, T = 1.0;  // 0 from inside the box
    for (;;) {
      t -= std::log1p(-rng.uniform()) / m.majorant;
      if (!(t < t_end)) return T;
      ++c.shadow_steps;
      T *= 1.0 - m.extinction[m.voxel_at(x + t * direction)] / m.majorant;
      if (!(T > 0.0)) return 0.0;
    }
  }
  buffer.clear();
  geometry::walk_voxels(m.placement, &m.mask, Ray{x, direction}, 0.0, max_t, buffer);
  c.shadow_steps += buffer.size();
  double tau = 0.0;
  for (const auto& s : buffer)
    tau +=
        m.extinction[static_cast<std::size_t>(s.i) +
                     static_cast<std::size_t>(m.n[0]) *
                         (static_cast<std::size_t>(s.j) + static_cast<std::size_t>(m.n[1]) * s.k)] *
        (s.t1 - s.t0);
  return std::exp(-tau);
}

int order_cap(const PathTracerOptions& o) {
  return o.max_scattering_order ? *o.max_scattering_order : std::numeric_limits<int>::max();
}

// The light's transmittance along a traced light path (world pieces): the walls' factor times
// the medium's transmittance along every piece.
double light_path_transmittance(const Medium& m, const geometry::VolumePlacement& volume,
                                ShadowTransmittance method, const LightPath& path, Rng& rng,
                                std::vector<geometry::VoxelSegment>& buffer, PathTracerStats& c) {
  double T = path.factor;
  for (int q = 0; q < path.count && T > 0.0; ++q) {
    const auto& piece = path.pieces[static_cast<std::size_t>(q)];
    const Ray local = volume.to_local(piece.ray);
    T *= transmittance(m, method, local.origin, local.direction, piece.length, rng, buffer, c);
  }
  return T;
}

}  // namespace

PathTracerStats& PathTracerStats::operator+=(const PathTracerStats& other) {
  paths += other.paths;
  real_collisions += other.real_collisions;
  null_collisions += other.null_collisions;
  shadow_rays += other.shadow_rays;
  shadow_steps += other.shadow_steps;
  roulette_kills += other.roulette_kills;
  surface_queries += other.surface_queries;
  surface_bounces += other.surface_bounces;
  glass_crossings += other.glass_crossings;
  for (std::size_t n = 0; n < scattering_orders.size(); ++n)
    scattering_orders[n] += other.scattering_orders[n];
  return *this;
}

PathTracedBasis build_path_traced_basis(const scene::Volume& volume, const geometry::Rig& rig,
                                        const PathTracerOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate(options, volume);
  check_rig(volume, rig);
  const Medium medium = make_medium(volume, options);
  const int width = rig.camera.superpixel_columns(), height = rig.camera.superpixel_rows();
  const int stripes = rig.projector.stripes;
  const int N = options.samples_per_superpixel;
  const double b = rig.camera.binning;
  const int cap = order_cap(options);
  const geometry::RigidTransform world_from_volume = rig.volume.pose;
  const geometry::Mat3 volume_from_world_rotation = glm::transpose(rig.volume.pose.rotation);
  const auto& projector = rig.projector;
  const scene::Surfaces* surfaces =
      options.surfaces && !options.surfaces->empty() ? options.surfaces : nullptr;

  PathTracedBasis out;
  out.all_lit_variance.assign(static_cast<std::size_t>(width) * height, 0.0);
  std::vector<std::vector<std::uint32_t>> ids(static_cast<std::size_t>(width) * height);
  std::vector<std::vector<double>> weights(ids.size());

  struct Scratch {
    std::vector<double> per_stripe;
    std::vector<int> touched;
    std::vector<geometry::VoxelSegment> buffer;
    PathTracerStats stats;  // the thread's counts (integers: any summation order is exact)
  };
  tbb::enumerable_thread_specific<Scratch> scratch;
  tbb::parallel_for(0, height, [&](int row) {
    Scratch& s = scratch.local();
    s.per_stripe.assign(static_cast<std::size_t>(stripes), 0.0);
    PathTracerStats c;  // this row's counts
    for (int col = 0; col < width; ++col) {
      const std::size_t p = static_cast<std::size_t>(row) * width + col;
      Rng rng(options.seed, p, kPathStream);
      double sum = 0.0, sum_sq = 0.0;
      for (int n = 0; n < N; ++n) {
        const double u = b * (col + rng.uniform()), v = b * (row + rng.uniform());
        const Ray world = rig.camera.ray(u, v);
        Ray ray = rig.volume.to_local(world);
        Ray wray = world;     // the same flight in world mm (with surfaces)
        double t_near = 0.0;  // surface queries skip the surface the flight leaves
        int walls = 0;        // glass walls crossed by the current straight flight
        double beta = 1.0, contribution = 0.0;
        int order = 0;
        auto add = [&](double coordinate, double w) {
          const auto st =
              static_cast<std::size_t>(std::min(static_cast<int>(coordinate), stripes - 1));
          if (s.per_stripe[st] == 0.0) s.touched.push_back(static_cast<int>(st));
          s.per_stripe[st] += w;
          contribution += w;
        };
        // Russian roulette: false when the path ends.
        auto survives = [&]() {
          if (beta < options.roulette_threshold) {
            const double survive = beta / options.roulette_threshold;
            if (rng.uniform() >= survive) {
              ++c.roulette_kills;
              return false;
            }
            beta /= survive;
          }
          return true;
        };
        for (;;) {
          // The nearest surface along the flight: the medium is sampled up to t_end (a glass
          // wall's entry face, an opaque surface's hit).
          const scene::Surface* met = nullptr;
          geometry::TriangleScene::Hit hit;
          PlateCrossing plate;
          double t_end = HUGE_VAL;
          if (surfaces) {
            hit = surfaces->scene->intersect(wray, t_near, HUGE_VAL);
            ++c.surface_queries;
            if (hit.hit()) {
              met = &surfaces->list[static_cast<std::size_t>(hit.mesh)];
              if (met->material.type == scene::SurfaceMaterialType::lambertian) {
                t_end = hit.t;
              } else {
                plate =
                    cross_thin_plate(wray.at(hit.t), wray.direction, hit.normal,
                                     met->material.thickness_mm, met->material.refractive_index);
                t_end = std::max(0.0, glm::dot(plate.entry - wray.origin, wray.direction));
              }
            }
          }
          std::size_t vox = 0;
          double t = -1.0;
          if (options.free_flight == FreeFlight::forced_collision) {
            double collide = 0.0;  // 1 - T to t_end
            t = forced_flight(medium, ray, t_end, rng, vox, collide, s.buffer, c);
            if (!met) {
              beta *= collide;
            } else if (t >= 0.0) {
              // Collide with probability q, else reach the surface (both unbiased).
              const double q = std::max(collide, 0.5);
              if (rng.uniform() < q) {
                beta *= collide / q;
              } else {
                beta *= (1.0 - collide) / (1.0 - q);
                t = -1.0;
                --c.real_collisions;
              }
            }
          } else if (const auto span = medium.box.intersect(ray, 0.0)) {
            t = free_flight(medium, ray, span->first, std::min(span->second, t_end), rng, vox, c);
          }
          if (t < 0.0) {
            if (!met) break;  // the path leaves: no light comes back from outside
            if (met->material.type == scene::SurfaceMaterialType::thin_glass) {
              ++c.glass_crossings;
              beta *= plate.transmittance;
              if (!(beta > 0.0) || ++walls > kMaxSurfaceEvents) break;
              wray.origin = plate.exit;
              ray = rig.volume.to_local(wray);
              t_near = kSurfaceEpsilonMm;  // past the wall just left
              continue;
            }
            // An opaque Lambertian surface at x: next-event estimation, then a diffuse bounce.
            const Vec3 x = wray.at(hit.t);
            const double rho = met->material.albedo;
            ++order;
            ++c.surface_bounces;
            if (rho > 0.0) {
              const LightPath path = trace_light_path(*surfaces, projector, x, kSurfaceEpsilonMm);
              c.surface_queries += static_cast<std::uint64_t>(path.count);
              const double facing_path = glm::dot(hit.normal, wray.direction);
              const double facing_light = glm::dot(hit.normal, path.light_direction);
              if (path.factor > 0.0 && facing_path * facing_light > 0.0) {
                const Vec3 seen = x + path.offset;
                if (const auto stripe = projector.stripe_coordinate(seen)) {
                  const double w = beta * 4.0 * rho * std::abs(facing_light) *
                                   projector.relative_irradiance(seen) *
                                   light_path_transmittance(medium, rig.volume, options.shadow,
                                                            path, rng, s.buffer, c);
                  if (w > 0.0) add(*stripe, w);
                }
              }
            }
            beta *= rho;
            if (order >= cap || !(beta > 0.0)) break;
            const Vec3 up = glm::dot(hit.normal, wray.direction) > 0.0 ? -hit.normal : hit.normal;
            wray = Ray{x, sample_cosine_hemisphere(up, rng.uniform(), rng.uniform())};
            ray = rig.volume.to_local(wray);
            t_near = kSurfaceEpsilonMm;
            walls = 0;
            if (!survives()) break;
            continue;
          }
          const Vec3 x = ray.at(t);
          const double albedo =
              medium.scattering[vox] / static_cast<double>(medium.extinction[vox]);
          ++order;
          // Next-event estimation to the stripe that lights x.
          const Vec3 xw = world_from_volume.point(x);
          if (albedo > 0.0 && !surfaces) {
            if (const auto stripe = projector.stripe_coordinate(xw)) {
              const Vec3 light = volume_from_world_rotation * projector.light_direction(xw);
              double max_t = 0.0;
              projector.towards_source(xw, &max_t);
              const double w =
                  beta * albedo * 4.0 * std::numbers::pi *
                  phase_density(options.phase, options.anisotropy_g,
                                glm::dot(light, -ray.direction)) *
                  projector.relative_irradiance(xw) *
                  transmittance(medium, options.shadow, x, -light, max_t, rng, s.buffer, c);
              if (w > 0.0) add(*stripe, w);
            }
          } else if (albedo > 0.0) {
            // Through the surfaces: the ray-marcher's light path (walls, occluders, offset).
            const LightPath path = trace_light_path(*surfaces, projector, xw, 0.0);
            c.surface_queries += static_cast<std::uint64_t>(path.count);
            const Vec3 seen = xw + path.offset;
            if (path.factor > 0.0)
              if (const auto stripe = projector.stripe_coordinate(seen)) {
                const Vec3 light = volume_from_world_rotation * path.light_direction;
                const double w = beta * albedo * 4.0 * std::numbers::pi *
                                 phase_density(options.phase, options.anisotropy_g,
                                               glm::dot(light, -ray.direction)) *
                                 projector.relative_irradiance(seen) *
                                 light_path_transmittance(medium, rig.volume, options.shadow, path,
                                                          rng, s.buffer, c);
                if (w > 0.0) add(*stripe, w);
              }
          }
          beta *= albedo;
          if (order >= cap || !(beta > 0.0)) break;
          ray.origin = x;
          ray.direction = sample_phase(options.phase, options.anisotropy_g, ray.direction,
                                       rng.uniform(), rng.uniform());
          if (surfaces) {
            wray = Ray{xw, world_from_volume.vector(ray.direction)};
            t_near = 0.0;
            walls = 0;
          }
          if (!survives()) break;
        }
        ++c.scattering_orders[static_cast<std::size_t>(std::min(order, 15))];
        sum += contribution;
        sum_sq += contribution * contribution;
      }
      std::sort(s.touched.begin(), s.touched.end());
      for (int st : s.touched) {
        const double w = s.per_stripe[static_cast<std::size_t>(st)] / N;
        if (w > 0.0) {
          ids[p].push_back(static_cast<std::uint32_t>(st));
          weights[p].push_back(w);
        }
        s.per_stripe[static_cast<std::size_t>(st)] = 0.0;
      }
      s.touched.clear();
      const double mean = sum / N;
      out.all_lit_variance[p] =
          N > 1 ? std::max(0.0, (sum_sq - N * mean * mean) / (static_cast<double>(N) * (N - 1)))
                : 0.0;
    }
    s.stats += c;
  });

  StripeBasis& basis = out.basis;
  basis.stripes = stripes;
  basis.width = width;
  basis.height = height;
  basis.row_start.resize(basis.pixels() + 1);
  std::size_t total = 0;
  for (std::size_t p = 0; p < ids.size(); ++p) {
    basis.row_start[p] = static_cast<std::uint32_t>(total);
    total += ids[p].size();
    if (total > UINT32_MAX) throw ValueError("stripe basis too large (more than 2^32 entries)");
  }
  basis.row_start[ids.size()] = static_cast<std::uint32_t>(total);
  basis.stripe.reserve(total);
  basis.weight.reserve(total);
  for (std::size_t p = 0; p < ids.size(); ++p) {
    basis.stripe.insert(basis.stripe.end(), ids[p].begin(), ids[p].end());
    basis.weight.insert(basis.weight.end(), weights[p].begin(), weights[p].end());
  }
  out.stats.paths = static_cast<std::uint64_t>(width) * height * N;
  for (const Scratch& thread : scratch) out.stats += thread.stats;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

namespace {

// The face of the box a point on its surface lies on (-x, +x, -y, +y, -z, +z = 0..5).
int exit_face(const geometry::Box& box, const Vec3& p) {
  int best = 0;
  double best_d = HUGE_VAL;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::abs(p[a] - box.lo[a]), hi = std::abs(p[a] - box.hi[a]);
    if (lo < best_d) best_d = lo, best = 2 * a;
    if (hi < best_d) best_d = hi, best = 2 * a + 1;
  }
  return best;
}

struct Tally {
  std::array<double, 6> sum{}, sum_sq{};
  double absorbed = 0.0, beyond = 0.0;
  std::uint64_t real = 0;
};

}  // namespace

PhotonEscape trace_photons(const scene::Volume& volume, const Vec3& origin_mm,
                           const Vec3& direction, std::uint64_t photons,
                           const PathTracerOptions& options) {
  validate(options, volume);
  if (photons == 0) throw ValueError("trace_photons: photons must be at least 1");
  if (!(glm::length(direction) > 0.0)) throw ValueError("trace_photons: zero direction");
  const Medium medium = make_medium(volume, options);
  if (!medium.box.contains(origin_mm))
    throw ValueError("trace_photons: the origin lies outside the volume's box");
  const Vec3 d0 = glm::normalize(direction);
  const int cap = order_cap(options);
  constexpr std::uint64_t kBlock = 4096;
  const std::uint64_t blocks = (photons + kBlock - 1) / kBlock;
  std::vector<Tally> tallies(blocks);
  tbb::parallel_for(std::uint64_t{0}, blocks, [&](std::uint64_t block) {
    Tally& tally = tallies[block];
    PathTracerStats c;
    const std::uint64_t end = std::min(photons, (block + 1) * kBlock);
    for (std::uint64_t i = block * kBlock; i < end; ++i) {
      Rng rng(options.seed, i, kPhotonStream);
      Ray ray{origin_mm, d0};
      double beta = 1.0;
      int order = 0;
      for (;;) {
        const auto span = medium.box.intersect(ray, 0.0);
        if (!span) {  // on a face, heading out
          const int f = exit_face(medium.box, ray.origin);
          tally.sum[f] += beta;
          tally.sum_sq[f] += beta * beta;
          break;
        }
        std::size_t vox = 0;
        const double t = free_flight(medium, ray, span->first, span->second, rng, vox, c);
        if (t < 0.0) {
          const int f = exit_face(medium.box, ray.at(span->second));
          tally.sum[f] += beta;
          tally.sum_sq[f] += beta * beta;
          break;
        }
        if (++order > cap) {
          tally.beyond += beta;
          break;
        }
        const double albedo = medium.scattering[vox] / static_cast<double>(medium.extinction[vox]);
        tally.absorbed += beta * (1.0 - albedo);
        beta *= albedo;
        if (!(beta > 0.0)) break;
        ray.origin = ray.at(t);
        ray.direction = sample_phase(options.phase, options.anisotropy_g, ray.direction,
                                     rng.uniform(), rng.uniform());
        if (beta < options.roulette_threshold) {
          const double survive = beta / options.roulette_threshold;
          if (rng.uniform() >= survive) break;
          beta /= survive;
        }
      }
    }
    tally.real = c.real_collisions;
  });
  Tally total;
  for (const Tally& t : tallies) {
    for (int f = 0; f < 6; ++f) total.sum[f] += t.sum[f], total.sum_sq[f] += t.sum_sq[f];
    total.absorbed += t.absorbed;
    total.beyond += t.beyond;
    total.real += t.real;
  }
  PhotonEscape out;
  const double n = static_cast<double>(photons);
  for (int f = 0; f < 6; ++f) {
    out.fraction[f] = total.sum[f] / n;
    const double var =
        n > 1 ? std::max(0.0, (total.sum_sq[f] - n * out.fraction[f] * out.fraction[f]) / (n - 1.0))
              : 0.0;
    out.standard_error[f] = std::sqrt(var / n);
  }
  out.absorbed = total.absorbed / n;
  out.beyond_order = total.beyond / n;
  out.photons = photons;
  out.real_collisions = total.real;
  return out;
}

}  // namespace hcsl::twin
