// register_doe driven in-process through CLI11: argument wiring, files and exit status.
#include "apps/cmd_doe.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Parses argv with a fresh app; returns the exit code CLI11 would give.
int run(std::vector<std::string> args) {
  CLI::App app{"test"};
  register_doe(app);
  std::vector<const char*> argv{"trench-simulation"};
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.get_exit_code();
  }
  return 0;
}

std::string paper(const char* f) {
  return (fs::path(TRENCH_SOURCE_DIR) / "cases" / "paper" / f).string();
}

}  // namespace

TEST_CASE("cmd_doe: screen and fit write their JSON", "[calibration][cmd_doe]") {
  const auto out = fs::temp_directory_path() / ("calibration_cmd_doe_" + std::to_string(::getpid()));
  fs::remove_all(out);
  REQUIRE(run({"doe", "screen", "--data", paper("table3_pb_aor.csv"), "--response", "theta_deg",
               "--dummies", "X8,X9,X10,X11", "--out", out.string()}) == 0);
  {
    std::ifstream in(out / "screen.json");
    const auto j = nlohmann::json::parse(in);
    CHECK(j["significant"] == nlohmann::json({"X3", "X5", "X7"}));
  }
  REQUIRE(run({"doe", "fit", "--data", paper("table5_ccd_aor.csv"), "--response", "theta_deg",
               "--coding", "X3=0.18:0.02,X5=0.36:0.04,X7=8.4:1.6", "--model", "quadratic",
               "--out", out.string()}) == 0);
  {
    std::ifstream in(out / "fit.json");
    const auto j = nlohmann::json::parse(in);
    CHECK(j["coefficients"]["X7"].get<double>() == Approx(0.2562).margin(5e-5));
    CHECK(j["lack_of_fit_p"].is_number());
  }
  fs::remove_all(out);
}

TEST_CASE("cmd_doe: bad input exits non-zero", "[calibration][cmd_doe]") {
  const auto out = (fs::temp_directory_path() / "calibration_cmd_doe_bad").string();
  CHECK(run({"doe"}) != 0);  // a sub-subcommand is required
  CHECK(run({"doe", "screen", "--data", paper("table3_pb_aor.csv"), "--response", "theta_deg",
             "--out", out}) != 0);  // --dummies missing
  CHECK(run({"doe", "screen", "--data", paper("table3_pb_aor.csv"), "--response", "nope",
             "--dummies", "X8", "--out", out}) == 2);
  CHECK(run({"doe", "fit", "--data", "/nonexistent/file.csv", "--response", "y", "--out", out}) == 2);
  CHECK(run({"doe", "fit", "--data", paper("table5_ccd_aor.csv"), "--response", "theta_deg",
             "--coding", "X3=0.18", "--out", out}) == 2);
  CHECK(run({"doe", "fit", "--data", paper("table5_ccd_aor.csv"), "--response", "theta_deg",
             "--model", "cubic", "--out", out}) != 0);
  CHECK_FALSE(fs::exists(fs::path(out) / "fit.json"));
}
