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
      {"text that is no mesh", "garbage.stl", "this is not a mesh\n", {"19 bytes, too short for a binary STL", "it does not begin with 'solid'", "expected a binary or ASCII STL"}},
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
      {"binary STL shorter than its count", "short.stl", binary_stl(1000, {kTri}), {"134 bytes, while a binary STL of the 1000 facets its header counts has 84 + 50 x 1000 = 50084 bytes"}},
      {"binary STL of no facets", "zero.stl", binary_stl(0, {}), {"expected"}},
      {"binary STL with a NaN corner", "nanbin.stl", binary_stl(1, {{0, 0, 0, 1, nan, 0, 0, 1, 0}}), {"non-finite coordinate"}},
      {"binary STL of repeated corners", "point.stl", binary_stl(2, {{1, 1, 1, 1, 1, 1, 1, 1, 1}, {1, 1, 1, 1, 1, 1, 1, 1, 1}}),
       {"expected"}},
      {"OBJ of vertices only", "points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", {"no triangles"}},
      {"OBJ of lines only", "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n", {"no triangles"}},
      {"OBJ face of a vertex that does not exist", "badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", {"expected"}},
      {"OBJ with a NaN", "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", {"non-finite coordinate"}},
      // the syntax check before assimp (tool/mesh_syntax.hpp): the line and what was expected
      {"ASCII STL cut off in a facet", "cut.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n",
       {"line 5: the file ends here; expected 'endsolid'"}},
      {"ASCII STL with a word for a coordinate", "word.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 *\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
       {"line 5: vertex: '*' is not a number; expected a decimal number"}},
      {"ASCII STL facet of four corners", "quad.stl",
       "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nvertex 1 1 0\nendloop\nendfacet\nendsolid x\n",
       {"line 7: expected 'endloop (a facet has three vertices)'"}},
      {"ASCII STL with a hex float", "hex.stl",
       "solid x\nfacet normal 0 0 0x1p0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
       {"line 2: facet normal: '0x1p0' is not a number"}},
      {"ASCII STL with a control character", "ctrl.stl", std::string("solid x\nfacet normal 0 0 1\x01\n"),
       {"line 2: unexpected control character"}},
      {"OBJ face index 0", "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", {"line 4: '0': index 0"}},
      {"OBJ face with four parts", "parts.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", {"line 4", "more than three parts"}},
      {"OBJ face of a normal that does not exist", "badnormal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n",
       {"line 4: '1//1' refers to normal 1 of 0 defined so far"}},
      {"OBJ negative index too far back", "back.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", {"refers to vertex -4 of 3"}},
      {"OBJ free-form statement", "curve.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ncstype bspline\nf 1 2 3\n",
       {"line 4: unsupported OBJ statement 'cstype'"}},
      {"OBJ vertex with two numbers", "short.obj", "v 0 0\n", {"line 1: 'v' with 2 numbers; expected x y z"}},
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

// Inputs the mesh fuzzers found (tests/fuzz/regressions/mesh_stl, mesh_obj): each reached assimp
// 5.2.5's leaking error path (assimp/assimp#5946) and is now refused by the syntax check, with the
// file and the line. (The leak itself is seen only under LeakSanitizer: scripts/fuzz.sh.)
TEST_CASE("tool_mesh_fuzz_regressions_refused_before_assimp", "[tool][mesh][bad_input]") {
  namespace fs = std::filesystem;
  const fs::path src(TRENCH_SOURCE_DIR);
  int files = 0;
  for (const char* sub : {"tests/fuzz/regressions/mesh_stl", "tests/fuzz/regressions/mesh_obj"}) {
    for (const auto& e : fs::directory_iterator(src / sub)) {
      ++files;
      const std::string path = e.path().string();
      std::string message;
      try {
        (void)tool::load_mesh(path);
      } catch (const tool::MeshError& ex) {
        message = ex.what();
      }
      INFO(path << ": " << message);
      CHECK(message.rfind(path, 0) == 0);
      CHECK(message.find(": line ") != std::string::npos);
    }
  }
  CHECK(files >= 2);
}
