// State files found by the checkpoint fuzzer (tests/fuzz/fuzz_checkpoint.cpp, issue #23), kept in
// tests/fuzz/regressions/checkpoint/: each has a valid header and checksum around a payload that
// no run writes, and must be refused with a CheckpointError (before the fix, the restore built a
// neighbour grid from NaN or unbounded positions: undefined behaviour, or a hang).
#include <catch2/catch.hpp>

#include <filesystem>

#include "dem/checkpoint.hpp"
#include "dem/walls.hpp"

namespace {
// as in the harness
void setup(dem::Simulation& s) {
  dem::Material m;
  m.name = "a";
  m.density = 2500;
  m.youngs_modulus = 1e7;
  m.poisson = 0.3;
  const int a = s.materials.add_material(m);
  dem::InteractionParams p;
  p.restitution = 0.5;
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = dem::RollingModel::ElasticPlastic;
  p.surface_energy = 0.05;
  s.materials.set_interaction(a, a, p);
  for (auto& w : dem::make_box("box", dem::Vec3::Zero(), dem::Vec3(0.01, 0.01, 0.03), a)) s.walls.push_back(w);
  s.walls.back().velocity = dem::Vec3(0, 0, -0.05);
  s.params.dt = 2e-7;
  s.params.skin = 0.1e-3;
  s.params.threads = 1;
}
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
