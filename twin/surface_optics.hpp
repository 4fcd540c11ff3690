// Light crossing a scene's surfaces (scene/surfaces.hpp): the thin glass wall in closed form and
// the path from a point back to the projector through glass walls and past opaque surfaces.
//
// Thin glass wall (plane-parallel plate of thickness t, index n, in air, centred on the
// surface): a ray of unit direction d meets the mid-plane at h with incidence i (cos i = |d.N|,
// N the unit normal). Snell: sin r = sin i / n. It enters at p_in = h - (t / 2 / cos i) d, runs
// t / cos r along the refracted direction
//   d_r = (d - cos i N_f) / n + cos r N_f      (N_f = N oriented along d),
// and leaves at p_out = p_in + (t / cos r) d_r parallel to d, displaced sideways by
//   delta = t sin(i - r) / cos r.
// Power transmitted, unpolarised, entry and exit (Fresnel, optics/glass.hpp; light reflected
// inside the plate is dropped, 0.16 % of it at normal incidence for n = 1.5):
//   T = (T_s(i) T_s'(r) + T_p(i) T_p'(r)) / 2 = (T_s(i)^2 + T_p(i)^2) / 2,
// at normal incidence (1 - R)^2 with R = ((n - 1) / (n + 1))^2 (n = 1.5: T = 0.9216). A plate
// never totally reflects (it is entered from air), and T -> 0 at grazing incidence.
//
// Light path: the ray from a point x towards the projector (geometry/projector.hpp) is traced
// through the surfaces: an opaque surface stops the light (factor 0); a glass wall multiplies
// the factor by its T and shifts the rest of the path sideways. The light that reaches x left
// the projector along the last straight piece, which is the line through x + offset parallel to
// the first piece: the projector sees x at x + offset (its stripe and relative irradiance are
// those of x + offset). Exact for collimated light (the stripe coordinate is constant along the
// light); for a divergent projector the last piece is aimed at the pinhole only to first order
// in |offset| / distance (1e-3 for a 3 mm wall at 300 mm).
#pragma once

#include <array>

#include "geometry/projector.hpp"
#include "scene/surfaces.hpp"

namespace hcsl::twin {

using geometry::Vec3;

// Rays start this far past a surface they leave (Embree works in single precision: 1e-3 mm
// is ~100 float ulps at 1 m from the origin).
inline constexpr double kSurfaceEpsilonMm = 1e-3;
// At most this many glass walls along one ray; a ray that meets more is dropped (no light).
inline constexpr int kMaxSurfaceEvents = 16;

struct PlateCrossing {
  Vec3 entry{0.0}, exit{0.0};
  double transmittance = 0.0;
  double incidence_rad = 0.0, refraction_rad = 0.0;
};

// The crossing of a thin glass wall whose mid-plane the ray (direction unit) meets at `hit`.
PlateCrossing cross_thin_plate(const Vec3& hit, const Vec3& direction, const Vec3& normal,
                               double thickness_mm, double index);

// T of the formula above at incidence i.
double thin_plate_transmittance(double incidence_rad, double index);

struct LightPath {
  // Straight pieces of the path, starting at x: ray origin and direction, t in [0, length].
  struct Piece {
    geometry::Ray ray;
    double length = 0.0;  // infinity for collimated light's last piece
  };
  std::array<Piece, kMaxSurfaceEvents + 1> pieces;
  int count = 0;
  double factor = 1.0;  // product of the walls' T; 0 when an opaque surface blocks the light
  Vec3 offset{0.0};     // where the projector sees x: x + offset
  Vec3 light_direction{0.0, 0.0, 1.0};  // the direction the light travels when it reaches x
};

// Traces from `x` towards the projector; `t_near` skips the surface x lies on.
LightPath trace_light_path(const scene::Surfaces& surfaces,
                           const geometry::ProjectorGeometry& projector, const Vec3& x,
                           double t_near);

}  // namespace hcsl::twin
