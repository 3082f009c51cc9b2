// Scene case reading: strict keys, messages that name file, line and key; output folders.
#include <catch2/catch.hpp>
#include <array>
#include <filesystem>
#include <fstream>

#include "runs/run_output.hpp"
#include "case_io/scene_case.hpp"

namespace fs = std::filesystem;
using trench::cases::CaseError;

namespace {
const char* kGood = R"(
[simulation]
dt = 1e-6
duration = 1e-4
threads = 1

[[materials]]
name = "soil"
density = 1810.0
shear_modulus = 1e6
poisson = 0.3

[[interactions]]
a = "soil"
b = "soil"
restitution = 0.5
static_friction = 0.6
rolling_friction = 0.1
rolling_model = "elastic_plastic"
surface_energy = 0.1

[[walls]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "soil"

[[walls]]
type = "cylinder"
base = [0.0, 0.0, 0.0]
radius = 0.01
height = 0.02
material = "soil"
velocity = [0.0, 0.0, 0.01]
start_time = 0.5

[[particles]]
radius = 1e-3
material = "soil"
position = [0.0, 0.0, 0.002]

[[particles]]
id = 7
radius = 1.2e-3
material = "soil"
position = [0.003, 0.0, 0.002]
velocity = [0.1, 0.0, 0.0]
)";

std::string write(const std::string& name, const std::string& text) {
  fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string error_of(const std::string& text) {
  const std::string path = write("trench_case_test.toml", text);
  trench::cases::SceneCase sc;
  try {
    trench::cases::load_scene(path, sc);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& a, const std::string& b) {
  auto pos = s.find(a);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, a.size(), b);
}
}  // namespace

TEST_CASE("a valid scene loads with every section", "[apps][case]") {
  trench::cases::SceneCase sc;
  trench::cases::load_scene(write("trench_good.toml", kGood), sc);
  REQUIRE(sc.sim.particles.size() == 2);
  REQUIRE(sc.sim.particles.id[1] == 7);
  REQUIRE(sc.sim.walls.size() == 2);
  REQUIRE(sc.sim.walls[1].type == dem::WallType::Cylinder);
  REQUIRE(sc.sim.walls[1].start_time == 0.5);
  REQUIRE(sc.sim.materials.law(0, 0).rolling == dem::RollingModel::ElasticPlastic);
  REQUIRE(sc.sim.materials.law(0, 0).jkr);
  REQUIRE(sc.run.duration == 1e-4);
  REQUIRE_NOTHROW(sc.sim.initialize());
}

TEST_CASE("case errors name the file, the line and the key", "[apps][case]") {
  // unknown key (line 6 of the text, which starts with a newline)
  std::string m = error_of(replace(kGood, "threads = 1", "threads = 1\ntimestep = 2"));
  CHECK(m.find("trench_case_test.toml:6:") != std::string::npos);
  CHECK(m.find("unknown key 'timestep'") != std::string::npos);
  // wrong type
  m = error_of(replace(kGood, "dt = 1e-6", "dt = \"small\""));
  CHECK(m.find(":3:") != std::string::npos);
  CHECK(m.find("'dt'") != std::string::npos);
  CHECK(m.find("a number") != std::string::npos);
  // NaN and non-positive values
  CHECK(error_of(replace(kGood, "density = 1810.0", "density = nan")).find("'density': expected a finite number") != std::string::npos);
  CHECK(error_of(replace(kGood, "radius = 1e-3", "radius = -1e-3")).find("'radius': expected a number > 0") != std::string::npos);
  CHECK(error_of(replace(kGood, "poisson = 0.3", "poisson = 0.7")).find("'poisson'") != std::string::npos);
  CHECK(error_of(replace(kGood, "restitution = 0.5", "restitution = 1.5")).find("'restitution'") != std::string::npos);
  // references to unknown materials, bad enum, duplicated ids and pairs
  CHECK(error_of(replace(kGood, "material = \"soil\"\nposition = [0.0, 0.0, 0.002]", "material = \"clay\"\nposition = [0.0, 0.0, 0.002]"))
            .find("'material': expected the name of a [[materials]] entry") != std::string::npos);
  CHECK(error_of(replace(kGood, "\"elastic_plastic\"", "\"sticky\"")).find("'rolling_model'") != std::string::npos);
  CHECK(error_of(replace(kGood, "id = 7", "id = 1")).find("unique particle id") != std::string::npos);
  CHECK(error_of(replace(kGood, "position = [0.003, 0.0, 0.002]", "position = [0.003, 0.0]")).find("3 numbers") != std::string::npos);
  CHECK(error_of(std::string(kGood) + "\n[[interactions]]\na = \"soil\"\nb = \"soil\"\nrestitution = 0.4\n").find("defined twice") != std::string::npos);
  // syntax errors carry the position too
  m = error_of("[simulation]\ndt = = 1\n");
  CHECK(m.find("trench_case_test.toml:2:") != std::string::npos);
  CHECK(m.find("TOML syntax error") != std::string::npos);
  // missing sections
  CHECK(error_of("[[materials]]\nname = \"a\"\ndensity = 1.0\nshear_modulus = 1.0\npoisson = 0.3\n").find("missing [simulation]") != std::string::npos);
}

TEST_CASE("periodic axes: read with their box, refused when malformed or unsafe", "[apps][case][periodic]") {
  // the particles lie at x in [0, 0.003], the walls are a floor (parallel to x) and a cylinder
  // (not invariant along x): without the cylinder, x periodic over [-0.02, 0.02) loads and runs
  std::string text = replace(kGood, "threads = 1", "threads = 1\nperiodic = [true, false, false]\n"
                                                     "periodic_lo = [-0.02, 0.0, 0.0]\nperiodic_hi = [0.02, 0.0, 0.0]");
  const std::string no_cylinder = text.substr(0, text.find("[[walls]]\ntype = \"cylinder\"")) +
                                  text.substr(text.find("[[particles]]"));
  trench::cases::SceneCase sc;
  trench::cases::load_scene(write("trench_periodic.toml", no_cylinder), sc);
  REQUIRE(sc.sim.params.periodic.axis == std::array<bool, 3>{true, false, false});
  REQUIRE(sc.sim.params.periodic.length(0) == Approx(0.04));
  REQUIRE_NOTHROW(sc.sim.initialize());
  // the cylinder cuts the period: refused when the simulation starts, naming the wall
  trench::cases::SceneCase bad;
  trench::cases::load_scene(write("trench_periodic_cyl.toml", text), bad);
  REQUIRE_THROWS_WITH(bad.sim.initialize(), Catch::Contains("not invariant along the periodic x axis"));
  // malformed keys name the key and the line
  CHECK(error_of(replace(text, "periodic = [true, false, false]", "periodic = [true, false]")).find("'periodic': expected an array of 3 booleans") != std::string::npos);
  CHECK(error_of(replace(text, "periodic = [true, false, false]", "periodic = [1, 0, 0]")).find("'periodic'") != std::string::npos);
  CHECK(error_of(replace(text, "periodic_hi = [0.02, 0.0, 0.0]", "periodic_hi = [-0.03, 0.0, 0.0]")).find("'periodic_hi'") != std::string::npos);
  const std::string m = error_of(replace(text, "periodic_lo = [-0.02, 0.0, 0.0]\n", ""));
  CHECK(m.find("'periodic_lo'") != std::string::npos);
  CHECK(m.find("trench_case_test.toml") != std::string::npos);
}

TEST_CASE("a particle block of any size stops at max_particles", "[apps][case]") {
  // before issue #23 a block of 1e30 m overflowed the int lattice count (undefined behaviour) and
  // a block far larger than max_particles looped over all its rows after the cap
  const std::string block = "\n[[particle_blocks]]\nmaterial = \"soil\"\nmin = [0.0, 0.0, 0.0]\nmax = [1e30, 1e30, 1e30]\n"
                            "radius = 1e-3\nmax_particles = 10\n";
  trench::cases::SceneCase sc;
  trench::cases::load_scene(write("trench_block.toml", std::string(kGood) + block), sc);
  CHECK(sc.sim.particles.size() == 2 + 10);
  CHECK(error_of(std::string(kGood) + replace(block, "max_particles = 10", "max_particles = 0"))
            .find("'max_particles': expected an integer >= 1") != std::string::npos);
}

TEST_CASE("missing interactions are reported when the simulation starts", "[apps][case]") {
  trench::cases::SceneCase sc;
  std::string text = kGood;
  auto a = text.find("[[interactions]]"), b = text.find("[[walls]]");
  text.erase(a, b - a);
  trench::cases::load_scene(write("trench_noint.toml", text), sc);
  REQUIRE_THROWS_WITH(sc.sim.initialize(), Catch::Contains("no [[interactions]] entry for materials 'soil' and 'soil'"));
}

TEST_CASE("run folders appear only when complete", "[apps][output]") {
  fs::path final_dir = fs::temp_directory_path() / "trench_run_output_test";
  fs::remove_all(final_dir);
  {
    trench::RunOutput out(final_dir);
    std::ofstream(out.file("a.txt")) << "x";
    REQUIRE_FALSE(fs::exists(final_dir));   // not committed: nothing under the final name
  }
  REQUIRE_FALSE(fs::exists(final_dir));     // abandoned: the partial folder is gone too
  {
    trench::RunOutput out(final_dir);
    std::ofstream(out.file("a.txt")) << "x";
    out.commit();
  }
  REQUIRE(fs::exists(final_dir / "a.txt"));
  {
    trench::RunOutput out(final_dir);       // a second run replaces the first whole
    std::ofstream(out.file("b.txt")) << "y";
    out.commit();
  }
  REQUIRE(fs::exists(final_dir / "b.txt"));
  REQUIRE_FALSE(fs::exists(final_dir / "a.txt"));
  fs::remove_all(final_dir);
}

