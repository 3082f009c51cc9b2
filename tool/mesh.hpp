#pragma once
// Triangle meshes of tools: loading (assimp), validation, mass properties, STL output.
//
// Units: metres everywhere. A file in millimetres is loaded with MeshLoadOptions::unit_scale =
// 0.001. Coordinates are read through assimp, which stores them as 32-bit floats (Debian's
// build does not define ASSIMP_DOUBLE_PRECISION): a file's coordinates keep ~7 significant
// digits, i.e. ~3e-8 m at 0.25 m from the origin.
#include "dem/types.hpp"

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tool {

using dem::Mat3;
using dem::Vec3;

/// Indexed triangle mesh. Triangles are index triples into `vertices`, counter-clockwise seen
/// from outside (right-hand rule gives the outward normal) for a correctly oriented solid.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;

  std::size_t size() const { return triangles.size(); }
  const Vec3& corner(std::size_t t, int k) const { return vertices[triangles[t][k]]; }
  /// Unnormalised normal (b−a)×(c−a): its length is twice the triangle's area.
  Vec3 area_vector(std::size_t t) const {
    return (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  }
  Vec3 unit_normal(std::size_t t) const { return area_vector(t).normalized(); }
};

/// Thrown for files that cannot become a usable mesh. The message names the file and what was
/// expected.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MeshLoadOptions {
  double unit_scale = 1.0;  ///< file units → metres (1 for m, 0.001 for mm); applied first
  Eigen::Affine3d placement = Eigen::Affine3d::Identity();  ///< then this rigid placement
  double density = 7850.0;  ///< kg/m³, for MeshReport::solid (steel by default, DESIGN.md §5)
};

/// Mass properties of the solid enclosed by a closed, outward-oriented mesh.
struct MassProperties {
  double volume = 0.0;   ///< m³ (negative if the mesh is oriented inwards)
  double mass = 0.0;     ///< kg = density × volume
  Vec3 centroid = Vec3::Zero();        ///< m, in the mesh frame
  Mat3 inertia = Mat3::Zero();         ///< kg·m², about the centroid, axes of the mesh frame
  Mat3 inertia_origin = Mat3::Zero();  ///< kg·m², about the mesh-frame origin
};

/// Edge topology counts. An edge is an unordered vertex pair.
struct EdgeTopology {
  std::size_t edges = 0;
  std::size_t boundary_edges = 0;      ///< used by exactly one triangle (the mesh is open)
  std::size_t non_manifold_edges = 0;  ///< used by more than two triangles
  std::size_t misoriented_edges = 0;   ///< used by two triangles that traverse it the same way
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  bool consistently_oriented() const { return misoriented_edges == 0; }
};

struct MeshReport {
  std::string source;                     ///< file name (or a label for generated meshes)
  std::size_t input_triangles = 0;        ///< triangles read, before cleaning
  std::size_t degenerate_dropped = 0;     ///< zero-area or repeated-index triangles removed
  std::size_t triangles = 0;              ///< triangles kept
  std::size_t vertices = 0;
  EdgeTopology topology;
  Eigen::AlignedBox3d bounds;             ///< axis-aligned bounding box, m
  double area = 0.0;                      ///< total surface area, m²
  /// Only for a closed, consistently oriented mesh: volume, centroid and inertia of a solid of
  /// MeshLoadOptions::density (validate_mesh: of the density argument).
  std::optional<MassProperties> solid;
  std::vector<std::string> warnings;      ///< human-readable, one line each
};

struct LoadedMesh {
  TriangleMesh mesh;
  MeshReport report;
};

/// Reads a mesh file through assimp (binary and ASCII STL, OBJ, and whatever else assimp
/// reads), joins identical vertices (assimp's JoinIdenticalVertices, then an exact-position
/// weld across sub-meshes), scales, places, and validates it (validate_mesh).
/// Throws MeshError: missing/unreadable file, a file assimp cannot parse, no triangles,
/// non-finite coordinates, or nothing left after dropping degenerate triangles.
LoadedMesh load_mesh(const std::string& path, const MeshLoadOptions& options = {});

/// Cleans and checks a mesh in place: throws MeshError (naming `source`) on non-finite
/// coordinates, out-of-range indices or no triangles; drops degenerate triangles (repeated
/// indices, or area ≤ 1e-12 × the longest edge squared) with a count and a warning; warns for
/// boundary, non-manifold and misoriented edges and for an inward (negative-volume) closed
/// mesh; fills bounds, area and, for a closed consistently oriented mesh, `solid`.
MeshReport validate_mesh(TriangleMesh& mesh, const std::string& source, double density = 7850.0);

/// Removes degenerate triangles; returns how many were removed.
std::size_t drop_degenerate_triangles(TriangleMesh& mesh);

/// Merges vertices whose coordinates are bit-identical and renumbers the triangles.
void weld_identical_vertices(TriangleMesh& mesh);

EdgeTopology edge_topology(const TriangleMesh& mesh);

/// Divergence-theorem mass properties (each triangle with the origin spans a signed
/// tetrahedron; its volume det/6 and second moment det/120·(ΣvvT + s sT) are summed).
/// Meaningful only for a closed, consistently oriented mesh.
MassProperties mass_properties(const TriangleMesh& mesh, double density);

double surface_area(const TriangleMesh& mesh);

/// Makes orientation consistent across shared edges (flood fill over manifold edges, per
/// connected component) and then outward (each closed component with positive volume).
/// Returns the number of triangles flipped.
std::size_t orient_outward(TriangleMesh& mesh);

/// Splits every triangle into n² (n ≥ 1) with shared edge points: the points on an edge are
/// computed from its lower-index end, so both triangles of an edge get bit-identical points
/// and a closed mesh stays closed.
TriangleMesh subdivide_triangles(const TriangleMesh& in, int n);

/// Writes a binary STL (float32 coordinates, facet normals from the vertex order).
/// Throws MeshError if the file cannot be written.
void write_stl_binary(const std::string& path, const TriangleMesh& mesh,
                      const std::string& header = "trench-simulation mesh, metres");

/// Writes an ASCII STL with %.9g coordinates (used by tests to craft files).
void write_stl_ascii(const std::string& path, const TriangleMesh& mesh,
                     const std::string& name = "mesh");

}  // namespace tool
