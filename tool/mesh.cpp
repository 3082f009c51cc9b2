#include "tool/mesh.hpp"

#include "tool/mesh_syntax.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>
#include <unordered_map>

namespace tool {
namespace {

std::uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

struct EdgeUse {
  int count = 0;
  int forward = 0;  // times traversed from the smaller to the larger index
};

std::unordered_map<std::uint64_t, EdgeUse> edge_uses(const TriangleMesh& mesh) {
  std::unordered_map<std::uint64_t, EdgeUse> uses;
  uses.reserve(mesh.size() * 2);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      auto& u = uses[edge_key(a, b)];
      ++u.count;
      if (a < b) ++u.forward;
    }
  return uses;
}

std::string plural(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

}  // namespace

double surface_area(const TriangleMesh& mesh) {
  double a = 0.0;
  for (std::size_t t = 0; t < mesh.size(); ++t) a += 0.5 * mesh.area_vector(t).norm();
  return a;
}

std::size_t drop_degenerate_triangles(TriangleMesh& mesh) {
  const std::size_t before = mesh.size();
  std::erase_if(mesh.triangles, [&](const std::array<int, 3>& t) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    const double longest2 =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    return (b - a).cross(c - a).norm() <= 1e-12 * longest2;
  });
  return before - mesh.size();
}

void weld_identical_vertices(TriangleMesh& mesh) {
  std::map<std::array<double, 3>, int> index;
  std::vector<Vec3> kept;
  std::vector<int> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& v = mesh.vertices[i];
    // +0.0 turns −0.0 into +0.0 so that both weld together.
    const std::array<double, 3> key{v.x() + 0.0, v.y() + 0.0, v.z() + 0.0};
    auto [it, inserted] = index.emplace(key, static_cast<int>(kept.size()));
    if (inserted) kept.push_back(v);
    remap[i] = it->second;
  }
  for (auto& t : mesh.triangles)
    for (int& k : t) k = remap[k];
  mesh.vertices = std::move(kept);
}

EdgeTopology edge_topology(const TriangleMesh& mesh) {
  EdgeTopology topo;
  for (const auto& [key, u] : edge_uses(mesh)) {
    ++topo.edges;
    if (u.count == 1) ++topo.boundary_edges;
    else if (u.count > 2) ++topo.non_manifold_edges;
    else if (u.forward != 1) ++topo.misoriented_edges;
  }
  return topo;
}

MassProperties mass_properties(const TriangleMesh& mesh, double density) {
  // Each triangle (a, b, c) and the origin span a signed tetrahedron with det = a·(b×c):
  //   volume = det/6, first moment = det/24 (a+b+c),
  //   ∫ x xᵀ dV = det/120 (a aᵀ + b bᵀ + c cᵀ + s sᵀ), s = a+b+c
  // (the second moment of a tetrahedron with one vertex at the origin). Summed over a closed
  // surface the signed pieces add up to the enclosed solid (divergence theorem).
  double six_v = 0.0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    const Vec3& a = mesh.corner(t, 0);
    const Vec3& b = mesh.corner(t, 1);
    const Vec3& c = mesh.corner(t, 2);
    const double det = a.dot(b.cross(c));
    const Vec3 s = a + b + c;
    six_v += det;
    m1 += det * s;
    m2 += det * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  MassProperties mp;
  mp.volume = six_v / 6.0;
  mp.mass = density * mp.volume;
  if (mp.volume != 0.0) mp.centroid = (m1 / 24.0) / mp.volume;
  const Mat3 cov_origin = density * m2 / 120.0;  // ∫ρ x xᵀ dV
  const Mat3 cov_centroid = cov_origin - mp.mass * mp.centroid * mp.centroid.transpose();
  mp.inertia_origin = cov_origin.trace() * Mat3::Identity() - cov_origin;
  mp.inertia = cov_centroid.trace() * Mat3::Identity() - cov_centroid;
  return mp;
}

std::size_t orient_outward(TriangleMesh& mesh) {
  const std::size_t n = mesh.size();
  // Edge → triangles using it.
  std::unordered_map<std::uint64_t, std::vector<int>> users;
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k)
      users[edge_key(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3])].push_back(
          static_cast<int>(t));
  auto traverses = [&](int t, int a, int b) {  // does t go a→b?
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] == a && tri[(k + 1) % 3] == b) return true;
    return false;
  };
  const auto original = mesh.triangles;
  std::vector<int> component(n, -1);
  int ncomp = 0;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (component[seed] >= 0) continue;
    std::vector<int> stack{static_cast<int>(seed)}, members;
    component[seed] = ncomp;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      members.push_back(t);
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
        const auto& u = users[edge_key(a, b)];
        if (u.size() != 2) continue;  // boundary or non-manifold: no orientation constraint
        const int o = u[0] == t ? u[1] : u[0];
        if (component[o] >= 0) continue;
        // t goes a→b, so its neighbour must go b→a.
        if (traverses(o, a, b)) {
          std::swap(mesh.triangles[o][1], mesh.triangles[o][2]);
        }
        component[o] = ncomp;
        stack.push_back(o);
      }
    }
    // Outward: the component's signed volume must be positive.
    TriangleMesh part;
    part.vertices = mesh.vertices;
    for (int t : members) part.triangles.push_back(mesh.triangles[t]);
    if (mass_properties(part, 1.0).volume < 0.0) {
      for (int t : members) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
    }
    ++ncomp;
  }
  std::size_t flipped = 0;
  for (std::size_t t = 0; t < n; ++t) flipped += mesh.triangles[t] != original[t];
  return flipped;
}

MeshReport validate_mesh(TriangleMesh& mesh, const std::string& source, double density) {
  MeshReport r;
  r.source = source;
  r.input_triangles = mesh.size();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) {
      std::ostringstream msg;
      msg << source << ": vertex " << i << " has a non-finite coordinate (" << mesh.vertices[i].x()
          << ", " << mesh.vertices[i].y() << ", " << mesh.vertices[i].z()
          << "); expected finite coordinates";
      throw MeshError(msg.str());
    }
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int k : t)
      if (k < 0 || k >= nv)
        throw MeshError(source + ": triangle refers to vertex " + std::to_string(k) +
                        " of " + std::to_string(nv) + "; expected indices in range");
  if (mesh.triangles.empty())
    throw MeshError(source + ": contains no triangles; expected a triangle surface mesh");

  r.degenerate_dropped = drop_degenerate_triangles(mesh);
  if (r.degenerate_dropped > 0)
    r.warnings.push_back(source + ": dropped " +
                         plural(r.degenerate_dropped, "degenerate triangle") +
                         " (zero area or repeated vertex)");
  if (mesh.triangles.empty())
    throw MeshError(source + ": all " + std::to_string(r.input_triangles) +
                    " triangles are degenerate; expected triangles with non-zero area");

  r.triangles = mesh.size();
  r.vertices = mesh.vertices.size();
  r.topology = edge_topology(mesh);
  for (const auto& t : mesh.triangles)
    for (int k : t) r.bounds.extend(mesh.vertices[k]);
  r.area = surface_area(mesh);
  if (r.topology.boundary_edges > 0)
    r.warnings.push_back(source + ": open mesh, " +
                         plural(r.topology.boundary_edges, "boundary edge") +
                         " (used by one triangle only); no volume or mass computed");
  if (r.topology.non_manifold_edges > 0)
    r.warnings.push_back(source + ": " +
                         plural(r.topology.non_manifold_edges, "non-manifold edge") +
                         " (used by more than two triangles)");
  if (r.topology.misoriented_edges > 0)
    r.warnings.push_back(source + ": inconsistent orientation, " +
                         plural(r.topology.misoriented_edges, "edge") +
                         " traversed the same way by both of its triangles");
  if (r.topology.closed() && r.topology.consistently_oriented()) {
    r.solid = mass_properties(mesh, density);
    if (r.solid->volume < 0.0)
      r.warnings.push_back(source + ": closed mesh with negative volume " +
                           std::to_string(r.solid->volume) +
                           " m^3: its normals point inwards (see tool::orient_outward)");
  }
  return r;
}

LoadedMesh load_mesh(const std::string& path, const MeshLoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw MeshError(path + ": no such file; expected a mesh file (STL or OBJ)");
  if (!fs::is_regular_file(path, ec))
    throw MeshError(path + ": not a regular file; expected a mesh file (STL or OBJ)");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw MeshError(path + ": cannot be opened for reading");
  }
  if (fs::file_size(path, ec) == 0)
    throw MeshError(path + ": file is empty; expected a mesh file (STL or OBJ) with triangles");
  if (!(options.unit_scale > 0.0) || !std::isfinite(options.unit_scale))
    throw MeshError(path + ": unit_scale must be positive and finite");
  {
    std::ifstream in(path, std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) throw MeshError(path + ": read error");
    check_mesh_syntax(path, text);   // assimp sees only well-formed files (tool/mesh_syntax.hpp)
  }

  Assimp::Importer importer;
  // Read raw first (no post-processing), so that empty meshes and non-finite coordinates are
  // seen as they are in the file: the vertex join would otherwise fold a NaN vertex away.
  const aiScene* raw = importer.ReadFile(path, 0);
  if (raw == nullptr)
    throw MeshError(path + ": assimp could not read it (" + importer.GetErrorString() +
                    "); expected a binary or ASCII STL or an OBJ file");
  std::size_t polygons = 0;
  for (unsigned m = 0; m < raw->mNumMeshes; ++m) {
    const aiMesh* am = raw->mMeshes[m];
    for (unsigned f = 0; f < am->mNumFaces; ++f) polygons += am->mFaces[f].mNumIndices >= 3;
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        std::ostringstream msg;
        msg << path << ": mesh " << m << " vertex " << v << " has a non-finite coordinate ("
            << p.x << ", " << p.y << ", " << p.z << "); expected finite numbers";
        throw MeshError(msg.str());
      }
    }
  }
  if (polygons == 0)
    throw MeshError(path + ": contains no triangles (" + std::to_string(raw->mNumMeshes) +
                    " meshes); expected a triangle surface mesh");
  // Normals are dropped before the join, or STL's per-facet normals would keep the corners of
  // neighbouring facets apart. Points and lines are removed.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const unsigned flags = aiProcess_Triangulate | aiProcess_DropNormals |
                         aiProcess_JoinIdenticalVertices | aiProcess_SortByPType;
  const aiScene* scene = importer.ApplyPostProcessing(flags);
  if (scene == nullptr)
    throw MeshError(path + ": assimp post-processing failed (" + importer.GetErrorString() + ")");

  LoadedMesh out;
  TriangleMesh& mesh = out.mesh;
  std::size_t non_triangles = 0;
  // Sub-meshes are collected without node transforms: STL and OBJ have none that matter.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) {
        ++non_triangles;
        continue;
      }
      mesh.triangles.push_back({base + static_cast<int>(face.mIndices[0]),
                                base + static_cast<int>(face.mIndices[1]),
                                base + static_cast<int>(face.mIndices[2])});
    }
  }
  if (mesh.triangles.empty())
    throw MeshError(path + ": contains no triangles (" + std::to_string(scene->mNumMeshes) +
                    " meshes, " + std::to_string(mesh.vertices.size()) +
                    " vertices); expected a triangle surface mesh");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      throw MeshError(path + ": vertex " + std::to_string(i) +
                      " has a non-finite coordinate (NaN or infinity); expected finite numbers");
  weld_identical_vertices(mesh);
  for (Vec3& v : mesh.vertices) v = options.placement * (options.unit_scale * v);
  out.report = validate_mesh(mesh, path, options.density);
  if (non_triangles > 0)
    out.report.warnings.push_back(path + ": ignored " + plural(non_triangles, "non-triangle face"));
  return out;
}

namespace {
void put_f32(std::ostream& os, double v) {
  const float f = static_cast<float>(v);
  char b[4];
  std::memcpy(b, &f, 4);
  os.write(b, 4);
}
}  // namespace

void write_stl_binary(const std::string& path, const TriangleMesh& mesh,
                      const std::string& header) {
  std::ofstream os(path, std::ios::binary);
  if (!os) throw MeshError(path + ": cannot be opened for writing");
  char head[80] = {};
  // A binary STL header must not begin with "solid", or readers take it for ASCII.
  std::string h = header.rfind("solid", 0) == 0 ? "binary " + header : header;
  std::memcpy(head, h.data(), std::min<std::size_t>(h.size(), 80));
  os.write(head, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(mesh.size());
  char nb[4];
  std::memcpy(nb, &n, 4);
  os.write(nb, 4);
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    const Vec3 nrm = mesh.unit_normal(t);
    for (int i = 0; i < 3; ++i) put_f32(os, nrm[i]);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) put_f32(os, mesh.corner(t, k)[i]);
    const char attr[2] = {0, 0};
    os.write(attr, 2);
  }
  if (!os) throw MeshError(path + ": write failed");
}

void write_stl_ascii(const std::string& path, const TriangleMesh& mesh, const std::string& name) {
  std::ofstream os(path);
  if (!os) throw MeshError(path + ": cannot be opened for writing");
  char buf[160];
  os << "solid " << name << "\n";
  for (std::size_t t = 0; t < mesh.size(); ++t) {
    Vec3 nrm = mesh.area_vector(t);
    if (nrm.norm() > 0) nrm.normalize();
    std::snprintf(buf, sizeof buf, "  facet normal %.9g %.9g %.9g\n    outer loop\n", nrm.x(),
                  nrm.y(), nrm.z());
    os << buf;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.corner(t, k);
      std::snprintf(buf, sizeof buf, "      vertex %.9g %.9g %.9g\n", p.x(), p.y(), p.z());
      os << buf;
    }
    os << "    endloop\n  endfacet\n";
  }
  os << "endsolid " << name << "\n";
  if (!os) throw MeshError(path + ": write failed");
}

// Splits every triangle into n² with shared edge points (keyed by edge and step, computed from
// the lower-index end so both triangles of an edge get bit-identical points).
TriangleMesh subdivide_triangles(const TriangleMesh& in, int n) {
  if (n <= 1) return in;
  TriangleMesh out;
  out.vertices = in.vertices;
  std::map<std::tuple<int, int, int>, int> edge_pts;
  auto edge_point = [&](int a, int b, int k) {  // k/n of the way from a to b
    if (k == 0) return a;
    if (k == n) return b;
    int lo = a, hi = b, kk = k;
    if (lo > hi) {
      std::swap(lo, hi);
      kk = n - k;
    }
    auto [it, inserted] = edge_pts.emplace(std::make_tuple(lo, hi, kk), -1);
    if (inserted) {
      const double s = static_cast<double>(kk) / n;
      out.vertices.push_back(out.vertices[lo] + s * (out.vertices[hi] - out.vertices[lo]));
      it->second = static_cast<int>(out.vertices.size()) - 1;
    }
    return it->second;
  };
  for (const auto& t : in.triangles) {
    const int A = t[0], B = t[1], C = t[2];
    std::map<std::pair<int, int>, int> local;
    auto idx = [&](int i, int j) {  // point A + i/n (B−A) + j/n (C−A)
      if (j == 0) return edge_point(A, B, i);
      if (i == 0) return edge_point(A, C, j);
      if (i + j == n) return edge_point(B, C, j);
      auto [it, inserted] = local.emplace(std::make_pair(i, j), -1);
      if (inserted) {
        const Vec3& a = in.vertices[A];
        out.vertices.push_back(a + (double(i) / n) * (in.vertices[B] - a) +
                               (double(j) / n) * (in.vertices[C] - a));
        it->second = static_cast<int>(out.vertices.size()) - 1;
      }
      return it->second;
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        out.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i, j + 1)});
        if (i + j < n - 1) out.triangles.push_back({idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)});
      }
  }
  return out;
}


}  // namespace tool
