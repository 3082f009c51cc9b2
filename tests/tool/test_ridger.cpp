// The ridger (tool/ridger.hpp), the default shovel's kind, and the checked-in
// meshes/shovel_default.stl.
#include "tool/mesh.hpp"
#include "tool/ridger.hpp"
#include "tests/tool/stl_is_current.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <numbers>

using tool::TriangleMesh;
using tool::Vec3;

namespace {

constexpr double kDeg = std::numbers::pi / 180;

// Independent volume: midpoint quadrature over the plan of the body's height above its sole,
// written from the definition (below both wing planes and the top, within the sides and back).
double volume_by_quadrature(const tool::RidgerParams& p, double h) {
  const double tb = std::tan(tool::face_deg(p) * kDeg);
  const double s = std::sin(p.sweep_deg * kDeg), c = std::cos(p.sweep_deg * kDeg);
  const double L = tool::ridger_length(p);
  double v = 0;
  for (double x = -L + h / 2; x < 0; x += h)
    for (double y = -p.width / 2 + h / 2; y < p.width / 2; y += h) {
      const double behind = std::min(-x * s - y * c, -x * s + y * c);  // behind both cutting edges
      const double height = std::min(p.depth + p.top, tb * behind);
      if (height > 0) v += height * h * h;
    }
  return v;
}

}  // namespace

TEST_CASE("tool_ridger_default_is_closed_convex_and_to_size", "[tool][ridger]") {
  const tool::RidgerParams p;
  TriangleMesh m = tool::make_ridger(p);
  const auto r = tool::validate_mesh(m, "ridger");
  CHECK(r.topology.closed());
  CHECK(r.topology.misoriented_edges == 0);
  CHECK(r.warnings.empty());
  REQUIRE(r.solid);
  CHECK(r.bounds.min().z() == Approx(-0.18).margin(1e-12));
  CHECK(r.bounds.max().z() == Approx(0.08).margin(1e-12));
  CHECK(r.bounds.max().y() == Approx(0.1225).margin(1e-12));
  CHECK(r.bounds.min().y() == Approx(-0.1225).margin(1e-12));
  CHECK(r.bounds.max().x() == Approx(0.0).margin(1e-12));   // the tip
  CHECK(r.bounds.min().x() == Approx(-tool::ridger_length(p)).margin(1e-12));
  // rake 30° on the centre line, 45° sweep: each wing face rises at atan(tan 30° / sin 45°)
  CHECK(tool::face_deg(p) == Approx(std::atan(std::tan(30 * kDeg) * std::numbers::sqrt2) / kDeg));
  // convex and outward: every vertex lies on the inner side of every triangle's plane
  double worst = -1;
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    const Vec3 n = (b - a).cross(c - a).normalized();
    for (const auto& v : m.vertices) worst = std::max(worst, n.dot(v - a));
  }
  CHECK(worst < 1e-12);
  CHECK(r.solid->volume == Approx(volume_by_quadrature(p, 0.5e-3)).epsilon(2e-3));
}

TEST_CASE("tool_ridger_wings_face_forward_outward_and_up_at_the_rake", "[tool][ridger]") {
  const tool::RidgerParams p;
  const TriangleMesh m = tool::make_ridger(p);
  const double face = tool::face_deg(p);
  double area_left = 0, area_right = 0;
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    const Vec3 cr = (b - a).cross(c - a);
    const Vec3 n = cr.normalized();
    if (n.x() <= 1e-9) continue;   // only the wings face forward
    CHECK(std::acos(n.z()) / kDeg == Approx(face).epsilon(1e-9));
    // the normal's plan direction is perpendicular to the 45° cutting edge, outward
    CHECK(std::abs(n.y()) == Approx(n.x() / std::tan(p.sweep_deg * kDeg)).epsilon(1e-9));
    (n.y() > 0 ? area_left : area_right) += 0.5 * cr.norm();
  }
  CHECK(area_left > 0.05);   // m²: each wing spans the whole working depth
  CHECK(area_left == Approx(area_right).epsilon(1e-9));
  // the shin (centre line of the wings) reaches the top at x = −(depth + top) / tan(rake)
  const double xs = -(p.depth + p.top) / std::tan(p.rake_deg * kDeg);
  bool found = false;
  for (const auto& v : m.vertices)
    found = found || (std::abs(v.x() - xs) < 1e-12 && std::abs(v.y()) < 1e-12 && std::abs(v.z() - p.top) < 1e-12);
  CHECK(found);
}

TEST_CASE("tool_ridger_parameters", "[tool][ridger]") {
  tool::RidgerParams p;
  p.width = 0.3;
  p.depth = 0.2;
  p.rake_deg = 45;
  p.subdivisions = 1;
  TriangleMesh m = tool::make_ridger(p);
  const auto r = tool::validate_mesh(m, "variant");
  CHECK(r.topology.closed());
  REQUIRE(r.solid);
  CHECK(r.bounds.max().y() == Approx(0.15));
  CHECK(r.bounds.min().z() == Approx(-0.2));
  CHECK(r.solid->volume == Approx(volume_by_quadrature(p, 0.5e-3)).epsilon(2e-3));
  CHECK(m.size() * 16 == tool::make_ridger(tool::RidgerParams{}).size());   // n² subdivision
  for (auto bad : {+[](tool::RidgerParams& q) { q.rake_deg = 5; }, +[](tool::RidgerParams& q) { q.top = 0; },
                   +[](tool::RidgerParams& q) { q.width = std::numeric_limits<double>::quiet_NaN(); },
                   +[](tool::RidgerParams& q) { q.tail = 0; }, +[](tool::RidgerParams& q) { q.subdivisions = 0; }}) {
    tool::RidgerParams q;
    bad(q);
    CHECK_THROWS_AS(tool::make_ridger(q), std::invalid_argument);
  }
}

TEST_CASE("tool_ridger_default_stl_is_current", "[tool][ridger]") {
  // meshes/shovel_default.stl must be what `gen-shovel` writes with its defaults.
  check_stl_is_current("meshes/shovel_default.stl", tool::make_ridger());
}
