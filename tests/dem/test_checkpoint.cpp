#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "dem/checkpoint.hpp"
#include "fixtures.hpp"

using namespace dem;

namespace {
void setup(Simulation& s) {
  int a = fixtures::add_mat(s, "a");
  auto p = fixtures::frictionless(0.5);
  p.static_friction = 0.5;
  p.rolling_friction = 0.1;
  p.rolling_model = RollingModel::ElasticPlastic;
  p.surface_energy = 0.05;
  s.materials.set_interaction(a, a, p);
  for (auto& w : make_box("box", Vec3::Zero(), Vec3(0.01, 0.01, 0.03), a)) s.walls.push_back(w);
  s.walls.back().velocity = Vec3(0, 0, -0.05);   // a moving lid
  s.params.dt = 2e-7;
  s.params.skin = 0.1e-3;
  s.params.sort_every_rebuilds = 2;
}
}  // namespace

TEST_CASE("save -> load -> continue gives the uninterrupted trajectory bit for bit", "[dem][checkpoint]") {
  const auto path = std::filesystem::temp_directory_path() / "trench_ckpt_test.bin";
  Simulation a;
  setup(a);
  fixtures::random_cloud(a, 500, 0.01, 0.5e-3, 0.2, 4, 0, 0.3);
  Simulation b;
  setup(b);
  b.particles = a.particles;
  a.initialize();
  a.run(3000);
  b.initialize();
  b.run(1500);
  write_checkpoint(path.string(), "test", b);
  Simulation c;
  setup(c);
  read_checkpoint(path.string(), "test", c);
  c.run(1500);
  REQUIRE(a.rebuilds > 10);
  REQUIRE(fixtures::hash_state(a) == fixtures::hash_state(c));
  REQUIRE(a.time == c.time);

  // refusals: wrong kind, corrupt byte, wrong version
  Simulation d;
  setup(d);
  REQUIRE_THROWS_WITH(read_checkpoint(path.string(), "soil-bin", d), Catch::Contains("expected 'soil-bin'"));
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    char ch;
    f.seekg(100);
    f.read(&ch, 1);
    ch ^= 0x5a;
    f.seekp(100);
    f.write(&ch, 1);
  }
  REQUIRE_THROWS_WITH(read_checkpoint(path.string(), "test", d), Catch::Contains("checksum"));
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    unsigned v = 99;
    f.seekp(8);
    f.write(reinterpret_cast<const char*>(&v), 4);
  }
  REQUIRE_THROWS_WITH(read_checkpoint(path.string(), "test", d), Catch::Contains("version 99"));
  std::filesystem::remove(path);
}
