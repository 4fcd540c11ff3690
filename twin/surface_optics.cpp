#include "twin/surface_optics.hpp"

#include <cmath>
#include <limits>

#include "optics/glass.hpp"

namespace hcsl::twin {

double thin_plate_transmittance(double incidence_rad, double index) {
  const optics::FresnelTransmission in = optics::fresnel_transmission(1.0, index, incidence_rad);
  const double r = std::asin(std::sin(incidence_rad) / index);
  const optics::FresnelTransmission out = optics::fresnel_transmission(index, 1.0, r);
  return 0.5 * (in.s * out.s + in.p * out.p);
}

PlateCrossing cross_thin_plate(const Vec3& hit, const Vec3& direction, const Vec3& normal,
                               double thickness_mm, double index) {
  PlateCrossing c;
  const double dn = glm::dot(direction, normal);
  const Vec3 nf = dn >= 0.0 ? normal : -normal;
  const double cos_i = std::min(1.0, std::abs(dn));
  if (!(cos_i > 1e-9)) {  // grazing: no light crosses
    c.entry = c.exit = hit;
    c.incidence_rad = 0.5 * M_PI;
    return c;
  }
  const double sin_i = std::sqrt(std::max(0.0, 1.0 - cos_i * cos_i));
  const double sin_r = sin_i / index, cos_r = std::sqrt(std::max(0.0, 1.0 - sin_r * sin_r));
  c.incidence_rad = std::acos(cos_i);
  c.refraction_rad = std::asin(sin_r);
  const Vec3 refracted = (direction - cos_i * nf) / index + cos_r * nf;
  c.entry = hit - (0.5 * thickness_mm / cos_i) * direction;
  c.exit = c.entry + (thickness_mm / cos_r) * refracted;
  c.transmittance = thin_plate_transmittance(c.incidence_rad, index);
  return c;
}

LightPath trace_light_path(const scene::Surfaces& surfaces,
                           const geometry::ProjectorGeometry& projector, const Vec3& x,
                           double t_near) {
  LightPath path;
  double remaining = 0.0;
  geometry::Ray ray = projector.towards_source(x, &remaining);
  path.light_direction = -ray.direction;
  const bool collimated = !std::isfinite(remaining);
  double near = t_near;
  for (int event = 0; event <= kMaxSurfaceEvents; ++event) {
    const auto hit = surfaces.scene ? surfaces.scene->intersect(ray, near, remaining)
                                    : geometry::TriangleScene::Hit{};
    if (!hit.hit()) {
      path.pieces[static_cast<std::size_t>(path.count++)] = {ray, remaining};
      return path;
    }
    const scene::Surface& s = surfaces.list[static_cast<std::size_t>(hit.mesh)];
    if (s.material.type == scene::SurfaceMaterialType::lambertian || event == kMaxSurfaceEvents) {
      path.factor = 0.0;
      return path;
    }
    const PlateCrossing c = cross_thin_plate(ray.at(hit.t), ray.direction, hit.normal,
                                             s.material.thickness_mm, s.material.refractive_index);
    path.factor *= c.transmittance;
    if (!(path.factor > 0.0)) return path;
    const double entry_t = std::max(0.0, glm::dot(c.entry - ray.origin, ray.direction));
    path.pieces[static_cast<std::size_t>(path.count++)] = {ray, entry_t};
    const Vec3 moved = c.exit - c.entry;
    path.offset += moved - glm::dot(moved, ray.direction) * ray.direction;
    const double advanced = glm::dot(c.exit - ray.origin, ray.direction);
    ray.origin = c.exit;
    if (!collimated) remaining = std::max(0.0, remaining - advanced);
    near = kSurfaceEpsilonMm;  // past the wall just left (zero thickness leaves x on it)
  }
  path.factor = 0.0;
  return path;
}

}  // namespace hcsl::twin
