// Bad mesh files (issue #23), table-driven: each is refused by tool::load_mesh with one line
// naming the file and what was expected.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "test_meshes.hpp"
#include "tool/mesh.hpp"

namespace {

// A binary STL: 80-byte header, the declared count, then `tris` facets of 12 floats (normal and
// three corners) and a 2-byte attribute.
std::string binary_stl(std::uint32_t declared, const std::vector<std::array<float, 9>>& tris) {
  std::string s(80, ' ');
  s.replace(0, 6, "binary");
  s.append(reinterpret_cast<const char*>(&declared), 4);
  for (const auto& t : tris) {
    const float n[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(n), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}

const std::array<float, 9> kTri = {0, 0, 0, 1, 0, 0, 0, 1, 0};

struct BadMesh {
  const char* what;
  const char* name;     // file name (its extension picks the reader)
  std::string bytes;
  std::vector<std::string> says;
};

}  // namespace

TEST_CASE("tool_bad_meshes_one_line_naming_the_file_and_what_was_expected", "[tool][mesh][bad_input]") {
  const auto dir = tool_test::scratch_dir("bad_meshes");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<BadMesh> list = {
      {"empty STL", "empty.stl", "", {"file is empty; expected a mesh file (STL or OBJ) with triangles"}},
      {"text that is no mesh", "garbage.stl", "this is not a mesh\n", {"assimp could not read it", "expected a binary or ASCII STL or an OBJ file"}},
      {"ASCII STL without facets", "nofacets.stl", "solid x\nendsolid x\n", {"no triangles", "expected a triangle surface mesh"}},
      {"ASCII STL with a NaN", "nan.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
       {"non-finite coordinate", "expected finite numbers"}},
      {"ASCII STL with a float overflow", "huge.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
       {"non-finite coordinate"}},
      {"ASCII STL with one degenerate facet", "degenerate.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid x\n",
       {"all 1 triangles are degenerate; expected triangles with non-zero area"}},
      {"binary STL shorter than its count", "short.stl", binary_stl(1000, {kTri}), {"assimp could not read it"}},
      {"binary STL of no facets", "zero.stl", binary_stl(0, {}), {"expected"}},
      {"binary STL with a NaN corner", "nanbin.stl", binary_stl(1, {{0, 0, 0, 1, nan, 0, 0, 1, 0}}), {"non-finite coordinate"}},
      {"binary STL of repeated corners", "point.stl", binary_stl(2, {{1, 1, 1, 1, 1, 1, 1, 1, 1}, {1, 1, 1, 1, 1, 1, 1, 1, 1}}),
       {"expected"}},
      {"OBJ of vertices only", "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", {"no triangles"}},
      {"OBJ of lines only", "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n", {"no triangles"}},
      {"OBJ face of a vertex that does not exist", "badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", {"expected"}},
      {"OBJ with a NaN", "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", {"non-finite coordinate"}},
  };
  for (const BadMesh& b : list) {
    const std::string path = (dir / b.name).string();
    std::ofstream(path, std::ios::binary) << b.bytes;
    std::string message;
    try {
      (void)tool::load_mesh(path);
    } catch (const tool::MeshError& e) {
      message = e.what();
    }
    INFO(b.what << ": " << message);
    CHECK_FALSE(message.empty());
    CHECK(message.rfind(path, 0) == 0);   // the message starts with the file
    CHECK(message.find('\n') == std::string::npos);
    for (const auto& piece : b.says) CHECK(message.find(piece) != std::string::npos);
  }
  // not a file
  std::filesystem::create_directories(dir / "folder.stl");
  CHECK_THROWS_WITH(tool::load_mesh((dir / "folder.stl").string()), Catch::Contains("not a regular file"));
  CHECK_THROWS_WITH(tool::load_mesh((dir / "missing.obj").string()), Catch::Contains("no such file"));
  std::filesystem::remove_all(dir);
}
