#include "tool/shovel.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace tool {
namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Ear clipping of a simple polygon given in 2D (any orientation). Returns index triples into
// `poly`, counter-clockwise in 2D.
std::vector<std::array<int, 3>> ear_clip(const std::vector<Vec2>& pts) {
  const int n = static_cast<int>(pts.size());
  std::vector<int> ring(n);
  double area2 = 0.0;
  for (int i = 0; i < n; ++i) {
    ring[i] = i;
    area2 += cross2(pts[i], pts[(i + 1) % n]);
  }
  if (area2 < 0.0) std::reverse(ring.begin(), ring.end());
  std::vector<std::array<int, 3>> tris;
  auto inside_or_on = [&](const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
    return cross2(b - a, p - a) >= 0.0 && cross2(c - b, p - b) >= 0.0 &&
           cross2(a - c, p - c) >= 0.0;
  };
  int guard = 0;
  while (ring.size() > 3) {
    const int m = static_cast<int>(ring.size());
    bool clipped = false;
    for (int i = 0; i < m && !clipped; ++i) {
      const int ip = ring[(i + m - 1) % m], ic = ring[i], in = ring[(i + 1) % m];
      const Vec2 &a = pts[ip], &b = pts[ic], &c = pts[in];
      if (cross2(b - a, c - b) <= 0.0) continue;  // reflex or collinear
      bool blocked = false;
      for (int j : ring)
        if (j != ip && j != ic && j != in && inside_or_on(pts[j], a, b, c)) {
          blocked = true;
          break;
        }
      if (blocked) continue;
      tris.push_back({ip, ic, in});
      ring.erase(ring.begin() + i);
      clipped = true;
    }
    if (!clipped || ++guard > 10 * n) throw std::logic_error("make_shovel: ear clipping failed");
  }
  tris.push_back({ring[0], ring[1], ring[2]});
  return tris;
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("shovel parameters: ") + what);
}

}  // namespace

void check(const ShovelParams& p) {
  require(p.width > 0 && p.depth > 0 && p.share_length > 0 && p.wing_chord > 0,
          "width, depth, share_length and wing_chord must be positive");
  require(p.rake_deg > 0 && p.rake_deg < 80, "rake_deg must be in (0, 80)");
  require(p.sweep_deg > 10 && p.sweep_deg < 85, "sweep_deg must be in (10, 85)");
  require(p.wing_tilt_deg >= 0 && p.wing_tilt_deg < 60, "wing_tilt_deg must be in [0, 60)");
  require(p.edge_thickness > 0 && p.thickness >= p.edge_thickness,
          "need 0 < edge_thickness <= thickness");
  require(p.shank_thickness > 0 && p.shank_thickness < p.width, "shank_thickness out of range");
  require(p.shank_offset > 0 && p.shank_nose > 0 && p.shank_length > p.shank_nose,
          "need shank_offset > 0 and shank_length > shank_nose > 0");
  require(p.shank_offset + p.shank_length < p.share_length,
          "shank_offset + shank_length must be less than share_length (shank stands on the share)");
  require(p.subdivisions >= 1 && p.subdivisions <= 20, "subdivisions must be in [1, 20]");
  const double h = p.width / 2, a = h / std::tan(p.sweep_deg * std::numbers::pi / 180);
  const double ys = p.shank_thickness / 2;
  // The shank's side corners must lie inside the share's plan outline.
  const double x_lead = -a * ys / h;
  const double x_back = -p.share_length + (p.share_length - (a + p.wing_chord)) * ys / h;
  require(-(p.shank_offset + p.shank_nose) < x_lead,
          "shank nose corners lie in front of the leading edge (increase shank_offset)");
  require(-(p.shank_offset + p.shank_length) > x_back,
          "shank back lies behind the share's back edge (shorten the shank)");
}

TriangleMesh make_shovel(const ShovelParams& p) {
  check(p);
  const double deg = std::numbers::pi / 180;
  const double h = p.width / 2;
  const double a = h / std::tan(p.sweep_deg * deg);
  const double tr = std::tan(p.rake_deg * deg), tt = std::tan(p.wing_tilt_deg * deg);
  const double lead_len = std::hypot(a, h);
  // Plate thickness: affine in the distance from the leading-edge line (inward normal (−h,−a)).
  const double dist_back = p.share_length * h / lead_len;
  const double kthick = (p.thickness - p.edge_thickness) / dist_back;
  auto z_top = [&](double x, double y) { return -tr * x - tt * std::abs(y); };  // tip top at 0
  auto thick = [&](double x, double y) {
    return p.edge_thickness + kthick * (-h * x - a * std::abs(y)) / lead_len;
  };

  // Plan-view points (left half, y ≥ 0; the right half mirrors y).
  const double ys = p.shank_thickness / 2;
  const double xn = -p.shank_offset, xsf = -(p.shank_offset + p.shank_nose),
               xsb = -(p.shank_offset + p.shank_length);
  const Vec2 TIP(0, 0), FC(-a, h), RC(-(a + p.wing_chord), h), BC(-p.share_length, 0),
      P1(xsb, 0), SB(xsb, ys), SF(xsf, ys), N(xn, 0);

  TriangleMesh m;
  auto top = [&](const Vec2& q) {
    m.vertices.emplace_back(q.x(), q.y(), z_top(q.x(), q.y()));
    return static_cast<int>(m.vertices.size()) - 1;
  };
  auto bottom = [&](const Vec2& q) {
    m.vertices.emplace_back(q.x(), q.y(), z_top(q.x(), q.y()) - thick(q.x(), q.y()));
    return static_cast<int>(m.vertices.size()) - 1;
  };
  auto mirror = [](const Vec2& q) { return Vec2(q.x(), -q.y()); };

  // Upper surface vertices. Centre-line points are shared by both halves.
  const int tTIP = top(TIP), tBC = top(BC), tP1 = top(P1), tN = top(N);
  const int tFC[2] = {top(FC), top(mirror(FC))}, tRC[2] = {top(RC), top(mirror(RC))},
            tSB[2] = {top(SB), top(mirror(SB))}, tSF[2] = {top(SF), top(mirror(SF))};
  // Lower surface vertices.
  const int bTIP = bottom(TIP), bBC = bottom(BC);
  const int bFC[2] = {bottom(FC), bottom(mirror(FC))}, bRC[2] = {bottom(RC), bottom(mirror(RC))};

  auto add_polygon = [&](const std::vector<int>& ids) {  // planar, not vertical: clip in xy
    std::vector<Vec2> pts;
    for (int id : ids) pts.push_back(m.vertices[id].head<2>());
    for (const auto& t : ear_clip(pts)) m.triangles.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
  };
  auto add_quad = [&](int q0, int q1, int q2, int q3) {  // a planar quad, in ring order
    m.triangles.push_back({q0, q1, q2});
    m.triangles.push_back({q0, q2, q3});
  };

  for (int s = 0; s < 2; ++s) {
    // Upper surface of the wing, with the shank's footprint cut out.
    add_polygon({tTIP, tFC[s], tRC[s], tBC, tP1, tSB[s], tSF[s], tN});
    // Lower surface.
    add_polygon({bTIP, bFC[s], bRC[s], bBC});
    // Side walls round the outline: leading edge, wing tip, back edge.
    add_quad(tTIP, tFC[s], bFC[s], bTIP);
    add_quad(tFC[s], tRC[s], bRC[s], bFC[s]);
    add_quad(tRC[s], tBC, bBC, bRC[s]);
  }

  // Shank: a vertical prism over the footprint N, SF, SB, P1, SB', SF', standing on the share.
  // Its top ring is placed after the vertical shift below.
  const std::vector<int> ring = {tN, tSF[0], tSB[0], tP1, tSB[1], tSF[1]};

  // Shift so that the lowest point (of the lower surface) is at z = −depth.
  double zmin = 0.0;
  for (const auto& v : m.vertices) zmin = std::min(zmin, v.z());
  for (auto& v : m.vertices) v.z() += -p.depth - zmin;

  std::vector<int> up;
  for (int id : ring) {
    m.vertices.emplace_back(m.vertices[id].x(), m.vertices[id].y(), p.shank_top);
    up.push_back(static_cast<int>(m.vertices.size()) - 1);
  }
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const std::size_t j = (i + 1) % ring.size();
    add_quad(ring[i], ring[j], up[j], up[i]);
  }
  // Top cap: fan from the nose (the back edge has the collinear centre point P1').
  for (std::size_t i = 1; i + 1 < up.size(); ++i) m.triangles.push_back({up[0], up[i], up[i + 1]});

  orient_outward(m);
  TriangleMesh out = subdivide_triangles(m, p.subdivisions);
  if (drop_degenerate_triangles(out) != 0)
    throw std::logic_error("make_shovel: produced degenerate triangles");
  return out;
}

std::string describe(const ShovelParams& p) {
  std::ostringstream o;
  o << "width = " << p.width << " m\n"
    << "depth = " << p.depth << " m\n"
    << "rake_deg = " << p.rake_deg << "\n"
    << "sweep_deg = " << p.sweep_deg << "\n"
    << "wing_tilt_deg = " << p.wing_tilt_deg << "\n"
    << "share_length = " << p.share_length << " m\n"
    << "wing_chord = " << p.wing_chord << " m\n"
    << "thickness = " << p.thickness << " m\n"
    << "edge_thickness = " << p.edge_thickness << " m\n"
    << "shank_thickness = " << p.shank_thickness << " m\n"
    << "shank_offset = " << p.shank_offset << " m\n"
    << "shank_length = " << p.shank_length << " m\n"
    << "shank_nose = " << p.shank_nose << " m\n"
    << "shank_top = " << p.shank_top << " m\n"
    << "subdivisions = " << p.subdivisions << "\n";
  return o.str();
}

}  // namespace tool
