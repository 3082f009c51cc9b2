// The envelope calibration (issue #19 §2; calibration/pipeline/run_envelope.cpp) with a closed-form
// "DEM": a Mohr-Coulomb soil whose cohesion is linear in the bond shear strength and whose
// friction is quadratic in the soil-soil friction, so that every stress's strength is exactly a
// quadratic in the two factors and a reachable target line is met exactly.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/lab_runs.hpp"
#include "case_io/case_reader.hpp"
#include "tests/calibration/pipeline/calibration_test_plans.hpp"

namespace fs = std::filesystem;
using trench::calibration_pipeline::CalibrationPlan;
using trench::calibration_pipeline::PointJob;
using trench::calibration_pipeline::PointResult;

namespace {

const double kSigma[4] = {25, 50, 100, 200};

// c = 2 kPa + 1e-4 b (b the bond shear strength in Pa), tan(phi) = 0.2 + 0.5 mu + 0.1 mu^2
double cohesion(double b) { return 2 + 1e-4 * b; }
double tan_phi(double mu) { return 0.2 + 0.5 * mu + 0.1 * mu * mu; }

PointResult evaluate_one(const PointJob& j) {
  toml::table t = toml::parse(j.case_text);
  const toml::table& soil = *t["lab"]["soil"].as_table();
  const double mu = soil["static_friction"].value_or(-1.0), b = soil["bond_shear_strength"].value_or(-1.0);
  PointResult r;
  for (double s : kSigma) r.responses.push_back(cohesion(b) + s * tan_phi(mu));
  r.response = std::nan("");
  r.run_dir = "runs/" + j.hash;
  return r;
}

struct Dir {
  fs::path p;
  Dir() {
    p = fs::temp_directory_path() / ("trench_calibrate_env_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    calibration_test_plans::write_envelope_base_case(p);
  }
  ~Dir() { fs::remove_all(p); }
  fs::path plan(const std::string& targets, const std::string& extra = "") const {
    std::ofstream(p / "plan.toml") << "[calibration]\ntest = \"shear\"\nbase_case = \"base.toml\"\ndesign = \"ccd\"\n"
                                      "centre_points = 2\nenvelope_kPa = [25, 50, 100, 200]\n" << extra
                                   << "[[calibration.factors]]\nname = \"X9\"\nkey = \"static_friction\"\nlow = 0.4\nhigh = 0.8\n"
                                      "[[calibration.factors]]\nname = \"X15\"\nkey = \"bond_shear_strength\"\nlow = 3e4\nhigh = 1.2e5\n"
                                   << targets;
    return p / "plan.toml";
  }
};

double deg(double rad) { return rad * 180 / M_PI; }

}  // namespace

TEST_CASE("calibrate_envelope_line_of_points_is_the_least_squares_mohr_coulomb_line", "[calibration][envelope]") {
  const auto l = trench::calibration_pipeline::envelope_line({25, 50, 100, 200}, {10 + 25 * 0.5, 10 + 50 * 0.5, 10 + 100 * 0.5, 10 + 200 * 0.5});
  CHECK(l.cohesion_kPa == Approx(10).epsilon(1e-12));
  CHECK(l.friction_angle_deg == Approx(deg(std::atan(0.5))).epsilon(1e-12));
  CHECK(l.r2 == Approx(1).epsilon(1e-12));
  CHECK_THROWS(trench::calibration_pipeline::envelope_line({100, 100}, {1, 2}));
}

TEST_CASE("calibrate_envelope_recovers_a_cohesion_and_friction_angle_and_a_set_of_points", "[calibration][envelope]") {
  Dir d;
  // surface: c = 8 kPa, phi = 30 deg; deep: the points of c = 10 kPa, phi = 27 deg
  std::string pts;
  for (double s : kSigma) pts += (pts.empty() ? "" : ", ") + std::to_string(10 + s * std::tan(27 * M_PI / 180));
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan("[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 30\n"
             "[[calibration.targets]]\nlayer = \"deep\"\nshear_strength_kPa = [" + pts + "]\n")
          .string());
  REQUIRE(plan.envelope());
  REQUIRE(plan.envelope_keys == std::vector<std::string>{"25", "50", "100", "200"});
  REQUIRE(plan.targets[0].envelope.size() == 4);
  CHECK(plan.targets[0].envelope[2] == Approx(8 + 100 * std::tan(M_PI / 6)).epsilon(1e-12));
  int batches = 0;
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    ++batches;
    std::vector<PointResult> out;
    for (const auto& job : jobs) out.push_back(evaluate_one(job));
    return out;
  });
  CHECK(batches == 2);   // the design, then the verifications
  CHECK(j["mode"] == "envelope");
  REQUIRE(j["fits"].size() == 4);
  for (const auto& f : j["fits"]) CHECK(f["fit"]["r2"].get<double>() == Approx(1).epsilon(1e-9));   // exactly quadratic
  REQUIRE(j["solutions"].size() == 2);
  const double expect_c[2] = {8, 10}, expect_phi[2] = {30, 27};
  for (std::size_t t = 0; t < 2; ++t) {
    const auto& s = j["solutions"][t];
    INFO(s.dump(1));
    CHECK(s["verification_error"].get<double>() < 1e-6);
    CHECK(s["verified_line"]["cohesion_kPa"].get<double>() == Approx(expect_c[t]).epsilon(1e-5));
    CHECK(s["verified_line"]["friction_angle_deg"].get<double>() == Approx(expect_phi[t]).epsilon(1e-6));
    CHECK_FALSE(s["on_boundary"].get<bool>());
    // the solution is the closed form: b from c, mu from tan(phi)
    const double tp = std::tan(expect_phi[t] * M_PI / 180);
    const double mu = (-5 + std::sqrt(25 + 40 * (tp - 0.2))) / 2;
    CHECK(s["settings"]["static_friction"].get<double>() == Approx(mu).epsilon(1e-5));
    CHECK(s["settings"]["bond_shear_strength"].get<double>() == Approx((expect_c[t] - 2) / 1e-4).epsilon(1e-5));
  }
  CHECK(j["bar_met"].get<bool>());
  // the files: design.csv with one column per stress, the report's tables, the layers fragment
  std::ifstream dc(d.p / "out" / "design.csv");
  std::string header;
  std::getline(dc, header);
  CHECK_THAT(header, Catch::Contains("shear_strength_kPa_at_25,shear_strength_kPa_at_50,shear_strength_kPa_at_100,shear_strength_kPa_at_200"));
  std::ifstream rf(d.p / "out" / "REPORT.md");
  std::stringstream rs;
  rs << rf.rdbuf();
  CHECK_THAT(rs.str(), Catch::Contains("shear strength envelope") && Catch::Contains("| surface | response surface | 8 | 30 |"));
  const toml::table layers = toml::parse_file((d.p / "out" / "layers.toml").string());
  CHECK(layers["soil_bin"]["layers"].as_array()->size() == 2);
}

TEST_CASE("calibrate_envelope_a_line_outside_the_box_is_reported_missed_on_the_boundary", "[calibration][envelope]") {
  Dir d;
  // phi = 45 deg needs tan(phi) = 1, mu = 1.4: outside [0.4, 0.8]
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan("[[calibration.targets]]\nlayer = \"middle\"\ncohesion_kPa = 8\nfriction_angle_deg = 45\n").string());
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) out.push_back(evaluate_one(job));
    return out;
  });
  const auto& s = j["solutions"][0];
  CHECK(s["on_boundary"].get<bool>());
  CHECK(s["settings"]["static_friction"].get<double>() == Approx(0.8).epsilon(1e-6));
  CHECK(s["verification_error"].get<double>() > 0.05);
  CHECK_FALSE(j["bar_met"].get<bool>());
  std::ifstream rf(d.p / "out" / "REPORT.md");
  std::stringstream rs;
  rs << rf.rdbuf();
  CHECK_THAT(rs.str(), Catch::Contains("lies on the box's boundary") && Catch::Contains("missed"));
}

TEST_CASE("calibrate_envelope_direct_route_fits_all_stresses_on_the_dem", "[calibration][envelope]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan("[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 30\n",
             "[calibration.direct]\nmax_evaluations = 30\nreplicates = 1\ntolerance = 0.005\n")
          .string());
  const auto j = trench::calibration_pipeline::run_calibration(plan, d.p / "out", [&](const std::vector<PointJob>& jobs) {
    std::vector<PointResult> out;
    for (const auto& job : jobs) out.push_back(evaluate_one(job));
    return out;
  });
  REQUIRE(j.contains("direct"));
  const auto& s = j["direct"]["solutions"][0];
  INFO(s.dump(1));
  CHECK(s["stop"].get<std::string>() == "stop value reached");
  // stopped at an RMS miss <= 0.5 % over the 4 stresses, so no stress misses by more than 2 x 0.5 %
  CHECK(s["verification_error"].get<double>() <= 0.01);
  std::ifstream dc(d.p / "out" / "direct.csv");
  std::string header;
  std::getline(dc, header);
  CHECK_THAT(header, Catch::Contains("mean_shear_strength_kPa_at_200,rms_relative_error"));
  REQUIRE(j["routes"].size() == 2);
}

TEST_CASE("calibrate_envelope_plan_errors_name_the_key", "[calibration][envelope][bad_input]") {
  Dir d;
  const std::string ok = "[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 30\n";
  auto error = [&](const std::string& targets, const std::string& extra) {
    try {
      (void)trench::calibration_pipeline::load_calibration_plan(d.plan(targets, extra).string());
    } catch (const trench::cases::CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  REQUIRE(error(ok, "").empty());
  CHECK_THAT(error(ok, "normal_stress_kPa = 100\n"), Catch::Contains("beside envelope_kPa"));
  CHECK_THAT(error(ok, "refine_steps = 1\n"), Catch::Contains("refine_steps") && Catch::Contains("0 with envelope_kPa"));
  CHECK_THAT(error(ok, "confirm_replicates = 4\n"), Catch::Contains("confirm_replicates"));
  CHECK_THAT(error("[[calibration.targets]]\nlayer = \"surface\"\nvalue = 60\n", ""), Catch::Contains("cohesion_kPa and friction_angle_deg"));
  CHECK_THAT(error("[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\n", ""), Catch::Contains("friction_angle_deg"));
  CHECK_THAT(error("[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 80\n", ""),
             Catch::Contains("friction angle in [0, 70)"));
  CHECK_THAT(error("[[calibration.targets]]\nlayer = \"surface\"\nshear_strength_kPa = [1, 2, 3]\n", ""),
             Catch::Contains("4 strengths in kPa"));
  CHECK_THAT(error("[[calibration.targets]]\nlayer = \"surface\"\nshear_strength_kPa = [1, 2, 3, 4]\ncohesion_kPa = 2\nfriction_angle_deg = 30\n", ""),
             Catch::Contains("shear_strength_kPa") && Catch::Contains("or shear_strength_kPa (one per envelope_kPa)"));
  // a stress the base case does not shear at, and stresses out of order
  {
    std::ofstream(d.p / "plan.toml") << "[calibration]\ntest = \"shear\"\nbase_case = \"base.toml\"\nenvelope_kPa = [25, 75]\n"
                                        "[[calibration.factors]]\nname = \"X9\"\nkey = \"static_friction\"\nlow = 0.4\nhigh = 0.8\n"
                                        "[[calibration.factors]]\nname = \"X15\"\nkey = \"bond_shear_strength\"\nlow = 3e4\nhigh = 1.2e5\n" << ok;
    try {
      (void)trench::calibration_pipeline::load_calibration_plan((d.p / "plan.toml").string());
      FAIL("no error");
    } catch (const trench::cases::CaseError& e) {
      CHECK_THAT(e.what(), Catch::Contains("envelope_kPa") && Catch::Contains("75 is not"));
    }
  }
  {
    std::ofstream(d.p / "plan.toml") << "[calibration]\ntest = \"shear\"\nbase_case = \"base.toml\"\nenvelope_kPa = [50, 25]\n"
                                        "[[calibration.factors]]\nname = \"X9\"\nkey = \"static_friction\"\nlow = 0.4\nhigh = 0.8\n"
                                        "[[calibration.factors]]\nname = \"X15\"\nkey = \"bond_shear_strength\"\nlow = 3e4\nhigh = 1.2e5\n" << ok;
    CHECK_THROWS_WITH(trench::calibration_pipeline::load_calibration_plan((d.p / "plan.toml").string()),
                      Catch::Contains("strictly increasing"));
  }
}

TEST_CASE("calibrate_envelope_reads_every_strength_of_a_lab_shear_summary", "[calibration][envelope]") {
  Dir d;
  const CalibrationPlan plan = trench::calibration_pipeline::load_calibration_plan(
      d.plan("[[calibration.targets]]\nlayer = \"surface\"\ncohesion_kPa = 8\nfriction_angle_deg = 30\n").string());
  // as `lab shear` writes it: shear_strength_kPa keyed by the stress in %g
  std::ofstream(d.p / "summary.json") << R"({"shear_strength_kPa": {"25": 20.5, "50": 33.25, "100": 61.0, "200": 118.75}})";
  PointResult r;
  trench::calibration_pipeline::read_responses(d.p / "summary.json", plan, r);
  CHECK(r.responses == std::vector<double>{20.5, 33.25, 61.0, 118.75});
  CHECK(std::isnan(r.response));
  CHECK(trench::calibration_pipeline::response_text(r, plan) == "shear_strength_kPa = 20.5 / 33.25 / 61 / 118.8 at 25 / 50 / 100 / 200 kPa");
  std::ofstream(d.p / "summary.json") << R"({"shear_strength_kPa": {"25": 20.5, "50": 33.25, "100": 61.0}})";
  CHECK_THROWS_WITH(trench::calibration_pipeline::read_responses(d.p / "summary.json", plan, r),
                    Catch::Contains("summary.json") && Catch::Contains("at '200'"));
}

TEST_CASE("calibrate_envelope_shipped_plans_load_and_keep_the_papers_strength_at_100_kPa", "[calibration][envelope]") {
  // cases/calibration/envelope_25mm*.toml: phi assumed 27 / 30 / 33 deg, c = tau(100 kPa) - 100 tan(phi)
  const double paper[3] = {63.33, 65.91, 73.05};   // Hao et al. 2025, Section 2.3.2
  for (const char* name : {"envelope_25mm.toml", "envelope_25mm_phi27.toml", "envelope_25mm_phi33.toml"}) {
    INFO(name);
    const CalibrationPlan plan =
        trench::calibration_pipeline::load_calibration_plan((fs::path(TRENCH_SOURCE_DIR) / "cases/calibration" / name).string());
    REQUIRE(plan.envelope_keys == std::vector<std::string>{"25", "50", "100", "200"});
    REQUIRE(plan.targets.size() == 3);
    for (std::size_t t = 0; t < 3; ++t) {
      const auto& tg = plan.targets[t];
      CHECK(tg.friction_angle_deg == (std::string(name).find("27") != std::string::npos ? 27
                                      : std::string(name).find("33") != std::string::npos ? 33 : 30));
      if (tg.cohesion_kPa > 0) CHECK(std::abs(tg.envelope[2] - paper[t]) < 0.01);   // c rounded to 0.01 kPa
      else CHECK(tg.envelope[2] > paper[t]);   // phi = 33: the surface layer's c = 0 (its line would need c < 0)
    }
  }
}
