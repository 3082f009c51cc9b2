// Closest points and the sphere–mesh contact rule (tool/contact_finder.hpp).
#include "test_meshes.hpp"
#include "tool/closest_point.hpp"
#include "tool/contact_finder.hpp"
#include "tool/shovel.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>

using namespace tool_test;
using tool::FeatureKey;
using tool::FeatureType;
using tool::MeshContactFinder;
using tool::SurfaceContact;

namespace {

std::vector<SurfaceContact> contacts_of(const MeshContactFinder& f, const Vec3& c, double r,
                                        double margin = 0.0) {
  std::vector<int> cand;
  f.candidates(c, r + margin + 0.01, cand);
  std::vector<SurfaceContact> out;
  f.contacts(c, r, cand, out, margin);
  return out;
}

FeatureKey key_of(const TriangleMesh& m, int t, tool::LocalFeature lf) {
  const auto& tri = m.triangles[t];
  const int i = static_cast<int>(lf);
  if (lf == tool::LocalFeature::Face) return {FeatureType::Face, t, -1};
  if (i <= 3) {
    const int a = tri[i - 1], b = tri[i % 3];
    return {FeatureType::Edge, std::min(a, b), std::max(a, b)};
  }
  return {FeatureType::Vertex, tri[i - 4], -1};
}

bool uses(const TriangleMesh& m, int t, const FeatureKey& k) {
  const auto& tri = m.triangles[t];
  auto has = [&](int v) { return tri[0] == v || tri[1] == v || tri[2] == v; };
  switch (k.type) {
    case FeatureType::Face: return t == k.a;
    case FeatureType::Edge: return has(k.a) && has(k.b);
    case FeatureType::Vertex: return has(k.a);
  }
  return false;
}

// Reference implementation of the documented rule by brute force over all triangles.
std::map<FeatureKey, double> brute_force_contacts(const TriangleMesh& m, const Vec3& c,
                                                  double limit) {
  const int n = static_cast<int>(m.size());
  std::vector<FeatureKey> key(n);
  std::vector<double> dist(n);
  for (int t = 0; t < n; ++t) {
    const auto cp = tool::closest_point_on_triangle(c, m.corner(t, 0), m.corner(t, 1), m.corner(t, 2));
    key[t] = key_of(m, t, cp.feature);
    dist[t] = (c - cp.point).norm();
  }
  std::map<FeatureKey, double> out;
  for (int t = 0; t < n; ++t) {
    if (!(dist[t] < limit) || out.count(key[t])) continue;
    bool local_min = true;
    for (int u = 0; u < n && local_min; ++u)
      if (uses(m, u, key[t]) && !(key[u] == key[t])) local_min = false;
    if (local_min) out[key[t]] = dist[t];
  }
  return out;
}

}  // namespace

TEST_CASE("tool_closest_point_on_triangle_vs_sampling", "[tool][contact]") {
  // Independent check of the primitive: the returned point lies on the triangle, no sampled
  // point of the triangle is closer, and c − p is orthogonal to the feature holding p.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int faces = 0, edges = 0, vertices = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng)), c(u(rng), u(rng), u(rng));
    const Vec3 p = 1.5 * Vec3(u(rng), u(rng), u(rng));
    const auto cp = tool::closest_point_on_triangle(p, a, b, c);
    const double d = (p - cp.point).norm();
    double sampled = 1e300;
    const int N = 120;
    for (int i = 0; i <= N; ++i)
      for (int j = 0; i + j <= N; ++j)
        sampled = std::min(sampled, (p - (a + (double(i) / N) * (b - a) + (double(j) / N) * (c - a))).norm());
    CHECK(d <= sampled + 1e-12);
    CHECK(d >= sampled - 0.05);  // grid spacing bound
    const Vec3 r = p - cp.point;
    const Vec3 corner[3] = {a, b, c};
    switch (cp.feature) {
      case tool::LocalFeature::Face:
        ++faces;
        CHECK(std::abs(r.dot(b - a)) < 1e-9);
        CHECK(std::abs(r.dot(c - a)) < 1e-9);
        break;
      case tool::LocalFeature::Edge0:
      case tool::LocalFeature::Edge1:
      case tool::LocalFeature::Edge2: {
        ++edges;
        const int k = static_cast<int>(cp.feature) - 1;
        const Vec3 e = corner[(k + 1) % 3] - corner[k];
        CHECK(std::abs(r.dot(e)) < 1e-9);
        CHECK(((cp.point - corner[k]).cross(e)).norm() < 1e-9);  // on the edge line
        break;
      }
      default: {
        ++vertices;
        const int k = static_cast<int>(cp.feature) - 4;
        CHECK((cp.point - corner[k]).norm() == 0.0);
      }
    }
  }
  // The random set exercises every kind of region.
  CHECK(faces > 10);
  CHECK(edges > 10);
  CHECK(vertices > 10);
}

TEST_CASE("tool_contacts_match_brute_force_near_shovel", "[tool][contact]") {
  const TriangleMesh shovel = tool::make_shovel();
  const MeshContactFinder finder(shovel);
  Eigen::AlignedBox3d box;
  for (const auto& v : shovel.vertices) box.extend(v);
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> ux(box.min().x() - 0.02, box.max().x() + 0.02),
      uy(box.min().y() - 0.02, box.max().y() + 0.02), uz(box.min().z() - 0.02, box.max().z() + 0.02),
      ur(0.002, 0.02);
  int with_contacts = 0, multi = 0, edge_or_vertex = 0;
  std::vector<int> cand;
  std::vector<SurfaceContact> out;
  for (int trial = 0; trial < 3000; ++trial) {
    Vec3 c(ux(rng), uy(rng), uz(rng));
    // Half of the spheres are pulled to the surface so that most of them touch it.
    if (trial % 2 == 0) {
      const auto cl = finder.closest(c);
      c = cl.point + ur(rng) * (c - cl.point).normalized();
    }
    const double r = ur(rng), margin = 0.002, skin = 0.004;
    finder.candidates(c, r + skin, cand);
    // Candidates: exactly the triangles within r + skin.
    std::vector<int> expect;
    for (int t = 0; t < static_cast<int>(shovel.size()); ++t) {
      const auto cp = tool::closest_point_on_triangle(c, shovel.corner(t, 0), shovel.corner(t, 1), shovel.corner(t, 2));
      if ((c - cp.point).norm() <= r + skin) expect.push_back(t);
    }
    REQUIRE(cand == expect);
    finder.contacts(c, r, cand, out, margin);
    const auto ref = brute_force_contacts(shovel, c, r + margin);
    REQUIRE(out.size() == ref.size());
    for (const auto& k : out) {
      INFO("trial " << trial);
      REQUIRE(ref.count(k.feature) == 1);
      CHECK(std::abs(ref.at(k.feature) - k.distance) < 1e-12);
      CHECK(std::abs(k.normal.norm() - 1.0) < 1e-12);
      CHECK((k.point + k.distance * k.normal - c).norm() < 1e-12);
      edge_or_vertex += k.feature.type != FeatureType::Face;
    }
    // The global closest point is never lost.
    const auto cl = finder.closest(c);
    if (cl.distance < r + margin) {
      REQUIRE_FALSE(out.empty());
      CHECK(std::abs(out.front().distance - cl.distance) < 1e-12);
    }
    with_contacts += !out.empty();
    multi += out.size() > 1;
  }
  CHECK(with_contacts > 1000);
  CHECK(multi > 5);
  CHECK(edge_or_vertex > 100);
}

TEST_CASE("tool_contact_shared_diagonal_of_square", "[tool][contact]") {
  const TriangleMesh sq = two_triangle_square();
  const MeshContactFinder finder(sq);
  for (const Vec3& c : {Vec3(0.5, 0.5, 0.1), Vec3(0.3, 0.3, 0.05), Vec3(0.71, 0.71, 0.08)}) {
    const auto out = contacts_of(finder, c, 0.12);
    REQUIRE(out.size() == 1);
    CHECK(out[0].feature == FeatureKey{FeatureType::Edge, 0, 2});
    CHECK((out[0].normal - Vec3::UnitZ()).norm() < 1e-12);
    CHECK(out[0].distance == Approx(c.z()).epsilon(1e-12));
    CHECK((out[0].point - Vec3(c.x(), c.y(), 0)).norm() < 1e-12);
  }
  // Just off the diagonal: one face contact, same normal.
  const auto off = contacts_of(finder, Vec3(0.5, 0.49, 0.1), 0.12);
  REQUIRE(off.size() == 1);
  CHECK(off[0].feature.type == FeatureType::Face);
  CHECK((off[0].normal - Vec3::UnitZ()).norm() < 1e-12);
  // Margin: distance 0.1 against radius 0.095 is a contact only with a margin above 0.005.
  CHECK(contacts_of(finder, Vec3(0.2, 0.6, 0.1), 0.095).empty());
  CHECK(contacts_of(finder, Vec3(0.2, 0.6, 0.1), 0.095, 0.006).size() == 1);
  CHECK(contacts_of(finder, Vec3(0.2, 0.6, 0.1), 0.095, 0.004).empty());
}

TEST_CASE("tool_contact_slides_over_convex_cube_edge", "[tool][contact]") {
  const TriangleMesh cube = unit_cube();
  const MeshContactFinder finder(cube);
  const double r = 0.1, gap = 0.08;  // constant gap to the surface along the path
  // Path: along the top (over its diagonal), round the edge x = 1, z = 1, down the +x face.
  std::vector<Vec3> path;
  const double y = 0.37;
  const int n = 400;
  for (int i = 0; i <= n; ++i) path.emplace_back(0.2 + 0.8 * i / n, y, 1 + gap);
  for (int i = 1; i <= n; ++i) {
    const double th = (std::numbers::pi / 2) * i / n;
    path.emplace_back(1 + gap * std::sin(th), y, 1 + gap * std::cos(th));
  }
  for (int i = 1; i <= n; ++i) path.emplace_back(1 + gap, y, 1 - 0.8 * i / n);
  // And a straight run at constant height across the edge (the gap grows beyond the edge).
  std::vector<Vec3> line;
  for (int i = 0; i <= n; ++i) line.emplace_back(0.8 + 0.28 * i / n, 0.61, 1 + gap);

  for (const auto* p : {&path, &line}) {
    std::vector<SurfaceContact> prev;
    int kinds[3] = {0, 0, 0};
    for (std::size_t i = 0; i < p->size(); ++i) {
      const auto out = contacts_of(finder, (*p)[i], r + 0.1);
      INFO("step " << i << " at " << (*p)[i].transpose());
      REQUIRE(out.size() == 1);
      ++kinds[static_cast<int>(out[0].feature.type)];
      if (p == &path) CHECK(out[0].distance == Approx(gap).epsilon(1e-12));
      if (!prev.empty()) {
        const double step = ((*p)[i] - (*p)[i - 1]).norm();
        // A normal from a point at distance ≥ gap turns by at most step/gap per step.
        CHECK((out[0].normal - prev[0].normal).norm() <= 1.0001 * step / gap + 1e-12);
        CHECK(std::abs(out[0].distance - prev[0].distance) <= step + 1e-12);
      }
      prev = out;
    }
    CHECK(kinds[0] > 0);  // faces
    CHECK(kinds[1] > 0);  // the convex edge (and the top diagonal)
  }
  // Round the edge the normal has rotated from +z to +x.
  CHECK((contacts_of(finder, path.front(), 0.2)[0].normal - Vec3::UnitZ()).norm() < 1e-12);
  CHECK((contacts_of(finder, path.back(), 0.2)[0].normal - Vec3::UnitX()).norm() < 1e-12);
  const auto mid = contacts_of(finder, path[n + n / 2], 0.2);
  REQUIRE(mid.size() == 1);
  CHECK(mid[0].feature == FeatureKey{FeatureType::Edge, 5, 7});  // (1,0,1)–(1,1,1)
  CHECK((mid[0].normal - Vec3(1, 0, 1).normalized()).norm() < 1e-12);
}

TEST_CASE("tool_contact_cube_corner_and_inside", "[tool][contact]") {
  const TriangleMesh cube = unit_cube();
  const MeshContactFinder finder(cube);
  const auto corner = contacts_of(finder, Vec3(1.05, 1.05, 1.05), 0.1);
  REQUIRE(corner.size() == 1);
  CHECK(corner[0].feature == FeatureKey{FeatureType::Vertex, 7, -1});
  CHECK((corner[0].normal - Vec3(1, 1, 1).normalized()).norm() < 1e-12);
  CHECK_FALSE(corner[0].back_side);
  // A centre just inside the top face: one contact, flagged as behind the surface.
  const auto inside = contacts_of(finder, Vec3(0.4, 0.3, 0.97), 0.1);
  REQUIRE(inside.size() == 1);
  CHECK(inside[0].back_side);
  CHECK(inside[0].distance == Approx(0.03));
  CHECK((inside[0].normal + Vec3::UnitZ()).norm() < 1e-12);  // towards the centre: downwards
}

TEST_CASE("tool_contact_concave_corner_two_faces", "[tool][contact]") {
  SECTION("floor and wall") {
    // Floor z = 0 (x, y ∈ [0, 1]) and wall x = 0 (y, z ∈ [0, 1]) meeting in a concave edge.
    TriangleMesh m;
    m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0, 1, 1)};
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
    const MeshContactFinder finder(m);
    const auto out = contacts_of(finder, Vec3(0.08, 0.4, 0.08), 0.1);
    REQUIRE(out.size() == 2);
    std::set<std::pair<long, long>> normals;
    for (const auto& c : out) {
      CHECK(c.feature.type == FeatureType::Face);
      CHECK(c.distance == Approx(0.08));
      normals.insert({std::lround(c.normal.x()), std::lround(c.normal.z())});
    }
    CHECK(normals == std::set<std::pair<long, long>>{{1, 0}, {0, 1}});
  }
  SECTION("shank side and wing surface of the shovel") {
    const tool::ShovelParams p;
    const TriangleMesh shovel = tool::make_shovel(p);
    const MeshContactFinder finder(shovel);
    // Beside the shank's +y side (y = 0.01), above the left wing: the wing surface there has
    // normal ∝ (tan rake, tan tilt, 1) and passes through the tip's upper edge.
    const double tr = std::tan(p.rake_deg * std::numbers::pi / 180);
    const double tt = std::tan(p.wing_tilt_deg * std::numbers::pi / 180);
    const Vec3 n = Vec3(tr, tt, 1).normalized();
    const double x = -0.09, y = 0.01 + 0.004;
    const double z_surface = -p.depth + p.edge_thickness - tr * x - tt * y;
    const Vec3 c = Vec3(x, y, z_surface) + 0.004 / n.z() * Vec3::UnitZ();
    const auto out = contacts_of(finder, c, 0.006);
    REQUIRE(out.size() == 2);
    int wall = 0, wing = 0;
    for (const auto& k : out) {
      CHECK(k.feature.type != FeatureType::Vertex);
      if ((k.normal - Vec3::UnitY()).norm() < 1e-9) ++wall;
      if ((k.normal - n).norm() < 1e-9) ++wing;
    }
    CHECK(wall == 1);
    CHECK(wing == 1);
  }
}
