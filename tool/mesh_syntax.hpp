#pragma once
// The project's own syntax check of a mesh file before assimp reads it (issue #23).
//
// Why: assimp 5.2.5 (Debian 12) leaks the mesh it was building when an ASCII STL or an OBJ file is
// malformed (upstream assimp/assimp#5946 for STL; found again here by fuzz_mesh_stl and
// fuzz_mesh_obj), and its messages name neither the line nor what was expected. This check reads
// the file's grammar, line by line, and refuses a malformed file with the file, the line and what
// was expected, so that assimp only ever sees well-formed input.
//
// STL: a file whose size is 84 + 50 n bytes, n being the count in bytes 80..83, is binary (the rule
// assimp uses) and is left to assimp and the checks after it. Otherwise it must be an ASCII STL:
//   solid [name]
//     facet normal nx ny nz / outer loop / vertex x y z (three times) / endloop / endfacet   (any number)
//   endsolid [name]
// (several solids may follow each other; keywords are case-insensitive).
// OBJ: the statements v, vt, vn, vp, f, l, p, g, o, s, usemtl and mtllib, comments (#) and blank
// lines; numbers finite and within single precision (assimp stores floats); every index of f, l
// and p refers to an element defined before it (1-based, or negative = counted back from the last).
// Anything else (free-form curves and surfaces: cstype, curv, surf, ...) is refused by name.
#include <string>

namespace tool {

// Throws MeshError naming `path`, the line and what was expected. `text` is the file's content.
void check_mesh_syntax(const std::string& path, const std::string& text);

}  // namespace tool
