#include "tool/ridger.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace tool {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("ridger parameters: ") + what);
}

struct Plane {
  Vec3 n;    // outward, unit
  double c;  // the body is n·x ≤ c
};

std::vector<Plane> planes_of(const RidgerParams& p) {
  const double tb = std::tan(face_deg(p) * kDeg);
  const double s = std::sin(p.sweep_deg * kDeg), co = std::cos(p.sweep_deg * kDeg);
  // Left wing: height above the sole = tan(face) × distance behind its cutting edge, the
  // edge being the line through the tip with direction (−cos sweep, sin sweep) in plan, so
  // the distance behind it is −x sin sweep − y cos sweep.
  auto unit = [](Vec3 n, double c) { const double l = n.norm(); return Plane{n / l, c / l}; };
  return {unit({0, 0, -1}, p.depth),
          unit({0, 0, 1}, p.top),
          unit({tb * s, tb * co, 1}, -p.depth),
          unit({tb * s, -tb * co, 1}, -p.depth),
          unit({0, 1, 0}, p.width / 2),
          unit({0, -1, 0}, p.width / 2),
          unit({-1, 0, 0}, ridger_length(p))};
}

}  // namespace

void check(const RidgerParams& p) {
  require(std::isfinite(p.width) && p.width > 0, "width must be positive");
  require(std::isfinite(p.depth) && p.depth > 0, "depth must be positive");
  require(std::isfinite(p.top) && p.top > 0, "top must be above the soil surface (top > 0)");
  require(p.rake_deg >= 10 && p.rake_deg <= 80, "rake_deg must be in [10, 80]");
  require(p.sweep_deg >= 15 && p.sweep_deg <= 80, "sweep_deg must be in [15, 80]");
  require(std::isfinite(p.tail) && p.tail >= 1e-3, "tail must be at least 1 mm");
  require(p.subdivisions >= 1 && p.subdivisions <= 20, "subdivisions must be in [1, 20]");
}

double face_deg(const RidgerParams& p) {
  return std::atan(std::tan(p.rake_deg * kDeg) / std::sin(p.sweep_deg * kDeg)) / kDeg;
}

double ridger_length(const RidgerParams& p) {
  // On the side wall y = width/2 the wing reaches the top where its distance behind the edge
  // is (depth + top) / tan(face): −x sin sweep − (width/2) cos sweep = that.
  const double s = std::sin(p.sweep_deg * kDeg), co = std::cos(p.sweep_deg * kDeg);
  const double dist = (p.depth + p.top) / std::tan(face_deg(p) * kDeg);
  return (dist + 0.5 * p.width * co) / s + p.tail;
}

TriangleMesh make_ridger(const RidgerParams& p) {
  check(p);
  const std::vector<Plane> pl = planes_of(p);
  const double scale = std::max({p.width, p.depth + p.top, ridger_length(p)});
  const double tol = 1e-12 * scale;

  // Vertices: every intersection of three planes that lies in the body.
  TriangleMesh m;
  for (std::size_t i = 0; i < pl.size(); ++i)
    for (std::size_t j = i + 1; j < pl.size(); ++j)
      for (std::size_t k = j + 1; k < pl.size(); ++k) {
        Mat3 A;
        A << pl[i].n.transpose(), pl[j].n.transpose(), pl[k].n.transpose();
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Vec3 v = A.fullPivLu().solve(Vec3(pl[i].c, pl[j].c, pl[k].c));
        bool inside = true;
        for (const auto& q : pl) inside = inside && q.n.dot(v) <= q.c + tol;
        if (!inside) continue;
        bool dup = false;
        for (const auto& w : m.vertices) dup = dup || (w - v).norm() < 1e3 * tol;
        if (!dup) m.vertices.push_back(v);
      }

  // Faces: the vertices on each plane, in order round their centroid, fanned.
  for (const auto& q : pl) {
    std::vector<int> on;
    for (std::size_t v = 0; v < m.vertices.size(); ++v)
      if (std::abs(q.n.dot(m.vertices[v]) - q.c) < 1e3 * tol) on.push_back(static_cast<int>(v));
    if (on.size() < 3) throw std::logic_error("make_ridger: a face has fewer than 3 corners");
    Vec3 cen = Vec3::Zero();
    for (int v : on) cen += m.vertices[v];
    cen /= static_cast<double>(on.size());
    const Vec3 e1 = (m.vertices[on[0]] - cen).normalized(), e2 = q.n.cross(e1);
    std::sort(on.begin(), on.end(), [&](int a, int b) {
      const Vec3 da = m.vertices[a] - cen, db = m.vertices[b] - cen;
      return std::atan2(da.dot(e2), da.dot(e1)) < std::atan2(db.dot(e2), db.dot(e1));
    });
    for (std::size_t t = 1; t + 1 < on.size(); ++t) m.triangles.push_back({on[0], on[t], on[t + 1]});
  }
  orient_outward(m);
  TriangleMesh out = subdivide_triangles(m, p.subdivisions);
  if (drop_degenerate_triangles(out) != 0)
    throw std::logic_error("make_ridger: produced degenerate triangles");
  return out;
}

std::string describe(const RidgerParams& p) {
  std::ostringstream o;
  o << "style = ridger\n"
    << "width = " << p.width << " m\n"
    << "depth = " << p.depth << " m\n"
    << "rake_deg = " << p.rake_deg << "\n"
    << "sweep_deg = " << p.sweep_deg << "\n"
    << "top = " << p.top << " m\n"
    << "tail = " << p.tail << " m\n"
    << "subdivisions = " << p.subdivisions << "\n"
    << "face_deg = " << face_deg(p) << " (derived)\n"
    << "length = " << ridger_length(p) << " m (derived)\n";
  return o.str();
}

}  // namespace tool
