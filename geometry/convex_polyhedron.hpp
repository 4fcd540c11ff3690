// A convex polyhedron cut by planes, with its volume and centroid: the exact overlap of a
// camera pixel's frustum, a voxel and a projector stripe (recon/light_transport.hpp), all of
// which are bounded by planes.
//
// Representation: the boundary as faces, each a convex polygon with its vertices in cyclic
// order (either orientation), stored flat. A plane is the set n . p = d; its lower half-space
// n . p <= d. split() cuts a polyhedron into the parts below and above the plane
// (Sutherland-Hodgman on every face, plus the cap polygon: the cut points sorted by angle
// about their mean in the plane). Points within `tolerance` (mm) of the plane count as on it,
// so a plane through a vertex, an edge or a face leaves no sliver.
//
// Volume and centroid: fans of tetrahedra from r, the mean of the face vertices (inside, the
// polyhedron being convex), V = sum |det(a - r, b - r, c - r)| / 6 over the face triangles
// (a, b, c); centroid = sum V_t (r + a + b + c) / 4 / V. Exact up to rounding.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/pose.hpp"

namespace hcsl::geometry {

struct Plane {
  Vec3 normal{0.0, 0.0, 1.0};  // any length
  double offset = 0.0;         // the plane n . p = offset; below: n . p <= offset
  double distance(const Vec3& p) const { return glm::dot(normal, p) - offset; }
};

class ConvexPolyhedron {
 public:
  // The axis-aligned box [lo, hi] (empty if any hi <= lo).
  static ConvexPolyhedron box(const Box& b);

  bool empty() const { return m_face_end.empty(); }
  void clear() {
    m_vertices.clear();
    m_face_end.clear();
  }
  int faces() const { return static_cast<int>(m_face_end.size()); }
  // All face vertices (a vertex appears once per face that holds it).
  const std::vector<Vec3>& face_vertices() const { return m_vertices; }
  // Min and max of f . p over the polyhedron (over its vertices: f is linear). Empty: (0, 0).
  std::pair<double, double> range(const Vec3& f) const;
  double volume() const;
  // Volume and centroid at once (centroid = 0 when the volume is 0).
  double moments(Vec3& centroid) const;

 private:
  friend void split(const ConvexPolyhedron&, const Plane&, double, ConvexPolyhedron*,
                    ConvexPolyhedron*, std::vector<double>&, std::vector<Vec3>&);
  std::vector<Vec3> m_vertices;
  std::vector<std::uint32_t> m_face_end;  // face f: m_vertices[end(f-1), end(f))
};

// Cuts `p` by `plane` into `below` (n . p <= d) and `above` (either may be null: not wanted);
// a part that is empty (or thinner than `tolerance`) comes out empty. `distances` and `cap` are
// scratch (kept to reuse their storage). `below` and `above` must not alias `p`.
void split(const ConvexPolyhedron& p, const Plane& plane, double tolerance, ConvexPolyhedron* below,
           ConvexPolyhedron* above, std::vector<double>& distances, std::vector<Vec3>& cap);

}  // namespace hcsl::geometry
