// Bad calibration plans (issue #23): each refused with one line naming the file, the line and
// key, and what was expected. The valid base: two factors of cases/lab/aor_tiny.toml's soil.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "calibration/pipeline/calibrate.hpp"
#include "case_io/case_reader.hpp"
#include "tests/support/bad_input.hpp"

namespace fs = std::filesystem;
using bad_input::Entry;

namespace {
const std::string kFactor2 =
    "[[calibration.factors]]\n"                // 12
    "name = \"X7\"\n"                          // 13
    "key = \"surface_energy\"\n"               // 14
    "low = 5\n"                                // 15
    "high = 15\n";                             // 16
const std::string kTarget =
    "[[calibration.targets]]\n"                // 17
    "layer = \"surface\"\n"                    // 18
    "value = 30.0\n";                          // 19
const std::string kGood =
    "[calibration]\n"                          // 1
    "test = \"aor\"\n"                         // 2
    "base_case = \"base.toml\"\n"              // 3
    "design = \"ccd\"\n"                       // 4
    "centre_points = 2\n"                      // 5
    "replicates = 1\n"                         // 6
    "[[calibration.factors]]\n"                // 7
    "name = \"X3\"\n"                          // 8
    "key = \"rolling_friction\"\n"             // 9
    "low = 0.1\n"                              // 10
    "high = 0.3\n" +                           // 11
    kFactor2 + kTarget;

std::string load_error(const std::string& path) {
  try {
    (void)trench::calibration_pipeline::load_calibration_plan(path);
  } catch (const trench::cases::CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("bad calibration plans: one line naming the file, the line and key, and what was expected",
          "[calibration][bad_input]") {
  const fs::path dir = fs::temp_directory_path() / ("trench_bad_plan_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(fs::path(TRENCH_SOURCE_DIR) / "cases/lab/aor_tiny.toml", dir / "base.toml", fs::copy_options::overwrite_existing);
  const std::string path = (dir / "plan.toml").string();
  std::ofstream(path) << kGood;
  INFO(load_error(path));
  REQUIRE(load_error(path).empty());   // the base is valid

  const std::vector<Entry> list = {
      {"unknown test", "test = \"aor\"", "test = \"triaxial\"", {":2:", "[calibration]", "'test'", "expected \"aor\" or \"shear\""}},
      {"missing base case", "base_case = \"base.toml\"", "base_case = \"missing.toml\"",
       {":3:", "'base_case'", "expected a lab case file (relative to the plan)", "does not exist"}},
      {"base case a folder", "base_case = \"base.toml\"", "base_case = \".\"", {":3:", "'base_case'", "does not exist"}},
      {"unknown design", "design = \"ccd\"", "design = \"factorial\"", {":4:", "'design'", "expected \"ccd\" or \"bbd\""}},
      {"Box-Behnken with two factors", "design = \"ccd\"", "design = \"bbd\"", {":4:", "'design'", "Box-Behnken needs 3 or more"}},
      {"no centre points", "centre_points = 2", "centre_points = 0", {":5:", "'centre_points'", "expected an integer in [1, 10]"}},
      {"too many replicates", "replicates = 1", "replicates = 50", {":6:", "'replicates'", "expected an integer in [1, 20]"}},
      {"replicates as text", "replicates = 1", "replicates = \"one\"", {":6:", "'replicates'", "expected an integer"}},
      {"unknown key", "replicates = 1", "replicates = 1\nreplicate = 2", {":7:", "[calibration] unknown key 'replicate'"}},
      {"factor of an unknown key", "key = \"rolling_friction\"", "key = \"colour\"",
       {":9:", "[calibration.factors[0]]", "'key'", "expected a [lab.soil] key"}},
      {"factor range reversed", "high = 0.3", "high = 0.05", {":11:", "'high'", "expected a finite range with low < high"}},
      {"factor bound missing", "low = 0.1\n", "", {"[calibration.factors[0]]", "'low'", "expected a number (missing)"}},
      {"factor name used twice", "name = \"X3\"", "name = \"X7\"", {":13:", "[calibration.factors[1]]", "'name'", "a name not used by another factor"}},
      {"factor key set twice", "key = \"surface_energy\"", "key = \"rolling_friction\"",
       {":14:", "'key'", "expected a key not set by another factor"}},
      {"unknown factor key", "high = 15\n", "high = 15\nstep = 1\n", {":17:", "[calibration.factors[1]] unknown key 'step'"}},
      {"one factor", kFactor2, "", {"'factors'", "expected 2 to 6 [[calibration.factors]]"}},
      {"design points below the key's minimum", "low = 0.1", "low = 0.0",
       {"factor X3 (rolling_friction): design point", "expected a number >= 0", "narrow the range"}},
      {"unknown target layer", "layer = \"surface\"", "layer = \"topsoil\"",
       {":18:", "[calibration.targets[0]]", "'layer'", "expected \"surface\", \"middle\" or \"deep\""}},
      {"target as text", "value = 30.0", "value = \"30 deg\"", {":19:", "'value'", "expected a number"}},
      {"no targets", kTarget, "", {"'targets'", "expected [[calibration.targets]] tables"}},
      {"layer parameters missing", "replicates = 1", "replicates = 1\nlayer_parameters = \"nowhere.toml\"",
       {":7:", "'layer_parameters'", "does not exist"}},
      {"direct search with too few evaluations", "", "[calibration.direct]\nmax_evaluations = 3\n",
       {":21:", "[calibration.direct]", "'max_evaluations'", "expected an integer in [2k + 2, 99] = [6, 99]"}},
      {"direct search tolerance of 0.5", "", "[calibration.direct]\ntolerance = 0.5\n",
       {":21:", "'tolerance'", "expected a relative error in (0, 0.5)"}},
      {"ascent without a screen", "", "[calibration.ascent]\nsteps = 4\n",
       {"[calibration.ascent]", "'steps'", "expected a [calibration.screen] first"}},
      {"screen of 13 runs", "", "[calibration.screen]\nruns = 13\n", {":21:", "'runs'", "expected 12, 20 or 24"}},
      {"screen without factors", "", "[calibration.screen]\nruns = 12\n", {"[calibration.screen]", "'factors'", "expected [[calibration.screen.factors]]"}},
      {"TOML syntax error", "centre_points = 2", "centre_points = 2 2", {":5:", "TOML syntax error"}},
      {"[calibration] misspelt", "[calibration]\n", "[calibrate]\n", {":1:1:", "[top level] unknown key 'calibrate'"}},   // [[calibration.factors]] still make one
  };
  for (const Entry& e : list) {
    std::ofstream(path) << bad_input::apply(kGood, e);
    bad_input::check_message(e, path, load_error(path));
  }
  fs::remove_all(dir);
}
