#include "bench/workload/workload.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace fs = std::filesystem;

TEST_CASE("bench workloads: W1 and W2 differ only in the particles' cohesion, another name is refused", "[bench]") {
  dem::Simulation w1, w2;
  trench::bench::setup_workload(w1, "W1");
  trench::bench::setup_workload(w2, "W2");
  REQUIRE(w1.walls.size() == 5);
  CHECK(w1.materials.interaction(0, 0).surface_energy == 0);
  CHECK(w2.materials.interaction(0, 0).surface_energy == 0.25);
  CHECK(w2.materials.interaction(0, 1).surface_energy == 0);   // walls non-cohesive
  CHECK(w1.materials.interaction(0, 0).rolling_friction == w2.materials.interaction(0, 0).rolling_friction);
  dem::Simulation w3;
  CHECK_THROWS_WITH(trench::bench::setup_workload(w3, "W3"), Catch::Contains("W1 or W2"));
}

TEST_CASE("bench workloads: the lattice fills the box layer by layer", "[bench]") {
  dem::Simulation s;
  trench::bench::setup_workload(s, "W1");
  trench::bench::fill_lattice(s, 1300, 7);   // one full layer of 36 x 36 and 4 more
  REQUIRE(s.particles.size() == 1300);
  int upper = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    const auto& x = s.particles.x[i];
    CHECK((x.x() > 0 && x.x() < 0.1 && x.y() > 0 && x.y() < 0.1));
    if (x.z() > 0.1 / 36) ++upper;
  }
  CHECK(upper == 4);
}

TEST_CASE("bench workloads: a LAMMPS data file is read, a bad row named by its line", "[bench]") {
  const fs::path d = fs::temp_directory_path() / ("trench_bench_" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::ofstream(d / "ok.data") << "LAMMPS data file\n\n2 atoms\n1 atom types\n\nAtoms # sphere\n\n"
                                  "1 1 0.0025 1810 0.01 0.02 0.03\n2 1 0.002 1810 0.05 0.05 0.05\n\nVelocities\n\n2 0.1 -0.2 0.3\n";
  dem::Simulation s;
  trench::bench::read_lammps_data(s, (d / "ok.data").string());
  REQUIRE(s.particles.size() == 2);
  CHECK(s.particles.radius[0] == Approx(0.00125));
  CHECK(s.particles.v[1].y() == Approx(-0.2));
  CHECK(s.particles.v[0].norm() == 0);
  std::ofstream(d / "bad.data") << "LAMMPS data file\n\nAtoms # sphere\n\n1 1 0.0025 1810 0.01 0.02 0.03\n2 1 0.002 x 0.05 0.05 0.05\n";
  dem::Simulation b;
  CHECK_THROWS_WITH(trench::bench::read_lammps_data(b, (d / "bad.data").string()),
                    Catch::Contains("bad.data:6:") && Catch::Contains("id type diameter density x y z"));
  std::ofstream(d / "none.data") << "LAMMPS data file\n\n2 atoms\n";
  CHECK_THROWS_WITH(trench::bench::read_lammps_data(b, (d / "none.data").string()), Catch::Contains("no Atoms section"));
  fs::remove_all(d);
}

TEST_CASE("bench workloads: a tiny timed run reports its rate and stages", "[bench]") {
  trench::bench::BenchOptions o;
  o.particles = 300;
  o.settle_steps = 20;
  o.steps = 20;
  const auto r = trench::bench::run_workload(o);
  CHECK(r.particles == 300);
  CHECK(r.ptps > 0);
  CHECK(r.loop_seconds > 0);
  CHECK(r.peak_rss_kb > 0);
  CHECK_FALSE(r.stages.empty());
  o.workload = "W2";   // W2 starts from a settled W1 bed
  CHECK_THROWS_WITH(trench::bench::run_workload(o), Catch::Contains("settled W1 bed"));
}
