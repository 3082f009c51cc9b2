// The parametric flat winged share (tool/shovel.hpp) and the checked-in meshes/share_v.stl.
#include "tool/mesh.hpp"
#include "tool/shovel.hpp"
#include "tests/tool/stl_is_current.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using tool::Mat3;
using tool::TriangleMesh;
using tool::Vec3;

namespace {

struct RayIntegral {
  double volume = 0;
  Vec3 first = Vec3::Zero();   // ∫ x dV
  Mat3 second = Mat3::Zero();  // ∫ x xᵀ dV
};

// Independent estimate of the solid's moments: midpoint quadrature over a grid of vertical
// lines with cells of h × h from the bounding box's low corner; along each line the solid's
// extent comes from the crossings with the triangles (leaving through an upward-facing
// triangle, entering through a downward-facing one) and is integrated exactly in z. The cell
// size should put the shank's side walls on cell boundaries, or the 20 mm shank is sampled
// with an aliasing error of up to h / 20 mm.
RayIntegral ray_integrate(const TriangleMesh& m, double h) {
  Eigen::AlignedBox3d box;
  for (const auto& v : m.vertices) box.extend(v);
  const double x0 = box.min().x(), y0 = box.min().y();
  const int nx = static_cast<int>(std::lround((box.max().x() - x0) / h));
  const int ny = static_cast<int>(std::lround((box.max().y() - y0) / h));
  const int n = std::max(nx, ny);  // index stride
  const double hx = h, hy = h;
  // Per line: Σ ±z, Σ ±z²/2, Σ ±z³/3 (signed by the crossing direction).
  std::vector<Eigen::Vector3d> acc(static_cast<std::size_t>(n) * n, Eigen::Vector3d::Zero());
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    const double nz = (b - a).cross(c - a).z();
    if (std::abs(nz) < 1e-15) continue;  // vertical walls: no vertical crossings
    const double sign = nz > 0 ? 1.0 : -1.0;
    const double xmin = std::min({a.x(), b.x(), c.x()}), xmax = std::max({a.x(), b.x(), c.x()});
    const double ymin = std::min({a.y(), b.y(), c.y()}), ymax = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, int(std::floor((xmin - x0) / hx - 0.5))), i1 = std::min(nx - 1, int(std::ceil((xmax - x0) / hx)));
    const int j0 = std::max(0, int(std::floor((ymin - y0) / hy - 0.5))), j1 = std::min(ny - 1, int(std::ceil((ymax - y0) / hy)));
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j) {
        // Slightly irrational offsets keep the lines off shared edges.
        const double x = x0 + (i + 0.5 + 1e-7 * std::numbers::sqrt2) * hx;
        const double y = y0 + (j + 0.5 + 1e-7 * std::numbers::pi) * hy;
        const double d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
        const double l1 = ((b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y)) / d;
        const double l2 = ((c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y)) / d;
        const double l3 = 1 - l1 - l2;
        if (l1 < 0 || l2 < 0 || l3 < 0) continue;
        const double z = l1 * a.z() + l2 * b.z() + l3 * c.z();
        acc[i * n + j] += sign * Eigen::Vector3d(z, z * z / 2, z * z * z / 3);
      }
  }
  RayIntegral r;
  const double dA = hx * hy;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = x0 + (i + 0.5) * hx, y = y0 + (j + 0.5) * hy;
      const auto& s = acc[i * n + j];
      const double len = s[0], zm = s[1], zz = s[2];
      r.volume += len * dA;
      r.first += Vec3(x * len, y * len, zm) * dA;
      Mat3 q;
      q << x * x * len, x * y * len, x * zm, x * y * len, y * y * len, y * zm, x * zm, y * zm, zz;
      r.second += q * dA;
    }
  return r;
}

}  // namespace

TEST_CASE("tool_shovel_default_is_closed_outward_and_to_size", "[tool][shovel]") {
  const tool::ShovelParams p;
  TriangleMesh m = tool::make_shovel(p);
  CHECK(m.size() < 2000);
  const auto r = tool::validate_mesh(m, "shovel");
  CHECK(r.degenerate_dropped == 0);
  CHECK(r.topology.boundary_edges == 0);
  CHECK(r.topology.non_manifold_edges == 0);
  CHECK(r.topology.misoriented_edges == 0);
  CHECK(r.warnings.empty());
  REQUIRE(r.solid);
  CHECK(r.solid->volume > 0);
  // Frame and dimensions: tip at x = 0, 245 mm across, 180 mm deep, shank top at +0.25 m.
  CHECK(r.bounds.max().x() == Approx(0.0).margin(1e-12));
  CHECK(r.bounds.max().y() == Approx(0.1225).epsilon(1e-12));
  CHECK(r.bounds.min().y() == Approx(-0.1225).epsilon(1e-12));
  CHECK(r.bounds.min().z() == Approx(-0.18).epsilon(1e-12));
  CHECK(r.bounds.max().z() == Approx(0.25).epsilon(1e-12));
  // Symmetric about y = 0.
  CHECK(std::abs(r.solid->centroid.y()) < 1e-12);
  CHECK(std::abs(r.solid->inertia(0, 1)) < 1e-12);
  // The upper surface rises backwards along the centre line at the rake angle: the centre-line
  // vertices in front of the shank lie on z = −depth + edge_thickness + tan(rake)·(−x).
  const double tr = std::tan(p.rake_deg * std::numbers::pi / 180);
  int ridge = 0;
  for (const auto& v : m.vertices)
    if (v.y() == 0.0 && v.x() > -p.shank_offset && v.x() < 0.0 &&
        v.z() > -p.depth + p.edge_thickness - tr * v.x() - 1e-4) {
      CHECK(v.z() == Approx(-p.depth + p.edge_thickness - tr * v.x()).epsilon(1e-12));
      ++ridge;
    }
  CHECK(ridge >= 3);
  // The wings' upper faces lean forward and outward, so soil is thrown to both sides.
  const double tt = std::tan(p.wing_tilt_deg * std::numbers::pi / 180);
  double left = 0, right = 0;
  for (std::size_t t = 0; t < m.size(); ++t) {
    const Vec3 n = m.unit_normal(t);
    const double area = 0.5 * m.area_vector(t).norm();
    if ((n - Vec3(tr, tt, 1).normalized()).norm() < 1e-9) left += area;
    if ((n - Vec3(tr, -tt, 1).normalized()).norm() < 1e-9) right += area;
  }
  CHECK(left > 0.005);  // m², most of a wing
  CHECK(left == Approx(right).epsilon(1e-9));
}

TEST_CASE("tool_shovel_mass_properties_vs_ray_quadrature", "[tool][shovel]") {
  const TriangleMesh m = tool::make_shovel();
  const auto mp = tool::mass_properties(m, 1.0);
  const auto q = ray_integrate(m, 0.25e-3);  // 0.25 mm: shank walls on cell boundaries
  CHECK(q.volume == Approx(mp.volume).epsilon(1e-4));  // seen: 6e-6
  const Vec3 cq = q.first / q.volume;
  CHECK((cq - mp.centroid).norm() < 5e-5);  // m; seen: 7e-6
  const Mat3 cov = q.second - q.volume * cq * cq.transpose();
  const Mat3 inertia_q = cov.trace() * Mat3::Identity() - cov;
  CHECK((inertia_q - mp.inertia).norm() < 1e-3 * mp.inertia.norm());  // seen: 8e-5
  // And a check of scale: a plausible steel mass for a 245 mm trenching shovel.
  CHECK(7850 * mp.volume > 3.0);
  CHECK(7850 * mp.volume < 12.0);
}

TEST_CASE("tool_shovel_parameters", "[tool][shovel]") {
  tool::ShovelParams p;
  p.rake_deg = 25;
  p.width = 0.3;
  p.depth = 0.2;
  p.subdivisions = 1;
  TriangleMesh m = tool::make_shovel(p);
  const auto r = tool::validate_mesh(m, "variant");
  CHECK(r.topology.closed());
  REQUIRE(r.solid);
  CHECK(r.solid->volume > 0);
  CHECK(r.bounds.max().y() == Approx(0.15));
  CHECK(r.bounds.min().z() == Approx(-0.2));
  CHECK(m.size() * 16 == tool::make_shovel(tool::ShovelParams{}).size());  // n² subdivision
  p.shank_offset = 0.001;  // with a short nose its corners are in front of the cutting edge
  p.shank_nose = 0.002;
  CHECK_THROWS_AS(tool::make_shovel(p), std::invalid_argument);
  p = {};
  p.edge_thickness = 0.02;  // thicker than the back
  CHECK_THROWS_AS(tool::make_shovel(p), std::invalid_argument);
}

TEST_CASE("tool_shovel_share_v_stl_is_current", "[tool][shovel]") {
  // The checked-in file must be what `gen-shovel --style share` writes with its defaults.
  check_stl_is_current("meshes/share_v.stl", tool::make_shovel());
}
