// State files found by the checkpoint fuzzer (tests/fuzz/fuzz_checkpoint.cpp, issue #23), kept in
// tests/fuzz/regressions/checkpoint/: each has a valid header and checksum around a payload that
// no run writes, and must be refused with a CheckpointError (before the fix, the restore built a
// neighbour grid from NaN or unbounded positions: undefined behaviour, or a hang).
#include <catch2/catch.hpp>

#include <filesystem>

#include "dem/checkpoint.hpp"
#include "dem/walls.hpp"
#include "../fuzz/checkpoint_scene.hpp"

namespace {
using fuzz_checkpoint_scene::setup;   // the harness's scene
}  // namespace

TEST_CASE("checkpoint: the fuzzer's state files are refused with a clear error", "[dem][checkpoint][fuzz]") {
  const std::filesystem::path dir = std::filesystem::path(TRENCH_SOURCE_DIR) / "tests/fuzz/regressions/checkpoint";
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string path = e.path().string();
    INFO(path);
    dem::Simulation s;
    setup(s);
    std::string message;
    try {
      (void)dem::read_checkpoint(path, "test", s);
    } catch (const dem::CheckpointError& err) {
      message = err.what();
    }
    INFO(message);
    CHECK(message.rfind(path + ": ", 0) == 0);
    ++n;
  }
  CHECK(n > 0);
}
