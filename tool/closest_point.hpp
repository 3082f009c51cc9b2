#pragma once
// Closest point of a triangle to a point, with the feature (face interior, edge, vertex) it lies
// on. Region tests follow the Voronoi-region method (Ericson, Real-Time Collision Detection,
// §5.1.5), written here with a small relative tolerance: a point whose barycentric coordinate
// or edge parameter is within kFeatureSnap of a boundary is put on that boundary. This makes two
// triangles that share an edge (or vertex) agree that a point projecting onto it lies on it,
// which is what lets the contact finder report a shared feature once.
#include "dem/types.hpp"

#include <algorithm>
#include <cstdint>

namespace tool {

inline constexpr double kFeatureSnap = 1e-10;

/// Which part of a triangle holds a closest point. Local numbering: Edge k joins corners k and
/// (k+1) mod 3; Vertex k is corner k.
enum class LocalFeature : std::uint8_t { Face, Edge0, Edge1, Edge2, Vertex0, Vertex1, Vertex2 };

struct TriangleClosest {
  dem::Vec3 point;
  LocalFeature feature;
};

inline TriangleClosest closest_point_on_triangle(const dem::Vec3& p, const dem::Vec3& a,
                                                 const dem::Vec3& b, const dem::Vec3& c) {
  using dem::Vec3;
  const Vec3 ab = b - a, ac = c - a, bc = c - b;
  const double lab = ab.squaredNorm(), lac = ac.squaredNorm(), lbc = bc.squaredNorm();
  const double eps = kFeatureSnap;
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= eps * lab && d2 <= eps * lac) return {a, LocalFeature::Vertex0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  // Along BC from B: (p−b)·(c−b) = d4 − d3.
  if (d3 >= -eps * lab && d4 - d3 <= eps * lbc) return {b, LocalFeature::Vertex1};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  // Along CA from C: (p−c)·(a−c) = −d6; along CB from C: (p−c)·(b−c) = d5 − d6.
  if (d6 >= -eps * lac && d5 - d6 <= eps * lbc) return {c, LocalFeature::Vertex2};
  // Twice-area-squared scaled barycentrics: vc ∝ w (weight of c), vb ∝ v, va ∝ u.
  const double vc = d1 * d4 - d3 * d2;
  const double vb = d5 * d2 - d1 * d6;
  const double va = d3 * d6 - d5 * d4;
  const double s = va + vb + vc;  // = |ab × ac|²
  const double snap = eps * s;
  // Edge parameters are clamped: inside the tolerance bands they may stray just outside [0, 1].
  if (vc <= snap && d1 >= -eps * lab && d3 <= eps * lab) {
    const double t = std::clamp(d1 / (d1 - d3), 0.0, 1.0);
    return {a + t * ab, LocalFeature::Edge0};
  }
  if (va <= snap && d4 - d3 >= -eps * lbc && d5 - d6 >= -eps * lbc) {
    const double t = std::clamp((d4 - d3) / ((d4 - d3) + (d5 - d6)), 0.0, 1.0);
    return {b + t * bc, LocalFeature::Edge1};
  }
  if (vb <= snap && d2 >= -eps * lac && d6 <= eps * lac) {
    const double t = std::clamp(d2 / (d2 - d6), 0.0, 1.0);
    return {a + t * ac, LocalFeature::Edge2};
  }
  if (!(s > 0.0)) {
    // Degenerate (needle or point) triangle that slipped through: nearest of the three edges.
    auto seg = [&](const Vec3& u, const Vec3& w) {
      const Vec3 d = w - u;
      const double l = d.squaredNorm();
      const double t = l > 0.0 ? std::clamp((p - u).dot(d) / l, 0.0, 1.0) : 0.0;
      return Vec3(u + t * d);
    };
    const Vec3 q0 = seg(a, b), q1 = seg(b, c), q2 = seg(c, a);
    const double e0 = (p - q0).squaredNorm(), e1 = (p - q1).squaredNorm(),
                 e2 = (p - q2).squaredNorm();
    if (e0 <= e1 && e0 <= e2) return {q0, LocalFeature::Edge0};
    if (e1 <= e2) return {q1, LocalFeature::Edge1};
    return {q2, LocalFeature::Edge2};
  }
  const double v = vb / s, w = vc / s;
  return {a + v * ab + w * ac, LocalFeature::Face};
}

}  // namespace tool
