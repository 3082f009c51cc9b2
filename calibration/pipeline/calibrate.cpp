#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/support.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unistd.h>

#include "case_io/case_reader.hpp"
#include "case_io/lab_case.hpp"
#include "runs/run_output.hpp"
#include "calibration/designs.hpp"
#include "calibration/direct_search.hpp"
#include "calibration/doe_report.hpp"
#include "calibration/inverse.hpp"
#include "calibration/refinement.hpp"
#include "calibration/regression.hpp"
#include "dem/hash.hpp"
#include "dem/terms/registry.hpp"

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using cases::CaseError;
using namespace detail;

namespace {

// [lab.soil] keys a factor may set, each with the values it admits: the material's moduli and
// density, and every numeric interaction key the contact terms declare (dem/terms/registry.hpp),
// with "steel_" before those of the soil-steel pair (which has no bond).
constexpr dem::terms::ParamSpec kMaterialKeys[] = {
    {.key = "density", .unit = "kg/m^3", .meaning = "particle density", .lo = {0.0, false}},
    {.key = "shear_modulus", .unit = "Pa", .meaning = "shear modulus G", .lo = {0.0, false}},
    {.key = "youngs_modulus", .unit = "Pa", .meaning = "Young's modulus E", .lo = {0.0, false}},
};

const dem::terms::ParamSpec* rule_for(const std::string& key) {
  for (const auto& k : kMaterialKeys)
    if (key == k.key) return &k;
  const bool steel = key.rfind("steel_", 0) == 0;
  const dem::terms::InteractionParam* q = dem::terms::find_param(steel ? key.substr(6) : key);
  if (!q || q->spec->type != dem::terms::ParamType::Number) return nullptr;
  if (steel && q->term && std::string(q->term->slot) == "bond") return nullptr;
  return q->spec;
}

// Loads the case text as a lab case (through a temporary file), so a design point is checked
// exactly as the DEM run will read it.
void check_case_text(const std::string& text, const std::string& test, const std::string& what) {
  try {
    cases::check_lab_case_text(text, test, "calibrate-check");
  } catch (const std::exception& e) {
    throw CaseError(what + ": " + e.what());
  }
}

}  // namespace

CalibrationPlan load_calibration_plan(const std::string& path) {
  CalibrationPlan p;
  p.path = path;
  toml::table root = cases::parse_file(path);
  cases::TableReader top(root, path, "top level");
  const toml::table* t = top.subtable("calibration");
  if (!t) throw CaseError(path + ": missing [calibration] table");
  top.finish();
  cases::TableReader r(*t, path, "calibration");
  p.test = r.string("test");
  if (p.test != "aor" && p.test != "shear") r.fail("test", "\"aor\" or \"shear\"");
  p.response = p.test == "aor" ? "angle_deg" : "shear_strength_kPa";
  const std::string base = r.string("base_case");
  p.base_case = (fs::path(path).parent_path() / base).lexically_normal().string();
  std::error_code fs_ec;   // the non-throwing form: a name too long is a bad value, not a crash (found by fuzz_calibration_plan)
  if (!fs::is_regular_file(p.base_case, fs_ec))
    r.fail("base_case", "a lab case file (relative to the plan): " + p.base_case.substr(0, 200) +
                            (p.base_case.size() > 200 ? "..." : "") + " does not exist" +
                            (fs_ec ? " (" + fs_ec.message() + ")" : ""));
  p.design = r.string("design", "ccd");
  if (p.design != "ccd" && p.design != "bbd") r.fail("design", "\"ccd\" or \"bbd\"");
  p.centre_points = r.integer_in("centre_points", p.centre_points, 1, 10, "the pure error needs replicates");
  double normal_stress_kPa = 0;
  if (p.test != "shear" && r.has("envelope_kPa")) r.fail("envelope_kPa", "a shear plan (test = \"shear\") for a strength envelope");
  if (p.test == "shear" && r.has("envelope_kPa")) {
    if (r.has("normal_stress_kPa"))
      r.fail("normal_stress_kPa", "no normal_stress_kPa beside envelope_kPa (one response, or the envelope's)");
    p.envelope_kPa = r.numbers("envelope_kPa", {});
    if (p.envelope_kPa.size() < 2 || p.envelope_kPa.size() > 8) r.fail("envelope_kPa", "2 to 8 normal stresses in kPa");
    for (std::size_t m = 0; m < p.envelope_kPa.size(); ++m) {
      const double v = p.envelope_kPa[m];
      if (!(std::isfinite(v) && v > 0 && v <= 1e4) || (m > 0 && !(v > p.envelope_kPa[m - 1])))
        r.fail("envelope_kPa", "strictly increasing normal stresses in (0, 1e4] kPa");
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      p.envelope_keys.push_back(b);
    }
  } else if (p.test == "shear") {
    normal_stress_kPa = r.positive("normal_stress_kPa", 100.0);
    char b[32];
    std::snprintf(b, sizeof b, "%g", normal_stress_kPa);
    p.response_at = b;
  }
  p.replicates = r.integer_in("replicates", p.replicates, 1, 20, "DEM runs per point, each a new packing");
  p.verify_replicates = r.integer_in("verify_replicates", p.replicates, 1, 50, "DEM runs per verification, each a new packing");
  p.refine_steps = r.integer_in("refine_steps", p.refine_steps, 0, 3, "bias-corrected re-solves after the verification");
  p.confirm_replicates = r.integer_in("confirm_replicates", p.confirm_replicates, 0, 50, "0: no confirmation; else fresh runs at the pooled solution of all steps");
  p.workers = r.integer_in("workers", p.workers, 1, 256);

  auto read_factors = [&](const toml::array& arr, const std::string& where, std::vector<CalibrationFactor>& out) {
    std::set<std::string> names, keys;
    int k = 0;
    for (const auto& node : arr) {
      if (!node.is_table()) throw CaseError(path + ": " + where + "[" + std::to_string(k) + "] must be a table");
      cases::TableReader fr(*node.as_table(), path, where + "[" + std::to_string(k++) + "]");
      CalibrationFactor f;
      f.name = fr.string("name");
      f.key = fr.string("key");
      if (!rule_for(f.key)) fr.fail("key", "a [lab.soil] key (static_friction, rolling_friction, surface_energy, bond_*, steel_*, ...)");
      f.low = fr.number("low");
      f.high = fr.number("high");
      if (!(std::isfinite(f.low) && std::isfinite(f.high) && f.high > f.low)) fr.fail("high", "a finite range with low < high");
      if (!names.insert(f.name).second) fr.fail("name", "a name not used by another factor");
      if (!keys.insert(f.key).second) fr.fail("key", "a key not set by another factor");
      fr.finish();
      out.push_back(f);
    }
    return keys;
  };
  const toml::array* fa = r.array_of_tables("factors");
  if (!fa) r.fail("factors", "[[calibration.factors]] tables (2 to 6)");
  const std::set<std::string> keys = read_factors(*fa, "calibration.factors", p.factors);
  int k = 0;
  if (p.factors.size() < 2 || p.factors.size() > 6) r.fail("factors", "2 to 6 [[calibration.factors]]");
  if (p.design == "bbd" && p.factors.size() < 3) r.fail("design", "\"ccd\" with 2 factors (Box-Behnken needs 3 or more)");

  const toml::array* ta = r.array_of_tables("targets");
  if (!ta) r.fail("targets", "[[calibration.targets]] tables (layer, value)");
  k = 0;
  for (const auto& node : *ta) {
    cases::TableReader tr(*node.as_table(), path, "calibration.targets[" + std::to_string(k++) + "]");
    CalibrationTarget tg;
    tg.layer = tr.string("layer");
    if (tg.layer != "surface" && tg.layer != "middle" && tg.layer != "deep") tr.fail("layer", "\"surface\", \"middle\" or \"deep\"");
    if (!p.envelope()) {
      tg.value = tr.number("value");
      if (!std::isfinite(tg.value)) tr.fail("value", "a finite target");
    } else {
      const char* both = "cohesion_kPa and friction_angle_deg, or shear_strength_kPa (one per envelope_kPa), for an envelope plan";
      if (tr.has("value")) tr.fail("value", both);
      const bool line = tr.has("cohesion_kPa") || tr.has("friction_angle_deg");
      if (line == tr.has("shear_strength_kPa")) tr.fail(line ? "shear_strength_kPa" : "cohesion_kPa", both);
      if (line) {
        tg.cohesion_kPa = tr.non_negative("cohesion_kPa", -1);
        if (!(tg.cohesion_kPa >= 0)) tr.fail("cohesion_kPa", "a cohesion >= 0 kPa (with friction_angle_deg)");
        tg.friction_angle_deg = tr.number("friction_angle_deg");
        if (!(tg.friction_angle_deg >= 0 && tg.friction_angle_deg < 70)) tr.fail("friction_angle_deg", "a friction angle in [0, 70) degrees");
        for (double sg : p.envelope_kPa) tg.envelope.push_back(tg.cohesion_kPa + sg * std::tan(tg.friction_angle_deg * M_PI / 180));
        if (!(tg.envelope.front() > 0)) tr.fail("cohesion_kPa", "a line with a strength > 0 at every envelope stress");
      } else {
        tg.envelope = tr.numbers("shear_strength_kPa", {});
        if (tg.envelope.size() != p.envelope_kPa.size())
          tr.fail("shear_strength_kPa", std::to_string(p.envelope_kPa.size()) + " strengths in kPa, one per envelope_kPa");
        for (double v : tg.envelope)
          if (!(std::isfinite(v) && v > 0)) tr.fail("shear_strength_kPa", "strengths > 0 kPa, one per envelope_kPa");
      }
    }
    tr.finish();
    p.targets.push_back(tg);
  }
  if (p.targets.empty()) r.fail("targets", "at least one [[calibration.targets]]");
  const std::string lp = r.string("layer_parameters", "");
  if (!lp.empty()) {
    p.layer_parameters = (fs::path(path).parent_path() / lp).lexically_normal().string();
    std::error_code lp_ec;   // non-throwing, as for base_case
    if (!fs::is_regular_file(p.layer_parameters, lp_ec))
      r.fail("layer_parameters", "a file of [layers.<name>] tables (relative to the plan): " + p.layer_parameters + " does not exist");
    const toml::table lroot = cases::parse_file(p.layer_parameters);
    const toml::table* layers = lroot["layers"].as_table();
    if (!layers) throw CaseError(p.layer_parameters + ": expected [layers.<name>] tables (the parameters.toml of a calibration)");
    for (const auto& [name, node] : *layers) {
      const std::string ln(name.str());
      if (ln != "surface" && ln != "middle" && ln != "deep")
        throw CaseError(p.layer_parameters + ": [layers." + ln + "]: expected a paper layer (surface, middle, deep)");
      if (!node.is_table()) throw CaseError(p.layer_parameters + ": layers." + ln + " must be a table");
    }
    for (const auto& tg : p.targets) {
      const toml::table* lt = (*layers)[tg.layer].as_table();
      if (!lt) throw CaseError(p.layer_parameters + ": no [layers." + tg.layer + "] for the target of layer " + tg.layer);
      std::vector<std::pair<std::string, double>> kv;
      for (const auto& [key, val] : *lt) {
        const std::string ks(key.str());
        const std::string where = p.layer_parameters + ":" + std::to_string(val.source().begin.line) + ": layers." + tg.layer + "." + ks;
        const dem::terms::ParamSpec* kr = rule_for(ks);
        if (!kr) throw CaseError(where + ": expected a [lab.soil] key (rolling_friction, surface_energy, bond_*, steel_*, ...)");
        if (keys.count(ks)) throw CaseError(where + ": is a factor of this plan; a layer parameter must be one the plan does not vary");
        const std::optional<double> v = val.value<double>();
        if (!v || !kr->admits(*v)) throw CaseError(where + ": expected " + kr->expected_text());
        kv.emplace_back(ks, *v);
      }
      p.layer_fixed.emplace_back(tg.layer, kv);
    }
  }
  if (const toml::table* dt = r.subtable("direct")) {
    cases::TableReader dr(*dt, path, "calibration.direct");
    p.direct = true;
    const long long kk = static_cast<long long>(p.factors.size());
    const long long me = dr.integer("max_evaluations", p.direct_max_evaluations);
    if (me < 2 * kk + 2 || me > 99)
      dr.fail("max_evaluations", "an integer in [2k + 2, 99] = [" + std::to_string(2 * kk + 2) + ", 99] (BOBYQA's start needs 2k + 2)");
    p.direct_max_evaluations = static_cast<int>(me);
    p.direct_replicates = dr.integer_in("replicates", p.direct_replicates, 1, 20);
    p.direct_tolerance = dr.positive("tolerance", p.direct_tolerance);
    if (p.direct_tolerance >= 0.5) dr.fail("tolerance", "a relative error in (0, 0.5)");
    dr.finish();
  }
  if (const toml::table* st = r.subtable("screen")) {
    cases::TableReader sr(*st, path, "calibration.screen");
    p.screen = true;
    const long long runs = sr.integer("runs", p.screen_runs);
    if (runs != 12 && runs != 20 && runs != 24) sr.fail("runs", "12, 20 or 24 (a Plackett-Burman design)");
    p.screen_runs = static_cast<int>(runs);
    p.screen_replicates = sr.integer_in("replicates", p.screen_replicates, 1, 10, "DEM runs per row, new packings");
    p.screen_alpha = sr.positive("alpha", p.screen_alpha);
    if (p.screen_alpha >= 0.5) sr.fail("alpha", "a significance level in (0, 0.5)");
    const toml::array* sf = sr.array_of_tables("factors");
    if (!sf) sr.fail("factors", "[[calibration.screen.factors]] tables (the candidates)");
    read_factors(*sf, "calibration.screen.factors", p.screen_factors);
    const int kk = static_cast<int>(p.screen_factors.size());
    if (kk < 2 || kk > p.screen_runs - 3)
      sr.fail("factors", "2 to " + std::to_string(p.screen_runs - 3) + " candidates (at least 2 of the " +
                             std::to_string(p.screen_runs - 1) + " columns are left as dummies for the error)");
    for (const auto& f : p.screen_factors) {
      const dem::terms::ParamSpec* kr = rule_for(f.key);
      if (!kr->admits(f.low))
        throw CaseError(path + ": [calibration.screen] factor " + f.name + " (" + f.key + "): low = " + fmt10(f.low) + ", expected " +
                        kr->expected_text());
    }
    sr.finish();
  }
  if (const toml::table* at = r.subtable("ascent")) {
    cases::TableReader ar(*at, path, "calibration.ascent");
    if (!p.screen) ar.fail("steps", "a [calibration.screen] first (the path starts from its first-order model)");
    p.ascent = true;
    p.ascent_steps = ar.integer_in("steps", p.ascent_steps, 2, 12, "points on the path, the screen centre first");
    p.ascent_lead_step = ar.positive("lead_step", p.ascent_lead_step);
    if (p.ascent_lead_step > 2) ar.fail("lead_step", "a coded step in (0, 2] for the lead factor");
    p.ascent_replicates = ar.integer_in("replicates", p.ascent_replicates, 1, 10);
    for (const auto& name : ar.strings("factors", {})) {
      bool known = false;
      for (const auto& f : p.screen_factors) known = known || f.name == name;
      if (!known) ar.fail("factors", "names of [[calibration.screen.factors]] (" + name + " is not one)");
      p.ascent_factors.push_back(name);
    }
    ar.finish();
  }
  if (p.envelope()) {
    const char* one = " (it is for one response; an envelope plan has one per normal stress)";
    if (p.refine_steps > 0) r.fail("refine_steps", std::string("0 with envelope_kPa") + one);
    if (p.confirm_replicates > 0) r.fail("confirm_replicates", std::string("0 with envelope_kPa") + one);
    if (p.screen) r.fail("screen", std::string("no [calibration.screen] with envelope_kPa") + one);
  }
  r.finish();

  // The base case, and every design point, must be valid lab cases.
  {
    std::ifstream f(p.base_case, std::ios::binary);
    std::ostringstream os;
    os << f.rdbuf();
    if (!f) throw CaseError(p.base_case + ": cannot be read");
    p.base_text = os.str();
  }
  {
    cases::LabCase lc;
    cases::load_lab_case(p.base_case, lc, p.test);
    p.base_seed = static_cast<long long>(lc.soil.seed);
    auto in_base = [&](double kPa) {
      bool found = false;
      for (double s : lc.shear.normal_stress) found = found || std::abs(s / 1e3 - kPa) < 1e-9;
      return found;
    };
    if (p.test == "shear" && !p.envelope() && !in_base(normal_stress_kPa))
      r.fail("normal_stress_kPa", "one of the base case's normal_stress_kPa (" + p.base_case + ")");
    for (double s : p.envelope_kPa)
      if (!in_base(s)) r.fail("envelope_kPa", "stresses each in the base case's normal_stress_kPa (" + fmt10(s) + " is not; " + p.base_case + ")");
  }
  const Eigen::MatrixXd D = plan_design(p);
  for (Eigen::Index i = 0; i < D.rows(); ++i) {
    const std::vector<double> v = natural_of(p, D.row(i).transpose());
    for (std::size_t j = 0; j < v.size(); ++j) {
      const dem::terms::ParamSpec* kr = rule_for(p.factors[j].key);
      if (!kr->admits(v[j]))
        throw CaseError(path + ": [calibration] factor " + p.factors[j].name + " (" + p.factors[j].key + "): design point " +
                        std::to_string(i + 1) + " sets " + fmt10(v[j]) + ", expected " + kr->expected_text() +
                        " (narrow the range: a CCD's axial points lie at +-" +
                        fmt10(calibration::rotatable_alpha(static_cast<int>(p.factors.size()))) + " half-ranges)");
    }
    check_case_text(point_case_text(p, v, "", p.base_seed + i), p.test, path + ": design point " + std::to_string(i + 1));
  }
  for (const auto& [ln, kv] : p.layer_fixed)
    check_case_text(point_case_text(p, natural_of(p, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p.factors.size()))), ln, p.base_seed),
                    p.test, p.layer_parameters + ": the " + ln + " layer's values at the box centre");
  return p;
}

Eigen::MatrixXd plan_design(const CalibrationPlan& plan) {
  const int k = static_cast<int>(plan.factors.size());
  return plan.design == "ccd" ? calibration::central_composite(k, plan.centre_points)
                              : calibration::box_behnken(k, plan.centre_points);
}

std::string point_case_text(const CalibrationPlan& plan, const std::vector<double>& natural, const std::string& layer,
                            long long seed) {
  std::vector<std::pair<std::string, double>> kv;
  for (std::size_t j = 0; j < plan.factors.size(); ++j) kv.emplace_back(plan.factors[j].key, natural.at(j));
  return settings_case_text(plan, kv, layer, seed);
}

std::string settings_case_text(const CalibrationPlan& plan, const std::vector<std::pair<std::string, double>>& settings,
                               const std::string& layer, long long seed) {
  toml::table root;
  try {
    root = toml::parse(plan.base_text, plan.base_case);
  } catch (const toml::parse_error& e) {
    throw CaseError(plan.base_case + ": " + std::string(e.description()));
  }
  toml::table* lab = root["lab"].as_table();
  if (!lab) throw CaseError(plan.base_case + ": missing [lab] table");
  if (!layer.empty()) lab->insert_or_assign("layer", layer);
  if (seed >= 0) lab->insert_or_assign("seed", static_cast<int64_t>(seed));
  if (!lab->contains("soil")) lab->insert("soil", toml::table{});
  toml::table* soil = (*lab)["soil"].as_table();
  if (!soil) throw CaseError(plan.base_case + ": [lab] soil must be a table");
  if (!layer.empty())
    for (const auto& [ln, kv] : plan.layer_fixed)
      if (ln == layer)
        for (const auto& [key, v] : kv) soil->insert_or_assign(key, v);
  for (const auto& [key, v] : settings) soil->insert_or_assign(key, v);
  std::ostringstream os;
  os << "# written by trench-simulation calibrate from " << plan.base_case << "\n" << root << "\n";
  return os.str();
}

PointJob make_point_job(const CalibrationPlan& plan, const std::string& label,
                        const std::vector<std::pair<std::string, double>>& settings, const std::string& layer, long long seed) {
  PointJob j;
  j.label = label;
  j.case_text = settings_case_text(plan, settings, layer, seed);
  j.hash = dem::fnv1a_hex(plan.test + "\n" + j.case_text + "\n" + TRENCH_VERSION);
  return j;
}

Verification verification_of(const std::vector<PointResult>& rs, const std::string& what) {
  Verification v;
  for (const auto& q : rs) {
    if (q.failed) {
      v.not_finished.push_back({{"run_dir", q.run_dir}, {"error", q.error}});
      continue;
    }
    v.runs.push_back(q.response);
    v.run_dirs.push_back(q.run_dir);
  }
  if (v.runs.empty()) throw std::runtime_error("calibrate: no run of the " + what + " finished (see " + rs.front().run_dir + "/log.txt)");
  const double n = static_cast<double>(v.runs.size());
  for (double x : v.runs) v.mean += x / n;
  for (double x : v.runs) v.sd += (x - v.mean) * (x - v.mean) / std::max(1.0, n - 1);
  v.sd = std::sqrt(v.sd);
  return v;
}

std::string layers_fragment(const CalibrationPlan& plan, const ordered_json& solutions) {
  std::ostringstream f;
  f << "# The calibrated layers as a trench case fragment ([[soil_bin.layers]], the paper's depths), written by\n"
    << "# `trench-simulation calibrate --plan " << plan.path << "`: each layer's " << plan.test << " values";
  if (!plan.layer_parameters.empty()) f << " and the values it was verified with from\n# " << plan.layer_parameters;
  f << ". Every other parameter is the paper's Table 7. A trench case includes it\n# (`include = \"...\"`).\n";
  const std::map<std::string, std::pair<double, double>> depth = {{"surface", {0.0, 0.06}}, {"middle", {0.06, 0.15}}, {"deep", {0.15, 0.21}}};
  for (const auto& s : solutions) {
    const std::string layer = s["layer"].get<std::string>();
    if (plan.envelope())
      f << "\n[[soil_bin.layers]]   # shear strength envelope: c = " << fmt10(s["verified_line"]["cohesion_kPa"].get<double>())
        << " kPa, phi = " << fmt10(s["verified_line"]["friction_angle_deg"].get<double>()) << " deg verified (worst miss "
        << fmt10(100 * s["verification_error"].get<double>()) << " %)\n";
    else
      f << "\n[[soil_bin.layers]]   # " << plan.response << ": " << fmt10(s["verified"].get<double>()) << " verified (target "
        << fmt10(s["target"].get<double>()) << ", " << fmt10(100 * s["verification_error"].get<double>()) << " %)\n";
    f << "name = \"" << layer << "\"\ntop = " << fmt10(depth.at(layer).first) << "\nbottom = " << fmt10(depth.at(layer).second) << "\n";
    for (const auto& [ln, kv] : plan.layer_fixed)
      if (ln == layer)
        for (const auto& [key, v] : kv) f << key << " = " << fmt10(v) << "\n";
    for (const auto& [key, v] : s["settings"].items()) f << key << " = " << fmt10(v.get<double>()) << "\n";
  }
  return f.str();
}

}  // namespace trench::calibration_pipeline
