// The validation plan, the case texts it derives, the comparison and its checks (validation/validate.hpp),
// and the trench case's `include` (case_io/case_reader.hpp). No DEM: the summaries are synthetic.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "case_io/case_reader.hpp"
#include "case_io/trench_case.hpp"
#include "validation/validate.hpp"

namespace fs = std::filesystem;
using namespace trench::validation;
using trench::cases::CaseError;
using json = nlohmann::json;

namespace {

const fs::path kSrc = TRENCH_SOURCE_DIR;

struct Dir {
  fs::path p;
  Dir() {
    p = fs::temp_directory_path() / ("trench_validate_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~Dir() { fs::remove_all(p); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(p / name) << text;
    return p / name;
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// A plan in a temporary folder that points at the committed quick trench case and lab cases.
std::string plan_text(const std::string& validation_extra = "", const std::string& tail = "") {
  const std::string c = (kSrc / "cases").string();
  return "[validation]\ntrench_case = \"" + c + "/validation/trench_quick.toml\"\naor_case = \"" + c +
         "/lab/aor_25mm.toml\"\nshear_case = \"" + c + "/lab/shear_25mm.toml\"\nshear_speed = 0.035\n" + validation_extra +
         "[field]\ndraft_force_N = 1526.94\ntrench_width_mm = 249.6\nridge_height_mm = 52.8\n"
         "[targets]\naor_deg = [28.34, 26.85, 24.56]\nshear_kPa = [63.33, 65.91, 73.05]\n" + tail;
}

}  // namespace

TEST_CASE("validate_committed_plans_load_with_their_variants", "[validate]") {
  for (const auto& [name, variants] : {std::pair<const char*, std::size_t>{"field.toml", 6}, {"quick.toml", 3}}) {
    const ValidationPlan p = load_validation_plan((kSrc / "cases/validation" / name).string());
    CHECK(p.variants.size() == variants);
    CHECK(p.aor_targets.size() == 3);
    CHECK(p.field_draft_N == Approx(1526.94));
    CHECK(p.field_bound == Approx(0.10));
    CHECK(p.lab_bound == Approx(0.03));
  }
}

TEST_CASE("validate_trench_text_expands_the_include_and_applies_a_variant", "[validate]") {
  const ValidationPlan p = load_validation_plan((kSrc / "cases/validation/quick.toml").string());
  const toml::table main = toml::parse(trench_run_text(p, nullptr));
  CHECK(!main.contains("include"));
  const toml::array* layers = main.at_path("soil_bin.layers").as_array();
  REQUIRE(layers);
  REQUIRE(layers->size() == 3);
  // the calibrated surface layer of cases/calibration/layers_25mm.toml
  const toml::table frag = toml::parse_file((kSrc / "cases/calibration/layers_25mm.toml").string());
  const double rf = frag.at_path("soil_bin.layers").as_array()->at(0).as_table()->at_path("rolling_friction").value_or(-1.0);
  REQUIRE(rf > 0);
  CHECK((*layers)[0].as_table()->at_path("rolling_friction").value_or(0.0) == Approx(rf));
  CHECK(main.at_path("soil_bin.coarse_grain_diameter").value_or(0.0) == Approx(0.03));
  const toml::table v = toml::parse(trench_run_text(p, &p.variants[0]));
  CHECK(v.at_path("soil_bin.coarse_grain_diameter").value_or(0.0) == Approx(0.035));
  CHECK(v.at_path("soil_bin.width").value_or(0.0) == Approx(0.5));   // untouched keys stay
  CHECK(v.at_path("soil_bin.layers").as_array()->size() == 3);
  const auto layers_of = trench_layers(trench_run_text(p, nullptr));
  REQUIRE(layers_of.size() == 3);
  CHECK(layers_of[1].name == "middle");
  CHECK(layers_of[1].top == Approx(0.06));
  CHECK(layers_of[1].bottom == Approx(0.15));
}

TEST_CASE("validate_lab_text_carries_the_trench_layer_and_scales_the_geometry", "[validate]") {
  const ValidationPlan p = load_validation_plan((kSrc / "cases/validation/quick.toml").string());
  const std::string trench = trench_run_text(p, nullptr);
  const toml::table aor = toml::parse(lab_run_text(p, "aor", trench, 2));
  CHECK(aor.at_path("lab.layer").value_or(std::string()) == "deep");
  CHECK(aor.at_path("lab.particle_diameter_mean").value_or(0.0) == Approx(0.03));
  CHECK(aor.at_path("lab.particle_diameter_std").value_or(0.0) == Approx(0.003));   // 0.25e-3 x 30 / 2.5
  CHECK(aor.at_path("lab.aor.cylinder_diameter").value_or(0.0) == Approx(0.30 * 1.2));
  CHECK(aor.at_path("lab.aor.fill_height").value_or(0.0) == Approx(0.25 * 1.2));
  CHECK(aor.at_path("lab.aor.lift_speed").value_or(0.0) == Approx(0.1));   // speeds are not lengths
  // the deep layer's values, as layers_25mm.toml gives them
  const toml::table frag = toml::parse_file((kSrc / "cases/calibration/layers_25mm.toml").string());
  const toml::table& deep = *frag.at_path("soil_bin.layers").as_array()->at(2).as_table();
  CHECK(aor.at_path("lab.soil.surface_energy").value_or(0.0) == Approx(deep.at_path("surface_energy").value_or(-1.0)));
  // the AoR test forms no bonds: its case (its cache key) carries no bond parameter
  for (const char* k : {"bond_normal_stiffness", "bond_shear_stiffness", "bond_normal_strength", "bond_shear_strength"})
    CHECK(!aor.at_path(std::string("lab.soil.") + k));
  CHECK(!aor.at_path("lab.soil.top"));
  const toml::table sh = toml::parse(lab_run_text(p, "shear", trench, 0));
  const toml::table& surface = *frag.at_path("soil_bin.layers").as_array()->at(0).as_table();
  CHECK(sh.at_path("lab.soil.bond_normal_strength").value_or(0.0) == Approx(surface.at_path("bond_normal_strength").value_or(-1.0)));
  CHECK(sh.at_path("lab.shear.box_diameter").value_or(0.0) == Approx(0.36));
  CHECK(sh.at_path("lab.shear.bonds").value_or(false));
  CHECK(sh.at_path("lab.shear.normal_stress_kPa").as_array()->size() == 3);
  CHECK(sh.at_path("lab.shear.shear_speed").value_or(0.0) == Approx(p.shear_speed));
  // the verification: the verify stress alone, at the lab case's own shear speed (the calibration's)
  const toml::table sv = toml::parse(lab_run_text(p, "shear", trench, 0, 0, true));
  REQUIRE(sv.at_path("lab.shear.normal_stress_kPa").as_array()->size() == 1);
  CHECK(sv.at_path("lab.shear.normal_stress_kPa[0]").value_or(0.0) == Approx(p.verify_stress_kPa));
  const toml::table base = toml::parse_file(p.shear_case);
  REQUIRE(base.at_path("lab.shear.shear_speed").value<double>());
  CHECK(sv.at_path("lab.shear.shear_speed").value_or(0.0) == Approx(*base.at_path("lab.shear.shear_speed").value<double>()));
  CHECK(sv.at_path("lab.shear.shear_speed").value_or(0.0) != Approx(p.shear_speed));
  // a trench without bonds shears an unbonded specimen
  ValidationPlan q = p;
  const std::string unbonded = trench_run_text(q, &q.variants[2]);
  const toml::table sh2 = toml::parse(lab_run_text(q, "shear", unbonded, 0));
  CHECK_FALSE(sh2.at_path("lab.shear.bonds").value_or(true));
}

TEST_CASE("validate_bad_plans_name_the_file_and_key", "[validate]") {
  Dir d;
  auto err = [&](const std::string& text) {
    const fs::path f = d.write("plan.toml", text);
    return error_of([&] { load_validation_plan(f.string()); });
  };
  CHECK(err(plan_text()).empty());
  const std::string e1 = err(plan_text("verify_stress_kPa = 120\n"));
  CHECK(e1.find("plan.toml") != std::string::npos);
  CHECK(e1.find("verify_stress_kPa") != std::string::npos);
  CHECK(err(plan_text("field_bound = 1.5\n")).find("field_bound") != std::string::npos);
  // a shear speed that is not quasi-static at the lowest stress is refused through the lab case
  std::string fast = plan_text();
  fast.replace(fast.find("shear_speed = 0.035"), 19, "shear_speed = 0.080");
  const std::string e0 = err(fast);
  CHECK(e0.find("direct shear") == std::string::npos);
  CHECK(e0.find("inertial number") != std::string::npos);
  CHECK(e0.find("shear test of layer 'surface'") != std::string::npos);
  CHECK(err(plan_text("nonsense = 1\n")).find("nonsense") != std::string::npos);
  CHECK(err(plan_text("trench_case_typo = 1\n")).find("unknown key") != std::string::npos);
  CHECK(err(plan_text("", "[[variants]]\nlabel = \"x\"\nkind = \"colour\"\nsoil_bin = { width = 0.6 }\n")).find("kind") !=
        std::string::npos);
  // a variant that breaks the trench case is refused before any DEM run, naming the variant
  const std::string e2 = err(plan_text("", "[[variants]]\nlabel = \"too thin\"\nkind = \"bin width\"\nsoil_bin = { width = -1 }\n"));
  CHECK(e2.find("too thin") != std::string::npos);
  CHECK(e2.find("width") != std::string::npos);
  CHECK(err(plan_text("", "[[variants]]\nlabel = \"x\"\nkind = \"bin width\"\nwidth = 0.6\n")).find("table") != std::string::npos);
  std::string missing = plan_text();
  missing.replace(missing.find("validation/trench_quick.toml"), 28, "validation/missing.toml");
  const std::string e3 = err(missing);
  CHECK(e3.find("trench_case") != std::string::npos);
  CHECK(err(plan_text().substr(0, plan_text().find("[targets]"))).find("[targets]") != std::string::npos);
}

TEST_CASE("validate_include_merges_and_reports_errors_in_the_included_file", "[validate][case]") {
  Dir d;
  const std::string base = "[soil_bin]\nlength = 1.2\nwidth = 0.5\ndepth = 0.21\ncoarse_grain_diameter = 0.025\n";
  d.write("layers.toml", "[[soil_bin.layers]]\nname = \"surface\"\ntop = 0\nbottom = 0.21\nrolling_friction = 0.11\n");
  const fs::path c = d.write("case.toml", "include = \"layers.toml\"\n" + base);
  using trench::cases::TrenchCase;
  TrenchCase tc;
  trench::cases::load_trench_case(c.string(), tc);
  REQUIRE(tc.spec.layers.size() == 1);
  CHECK(tc.spec.layers[0].soil_soil.rolling_friction == Approx(0.11));
  CHECK(tc.spec.width == Approx(0.5));
  // a bad key in the included file names that file and its line
  d.write("bad.toml", "[[soil_bin.layers]]\nname = \"surface\"\ntop = 0\nbottom = 0.21\nrolling_fiction = 0.11\n");
  const fs::path c2 = d.write("case2.toml", "include = \"bad.toml\"\n" + base);
  const std::string e = error_of([&] { TrenchCase t; trench::cases::load_trench_case(c2.string(), t); });
  INFO(e);
  CHECK(e.find("bad.toml:5") != std::string::npos);
  CHECK(e.find("rolling_fiction") != std::string::npos);
  // missing and circular includes
  const fs::path c3 = d.write("case3.toml", "include = \"nowhere.toml\"\n" + base);
  CHECK(error_of([&] { TrenchCase t; trench::cases::load_trench_case(c3.string(), t); }).find("nowhere.toml") != std::string::npos);
  d.write("loop_a.toml", "include = \"loop_b.toml\"\n");
  d.write("loop_b.toml", "include = \"loop_a.toml\"\n");
  const fs::path c4 = d.write("case4.toml", "include = \"loop_a.toml\"\n" + base);
  CHECK(error_of([&] { TrenchCase t; trench::cases::load_trench_case(c4.string(), t); }).find("includes itself") != std::string::npos);
  // the including file wins over the included one
  d.write("wide.toml", "[soil_bin]\nwidth = 0.9\nseed = 7\n");
  const fs::path c5 = d.write("case5.toml", "include = \"wide.toml\"\n" + base);
  TrenchCase t5;
  trench::cases::load_trench_case(c5.string(), t5);
  CHECK(t5.spec.width == Approx(0.5));
  CHECK(t5.spec.seed == 7);
}

namespace {
// Synthetic run summaries as the commands write them.
ValidationInputs synthetic(double draft, double width_mm, double ridge_mm, double aor_scale, double shear_scale) {
  ValidationInputs in;
  in.layers = {{"surface", 0, 0.06}, {"middle", 0.06, 0.15}, {"deep", 0.15, 0.21}};
  in.trench = {{"draft_force_N", draft},
               {"draft_force_std_N", 100.0},
               {"trench_width_mm", std::isfinite(width_mm) ? json(width_mm) : json(nullptr)},
               {"ridge_height_mm", ridge_mm},
               {"valid_stations", 5},
               {"particles", 1000},
               {"soil_bin", {{"layers", json::array({{{"name", "surface"}, {"bulk_density_kg_m3", 1500.0}},
                                                     {{"name", "middle"}, {"bulk_density_kg_m3", 1500.0}},
                                                     {{"name", "deep"}, {"bulk_density_kg_m3", 1500.0}}})}}},
               {"params", {{"soil_bin", {{"mean_diameter_m", 0.025}, {"width_m", 0.6}, {"length_m", 1.2}}}}}};
  const double aor[] = {28.34, 26.85, 24.56}, sh[] = {63.33, 65.91, 73.05};
  for (int k = 0; k < 3; ++k) {
    in.aor.push_back({{"angle_deg", aor[k] * aor_scale}, {"angle_std_deg", 1.0}});
    in.shear.push_back({{"shear_strength_kPa", {{"50", 40.0}, {"100", sh[k] * shear_scale}, {"150", 90.0}}},
                        {"cohesion_kPa", 15.0},
                        {"friction_angle_deg", 25.0},
                        {"mohr_coulomb_r2", 0.99},
                        {"soil", {{"soil_steel", {{"static_friction", 0.4}}}}}});
  }
  in.tool_depth_m = 0.18;
  in.tool_width_m = 0.245;
  in.dem_runs = 10;
  return in;
}
}  // namespace

TEST_CASE("validate_comparison_and_checks_against_the_bounds", "[validate]") {
  const ValidationPlan p = load_validation_plan((kSrc / "cases/validation/quick.toml").string());
  // within every bound: no failure
  auto v = assemble_validation(p, synthetic(1526.94 * 1.05, 249.6 * 0.98, 52.8 * 1.09, 1.02, 0.99));
  CHECK(validation_failures(v).empty());
  CHECK(v["bar_met"].get<bool>());
  CHECK(v["field"][0]["error"].get<double>() == Approx(0.05));
  CHECK(v["field"][0]["within_5_percent"].get<bool>());
  CHECK_FALSE(v["field"][2]["within_5_percent"].get<bool>());
  CHECK(v["field"][0]["paper_error"].get<double>() == Approx(0.0684));
  // the earthmoving equation ran with the thickness-weighted c and phi
  REQUIRE(v["earthmoving"].contains("3d"));
  CHECK(v["earthmoving"]["inputs"]["cohesion_kPa"].get<double>() == Approx(15.0));
  CHECK(v["earthmoving"]["inputs"]["unit_weight_N_m3"].get<double>() == Approx(1500 * 9.81));
  CHECK(v["earthmoving"]["3d"]["draft_N"].get<double>() > v["earthmoving"]["2d"]["draft_N"].get<double>());
  // the envelope through the targets' own strength at 100 kPa that gives the field draft: on the
  // line through the weighted target, and the 2D equation at it gives the field draft
  {
    const auto& e = v["earthmoving"]["envelope_for_field_draft"];
    const double tau = (63.33 * 0.06 + 65.91 * 0.09 + 73.05 * 0.03) / 0.18;
    CHECK(e["tau_ref_kPa"].get<double>() == Approx(tau));
    REQUIRE(e["2d"]["found"].get<bool>());
    const double phi = e["2d"]["friction_angle_deg"].get<double>(), c = e["2d"]["cohesion_kPa"].get<double>();
    CHECK(c == Approx(tau - 100.0 * std::tan(phi * M_PI / 180)));
    CHECK(e["2d"]["draft_N"].get<double>() == Approx(1526.94).epsilon(1e-6));
    CHECK(validation_report(v, {}).find("Which envelope the field draft asks for") != std::string::npos);
  }
  // the command line is in the report: --bins only when it overrode the plan
  CHECK_FALSE(v.contains("bins_option"));
  CHECK(validation_report(v, {}).find("--bins") == std::string::npos);
  {
    ValidationPlan pb = p;
    pb.trench_replicates = 3;
    pb.bins_from_command_line = true;
    const auto vb = assemble_validation(pb, synthetic(1526.94 * 1.05, 249.6 * 0.98, 52.8 * 1.09, 1.02, 0.99));
    CHECK(vb["bins_option"].get<int>() == 3);
    CHECK(validation_report(vb, {}).find(" --bins 3` (version ") != std::string::npos);
  }
  // draft 12 % low, no trench found, one lab test 4 % off: three failures, each named
  v = assemble_validation(p, synthetic(1526.94 * 0.88, std::nan(""), 52.8, 1.0, 1.04));
  const auto f = validation_failures(v);
  CHECK(f.size() == 2 + 3);
  CHECK(f[0].find("draft force") != std::string::npos);
  CHECK(f[0].find("-12.0 %") != std::string::npos);
  CHECK(f[1].find("trench width") != std::string::npos);
  CHECK(f[2].find("surface shear strength") != std::string::npos);
  CHECK_FALSE(v["bar_met"].get<bool>());
  const std::string report = validation_report(v, {"figures/force.png"});
  CHECK(report.find("not measured (no trench found)") != std::string::npos);
  CHECK(report.find("![figures/force.png](figures/force.png)") != std::string::npos);
  CHECK(report.find("**missed**") != std::string::npos);
  // the main run is bonded (no bonds key in the synthetic summary: not counted) - with bonds and no
  // station valid, the report says that no bonded run opened a trench
  // a lab run that did not finish is named in the report and in validation.json
  ValidationInputs nf = synthetic(1526.94, 249.6, 52.8, 1.0, 1.0);
  nf.lab_not_finished.push_back({{"run", "shear verification, deep, run 31"}, {"dir", "runs/shear-verify-deep-r31-x"}, {"error", "lab: fill did not settle"}});
  const auto vnf = assemble_validation(p, nf);
  CHECK(vnf["lab_runs_not_finished"].size() == 1);
  CHECK(validation_report(vnf, {}).find("Not finished, left out of its mean: shear verification, deep, run 31 (`runs/shear-verify-deep-r31-x`): lab: fill did not settle") != std::string::npos);
  ValidationInputs nb = synthetic(1526.94 * 1.4, std::nan(""), std::nan(""), 1.0, 1.0);
  nb.trench["valid_stations"] = 0;
  nb.trench["bonds"] = {{"formed", 1000}};
  const std::string r2 = validation_report(assemble_validation(p, nb), {});
  CHECK(r2.find("No trench is found in any of the 1 bonded run(s)") != std::string::npos);
  CHECK(report.find("No trench is found") == std::string::npos);
}

TEST_CASE("validate_lab_replicates_are_new_packings_and_their_mean_is_compared", "[validate]") {
  const ValidationPlan p = load_validation_plan((kSrc / "cases/validation/field.toml").string());
  CHECK(p.lab_replicates == 3);
  CHECK(p.verify_replicates == 48);
  const std::string trench = trench_run_text(p, nullptr);
  const long long s0 = toml::parse(lab_run_text(p, "aor", trench, 0, 0)).at_path("lab.seed").value_or(-1LL);
  CHECK(s0 == 1 + trench::validation::kLabSeedOffset);   // the lab case's seed 1, moved off calibrate's seeds
  CHECK(toml::parse(lab_run_text(p, "aor", trench, 0, 2)).at_path("lab.seed").value_or(-1LL) == s0 + 20000);
  CHECK(toml::parse(lab_run_text(p, "shear", trench, 0, 31, true)).at_path("lab.seed").value_or(-1LL) == s0 + 310000);
  const std::vector<json> aor = {{{"angle_deg", 27.0}}, {{"angle_deg", 29.0}}, {{"angle_deg", 31.0}}};
  const json a = mean_lab_summary(aor, "aor", 100);
  CHECK(a["angle_deg"].get<double>() == Approx(29.0));
  CHECK(a["replicate_sd"].get<double>() == Approx(2.0));
  CHECK(a["replicates"].size() == 3);
  const std::vector<json> sh = {{{"shear_strength_kPa", {{"50", 40.0}, {"100", 60.0}}}, {"cohesion_kPa", 20.0}, {"friction_angle_deg", 20.0}},
                                {{"shear_strength_kPa", {{"50", 44.0}, {"100", 66.0}}}, {"cohesion_kPa", 22.0}, {"friction_angle_deg", 24.0}}};
  const json b = mean_lab_summary(sh, "shear", 100);
  CHECK(b["shear_strength_kPa"]["100"].get<double>() == Approx(63.0));
  CHECK(b["shear_strength_kPa"]["50"].get<double>() == Approx(42.0));
  CHECK(b["cohesion_kPa"].get<double>() == Approx(21.0));
  CHECK(b["friction_angle_deg"].get<double>() == Approx(22.0));
  CHECK(b["replicates"][1].get<double>() == Approx(66.0));
  // a run without a Mohr-Coulomb line leaves the mean undefined rather than averaging the others
  std::vector<json> sh2 = sh;
  sh2[1]["cohesion_kPa"] = nullptr;
  CHECK(mean_lab_summary(sh2, "shear", 100)["cohesion_kPa"].is_null());
}

TEST_CASE("validate_field_quantities_are_means_over_the_bins", "[validate]") {
  const ValidationPlan fp = load_validation_plan((kSrc / "cases/validation/field.toml").string());
  CHECK(fp.trench_replicates == 8);
  // bin r of the main run: the case as written on soil_bin.seed + 1000 r, nothing else changed
  const toml::table b0 = toml::parse(trench_run_text(fp, nullptr)), b3 = toml::parse(trench_run_text(fp, nullptr, 3));
  const long long s0 = b0.at_path("soil_bin.seed").value_or(-1LL);
  CHECK(b3.at_path("soil_bin.seed").value_or(-1LL) == s0 + 3 * kTrenchBinSeedStep);
  CHECK(b3.at_path("measure.seed").value_or(-1LL) == b0.at_path("measure.seed").value_or(-2LL));   // the same stations
  CHECK(b3.at_path("soil_bin.width").value_or(0.0) == Approx(b0.at_path("soil_bin.width").value_or(-1.0)));
  CHECK_THROWS(trench_run_text(fp, &fp.variants[0], 1));   // bins are of the main run
  CHECK(trench_run_text(fp, nullptr, 0) == trench_run_text(fp, nullptr));   // bin 1's text (its cache key) is the case's

  const ValidationPlan p = load_validation_plan((kSrc / "cases/validation/quick.toml").string());
  // three bins: drafts 1500, 1600, 1700; a trench in two of them only
  ValidationInputs in = synthetic(1500, 240, 50, 1.0, 1.0);
  in.trench_bins = {in.trench, in.trench, in.trench};
  in.trench_bins[1]["draft_force_N"] = 1600.0;
  in.trench_bins[2]["draft_force_N"] = 1700.0;
  in.trench_bins[2]["trench_width_mm"] = nullptr;
  in.trench_bins[2]["ridge_height_mm"] = nullptr;
  auto v = assemble_validation(p, in);
  const auto& d = v["field"][0];
  CHECK(d["engine"].get<double>() == Approx(1600.0));
  CHECK(d["bins"].get<int>() == 3);
  CHECK(d["bins_measured"].get<int>() == 3);
  CHECK(d["sd_between_bins"].get<double>() == Approx(100.0));
  CHECK(d["se_of_mean"].get<double>() == Approx(100.0 / std::sqrt(3.0)));
  CHECK(d["error"].get<double>() == Approx((1600 - 1526.94) / 1526.94));
  CHECK(d["within_bound"].get<bool>());   // +4.8 %
  // 95 % interval +4.8 % +- 1.96 x 57.7 / 1526.94 = -2.6 ... +12.2 %: crosses the 10 % bound
  CHECK(d["error_95_interval"][0].get<double>() == Approx((1600 - 1.96 * 100 / std::sqrt(3.0) - 1526.94) / 1526.94));
  CHECK(d["decided"].get<std::string>() == "not decided by these bins");
  // the width: the mean of the two bins that opened a trench, but not within the bound (not every bin)
  const auto& w = v["field"][1];
  CHECK(w["engine"].get<double>() == Approx(240.0));
  CHECK(w["bins_measured"].get<int>() == 2);
  CHECK_FALSE(w["within_bound"].get<bool>());
  CHECK_FALSE(w.contains("decided"));
  CHECK_FALSE(v["bar_met"].get<bool>());
  REQUIRE(v["field_bins"].size() == 3);
  CHECK(v["field_bins"][2]["soil_bin_seed"].get<long long>() ==
        toml::parse(p.trench_text).at_path("soil_bin.seed").value_or(1LL) + 2 * kTrenchBinSeedStep);
  const std::string r = validation_report(v, {});
  CHECK(r.find("mean of 3 of 3 bins") != std::string::npos);
  CHECK(r.find("mean of 2 of 3 bins") != std::string::npos);
  CHECK(r.find("not decided by these bins") != std::string::npos);
  CHECK(r.find("| 3 | ") != std::string::npos);   // the bins' table
  CHECK(r.find("No bin opened a trench") == std::string::npos);
  // no bin with a trench, the soil standing over the track at every station: the report says so
  {
    ValidationInputs s = in;
    for (std::size_t k = 0; k < s.trench_bins.size(); ++k) {
      s.trench_bins[k]["valid_stations"] = 0;
      s.trench_bins[k]["trench_width_mm"] = nullptr;
      s.trench_bins[k]["stations"] = json::array({{{"centre_height_mm", 300.0 + 10 * k}}, {{"centre_height_mm", 250.0}},
                                                  {{"centre_height_mm", 320.0 + 10 * k}}});
    }
    const auto vs = assemble_validation(p, s);
    CHECK(vs["field_bins"][0]["centre_height_median_mm"].get<double>() == Approx(300.0));
    CHECK(vs["field_bins"][2]["centre_height_median_mm"].get<double>() == Approx(320.0));
    CHECK(validation_report(vs, {}).find("in every bin the surface on the centre line stands 300–320 mm above") != std::string::npos);
  }
  // every bin produces a draft close to the field: decided within the bound
  for (auto& b : in.trench_bins) {
    b["draft_force_N"] = 1526.94 * 1.01;
    b["trench_width_mm"] = 249.6;
    b["ridge_height_mm"] = 52.8;
  }
  in.trench_bins[0]["draft_force_N"] = 1526.94 * 1.02;
  v = assemble_validation(p, in);
  CHECK(v["field"][0]["decided"].get<std::string>() == "within the bound");
  CHECK(v["field"][1]["within_bound"].get<bool>());
  // far above it in every bin: decided outside
  for (auto& b : in.trench_bins) b["draft_force_N"] = b["draft_force_N"].get<double>() * 1.3;
  v = assemble_validation(p, in);
  CHECK(v["field"][0]["decided"].get<std::string>() == "outside the bound");
  CHECK_FALSE(v["field"][0]["within_bound"].get<bool>());
}
