// libFuzzer: the mesh loader (tool/mesh.cpp load_mesh: assimp, then the project's own checks and
// validate_mesh) on a .stl file.
#include "fuzz_support.hpp"
#include "tool/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("meshes/fuzz_input.stl", data, size);
  try {
    (void)tool::load_mesh(path);
  } catch (const tool::MeshError&) {
  }
  return 0;
}
