// Projector geometry: which stripe lights a world point, how strongly, and from which
// direction the light arrives.
//
// Projector axes (the pose's local frame): z = the direction the light travels, x = the
// direction in which the stripe index increases before the Dove prism, y = along the stripes.
// Stripe s (0 <= s < N) covers the stripe coordinate interval [s, s+1), where for a point with
// projector-frame coordinates (x, y, z)
//   (x_i, y_i) = T(theta) (x, y),  T(theta) = [[cos 2theta, sin 2theta], [sin 2theta, -cos 2theta]]
// is the Dove prism's image transform (optics/dove_prism.hpp: the stripes turn by 2 theta; 90 deg
// only reverses their order), and
//   collimated:  s(p) = x_i / w + N / 2            (w = stripe pitch at the object, mm)
//   divergent:   s(p) = (d x_i / z) / w + N / 2    (a pinhole at the origin; the stripe plane, the
//                                                   DMD's conjugate, at throw distance d)
// With a finite stripe length L only |y_i| <= L/2 (divergent: |d y_i / z| <= L/2) is lit: the
// cylindrical lens stretches each DMD row into a line of that length.
//
// Irradiance relative to a lit stripe on a surface facing the projector (collimated) or on the
// stripe plane (divergent, uniformly lit by design): collimated 1; divergent
//   E / E0 = d^2 / (z^2 cos(phi)) = d^2 r / z^3,  r = |p|, cos(phi) = z / r,
// the fluence of a source whose intensity I(phi) = E0 d^2 / cos^3(phi) lights the plane z = d
// uniformly, at distance r (inverse square).
#pragma once

#include <optional>
#include <vector>

#include "geometry/pose.hpp"

namespace hcsl::geometry {

enum class StripeModel { collimated, divergent };
const char* to_string(StripeModel m);
StripeModel stripe_model_from_string(const std::string& text);  // ValueError

// The part [t0, t1] (fractions of a segment, 0 <= t0 < t1 <= 1) lit by one stripe.
struct StripePiece {
  int stripe;
  double t0, t1;
};

struct ProjectorGeometry {
  StripeModel model = StripeModel::collimated;
  int stripes = 0;
  double stripe_pitch_mm = 1.0;
  double throw_distance_mm = 0.0;          // divergent only
  std::optional<double> stripe_length_mm;  // unbounded when empty
  double dove_angle_deg = 0.0;
  RigidTransform pose;  // world <- projector

  // Fractional stripe coordinate of a world point; nothing where no light arrives (behind a
  // divergent projector, beyond the stripe length). Unlit also when outside [0, N).
  std::optional<double> stripe_coordinate(const Vec3& world) const;
  // The same without the [0, N) range (the stripes' line continued beyond the pattern): for
  // filters that share a footprint among stripes, twin/stripe_filter.hpp.
  std::optional<double> unbounded_stripe_coordinate(const Vec3& world) const;
  // Unit direction the light travels at a world point.
  Vec3 light_direction(const Vec3& world) const;
  double relative_irradiance(const Vec3& world) const;
  // The ray from a world point back towards the source, and how far the light comes from
  // (infinity for collimated light).
  Ray towards_source(const Vec3& world, double* max_distance_mm) const;
  // Appends the pieces of the straight segment a -> b lit by each stripe, in increasing t.
  // Exact: the stripe coordinate is an affine (collimated) or linear-fractional (divergent)
  // function of t, monotone on the segment, so each boundary crossing is solved in closed form.
  void segment_coverage(const Vec3& a, const Vec3& b, std::vector<StripePiece>& out) const;
  // Throws ValueError naming the first out-of-range field.
  void validate() const;

 private:
  // Projector frame after the Dove transform: (x_i, y_i, z).
  Vec3 image_coordinates(const Vec3& world) const;
};

}  // namespace hcsl::geometry
