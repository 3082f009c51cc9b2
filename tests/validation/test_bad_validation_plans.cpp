// Bad validation plans (issue #23): each refused with one line naming the file, the line and
// key, and what was expected. The valid base points at the committed quick trench case and the
// 25 mm lab cases.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "case_io/case_reader.hpp"
#include "validation/validate.hpp"
#include "tests/support/bad_input.hpp"

namespace fs = std::filesystem;
using bad_input::Entry;

namespace {
std::string good_plan() {
  const std::string c = (fs::path(TRENCH_SOURCE_DIR) / "cases").string();
  return "[validation]\n"                                               // 1
         "trench_case = \"" + c + "/validation/trench_quick.toml\"\n"   // 2
         "aor_case = \"" + c + "/lab/aor_25mm.toml\"\n"                 // 3
         "shear_case = \"" + c + "/lab/shear_25mm.toml\"\n"             // 4
         "normal_stress_kPa = [50, 100, 150]\n"                         // 5
         "verify_stress_kPa = 100\n"                                    // 6
         "shear_speed = 0.035\n"                                        // 7
         "lab_replicates = 2\n"                                         // 8
         "field_bound = 0.10\n"                                         // 9
         "rake_deg = 30\n"                                              // 10
         "[field]\n"                                                    // 11
         "draft_force_N = 1526.94\n"                                    // 12
         "trench_width_mm = 249.6\n"                                    // 13
         "ridge_height_mm = 52.8\n"                                     // 14
         "[paper]\n"                                                    // 15
         "draft_force_error = 0.0684\n"                                 // 16
         "shear_errors = [0.0138, 0.0253, 0.0284]\n"                    // 17
         "[targets]\n"                                                  // 18
         "aor_deg = [28.34, 26.85, 24.56]\n"                            // 19
         "shear_kPa = [63.33, 65.91, 73.05]\n"                          // 20
         "[[variants]]\n"                                               // 21
         "label = \"0.6 m wide bin\"\n"                                 // 22
         "kind = \"bin width\"\n"                                       // 23
         "soil_bin = { width = 0.6 }\n";                                // 24
}

std::string load_error(const std::string& path) {
  try {
    (void)trench::validation::load_validation_plan(path);
  } catch (const trench::cases::CaseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("bad validation plans: one line naming the file, the line and key, and what was expected",
          "[validate][bad_input]") {
  const fs::path dir = fs::temp_directory_path() / ("trench_bad_validation_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "plan.toml").string();
  const std::string good = good_plan();
  std::ofstream(path) << good;
  INFO(load_error(path));
  REQUIRE(load_error(path).empty());   // the base is valid

  const std::vector<Entry> list = {
      {"missing trench case", "validation/trench_quick.toml", "validation/nowhere.toml",
       {":2:", "[validation]", "'trench_case'", "expected a file relative to the plan", "does not exist"}},
      {"lab case a folder", "/lab/aor_25mm.toml", "/lab", {":3:", "'aor_case'", "does not exist"}},
      {"no normal stresses", "normal_stress_kPa = [50, 100, 150]", "normal_stress_kPa = []",
       {":5:", "'normal_stress_kPa'", "expected a list of normal stresses > 0 (kPa)"}},
      {"a negative normal stress", "normal_stress_kPa = [50, 100, 150]", "normal_stress_kPa = [50, 100, -150]",
       {":5:", "'normal_stress_kPa'", "expected normal stresses > 0 (kPa)"}},
      {"verification stress not listed", "verify_stress_kPa = 100", "verify_stress_kPa = 120",
       {":6:", "'verify_stress_kPa'", "expected one of normal_stress_kPa"}},
      {"shear speed zero", "shear_speed = 0.035", "shear_speed = 0", {":7:", "'shear_speed'", "expected a number > 0"}},
      {"no lab replicates", "lab_replicates = 2", "lab_replicates = 0", {":8:", "'lab_replicates'", "expected an integer in [1, 20]"}},
      {"field bound as a percentage", "field_bound = 0.10", "field_bound = 10", {":9:", "'field_bound'", "expected a relative error in (0, 1)"}},
      {"rake above 90 degrees", "rake_deg = 30", "rake_deg = 95", {":10:", "'rake_deg'", "expected a rake angle in (0, 90] degrees"}},
      {"unknown key", "rake_deg = 30", "rake_deg = 30\nrake = 30", {":11:", "[validation] unknown key 'rake'"}},
      {"negative field draft", "draft_force_N = 1526.94", "draft_force_N = -1526.94",
       {":12:", "[field]", "'draft_force_N'", "expected a number > 0"}},
      {"field width missing", "trench_width_mm = 249.6\n", "", {"[field]", "'trench_width_mm'", "expected a number", "(missing)"}},
      {"negative paper error", "draft_force_error = 0.0684", "draft_force_error = -0.0684",
       {":16:", "[paper]", "'draft_force_error'", "expected a number >= 0"}},
      {"two shear errors for three layers", "shear_errors = [0.0138, 0.0253, 0.0284]", "shear_errors = [0.0138, 0.0253]",
       {":17:", "'shear_errors'", "expected three relative errors > 0"}},
      {"two angles of repose", "aor_deg = [28.34, 26.85, 24.56]", "aor_deg = [28.34, 26.85]",
       {":19:", "[targets]", "'aor_deg'", "expected three angles of repose (deg)"}},
      {"shear targets missing", "shear_kPa = [63.33, 65.91, 73.05]\n", "", {"[targets]", "'shear_kPa'", "(missing)"}},
      {"unknown variant kind", "kind = \"bin width\"", "kind = \"colour\"",
       {":23:", "[variants[0]]", "'kind'", "expected \"particle size\", \"bin width\" or \"evidence\""}},
      {"empty variant label", "label = \"0.6 m wide bin\"", "label = \"\"", {":22:", "'label'", "expected a non-empty label of its own"}},
      {"variant override not a table", "soil_bin = { width = 0.6 }", "soil_bin = 0.6",
       {":24:", "'soil_bin'", "expected a table of the trench case's keys to replace"}},
      {"variant that breaks the trench case", "soil_bin = { width = 0.6 }", "soil_bin = { width = -0.6 }",
       {"variant '0.6 m wide bin'", "'width'", "expected a number > 0"}},
      {"no [field] table", "[field]\n", "[fields]\n", {"missing [field] table"}},
      {"TOML syntax error", "rake_deg = 30", "rake_deg = [30", {":11:", "TOML syntax error"}},   // where the parser sees it
  };
  for (const Entry& e : list) {
    std::ofstream(path) << bad_input::apply(good, e);
    bad_input::check_message(e, path, load_error(path));
  }
  fs::remove_all(dir);
}
