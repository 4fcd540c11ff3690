#include "geometry/projector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.hpp"

namespace hcsl::geometry {

const char* to_string(StripeModel m) {
  return m == StripeModel::divergent ? "divergent" : "collimated";
}

StripeModel stripe_model_from_string(const std::string& text) {
  if (text == "collimated") return StripeModel::collimated;
  if (text == "divergent") return StripeModel::divergent;
  throw ValueError("projector model '" + text + "': expected 'collimated' or 'divergent'");
}

Vec3 ProjectorGeometry::image_coordinates(const Vec3& world) const {
  const Vec3 p = pose.inverse().point(world);
  const double c = std::cos(2.0 * dove_angle_deg * M_PI / 180.0);
  const double s = std::sin(2.0 * dove_angle_deg * M_PI / 180.0);
  return Vec3(c * p.x + s * p.y, s * p.x - c * p.y, p.z);
}

std::optional<double> ProjectorGeometry::stripe_coordinate(const Vec3& world) const {
  const auto s = unbounded_stripe_coordinate(world);
  if (!s || !(*s >= 0.0 && *s < stripes)) return std::nullopt;
  return s;
}

std::optional<double> ProjectorGeometry::unbounded_stripe_coordinate(const Vec3& world) const {
  const Vec3 q = image_coordinates(world);
  double x = q.x, y = q.y;
  if (model == StripeModel::divergent) {
    if (!(q.z > 0.0)) return std::nullopt;
    x *= throw_distance_mm / q.z;
    y *= throw_distance_mm / q.z;
  }
  if (stripe_length_mm && std::abs(y) > 0.5 * *stripe_length_mm) return std::nullopt;
  return x / stripe_pitch_mm + 0.5 * stripes;
}

Vec3 ProjectorGeometry::light_direction(const Vec3& world) const {
  if (model == StripeModel::collimated) return glm::normalize(pose.vector(Vec3(0.0, 0.0, 1.0)));
  const Vec3 d = world - pose.translation;
  const double r = glm::length(d);
  return r > 0.0 ? d / r : glm::normalize(pose.vector(Vec3(0.0, 0.0, 1.0)));
}

double ProjectorGeometry::relative_irradiance(const Vec3& world) const {
  if (model == StripeModel::collimated) return 1.0;
  const Vec3 p = pose.inverse().point(world);
  if (!(p.z > 0.0)) return 0.0;
  const double d = throw_distance_mm;
  return d * d * glm::length(p) / (p.z * p.z * p.z);
}

Ray ProjectorGeometry::towards_source(const Vec3& world, double* max_distance_mm) const {
  Ray r;
  r.origin = world;
  r.direction = -light_direction(world);
  if (max_distance_mm)
    *max_distance_mm = model == StripeModel::collimated ? std::numeric_limits<double>::infinity()
                                                        : glm::length(world - pose.translation);
  return r;
}

namespace {

// A function f(t) = (a + b t) / (c + e t) on t in [0, 1] with c + e t > 0 there.
struct Fractional {
  double a, b, c, e;
  double at(double t) const { return (a + b * t) / (c + e * t); }
  // t where f(t) = value, assuming it is crossed inside (0, 1).
  double solve(double value) const { return (value * c - a) / (b - value * e); }
};

// Clips [t0, t1] to where lo <= f(t) <= hi (f monotone on the interval). False if empty.
bool clip(const Fractional& f, double lo, double hi, double& t0, double& t1) {
  const double f0 = f.at(t0), f1 = f.at(t1);
  if (std::max(f0, f1) < lo || std::min(f0, f1) > hi) return false;
  auto crossing = [&](double value) { return std::clamp(f.solve(value), t0, t1); };
  double n0 = t0, n1 = t1;
  if (f0 <= f1) {
    if (f0 < lo) n0 = crossing(lo);
    if (f1 > hi) n1 = crossing(hi);
  } else {
    if (f0 > hi) n0 = crossing(hi);
    if (f1 < lo) n1 = crossing(lo);
  }
  t0 = n0;
  t1 = n1;
  return t1 > t0;
}

}  // namespace

void ProjectorGeometry::segment_coverage(const Vec3& a, const Vec3& b,
                                         std::vector<StripePiece>& out) const {
  const Vec3 qa = image_coordinates(a), qb = image_coordinates(b);
  double t0 = 0.0, t1 = 1.0;
  // Stripe coordinate and along-stripe coordinate as functions of t along the segment.
  Fractional s{qa.x, qb.x - qa.x, 1.0, 0.0}, y{qa.y, qb.y - qa.y, 1.0, 0.0};
  if (model == StripeModel::divergent) {
    // Only the part in front of the pinhole; z is affine in t.
    const double za = qa.z, dz = qb.z - qa.z,
                 eps = 1e-9 * std::max(1.0, std::abs(za) + std::abs(qb.z));
    if (za <= eps && qb.z <= eps) return;
    if (za <= eps) t0 = (eps - za) / dz;
    if (qb.z <= eps) t1 = (eps - za) / dz;
    const double d = throw_distance_mm;
    s = {d * qa.x, d * (qb.x - qa.x), za, dz};
    y = {d * qa.y, d * (qb.y - qa.y), za, dz};
  }
  // s in stripe units: divide by the pitch, shift by N/2 (applied to the bounds instead).
  const double half = 0.5 * stripes * stripe_pitch_mm;
  if (!clip(s, -half, half, t0, t1)) return;
  if (stripe_length_mm && !clip(y, -0.5 * *stripe_length_mm, 0.5 * *stripe_length_mm, t0, t1))
    return;
  auto stripe_at = [&](double t) { return s.at(t) / stripe_pitch_mm + 0.5 * stripes; };
  const double u0 = stripe_at(t0), u1 = stripe_at(t1);
  const int first = std::clamp(static_cast<int>(std::floor(std::min(u0, u1))), 0, stripes - 1);
  const int last = std::clamp(static_cast<int>(std::floor(std::max(u0, u1))), 0, stripes - 1);
  if (first == last) {
    out.push_back({first, t0, t1});
    return;
  }
  // Boundaries k = first+1 .. last, crossed in increasing t when u increases.
  const bool increasing = u1 >= u0;
  double t = t0;
  for (int k = 0; k < last - first; ++k) {
    const int boundary = increasing ? first + 1 + k : last - k;
    const double value = (boundary - 0.5 * stripes) * stripe_pitch_mm;
    const double tb = std::clamp(s.solve(value), t, t1);
    const int stripe = increasing ? boundary - 1 : boundary;
    if (tb > t) out.push_back({stripe, t, tb});
    t = tb;
  }
  if (t1 > t) out.push_back({increasing ? last : first, t, t1});
}

void ProjectorGeometry::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw ValueError(std::string(name) + " must be a finite number > 0, got " +
                       std::to_string(v));
  };
  if (stripes < 1) throw ValueError("stripes must be >= 1");
  positive(stripe_pitch_mm, "stripe_pitch_mm");
  if (model == StripeModel::divergent) positive(throw_distance_mm, "throw_distance_mm");
  if (stripe_length_mm) positive(*stripe_length_mm, "stripe_length_mm");
  if (!std::isfinite(dove_angle_deg)) throw ValueError("dove_angle_deg must be finite");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(pose.translation[a])) throw ValueError("position_mm must be finite");
  const std::string defect = rotation_defect(pose.rotation);
  if (!defect.empty()) throw ValueError("rotation " + defect);
}

}  // namespace hcsl::geometry
