// Bad lab cases (issue #23): each refused with one line naming the file, the line and key, and
// what was expected. The valid base is cases/lab/aor_tiny.toml's content with a [lab.shear].
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "case_io/lab_case.hpp"
#include "tests/support/bad_input.hpp"

namespace fs = std::filesystem;
using bad_input::Entry;

namespace {
// line numbers: the text starts with "[lab]" on line 1
const std::string kGood =
    "[lab]\n"                                  // 1
    "layer = \"surface\"\n"                    // 2
    "particle_diameter_mean = 6e-3\n"          // 3
    "particle_diameter_std = 0.5e-3\n"         // 4
    "truncation = 2.0\n"                       // 5
    "seed = 3\n"                               // 6
    "settle_speed = 0.01\n"                    // 7
    "gravity = [0.0, 0.0, -9.81]\n"            // 8
    "\n"                                       // 9
    "[lab.soil]\n"                             // 10
    "surface_energy = 0.0\n"                   // 11
    "restitution = 0.5\n"                      // 12
    "rolling_model = \"elastic_plastic\"\n"    // 13
    "poisson = 0.3\n"                          // 14
    "\n"                                       // 15
    "[lab.aor]\n"                              // 16
    "cylinder_diameter = 0.07\n"               // 17
    "fill_height = 0.05\n"                     // 18
    "lift_speed = 0.2\n"                       // 19
    "rest_time = 0.05\n"                       // 20
    "planes = 8\n"                             // 21
    "fit_hi = 0.9\n"                           // 22
    "\n"                                       // 23
    "[lab.shear]\n"                            // 24
    "box_diameter = 0.08\n"                    // 25
    "ring_height = 0.03\n"                     // 26
    "normal_stress_kPa = [100]\n"              // 27
    "shear_speed = 0.01\n"                     // 28
    "consolidation_tolerance = 0.05\n"         // 29
    "# text outside ASCII is fine in comments: 20 \xC2\xB0""C, \xC3\x97 2, \xCE\xBC = 0.5\n";   // 30

std::string load_error(const std::string& path, const std::string& need = "") {
  trench::cases::LabCase c;
  try {
    trench::cases::load_lab_case(path, c, need);
  } catch (const trench::cases::CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("bad lab cases: one line naming the file, the line and key, and what was expected", "[lab][bad_input]") {
  const fs::path dir = fs::temp_directory_path() / ("trench_bad_lab_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "lab_case.toml").string();
  std::ofstream(path) << kGood;
  INFO(load_error(path));
  REQUIRE(load_error(path).empty());   // the base is valid

  const std::vector<Entry> list = {
      {"unknown layer", "layer = \"surface\"", "layer = \"topsoil\"", {":2:", "'layer'", "expected a layer of the soil bin"}},
      {"layer not a string", "layer = \"surface\"", "layer = 1", {":2:", "'layer'", "expected a string"}},
      {"negative diameter", "particle_diameter_mean = 6e-3", "particle_diameter_mean = -6e-3",
       {":3:", "'particle_diameter_mean'", "expected a number > 0"}},
      {"diameter as text", "particle_diameter_mean = 6e-3", "particle_diameter_mean = \"6 mm\"",
       {":3:", "'particle_diameter_mean'", "expected a number"}},
      {"smallest diameter not positive", "particle_diameter_std = 0.5e-3", "particle_diameter_std = 4e-3",
       {"'particle_diameter_std'", "positive smallest diameter"}},
      {"negative seed", "seed = 3", "seed = -1", {":6:", "'seed'", "expected an integer >= 0"}},
      {"fractional seed", "seed = 3", "seed = 1.5", {":6:", "'seed'", "expected an integer"}},
      {"threads out of range", "seed = 3", "seed = 3\nthreads = 0", {":7:", "'threads'", "expected an integer in [1, 256]"}},
      {"unknown key in [lab]", "seed = 3", "seed = 3\ncolour = 1", {":7:", "unknown key 'colour'", "[lab]"}},
      {"NaN settle speed", "settle_speed = 0.01", "settle_speed = nan", {":7:", "'settle_speed'", "expected a finite number"}},
      {"gravity of two numbers", "gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, -9.81]",
       {":8:", "'gravity'", "expected an array of 3 numbers"}},
      {"packing fraction above a dense packing", "seed = 3", "seed = 3\npacking_estimate = 0.9",
       {":7:", "'packing_estimate'", "expected a solid fraction in (0.05, 0.74)"}},
      {"max_stage_steps zero", "seed = 3", "seed = 3\nmax_stage_steps = 0", {":7:", "'max_stage_steps'", "expected an integer >= 1"}},
      {"surface energy as text", "surface_energy = 0.0", "surface_energy = \"none\"",
       {":11:", "[lab.soil]", "'surface_energy'", "expected a number"}},
      {"restitution above 1", "restitution = 0.5", "restitution = 1.5",
       {":12:", "'restitution'", "expected a coefficient of restitution in (0, 1]"}},
      {"unknown rolling model", "rolling_model = \"elastic_plastic\"", "rolling_model = \"sticky\"",
       {":13:", "'rolling_model'", "expected \"none\", \"constant_torque\" or \"elastic_plastic\""}},
      {"Poisson's ratio 0.5", "poisson = 0.3", "poisson = 0.5", {":14:", "'poisson'", "expected a Poisson's ratio in (-1, 0.5)"}},
      {"unknown damping model", "poisson = 0.3", "poisson = 0.3\ndamping_model = \"viscous\"",
       {":15:", "'damping_model'", "expected \"exact\" or \"edem\""}},
      {"unknown key in [lab.soil]", "poisson = 0.3", "poisson = 0.3\nfriction = 0.5", {":15:", "[lab.soil]", "unknown key 'friction'"}},
      {"bond spread of 1", "poisson = 0.3", "poisson = 0.3\nbond_strength_spread = 1.0",
       {":15:", "'bond_strength_spread'", "expected a fraction in [0, 1)"}},
      {"too few planes", "planes = 8", "planes = 4", {":21:", "[lab.aor]", "'planes'", "expected an integer in [8, 360]"}},
      {"fit_hi above 1", "fit_hi = 0.9", "fit_hi = 1.5", {":22:", "'fit_hi'", "expected a fraction of the radial extent"}},
      {"cylinder lower than the fill", "fill_height = 0.05", "fill_height = 0.05\ncylinder_height = 0.02",
       {":19:", "'cylinder_height'", "expected 0 (auto) or >= fill_height"}},
      {"cylinder too narrow for the particles", "cylinder_diameter = 0.07", "cylinder_diameter = 0.02",
       {":17:", "[lab.aor]", "'cylinder_diameter'"}},
      {"[lab.soil] not a table", "seed = 3", "seed = 3\nsoil = 3", {"TOML syntax error"}},   // soil is defined twice
      {"unknown table under [lab]", "[lab.aor]", "[lab.aorr]", {":16:", "[lab] unknown key 'aorr'"}},
      {"negative normal stress", "normal_stress_kPa = [100]", "normal_stress_kPa = [100, -5]",
       {":27:", "[lab.shear]", "'normal_stress_kPa'", "expected normal stresses > 0 kPa"}},
      {"empty normal stresses", "normal_stress_kPa = [100]", "normal_stress_kPa = []",
       {":27:", "'normal_stress_kPa'", "expected one or more normal stresses in kPa"}},
      {"consolidation tolerance of 1", "consolidation_tolerance = 0.05", "consolidation_tolerance = 1.0",
       {":29:", "'consolidation_tolerance'", "expected a fraction in (0, 1)"}},
      {"shear too fast to be quasi-static", "shear_speed = 0.01", "shear_speed = 5.0",
       {":28:", "'shear_speed'", "inertial number"}},
      {"record_every negative", "shear_speed = 0.01", "shear_speed = 0.01\nrecord_every = -2",
       {":29:", "'record_every'", "expected an integer >= 0"}},
      {"box too small for the particles", "box_diameter = 0.08", "box_diameter = 0.03", {":25:", "'box_diameter'"}},
      {"TOML syntax error", "seed = 3", "seed = = 3", {":6:", "TOML syntax error"}},
      {"[lab] misspelt", "[lab]\nlayer", "[labs]\nlayer", {":1:1:", "[top level] unknown key 'labs'"}},   // [lab.soil] etc. still make a [lab]
      {"unknown top-level table", "", "\n[extra]\nx = 1\n", {":32:", "[top level] unknown key 'extra'"}},
  };
  for (const Entry& e : list) {
    std::ofstream(path) << bad_input::apply(kGood, e);
    bad_input::check_message(e, path, load_error(path));
  }
  // no [lab] at all
  std::ofstream(path) << "[soil]\nx = 1\n";
  bad_input::check_message({"no [lab] table", "", "", {"missing [lab] table"}}, path, load_error(path));
  // asked for a test the case does not have
  std::string aor_only = kGood.substr(0, kGood.find("[lab.shear]"));
  std::ofstream(path) << aor_only;
  bad_input::check_message({"no [lab.shear] for a shear run", "", "", {"[lab] the case has no [lab.shear] table"}}, path,
                           load_error(path, "shear"));
  fs::remove_all(dir);
}
