#include "geometry/convex_polyhedron.hpp"

#include <algorithm>
#include <cmath>

namespace hcsl::geometry {

ConvexPolyhedron ConvexPolyhedron::box(const Box& b) {
  ConvexPolyhedron p;
  if (!(b.hi.x > b.lo.x && b.hi.y > b.lo.y && b.hi.z > b.lo.z)) return p;
  auto corner = [&](int n) {
    return Vec3(n & 1 ? b.hi.x : b.lo.x, n & 2 ? b.hi.y : b.lo.y, n & 4 ? b.hi.z : b.lo.z);
  };
  // The six faces, each a cycle of corner indices (bit 0: x, bit 1: y, bit 2: z).
  static constexpr int kFaces[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                       {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& f : kFaces) {
    for (int c : f) p.m_vertices.push_back(corner(c));
    p.m_face_end.push_back(static_cast<std::uint32_t>(p.m_vertices.size()));
  }
  return p;
}

std::pair<double, double> ConvexPolyhedron::range(const Vec3& f) const {
  if (m_vertices.empty()) return {0.0, 0.0};
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const Vec3& v : m_vertices) {
    const double d = glm::dot(f, v);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {lo, hi};
}

double ConvexPolyhedron::moments(Vec3& centroid) const {
  centroid = Vec3(0.0);
  if (m_vertices.empty()) return 0.0;
  Vec3 r(0.0);
  for (const Vec3& v : m_vertices) r += v;
  r /= static_cast<double>(m_vertices.size());
  double volume = 0.0;
  Vec3 first(0.0);
  std::uint32_t begin = 0;
  for (std::uint32_t end : m_face_end) {
    const Vec3 a = m_vertices[begin] - r;
    for (std::uint32_t j = begin + 1; j + 1 < end; ++j) {
      const Vec3 b = m_vertices[j] - r, c = m_vertices[j + 1] - r;
      const double v = std::abs(glm::dot(a, glm::cross(b, c))) / 6.0;
      volume += v;
      first += v * (a + b + c);  // relative to r: the tetrahedron's centroid is (a+b+c)/4
    }
    begin = end;
  }
  if (volume > 0.0) centroid = r + first / (4.0 * volume);
  return volume;
}

double ConvexPolyhedron::volume() const {
  Vec3 c;
  return moments(c);
}

namespace {

// A monotone stand-in for atan2(y, x) in [0, 4) (the "diamond angle"): orders directions as
// the angle does, without a transcendental function.
double pseudo_angle(double x, double y) {
  const double sum = std::abs(x) + std::abs(y);
  if (!(sum > 0.0)) return 0.0;
  const double r = y / sum;
  return x >= 0.0 ? (y >= 0.0 ? r : 4.0 + r) : 2.0 - r;
}

// Orders the (deduplicated) cap points by angle about their mean in the plane with `normal`.
void order_cap(std::vector<Vec3>& cap, const Vec3& normal) {
  Vec3 c(0.0);
  for (const Vec3& p : cap) c += p;
  c /= static_cast<double>(cap.size());
  const Vec3 n = glm::normalize(normal);
  const Vec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? Vec3(1, 0, 0)
                 : std::abs(n.y) <= std::abs(n.z)                                 ? Vec3(0, 1, 0)
                                                                                  : Vec3(0, 0, 1);
  const Vec3 u = glm::normalize(glm::cross(n, a)), w = glm::cross(n, u);
  // Insertion sort by angle (caps have a handful of points; no allocation).
  constexpr std::size_t kMax = 64;
  double angle[kMax];
  const std::size_t count = std::min(cap.size(), kMax);
  cap.resize(count);
  for (std::size_t i = 0; i < count; ++i)
    angle[i] = pseudo_angle(glm::dot(cap[i] - c, u), glm::dot(cap[i] - c, w));
  for (std::size_t i = 1; i < count; ++i) {
    const double key = angle[i];
    const Vec3 p = cap[i];
    std::size_t j = i;
    for (; j > 0 && angle[j - 1] > key; --j) {
      angle[j] = angle[j - 1];
      cap[j] = cap[j - 1];
    }
    angle[j] = key;
    cap[j] = p;
  }
}

void add_unique(std::vector<Vec3>& cap, const Vec3& p, double tolerance) {
  const double t2 = tolerance * tolerance;
  for (const Vec3& q : cap) {
    const Vec3 d = q - p;
    if (glm::dot(d, d) <= t2) return;
  }
  cap.push_back(p);
}

}  // namespace

void split(const ConvexPolyhedron& p, const Plane& plane, double tolerance, ConvexPolyhedron* below,
           ConvexPolyhedron* above, std::vector<double>& distances, std::vector<Vec3>& cap) {
  if (below) below->clear();
  if (above) above->clear();
  if (p.empty()) return;
  // Scale the tolerance to the plane's normal: distances are n . p - d.
  const double eps = tolerance * glm::length(plane.normal);
  const std::size_t count = p.m_vertices.size();
  distances.resize(count);
  bool any_below = false, any_above = false;
  for (std::size_t i = 0; i < count; ++i) {
    const double d = plane.distance(p.m_vertices[i]);
    distances[i] = d < -eps ? d : (d > eps ? d : 0.0);
    any_below |= d < -eps;
    any_above |= d > eps;
  }
  if (!any_above) {
    if (below) *below = p;
    return;
  }
  if (!any_below) {
    if (above) *above = p;
    return;
  }
  cap.clear();
  std::uint32_t begin = 0;
  for (std::uint32_t end : p.m_face_end) {
    const std::size_t start_below = below ? below->m_vertices.size() : 0;
    const std::size_t start_above = above ? above->m_vertices.size() : 0;
    bool face_below = false, face_above = false;
    for (std::uint32_t i = begin; i < end; ++i) {
      const std::uint32_t j = i + 1 < end ? i + 1 : begin;
      const double di = distances[i], dj = distances[j];
      const Vec3& vi = p.m_vertices[i];
      if (di <= 0.0 && below) below->m_vertices.push_back(vi);
      if (di >= 0.0 && above) above->m_vertices.push_back(vi);
      face_below |= di < 0.0;
      face_above |= di > 0.0;
      if (di == 0.0) add_unique(cap, vi, tolerance);
      if ((di < 0.0 && dj > 0.0) || (di > 0.0 && dj < 0.0)) {
        const Vec3 x = vi + (di / (di - dj)) * (p.m_vertices[j] - vi);
        if (below) below->m_vertices.push_back(x);
        if (above) above->m_vertices.push_back(x);
        add_unique(cap, x, tolerance);
      }
    }
    if (below) {
      if (face_below && below->m_vertices.size() - start_below >= 3)
        below->m_face_end.push_back(static_cast<std::uint32_t>(below->m_vertices.size()));
      else
        below->m_vertices.resize(start_below);
    }
    if (above) {
      if (face_above && above->m_vertices.size() - start_above >= 3)
        above->m_face_end.push_back(static_cast<std::uint32_t>(above->m_vertices.size()));
      else
        above->m_vertices.resize(start_above);
    }
    begin = end;
  }
  if (cap.size() >= 3) {
    order_cap(cap, plane.normal);
    for (ConvexPolyhedron* part : {below, above}) {
      if (!part || part->empty()) continue;
      part->m_vertices.insert(part->m_vertices.end(), cap.begin(), cap.end());
      part->m_face_end.push_back(static_cast<std::uint32_t>(part->m_vertices.size()));
    }
  }
}

}  // namespace hcsl::geometry
