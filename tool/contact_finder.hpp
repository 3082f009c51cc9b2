#pragma once
// Sphere–mesh proximity queries for particle–tool contact, in the mesh's own frame.
//
// Two stages, matching the neighbour-list cycle of dem/:
//   candidates()  at a neighbour-list rebuild: the triangles within radius + skin of a particle
//                 (CGAL AABB tree box query, then an exact point–triangle distance filter);
//   contacts()    every step: the contact points of the sphere with the mesh, one per touched
//                 surface feature, from the candidate triangles.
//
// THE CONTACT RULE (what contacts() reports)
// ------------------------------------------
// For each candidate triangle T the closest point p_T of T to the centre c is found, together
// with the feature it lies on: the interior of T (Face), one of T's edges (Edge, keyed by the
// sorted pair of global vertex indices) or one of T's corners (Vertex, keyed by vertex index).
// A feature shared by several triangles has one key, so it is seen once however many candidate
// triangles lead to it. A contact is reported at p_T exactly when p_T is a local minimum of the
// distance to c over the surface near it:
//   • Face: always (the closest point of a plane region in its interior is a local minimum).
//   • Edge e: only if EVERY triangle of the mesh that uses e (looked up in the mesh's edge
//     table, whether or not it is a candidate) also has its closest point on e. If one of them
//     has its closest point in its interior or on another of its edges, moving from p_T into
//     that triangle brings the surface closer to c: p_T is no minimum and that triangle gives
//     the contact instead.
//   • Vertex v: only if every triangle using v has its closest point at v.
// Consequences, all tested:
//   • no double counting: a shared edge or vertex is one contact, never one per triangle;
//   • flat regions split into several triangles: a sphere above a shared (coplanar) edge or
//     vertex gets one contact with the plane normal;
//   • a convex edge: while c lies in the wedge between the two face normals both triangles
//     have their closest point on the edge and one Edge contact is reported, with the normal
//     from the edge point to c; at the wedge's sides this normal equals the face normal and the
//     contact hands over to the Face contact, so the normal rotates continuously and the force
//     has no jump when a sphere slides from one face over the edge onto the next;
//   • a concave corner: each face whose interior holds a local minimum is reported (two or
//     three Face contacts); the corner edge itself is not (it is no local minimum);
//   • the global closest point always passes the rule, so a sphere within range of the mesh
//     always gets at least one contact.
// Feature classification uses a relative tolerance (kFeatureSnap in closest_point.hpp) so that
// neighbouring triangles agree on points that lie on their shared edge.
//
// A contact is reported only when distance < radius + margin; the margin lets adhesion (JKR)
// act at small negative overlaps. normal is the unit vector from the surface point to the
// centre; if the centre lies on the surface (distance 0) it is the feature's pseudo-normal.
// back_side is true when the centre lies behind the feature, i.e. (c − p)·N < 0 with N the
// face normal, or for edges and vertices the angle-weighted pseudo-normal (Bærentzen & Aanæs
// 2005), whose sign test tells inside from outside for a closed, outward-oriented mesh. A
// particle whose centre has tunnelled into the tool has back_side contacts.
//
// Contract: the candidate list must hold every triangle within radius + margin of the centre
// (true if candidates() was called with radius + skin and the particle has since moved less than
// skin − margin). Edges and vertices are checked against the whole mesh's adjacency, so a
// short candidate list can lose a contact but can never produce a duplicate.
//
// Thread safety: the tree is built in the constructor; all queries are const and may run
// concurrently.
#include "tool/closest_point.hpp"
#include "tool/mesh.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace tool {

enum class FeatureType : std::uint8_t { Face, Edge, Vertex };

/// A surface feature of the mesh. Face: a = triangle index, b = −1. Edge: a < b, the two vertex
/// indices. Vertex: a = vertex index, b = −1.
struct FeatureKey {
  FeatureType type = FeatureType::Face;
  int a = -1;
  int b = -1;
  friend bool operator==(const FeatureKey&, const FeatureKey&) = default;
  friend auto operator<=>(const FeatureKey&, const FeatureKey&) = default;
};

struct SurfaceContact {
  Vec3 point;         ///< closest point on the surface, mesh frame, m
  Vec3 normal;        ///< unit, from `point` towards the sphere centre
  double distance;    ///< |centre − point|, m (overlap = radius − distance)
  FeatureKey feature; ///< the face, edge or vertex that holds `point`
  int triangle;       ///< one triangle holding `point` (the one that found it)
  bool back_side;     ///< centre behind the feature's outward (pseudo-)normal
};

class MeshContactFinder {
 public:
  /// Builds the AABB tree and edge/vertex adjacency of `mesh` (copied; mesh frame).
  explicit MeshContactFinder(TriangleMesh mesh);
  ~MeshContactFinder();
  MeshContactFinder(MeshContactFinder&&) noexcept;
  MeshContactFinder& operator=(MeshContactFinder&&) noexcept;

  const TriangleMesh& mesh() const { return mesh_; }

  /// Indices (ascending) of the triangles whose distance to `center` is ≤ radius_plus_skin.
  /// `out` is cleared first.
  void candidates(const Vec3& center, double radius_plus_skin, std::vector<int>& out) const;

  /// Contacts of the sphere (center, radius) with the candidate triangles, by the rule above,
  /// those with distance < radius + margin, sorted by distance. `out` is cleared first.
  void contacts(const Vec3& center, double radius, const std::vector<int>& candidate_list,
                std::vector<SurfaceContact>& out, double margin = 0.0) const;

  /// Closest point of the whole mesh (tree query), with its feature; for tests and tooling.
  SurfaceContact closest(const Vec3& center) const;

  /// The triangles that use an edge or a vertex (or the one triangle of a face).
  std::vector<int> triangles_of(const FeatureKey& key) const;

 private:
  struct Tree;
  TriangleMesh mesh_;
  std::unique_ptr<Tree> tree_;
  // Adjacency in CSR form: triangles using each vertex; for each triangle edge (3 t + k, edge
  // k from corner k to corner k+1) the triangles using that edge.
  std::vector<int> vertex_tri_start_, vertex_tris_;
  std::vector<int> edge_of_tri_;              // 3 per triangle → edge id
  std::vector<int> edge_tri_start_, edge_tris_;
  std::vector<Vec3> face_normal_, edge_pseudo_normal_, vertex_pseudo_normal_;

  SurfaceContact make_contact(const Vec3& center, int tri, const TriangleClosest& cp) const;
  bool is_local_minimum(const Vec3& center, const FeatureKey& key, int found_by) const;
};

}  // namespace tool
