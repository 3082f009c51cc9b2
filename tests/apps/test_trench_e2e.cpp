// End-to-end trench runs (issue #4) through apps::run_trench, the code behind
// `trench-simulation run`: a small coarse bin, a small shovel at two depths, every output read
// back. Needs an X display for the pictures (the test suite runs under xvfb-run).
//
// Built twice: trench_e2e_tests (default suite, about a minute) and, with TRENCH_VALIDATION,
// trench_validation_tests (label `validation`): the embedded default case, the README's main job.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>

#include "apps/cmd_trench.hpp"
#include "case_io/soil_bin_case.hpp"
#include "dem/soil_bin.hpp"
#include "tool/ridger.hpp"
#include "tool/shovel.hpp"
#include "viz_offscreen/display.hpp"
#include "viz_offscreen/png_stats.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

// trench::apps::exit_code() comes from tests/support/exit_code_stub.cpp

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

json summary(const fs::path& dir) { return json::parse(slurp(dir / "summary.json")); }

void check_pngs(const fs::path& dir, const json& s) {
  REQUIRE(s["pictures"].is_array());
  CHECK(s["pictures"].size() >= 8);
  for (const auto& name : s["pictures"]) {
    const fs::path p = dir / name.get<std::string>();
    INFO(p.string());
    REQUIRE(fs::exists(p));
    const viz::PngStats st = viz::png_stats(p);
    CHECK(st.width >= 64);
    CHECK(st.non_background_fraction > 0.01);   // not blank
    CHECK(st.distinct_colours > 8);
  }
  CHECK(fs::exists(dir / "paraview" / "trench_particles.pvd"));
  CHECK(fs::exists(dir / "paraview" / "trench_tool.pvd"));
}

#ifndef TRENCH_VALIDATION
// A 0.24 x 0.20 x 0.08 m bin of 10 mm particles (about 2,500), three layers, JKR cohesion
// without bonds (see README "The trench run" on Table 7's bonds); a 70 mm shovel at the field speed, 5 km/h.
const char* kSoilBin = R"(
[soil_bin]
length = 0.24
width = 0.20
depth = 0.08
coarse_grain_diameter = 0.010
settle_speed = 0.02
resettle_time = 0.01
relax_time = 0.01
overfill_height = 0.012
form_bonds = false
threads = 2
seed = 3
[[soil_bin.layers]]
name = "surface"
top = 0.0
bottom = 0.02
[[soil_bin.layers]]
name = "middle"
top = 0.02
bottom = 0.05
[[soil_bin.layers]]
name = "deep"
top = 0.05
bottom = 0.08
)";

std::string trench_case(const fs::path& bin, const fs::path& mesh, double depth, bool pictures) {
  std::ostringstream os;
  os << kSoilBin << R"(
[tool]
mesh = ")" << mesh.string() << R"("
depth = )" << depth << R"(
[trench]
speed_kmh = 5.0
start_x = -0.003
accel_distance = 0.03
hold_distance = 0.10
decel_distance = 0.03
settle_after = 0.02
sample_interval = 0.001
soil_bin_file = ")" << bin.string() << R"("
[measure]
stations = 5
seed = 2
half_window = 0.015
[output]
pictures = )" << (pictures ? "true" : "false") << R"(
paraview_interval = 0.05
image_width = 800
image_height = 450
log_every = 30
)";
  return os.str();
}

struct Fixture {
  fs::path dir;
  fs::path bin, mesh;
  tool::ShovelParams sp;
  Fixture() {
    dir = fs::temp_directory_path() / ("trench_e2e_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    // the small shovel (60 mm wide, mesh made for 50 mm depth, placed by [tool] depth)
    sp.width = 0.07;          // the default shovel scaled by about 0.3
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
    mesh = dir / "shovel_small.stl";
    tool::write_stl_binary(mesh.string(), tool::make_shovel(sp));
    // the bin, built once and shared by the runs
    const fs::path sb_case = dir / "bin.toml";
    std::ofstream(sb_case) << kSoilBin;
    trench::cases::SoilBinCase sc;
    trench::cases::load_soil_bin_case(sb_case.string(), sc);
    dem::Simulation sim;
    dem::build_soil_bin(sc.spec, sim, nullptr);
    bin = dir / "soil_bin.bin";
    dem::save_soil_bin(bin.string(), sim, nullptr, sc.spec);
  }
  ~Fixture() {
    if (!std::getenv("TRENCH_E2E_KEEP")) fs::remove_all(dir);
  }
  fs::path run(const std::string& name, double depth, bool pictures, long long stop_after = 0, bool resume = false) {
    const fs::path c = dir / (name + ".toml");
    std::ofstream(c) << trench_case(bin, mesh, depth, pictures);
    trench::apps::TrenchOptions o;
    o.case_path = c.string();
    o.out_dir = (dir / name).string();
    o.pictures = pictures;
    o.stop_after_steps = stop_after;
    o.resume = resume;
    const int rc = trench::apps::run_trench(o);
    if (stop_after > 0) {
      CHECK(rc == 130);
      CHECK_FALSE(fs::exists(dir / name));                          // not committed
      CHECK(fs::exists(dir / (name + ".partial") / "checkpoint.bin"));
    } else {
      CHECK(rc == 0);
      CHECK(fs::exists(dir / name / "summary.json"));
      CHECK_FALSE(fs::exists(dir / (name + ".partial")));
    }
    return dir / name;
  }
};

// The runs, made once and shared by the test cases below.
struct Runs {
  Fixture fx;
  const double shallow = 0.025, deep = 0.045;
  fs::path d_deep, d_shallow;
  json a, b;   // shallow, deep
  Runs() {
    d_deep = fx.run("deep", deep, true);
    d_shallow = fx.run("shallow", shallow, false);
    a = summary(d_shallow);
    b = summary(d_deep);
    std::printf("trench e2e: %lld particles, dt %.3g s, %lld steps; draft %.2f N at %.0f mm, %.2f N at %.0f mm "
                "(sensor vs DEM %.3f %% / %.3f %%)\n",
                b["particles"].get<long long>(), b["dt"].get<double>(), b["steps"].get<long long>(),
                a["draft_force_N"].get<double>(), 1e3 * shallow, b["draft_force_N"].get<double>(), 1e3 * deep,
                100 * a["sensor_vs_dem"]["draft_relative_difference"].get<double>(),
                100 * b["sensor_vs_dem"]["draft_relative_difference"].get<double>());
    for (const json* s : {&a, &b})
      std::printf("trench e2e: %s: width %s mm, ridge %s mm (left %s, right %s), %d valid stations, ridge/trench area %s\n",
                  (*s)["case"].get<std::string>().c_str(), (*s)["trench_width_mm"].dump().c_str(),
                  (*s)["ridge_height_mm"].dump().c_str(), (*s)["ridge_height_left_mm"].dump().c_str(),
                  (*s)["ridge_height_right_mm"].dump().c_str(), (*s)["valid_stations"].get<int>(),
                  (*s)["ridge_to_trench_area"].dump().c_str());
  }
};

Runs& runs() {
  std::string why;
  if (!viz::display_available(&why)) FAIL("the trench e2e tests draw PNGs and need an X display (run under xvfb-run -a): " << why);
  static Runs r;
  return r;
}


void draft_checks(Runs& R) {
  const double Fa = R.a["draft_force_N"], Fb = R.b["draft_force_N"];
  CHECK(Fa > 0);
  CHECK(Fb > 1.3 * Fa);
  CHECK(R.a["sensor_vs_dem"]["draft_relative_difference"].get<double>() < 0.02);
  CHECK(R.b["sensor_vs_dem"]["draft_relative_difference"].get<double>() < 0.02);
  CHECK(R.b["data_zone"]["samples"].get<int>() > 50);
}

void mass_checks(Runs& R) {
  for (const json* s : {&R.a, &R.b}) {
    const json& pa = (*s)["particle_accounting"];
    CHECK(pa["start"].get<long long>() == pa["end"].get<long long>() + pa["escaped_through_top"].get<long long>());
    const double m0 = pa["mass_start_kg"], m1 = pa["mass_end_kg"], me = pa["mass_escaped_kg"];
    CHECK(std::abs(m0 - m1 - me) < 1e-12 * m0);
    CHECK(m0 > 0);
  }
}

void output_checks(Runs& R) {
  check_pngs(R.d_deep, R.b);
  const std::string f = slurp(R.d_deep / "force.csv");
  CHECK(f.rfind("t_s,tool_x_m,sensor_fx_N,sensor_fy_N,sensor_fz_N,dem_fx_N,dem_fy_N,dem_fz_N\n", 0) == 0);
  CHECK(std::count(f.begin(), f.end(), '\n') > 150);
  const std::string p = slurp(R.d_deep / "profiles.csv");
  CHECK(p.rfind("station,station_x_m,y_m,z_m,z_before_m\n", 0) == 0);
  CHECK(std::count(p.begin(), p.end(), '\n') > 5 * 5);
  CHECK(fs::exists(R.d_deep / "case.toml"));
  CHECK(R.b["simulation"].is_object());
  CHECK(R.b["tool_load_data_zone"]["per_layer"].size() >= 2);
}

void resume_checks(Runs& R) {
  const double dt = R.a["dt"];
  const long long half = R.a["steps"].get<long long>() / 2;
  R.fx.run("resumed", R.shallow, false, half);
  const fs::path d_res = R.fx.run("resumed", R.shallow, false, 0, true);
  const json r = summary(d_res);
  CHECK(r["resumed"].get<bool>());
  CHECK(r["steps"].get<long long>() == R.a["steps"].get<long long>());
  CHECK(std::abs(r["simulated_seconds"].get<double>() - R.a["simulated_seconds"].get<double>()) < 2 * dt);
  // the resume is exact (coupling/trench_run.hpp; tests/apps/test_trench_resume.cpp checks every byte)
  const double Fr = r["draft_force_N"], Fa = R.a["draft_force_N"];
  std::printf("trench e2e: resumed draft %.3f N, uninterrupted %.3f N\n", Fr, Fa);
  CHECK(Fr == Fa);
  CHECK(slurp(d_res / "force.csv") == slurp(R.d_shallow / "force.csv"));
}

// The trench stays open behind the default shovel (the ridger) and ridges form on both sides:
// the embedded default case, the README's main job, without pictures (about 90 s on 2 cores).
// The small flat share of the runs above is no trencher (the soil flows back over its cut), and
// a small ridger in the 10 mm bin of these runs (70 mm wide at 45 mm, 4.5 particles deep) was
// tried and leaves no trench either: the opening needs the default case's tool-to-particle ratio.
void opening_checks(const json& s, double tool_width_m) {
  const json& w = s["trench_width_mm"];
  const json &hl = s["ridge_height_left_mm"], &hr = s["ridge_height_right_mm"];
  const double tw = 1e3 * tool_width_m;
  INFO("width " << w.dump() << " mm, ridges " << hl.dump() << " / " << hr.dump() << " mm, valid stations "
                << s["valid_stations"].get<int>());
  CHECK(s["valid_stations"].get<int>() >= 3);
  CHECK((w.is_number() && w.get<double>() > 0.5 * tw && w.get<double>() < 2.5 * tw));
  CHECK((hl.is_number() && hl.get<double>() > 0));
  CHECK((hr.is_number() && hr.get<double>() > 0));
  CHECK((s["trench_area_m2"].is_number() && s["trench_area_m2"].get<double>() > 0));
  CHECK((s["ridge_area_m2"].is_number() && s["ridge_area_m2"].get<double>() > 0));
}

}  // namespace

// One test case (CTest runs each in its own process, and the runs are what costs): the checks
// in order, each group in its own function.
TEST_CASE("trench_e2e_short_trench_two_depths", "[trench][e2e]") {
  Runs& R = runs();
  draft_checks(R);
  mass_checks(R);
  output_checks(R);
  resume_checks(R);
}

TEST_CASE("trench_e2e_default_case_trench_opens_and_ridges_form", "[trench][e2e]") {
  std::string why;
  if (!viz::display_available(&why)) FAIL("needs an X display (run under xvfb-run -a): " << why);
  const fs::path out = fs::temp_directory_path() / ("trench_e2e_default_" + std::to_string(::getpid()));
  trench::apps::TrenchOptions o;
  o.out_dir = out.string();
  o.pictures = false;
  REQUIRE(trench::apps::run_trench(o) == 0);
  const json s = summary(out);
  std::printf("trench e2e default case: draft %.1f N, width %s mm, ridge %s mm (left %s, right %s), %d valid stations, "
              "ridge/trench area %s\n",
              s["draft_force_N"].get<double>(), s["trench_width_mm"].dump().c_str(), s["ridge_height_mm"].dump().c_str(),
              s["ridge_height_left_mm"].dump().c_str(), s["ridge_height_right_mm"].dump().c_str(),
              s["valid_stations"].get<int>(), s["ridge_to_trench_area"].dump().c_str());
  opening_checks(s, tool::RidgerParams{}.width);   // the default shovel is the ridger with its defaults
  CHECK(s["draft_force_N"].get<double>() > 0);
  CHECK(s["sensor_vs_dem"]["draft_relative_difference"].get<double>() < 0.02);
  const json& pa = s["particle_accounting"];
  CHECK(pa["start"].get<long long>() == pa["end"].get<long long>() + pa["escaped_through_top"].get<long long>());
  if (!std::getenv("TRENCH_E2E_KEEP")) fs::remove_all(out);
}
#else
}  // namespace

TEST_CASE("trench_validation_default_case", "[trench][validation]") {
  // The README's main job: the embedded default case and the default shovel.
  std::string why;
  if (!viz::display_available(&why)) FAIL("needs an X display (run under xvfb-run -a): " << why);
  const fs::path out = fs::temp_directory_path() / ("trench_default_" + std::to_string(::getpid()));
  trench::apps::TrenchOptions o;
  o.out_dir = out.string();
  REQUIRE(trench::apps::run_trench(o) == 0);
  const json s = summary(out);
  std::printf("default case: %lld particles, %lld steps, %.1f s; draft %.1f N, width %s mm, ridge %s mm, agreement %.3f %%\n",
              s["particles"].get<long long>(), s["steps"].get<long long>(), s["wall_seconds"].get<double>(),
              s["draft_force_N"].get<double>(), s["trench_width_mm"].dump().c_str(), s["ridge_height_mm"].dump().c_str(),
              100 * s["sensor_vs_dem"]["draft_relative_difference"].get<double>());
  CHECK(s["draft_force_N"].get<double>() > 0);
  CHECK(s["sensor_vs_dem"]["draft_relative_difference"].get<double>() < 0.02);
  CHECK(s["wall_seconds"].get<double>() < 300);
  check_pngs(out, s);
  fs::remove_all(out);
}
#endif
