// libFuzzer: the scene case reader (case_io/scene_case.cpp, `trench-simulation scene`).
#include "case_io/scene_case.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz_support::put("cases/fuzz_scene.toml", data, size);
  try {
    trench::cases::SceneCase sc;
    trench::cases::load_scene(path, sc);
  } catch (const trench::cases::CaseError&) {
  }
  return 0;
}
