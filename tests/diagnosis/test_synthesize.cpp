// [[effects]] in a trench case (case_io/trench_case.cpp) and `trench-simulation synthesize`
// (coupling/job/synthesize_job.cpp, through apps/cmd_synthesize) end to end on a tiny case: a 0.20 x 0.16 x 0.06 m bin of 10 mm
// particles, a 70 mm shovel at 30 mm over 0.14 m of track, no pictures.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "apps/cmd_synthesize.hpp"
#include "case_io/trench_case.hpp"
#include "diagnosis/effects.hpp"
#include "diagnosis/recording.hpp"
#include "tool/mesh.hpp"
#include "tool/shovel.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using Catch::Contains;

// trench::apps::exit_code() comes from tests/support/exit_code_stub.cpp

namespace {

const char* kSoilBin = R"([soil_bin]
length = 0.20
width = 0.16
depth = 0.06
coarse_grain_diameter = 0.010
settle_speed = 0.02
resettle_time = 0.01
relax_time = 0.01
overfill_height = 0.012
form_bonds = false
threads = 2
seed = 4
[[soil_bin.layers]]
name = "surface"
top = 0.0
bottom = 0.02
[[soil_bin.layers]]
name = "middle"
top = 0.02
bottom = 0.04
[[soil_bin.layers]]
name = "deep"
top = 0.04
bottom = 0.06
)";

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("trench-synth-" + std::to_string(::getpid()) + "-" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    if (!std::getenv("TRENCH_E2E_KEEP")) fs::remove_all(path, ec);
  }
};

trench::cases::TrenchCase load_text(const std::string& text) {
  trench::cases::TrenchCase c;
  trench::cases::load_trench_case_text(text, "case.toml", "", c);
  return c;
}

void refuse(const std::string& text, const std::string& what) {
  INFO(text);
  try {
    load_text(text);
    FAIL("accepted");
  } catch (const trench::cases::CaseError& e) {
    CHECK_THAT(e.what(), Contains(what));
  }
}

}  // namespace

TEST_CASE("trench_case_reads_effects", "[diagnosis][effects][case]") {
  const std::string base = std::string(kSoilBin);
  const auto c = load_text(base + R"(
[[effects]]
name = "hard_pan"
top = 0.02
bottom = 0.04
strength_factor = 5
[[effects]]
name = "adhesion"
[[effects]]
name = "bond_spread"
seed = 3
)");
  REQUIRE(c.effects.size() == 3);
  CHECK(c.effects[0].name() == "hard_pan");
  CHECK(c.effects[0]["top"] == 0.02);
  CHECK(c.effects[0]["strength_factor"] == 5);
  CHECK(c.effects[0]["friction_factor"] == diagnosis::find_param(*c.effects[0].def, "friction_factor")->def);
  CHECK(c.effects[1].name() == "adhesion");
  CHECK(c.effects[2]["seed"] == 3);   // a TOML integer
  CHECK(load_text(base).effects.empty());

  // errors name the file, the line, the table and the key (the [soil_bin] text has 24 lines)
  refuse(base + "[[effects]]\nname = \"hard_pan\"\ntpo = 0.1\n", "case.toml:27:7: [effects.0] unknown key 'tpo'");
  refuse(base + "[[effects]]\nname = \"hard_pan\"\nstrength_factor = 50\n",
         "case.toml:27:19: [effects.0] key 'strength_factor': expected a value in [1, 20] (factor on JKR surface energy");
  refuse(base + "[[effects]]\nname = \"wet_spot\"\n",
         "case.toml:26:8: [effects.0] key 'name': expected one of the registered effects: stratification, bond_spread");
  refuse(base + "[[effects]]\ntop = 0.1\n", "[effects.0] key 'name': expected a string (missing)");
  refuse(base + "[[effects]]\nname = \"hard_pan\"\ntop = \"deep\"\n", "case.toml:27:7: [effects.0] key 'top': expected a number");
  refuse(base + "[[effects]]\nname = \"adhesion\"\n[[effects]]\nname = \"hard_pan\"\ntop = 0.3\nbottom = 0.2\n",
         "case.toml:30:10: [effects.1] key 'bottom': expected a depth greater than top");
  refuse(base + "[[effects]]\nname = \"bond_spread\"\nseed = 1.5\n", "key 'seed': expected a whole number");
}

TEST_CASE("synthesize_writes_a_recording_that_hides_the_effect", "[diagnosis][synthesize]") {
  TempDir d("roundtrip");
  tool::ShovelParams sp;   // the small shovel of tests/apps/test_trench_e2e.cpp
  sp.width = 0.07;
  sp.depth = 0.05;
  sp.share_length = 0.045;
  sp.wing_chord = 0.015;
  sp.thickness = 0.004;
  sp.edge_thickness = 0.0012;
  sp.shank_thickness = 0.007;
  sp.shank_offset = 0.012;
  sp.shank_length = 0.03;
  sp.shank_nose = 0.008;
  sp.shank_top = 0.06;
  sp.subdivisions = 2;
  const fs::path mesh = d.path / "shovel.stl";
  tool::write_stl_binary(mesh.string(), tool::make_shovel(sp));
  const fs::path base = d.path / "base.toml";
  std::ofstream(base) << kSoilBin << "[tool]\nmesh = \"" << mesh.string() << R"("
depth = 0.03
[trench]
speed_kmh = 5.0
start_x = -0.003
accel_distance = 0.03
hold_distance = 0.08
decel_distance = 0.03
settle_after = 0.01
sample_interval = 0.001
[measure]
stations = 3
seed = 2
half_window = 0.015
[output]
pictures = false
log_every = 60
)";
  trench::apps::SynthesizeOptions o;
  o.case_path = base.string();
  o.effects = {"hard_pan:top=0.01,bottom=0.04,strength_factor=5,friction_factor=1.5", "recorded_speed:speed_factor=0.9"};
  o.noise_force = 2.0;
  o.noise_profile_mm = 1.0;
  o.seed = 3;
  o.out_dir = (d.path / "rec").string();

  // the truth may not go into the recording's folder (checked before anything runs)
  o.reveal = (d.path / "rec" / "truth.json").string();
  CHECK_THROWS_WITH(trench::apps::run_synthesize(o), Contains("lies inside --out"));
  o.reveal = (d.path / "truth.json").string();
  o.effects.push_back("hard_pan:top=0.3");
  CHECK_THROWS_WITH(trench::apps::run_synthesize(o), Contains("--effect 'hard_pan:top=0.3'"));
  o.effects.pop_back();

  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(trench::apps::run_synthesize(o) == 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("synthesize round trip: %.1f s\n", wall);

  const diagnosis::Recording rec = diagnosis::load_recording(o.out_dir);
  const auto& c = rec.conditions;
  CHECK(c.name.rfind("synthetic recording ", 0) == 0);
  CHECK(c.depth == 0.03);
  CHECK(c.nominal_speed == Approx(5.0 / 3.6));   // the nominal speed, not the effect's
  CHECK(c.bin_length == 0.20);
  CHECK(c.zone_x0 == Approx(0.027));
  CHECK(c.zone_x1 == Approx(0.107));
  CHECK(c.stations.size() == 3);
  CHECK(*c.noise_force == 2.0);
  CHECK(*c.noise_profile == 0.001);
  CHECK(rec.force.size() > 100);
  REQUIRE(rec.force.speed.has_value());
  double vmax = 0;
  for (double v : *rec.force.speed) vmax = std::max(vmax, v);
  CHECK(vmax == Approx(0.9 * 5.0 / 3.6).epsilon(1e-6));   // the tractor's speed as recorded
  CHECK(rec.profiles.size() == 3);
  // nothing in the folder names an effect
  for (const auto& e : fs::directory_iterator(o.out_dir)) {
    const std::string text = slurp(e.path());
    for (const auto& def : diagnosis::effect_registry()) {
      INFO(e.path().string() << " names " << def.name);
      CHECK(text.find(def.name) == std::string::npos);
    }
  }
  // the truth
  const json r = json::parse(slurp(o.reveal));
  REQUIRE(r["effects"].size() == 2);
  CHECK(r["effects"][0]["name"] == "hard_pan");
  CHECK(r["effects"][0]["params"]["strength_factor"] == 5.0);
  CHECK(r["effects"][1]["params"]["speed_factor"] == 0.9);
  CHECK(r["soil_bin_seed"]["used"] == 4 + 1000 + 3);
  CHECK(r["noise"]["force_sd_N"] == 2.0);
  CHECK(r["effects_applied"].size() == 2);
  CHECK(r["effects_applied"][0]["result"]["particles"].get<double>() > 0);
  CHECK(r["run"]["field_speed_m_s"].get<double>() == Approx(0.9 * 5.0 / 3.6));
  CHECK(r["recording_name"] == c.name);
  // the run's temporary folder is gone
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    CHECK(e.path().filename().string().rfind("trench_synthesize_" + std::to_string(::getpid()) + "_", 0) != 0);
}
