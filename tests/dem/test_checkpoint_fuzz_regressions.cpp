// State files found by the checkpoint fuzzer (tests/fuzz/fuzz_checkpoint.cpp, issue #23), kept in
// tests/fuzz/regressions/checkpoint/: each has a valid header and checksum around a payload that
// no run writes, and must be refused with a CheckpointError (before the fix, the restore built a
// neighbour grid from NaN or unbounded positions: undefined behaviour, or a hang).
#include <catch2/catch.hpp>

#include <filesystem>

#include "dem/checkpoint.hpp"
#include "dem/neighbor.hpp"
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

// Found by fuzz_checkpoint on 2026-12-22: a state whose positions (within the reader's 1e12 m
// bound) lie some 1e14 cell sizes apart; the cell grid counted its cells in int and overflowed
// (undefined behaviour). Now the count is bounded before any conversion.
TEST_CASE("cell grid: particles 1e14 cell sizes apart give a bounded grid", "[dem][neighbor][fuzz]") {
  const std::vector<dem::Vec3> x = {dem::Vec3(0, 0, 0), dem::Vec3(4.8e11, -3e11, 1e11), dem::Vec3(1e-3, 0, 0)};
  dem::CellGrid g;
  g.build(x, 1e-3);
  const double cells = static_cast<double>(g.nx) * g.ny * g.nz;
  CHECK(g.nx >= 1);
  CHECK(g.ny >= 1);
  CHECK(g.nz >= 1);
  CHECK(cells <= 8.0 * 3 + 64);
  CHECK(g.items.size() == 3);
  int cx, cy, cz;
  g.cell_coords(x[1], cx, cy, cz);
  CHECK((cx >= 0 && cx < g.nx && cy >= 0 && cy < g.ny && cz >= 0 && cz < g.nz));
}
