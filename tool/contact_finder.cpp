// The only translation unit with CGAL headers (AABB tree), to keep builds fast.
#include "tool/contact_finder.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace tool {

struct MeshContactFinder::Tree {
  using K = CGAL::Simple_cartesian<double>;
  using Triangle = K::Triangle_3;
  using Iterator = std::vector<Triangle>::const_iterator;
  using Primitive = CGAL::AABB_triangle_primitive<K, Iterator>;
  using Traits = CGAL::AABB_traits<K, Primitive>;
  using AABB = CGAL::AABB_tree<Traits>;

  std::vector<Triangle> triangles;  // must outlive the tree (primitives hold iterators)
  AABB tree;
  double box_pad = 0.0;             // absolute padding of query boxes (rounding safety)
  double coincide_tol = 0.0;        // two contact points closer than this are one point
};

namespace {

FeatureKey global_key(const TriangleMesh& m, int t, LocalFeature f) {
  const auto& tri = m.triangles[t];
  switch (f) {
    case LocalFeature::Face: return {FeatureType::Face, t, -1};
    case LocalFeature::Edge0:
    case LocalFeature::Edge1:
    case LocalFeature::Edge2: {
      const int k = static_cast<int>(f) - static_cast<int>(LocalFeature::Edge0);
      const int a = tri[k], b = tri[(k + 1) % 3];
      return {FeatureType::Edge, std::min(a, b), std::max(a, b)};
    }
    default: {
      const int k = static_cast<int>(f) - static_cast<int>(LocalFeature::Vertex0);
      return {FeatureType::Vertex, tri[k], -1};
    }
  }
}

TriangleClosest closest_on(const TriangleMesh& m, int t, const Vec3& c) {
  return closest_point_on_triangle(c, m.corner(t, 0), m.corner(t, 1), m.corner(t, 2));
}

}  // namespace

MeshContactFinder::MeshContactFinder(TriangleMesh mesh)
    : mesh_(std::move(mesh)), tree_(std::make_unique<Tree>()) {
  const int nt = static_cast<int>(mesh_.size());
  const int nv = static_cast<int>(mesh_.vertices.size());
  if (nt == 0) throw MeshError("MeshContactFinder: the mesh has no triangles");

  // Vertex → triangles (CSR).
  vertex_tri_start_.assign(nv + 1, 0);
  for (const auto& t : mesh_.triangles)
    for (int k : t) ++vertex_tri_start_[k + 1];
  for (int v = 0; v < nv; ++v) vertex_tri_start_[v + 1] += vertex_tri_start_[v];
  vertex_tris_.resize(vertex_tri_start_[nv]);
  {
    std::vector<int> fill(vertex_tri_start_.begin(), vertex_tri_start_.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int k : mesh_.triangles[t]) vertex_tris_[fill[k]++] = t;
  }

  // Edges: ids, and edge → triangles (CSR).
  std::unordered_map<std::uint64_t, int> edge_id;
  edge_id.reserve(3 * nt);
  edge_of_tri_.resize(3 * nt);
  std::vector<int> edge_count;
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      int a = mesh_.triangles[t][k], b = mesh_.triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      const std::uint64_t key = (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
      auto [it, inserted] = edge_id.emplace(key, static_cast<int>(edge_count.size()));
      if (inserted) edge_count.push_back(0);
      ++edge_count[it->second];
      edge_of_tri_[3 * t + k] = it->second;
    }
  const int ne = static_cast<int>(edge_count.size());
  edge_tri_start_.assign(ne + 1, 0);
  for (int e = 0; e < ne; ++e) edge_tri_start_[e + 1] = edge_tri_start_[e] + edge_count[e];
  edge_tris_.resize(edge_tri_start_[ne]);
  {
    std::vector<int> fill(edge_tri_start_.begin(), edge_tri_start_.end() - 1);
    for (int t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k) edge_tris_[fill[edge_of_tri_[3 * t + k]]++] = t;
  }

  // Normals: faces; edges (sum of the face normals); vertices (angle-weighted).
  face_normal_.resize(nt);
  for (int t = 0; t < nt; ++t) face_normal_[t] = mesh_.unit_normal(t);
  edge_pseudo_normal_.assign(ne, Vec3::Zero());
  vertex_pseudo_normal_.assign(nv, Vec3::Zero());
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      edge_pseudo_normal_[edge_of_tri_[3 * t + k]] += face_normal_[t];
      const Vec3 u = (mesh_.corner(t, (k + 1) % 3) - mesh_.corner(t, k)).normalized();
      const Vec3 w = (mesh_.corner(t, (k + 2) % 3) - mesh_.corner(t, k)).normalized();
      const double angle = std::acos(std::clamp(u.dot(w), -1.0, 1.0));
      vertex_pseudo_normal_[mesh_.triangles[t][k]] += angle * face_normal_[t];
    }
  for (auto& n : edge_pseudo_normal_)
    if (n.norm() > 0) n.normalize();
  for (auto& n : vertex_pseudo_normal_)
    if (n.norm() > 0) n.normalize();

  // AABB tree.
  Eigen::AlignedBox3d box;
  tree_->triangles.reserve(nt);
  for (int t = 0; t < nt; ++t) {
    const Vec3 &a = mesh_.corner(t, 0), &b = mesh_.corner(t, 1), &c = mesh_.corner(t, 2);
    box.extend(a).extend(b).extend(c);
    tree_->triangles.emplace_back(Tree::K::Point_3(a.x(), a.y(), a.z()),
                                  Tree::K::Point_3(b.x(), b.y(), b.z()),
                                  Tree::K::Point_3(c.x(), c.y(), c.z()));
  }
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.build();  // now, not lazily on the first (possibly concurrent) query
  const double diag = box.diagonal().norm();
  tree_->box_pad = 1e-12 * diag + 1e-300;
  tree_->coincide_tol = 1e-10 * diag;
}

MeshContactFinder::~MeshContactFinder() = default;
MeshContactFinder::MeshContactFinder(MeshContactFinder&&) noexcept = default;
MeshContactFinder& MeshContactFinder::operator=(MeshContactFinder&&) noexcept = default;

void MeshContactFinder::candidates(const Vec3& center, double radius_plus_skin,
                                   std::vector<int>& out) const {
  out.clear();
  if (!(radius_plus_skin >= 0.0)) return;
  const double r = radius_plus_skin * (1.0 + 1e-12) + tree_->box_pad;
  const CGAL::Bbox_3 query(center.x() - r, center.y() - r, center.z() - r, center.x() + r,
                           center.y() + r, center.z() + r);
  std::vector<Tree::AABB::Primitive_id> hits;
  tree_->tree.all_intersected_primitives(query, std::back_inserter(hits));
  const double r2 = radius_plus_skin * radius_plus_skin;
  for (const auto& id : hits) {
    const int t = static_cast<int>(id - tree_->triangles.cbegin());
    if ((center - closest_on(mesh_, t, center).point).squaredNorm() <= r2) out.push_back(t);
  }
  std::sort(out.begin(), out.end());
}

std::vector<int> MeshContactFinder::triangles_of(const FeatureKey& key) const {
  switch (key.type) {
    case FeatureType::Face: return {key.a};
    case FeatureType::Vertex:
      return {vertex_tris_.begin() + vertex_tri_start_[key.a],
              vertex_tris_.begin() + vertex_tri_start_[key.a + 1]};
    case FeatureType::Edge: {
      // Find the edge through one triangle of its first vertex.
      for (int i = vertex_tri_start_[key.a]; i < vertex_tri_start_[key.a + 1]; ++i) {
        const int t = vertex_tris_[i];
        for (int k = 0; k < 3; ++k) {
          const int a = mesh_.triangles[t][k], b = mesh_.triangles[t][(k + 1) % 3];
          if (std::min(a, b) == key.a && std::max(a, b) == key.b) {
            const int e = edge_of_tri_[3 * t + k];
            return {edge_tris_.begin() + edge_tri_start_[e],
                    edge_tris_.begin() + edge_tri_start_[e + 1]};
          }
        }
      }
      return {};
    }
  }
  return {};
}

SurfaceContact MeshContactFinder::make_contact(const Vec3& center, int t,
                                               const TriangleClosest& cp) const {
  SurfaceContact c;
  c.point = cp.point;
  c.feature = global_key(mesh_, t, cp.feature);
  c.triangle = t;
  Vec3 pseudo;
  switch (c.feature.type) {
    case FeatureType::Face: pseudo = face_normal_[t]; break;
    case FeatureType::Edge:
      pseudo = edge_pseudo_normal_[edge_of_tri_[3 * t + (static_cast<int>(cp.feature) -
                                                         static_cast<int>(LocalFeature::Edge0))]];
      break;
    case FeatureType::Vertex: pseudo = vertex_pseudo_normal_[c.feature.a]; break;
  }
  const Vec3 d = center - cp.point;
  c.distance = d.norm();
  c.normal = c.distance > 0.0 ? Vec3(d / c.distance) : pseudo;
  c.back_side = d.dot(pseudo) < 0.0;
  return c;
}

bool MeshContactFinder::is_local_minimum(const Vec3& center, const FeatureKey& key,
                                         int found_by) const {
  if (key.type == FeatureType::Face) return true;
  auto check = [&](int begin, int end, const std::vector<int>& list) {
    for (int i = begin; i < end; ++i) {
      const int u = list[i];
      if (u == found_by) continue;
      if (!(global_key(mesh_, u, closest_on(mesh_, u, center).feature) == key)) return false;
    }
    return true;
  };
  if (key.type == FeatureType::Vertex)
    return check(vertex_tri_start_[key.a], vertex_tri_start_[key.a + 1], vertex_tris_);
  const auto& tri = mesh_.triangles[found_by];
  for (int k = 0; k < 3; ++k) {
    const int a = tri[k], b = tri[(k + 1) % 3];
    if (std::min(a, b) == key.a && std::max(a, b) == key.b) {
      const int e = edge_of_tri_[3 * found_by + k];
      return check(edge_tri_start_[e], edge_tri_start_[e + 1], edge_tris_);
    }
  }
  return false;
}

void MeshContactFinder::contacts(const Vec3& center, double radius,
                                 const std::vector<int>& candidate_list,
                                 std::vector<SurfaceContact>& out, double margin) const {
  out.clear();
  const double limit = radius + margin;
  // Keys already decided (kept ones are in `out`); rejected ones are remembered so that the
  // other triangles of a rejected edge or vertex do not redo its neighbourhood test.
  FeatureKey rejected[16];
  int nrejected = 0;
  int best_t = -1;
  TriangleClosest best_cp{};
  double best_d = std::numeric_limits<double>::infinity();
  for (int t : candidate_list) {
    const TriangleClosest cp = closest_on(mesh_, t, center);
    const double d = (center - cp.point).norm();
    if (!(d < limit)) continue;
    if (d < best_d) {
      best_d = d;
      best_t = t;
      best_cp = cp;
    }
    const FeatureKey key = global_key(mesh_, t, cp.feature);
    bool seen = false;
    for (const auto& c : out) seen = seen || c.feature == key;
    for (int i = 0; i < nrejected && !seen; ++i) seen = rejected[i] == key;
    if (seen) continue;
    if (!is_local_minimum(center, key, t)) {
      if (nrejected < 16) rejected[nrejected++] = key;
      continue;
    }
    // Safety net against rounding: a point that coincides with a kept contact's point is the
    // same contact (keeps the nearer).
    bool merged = false;
    for (auto& c : out)
      if ((c.point - cp.point).norm() <= tree_->coincide_tol) {
        if (d < c.distance) c = make_contact(center, t, cp);
        merged = true;
        break;
      }
    if (!merged) out.push_back(make_contact(center, t, cp));
  }
  // The global closest point is always a local minimum; should rounding at a tolerance band
  // have rejected every candidate, report that point rather than lose the contact.
  if (out.empty() && best_t >= 0) out.push_back(make_contact(center, best_t, best_cp));
  std::sort(out.begin(), out.end(),
            [](const SurfaceContact& x, const SurfaceContact& y) { return x.distance < y.distance; });
}

SurfaceContact MeshContactFinder::closest(const Vec3& center) const {
  // Bound the distance by triangle 0, gather everything within that bound, take the nearest.
  const double bound = (center - closest_on(mesh_, 0, center).point).norm();
  std::vector<int> near;
  candidates(center, bound, near);
  if (near.empty()) near.push_back(0);
  int best = near.front();
  TriangleClosest best_cp = closest_on(mesh_, best, center);
  double best_d = (center - best_cp.point).squaredNorm();
  for (int t : near) {
    const TriangleClosest cp = closest_on(mesh_, t, center);
    const double d = (center - cp.point).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = t;
      best_cp = cp;
    }
  }
  return make_contact(center, best, best_cp);
}

}  // namespace tool
