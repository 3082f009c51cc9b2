#include "apps/calibrate.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <unistd.h>

#include "apps/case_reader.hpp"
#include "apps/lab_case.hpp"
#include "apps/run_output.hpp"
#include "calibration/designs.hpp"
#include "calibration/direct_search.hpp"
#include "calibration/doe_report.hpp"
#include "calibration/inverse.hpp"
#include "calibration/refinement.hpp"
#include "calibration/regression.hpp"
#include "dem/hash.hpp"

namespace trench::apps {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using cases::CaseError;

namespace {

// [lab.soil] keys a factor may set, each with the smallest value it admits.
struct KeyRule {
  const char* key;
  double min;
  bool strict;   // value must be > min (else >= min)
};
constexpr KeyRule kKeys[] = {
    {"density", 0, true},           {"shear_modulus", 0, true},
    {"youngs_modulus", 0, true},    {"restitution", 0, true},
    {"static_friction", 0, false},  {"rolling_friction", 0, false},
    {"rolling_damping", 0, false},  {"surface_energy", 0, false},
    {"bond_normal_stiffness", 0, true}, {"bond_shear_stiffness", 0, true},
    {"bond_normal_strength", 0, true},  {"bond_shear_strength", 0, true},
    {"bond_disk_scale", 0, true},   {"steel_restitution", 0, true},
    {"steel_static_friction", 0, false}, {"steel_rolling_friction", 0, false},
    {"steel_surface_energy", 0, false},
};

const KeyRule* rule_for(const std::string& key) {
  for (const auto& k : kKeys)
    if (key == k.key) return &k;
  return nullptr;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// {key: natural value} of the plan's factors, in their order.
ordered_json settings_json(const CalibrationPlan& plan, const std::vector<double>& v) {
  ordered_json nat;
  for (std::size_t j = 0; j < plan.factors.size(); ++j) nat[plan.factors[j].key] = v.at(j);
  return nat;
}

// "key = value, ..." of a settings object, for the report's tables.
std::string settings_text(const ordered_json& settings) {
  std::string st;
  for (const auto& [key, val] : settings.items()) st += (st.empty() ? "" : ", ") + key + " = " + fmt(val.get<double>());
  return st;
}

std::vector<double> natural_of(const CalibrationPlan& plan, const Eigen::VectorXd& coded) {
  std::vector<double> v;
  for (std::size_t j = 0; j < plan.factors.size(); ++j)
    v.push_back(plan.factors[j].centre() + coded[static_cast<Eigen::Index>(j)] * plan.factors[j].half_range());
  return v;
}

// Loads the case text as a lab case (through a temporary file), so a design point is checked
// exactly as the DEM run will read it.
void check_case_text(const std::string& text, const std::string& test, const std::string& what) {
  const fs::path tmp = fs::temp_directory_path() / ("trench_calibrate_check_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream f(tmp);
    f << text;
  }
  try {
    cases::LabCase lc;
    cases::load_lab_case(tmp.string(), lc, test);
  } catch (const std::exception& e) {
    fs::remove(tmp);
    throw CaseError(what + ": " + e.what());
  }
  fs::remove(tmp);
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
  if (p.test == "shear") {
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
    tg.value = tr.number("value");
    if (!std::isfinite(tg.value)) tr.fail("value", "a finite target");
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
        const KeyRule* kr = rule_for(ks);
        if (!kr) throw CaseError(where + ": expected a [lab.soil] key (rolling_friction, surface_energy, bond_*, steel_*, ...)");
        if (keys.count(ks)) throw CaseError(where + ": is a factor of this plan; a layer parameter must be one the plan does not vary");
        const std::optional<double> v = val.value<double>();
        if (!v || !std::isfinite(*v) || (kr->strict ? !(*v > kr->min) : !(*v >= kr->min)))
          throw CaseError(where + ": expected a finite number " + (kr->strict ? "> " : ">= ") + fmt(kr->min));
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
      const KeyRule* kr = rule_for(f.key);
      if (kr->strict ? !(f.low > kr->min) : !(f.low >= kr->min))
        throw CaseError(path + ": [calibration.screen] factor " + f.name + " (" + f.key + "): low = " + fmt(f.low) + ", expected " +
                        (kr->strict ? "> " : ">= ") + fmt(kr->min));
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
    if (p.test == "shear") {
      bool found = false;
      for (double s : lc.shear.normal_stress) found = found || std::abs(s / 1e3 - normal_stress_kPa) < 1e-9;
      if (!found) r.fail("normal_stress_kPa", "one of the base case's normal_stress_kPa (" + p.base_case + ")");
    }
  }
  const Eigen::MatrixXd D = plan_design(p);
  for (Eigen::Index i = 0; i < D.rows(); ++i) {
    const std::vector<double> v = natural_of(p, D.row(i).transpose());
    for (std::size_t j = 0; j < v.size(); ++j) {
      const KeyRule* kr = rule_for(p.factors[j].key);
      if (kr->strict ? !(v[j] > kr->min) : !(v[j] >= kr->min))
        throw CaseError(path + ": [calibration] factor " + p.factors[j].name + " (" + p.factors[j].key + "): design point " +
                        std::to_string(i + 1) + " sets " + fmt(v[j]) + ", expected " + (kr->strict ? "> " : ">= ") +
                        fmt(kr->min) + " (narrow the range: a CCD's axial points lie at +-" +
                        fmt(calibration::rotatable_alpha(static_cast<int>(p.factors.size()))) + " half-ranges)");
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
    f << "\n[[soil_bin.layers]]   # " << plan.response << ": " << fmt(s["verified"].get<double>()) << " verified (target " << fmt(s["target"].get<double>())
      << ", " << fmt(100 * s["verification_error"].get<double>()) << " %)\n"
      << "name = \"" << layer << "\"\ntop = " << fmt(depth.at(layer).first) << "\nbottom = " << fmt(depth.at(layer).second) << "\n";
    for (const auto& [ln, kv] : plan.layer_fixed)
      if (ln == layer)
        for (const auto& [key, v] : kv) f << key << " = " << fmt(v) << "\n";
    for (const auto& [key, v] : s["settings"].items()) f << key << " = " << fmt(v.get<double>()) << "\n";
  }
  return f.str();
}

ordered_json run_calibration(const CalibrationPlan& plan, const fs::path& out_dir, const Evaluator& evaluate,
                             const PictureFn& pictures) {
  fs::create_directories(out_dir);
  const Eigen::MatrixXd D = plan_design(plan);
  const int n = static_cast<int>(D.rows()), k = static_cast<int>(plan.factors.size());
  std::vector<std::string> names;
  for (const auto& f : plan.factors) names.push_back(f.name);

  auto job_for = [&](const std::string& label, const std::vector<double>& v, const std::string& layer, long long seed) {
    std::vector<std::pair<std::string, double>> kv;
    for (std::size_t q = 0; q < plan.factors.size(); ++q) kv.emplace_back(plan.factors[q].key, v.at(q));
    return make_point_job(plan, label, kv, layer, seed);
  };

  // 0. the screen and the ascent (optional), reported before the response surface
  std::ostringstream stage_md;
  const ordered_json stages = run_screen_and_ascent(plan, out_dir, evaluate, stage_md);

  // 1. the design, `replicates` times (replicate r of run i: seed base + i + 10000 r)
  const int R = plan.replicates, RV = plan.verify_replicates;
  std::vector<PointJob> jobs;
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i)
      jobs.push_back(job_for("design " + std::to_string(i + 1) + (R > 1 ? "." + std::to_string(r + 1) : ""),
                             natural_of(plan, D.row(i).transpose()), "", plan.base_seed + i + 10000LL * r));
  const std::vector<PointResult> res = evaluate(jobs);
  Eigen::MatrixXd X(n * R, k);
  Eigen::VectorXd y(n * R);
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i) {
      X.row(r * n + i) = D.row(i);
      y[r * n + i] = res[static_cast<std::size_t>(r * n + i)].response;
    }

  std::ostringstream csv;
  csv << "run,replicate";
  for (const auto& f : plan.factors) csv << "," << f.name << "_coded";
  for (const auto& f : plan.factors) csv << "," << f.key;
  csv << "," << plan.response << ",cached,wall_s,run_dir\n";
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i) {
      csv << i + 1 << "," << r + 1;
      for (int j = 0; j < k; ++j) csv << "," << fmt(D(i, j));
      for (double v : natural_of(plan, D.row(i).transpose())) csv << "," << fmt(v);
      const auto& rr = res[static_cast<std::size_t>(r * n + i)];
      csv << "," << fmt(rr.response) << "," << (rr.cached ? 1 : 0) << "," << fmt(rr.wall_seconds) << "," << rr.run_dir << "\n";
    }
  write_file_atomic(out_dir / "design.csv", csv.str());

  // 2. the response surface
  const calibration::FitResult fit = calibration::fit_polynomial(X, y, calibration::ModelKind::quadratic, names);
  calibration::FitRequest freq;
  freq.response = plan.response;
  ordered_json fit_j = calibration::fit_to_json(fit, freq);

  // 3. one solution per target, verified by the mean of `replicates` DEM runs (replicate r of
  // target t: seed base + 1000 + t + 10000 r)
  const std::size_t T = plan.targets.size();
  std::vector<PointJob> vjobs;
  std::vector<calibration::InverseResult> inv;
  for (const auto& tg : plan.targets) inv.push_back(calibration::inverse_solve(fit.model, tg.value));
  for (int r = 0; r < RV; ++r)
    for (std::size_t t = 0; t < T; ++t)
    {
      vjobs.push_back(job_for("verify " + plan.targets[t].layer + (RV > 1 ? "." + std::to_string(r + 1) : ""),
                              natural_of(plan, inv[t].closest.x), plan.targets[t].layer,
                              plan.base_seed + 1000 + static_cast<long long>(t) + 10000LL * r));
      vjobs.back().may_fail = true;
    }
  const std::vector<PointResult> vres = evaluate(vjobs);

  ordered_json sol = ordered_json::array();
  std::ostringstream params, md;
  double worst = 0;
  for (std::size_t t = 0; t < plan.targets.size(); ++t) {
    const auto& tg = plan.targets[t];
    const auto& ir = inv[t];
    const std::vector<double> v = natural_of(plan, ir.closest.x);
    std::vector<PointResult> tr;
    for (int r = 0; r < RV; ++r) tr.push_back(vres[static_cast<std::size_t>(r) * T + t]);
    const Verification vf = verification_of(tr, "verification of " + tg.layer);
    const std::vector<double>& runs = vf.runs;
    const std::vector<std::string>& run_dirs = vf.run_dirs;
    const double verified = vf.mean, sd = vf.sd;
    const double err = (verified - tg.value) / tg.value;
    worst = std::max(worst, std::abs(err));
    ordered_json s;
    s["layer"] = tg.layer;
    s["target"] = tg.value;
    s["reachable_in_box"] = ir.reachable();
    s["solutions_found"] = ir.solutions.size();
    s["coded"] = std::vector<double>(ir.closest.x.data(), ir.closest.x.data() + ir.closest.x.size());
    s["settings"] = settings_json(plan, v);
    s["predicted"] = ir.closest.predicted;
    s["verified"] = verified;
    s["verification_error"] = err;
    s["verified_runs"] = runs;
    s["verified_sd"] = runs.size() > 1 ? ordered_json(sd) : ordered_json(nullptr);
    s["runs_not_finished"] = vf.not_finished;
    s["verification_runs"] = run_dirs;
    sol.push_back(s);
  }

  // 3b. bias-corrected refinement: the fit's miss at a solution, measured by the DEM, is taken as a
  // local bias; step s re-solves the fit for target + (sum of the misses so far), nearest the
  // previous solution, and verifies there (replicate r of target t: seed base + 4000 + 10 s + t +
  // 10000 r). The last step is the calibration; every step is kept in the report.
  long long refine_runs = 0;
  // (model target, DEM mean, its se) and the coded solution of every step, per target; step 0 is
  // the first solution. The refinement extends them; the confirmation pools them.
  std::vector<std::vector<calibration::RefinePoint>> path(T);
  std::vector<std::vector<Eigen::VectorXd>> step_x(T);
  for (std::size_t t = 0; t < T; ++t) {
    const std::size_t nr = sol[t]["verified_runs"].size();
    const double se = sol[t]["verified_sd"].is_number() && nr > 1 ? sol[t]["verified_sd"].get<double>() / std::sqrt(static_cast<double>(nr)) : 0.0;
    path[t].push_back({plan.targets[t].value, sol[t]["verified"].get<double>(), se});
    step_x[t].push_back(inv[t].closest.x);
  }
  if (plan.refine_steps > 0) {
    std::vector<Eigen::VectorXd> x(T);
    for (std::size_t t = 0; t < T; ++t) {
      x[t] = inv[t].closest.x;
      sol[t]["unrefined"] = {{"coded", sol[t]["coded"]}, {"settings", sol[t]["settings"]}, {"predicted", sol[t]["predicted"]},
                             {"verified", sol[t]["verified"]}, {"verification_error", sol[t]["verification_error"]},
                             {"verified_sd", sol[t]["verified_sd"]}, {"verified_runs", sol[t]["verified_runs"]},
                             {"runs_not_finished", sol[t]["runs_not_finished"]}};
      sol[t]["refinement"] = ordered_json::array();
    }
    for (int step = 1; step <= plan.refine_steps; ++step) {
      std::vector<PointJob> rj;
      std::vector<double> model_target(T);
      std::vector<std::string> rule(T);
      for (std::size_t t = 0; t < T; ++t) {
        const calibration::RefineStep rs = calibration::next_model_target(path[t], plan.targets[t].value);
        model_target[t] = rs.model_target;
        rule[t] = rs.rule;
        calibration::InverseOptions io;
        io.anchor = x[t];
        x[t] = calibration::inverse_solve(fit.model, model_target[t], io).closest.x;
      }
      for (int r = 0; r < RV; ++r)
        for (std::size_t t = 0; t < T; ++t) {
          std::string label = "refine " + std::to_string(step) + " " + plan.targets[t].layer;
          if (RV > 1) label += "." + std::to_string(r + 1);
          rj.push_back(job_for(label,
                               natural_of(plan, x[t]), plan.targets[t].layer,
                               plan.base_seed + 4000 + 10LL * step + static_cast<long long>(t) + 10000LL * r));
          rj.back().may_fail = true;
        }
      const std::vector<PointResult> rr = evaluate(rj);
      refine_runs += static_cast<long long>(rj.size());
      for (std::size_t t = 0; t < T; ++t) {
        std::vector<PointResult> tr;
        for (int r = 0; r < RV; ++r) tr.push_back(rr[static_cast<std::size_t>(r) * T + t]);
        const Verification vf = verification_of(tr, "refinement " + std::to_string(step) + " of " + plan.targets[t].layer);
        const ordered_json nat = settings_json(plan, natural_of(plan, x[t]));
        const double err = (vf.mean - plan.targets[t].value) / plan.targets[t].value;
        path[t].push_back({model_target[t], vf.mean, vf.runs.size() > 1 ? vf.sd / std::sqrt(static_cast<double>(vf.runs.size())) : 0.0});
        step_x[t].push_back(x[t]);
        ordered_json st = {{"step", step},
                           {"model_target", model_target[t]},
                           {"rule", rule[t]},
                           {"coded", std::vector<double>(x[t].data(), x[t].data() + x[t].size())},
                           {"settings", nat},
                           {"predicted", fit.model.predict(x[t])},
                           {"verified", vf.mean},
                           {"verified_sd", vf.runs.size() > 1 ? ordered_json(vf.sd) : ordered_json(nullptr)},
                           {"verification_error", err},
                           {"verified_runs", vf.runs},
                           {"runs_not_finished", vf.not_finished}};
        sol[t]["refinement"].push_back(st);
        // the last step is the calibration
        for (const char* key : {"coded", "settings", "predicted", "verified", "verified_sd", "verification_error", "verified_runs",
                                "runs_not_finished"})
          sol[t][key] = st[key];
      }
    }
  }

  // 3c. confirmation: the pooled solution of every step so far (the first solution and the
  // refinement steps, none selected: calibration::pooled_model_targets), re-solved nearest the step
  // whose model target is closest, and run with `confirm_replicates` fresh packings (replicate r of
  // target t: seed base + 5000 + t + 10000 r); that mean is the calibration's verification.
  long long confirm_runs = 0;
  if (plan.confirm_replicates > 0) {
    std::vector<double> targets(T);
    for (std::size_t t = 0; t < T; ++t) targets[t] = plan.targets[t].value;
    const std::vector<calibration::RefineStep> pooled = calibration::pooled_model_targets(path, targets);
    std::vector<Eigen::VectorXd> chosen(T);
    for (std::size_t t = 0; t < T; ++t) {
      std::size_t near = 0;
      for (std::size_t q = 1; q < path[t].size(); ++q)
        if (std::abs(path[t][q].model_target - pooled[t].model_target) < std::abs(path[t][near].model_target - pooled[t].model_target)) near = q;
      calibration::InverseOptions io;
      io.anchor = step_x[t][near];
      chosen[t] = calibration::inverse_solve(fit.model, pooled[t].model_target, io).closest.x;
    }
    const int RC = plan.confirm_replicates;
    std::vector<PointJob> cj;
    for (int r = 0; r < RC; ++r)
      for (std::size_t t = 0; t < T; ++t) {
        cj.push_back(job_for("confirm " + plan.targets[t].layer + (RC > 1 ? "." + std::to_string(r + 1) : ""), natural_of(plan, chosen[t]),
                             plan.targets[t].layer, plan.base_seed + 5000 + static_cast<long long>(t) + 10000LL * r));
        cj.back().may_fail = true;
      }
    const std::vector<PointResult> cr = evaluate(cj);
    confirm_runs = static_cast<long long>(cj.size());
    for (std::size_t t = 0; t < T; ++t) {
      std::vector<PointResult> tr;
      for (int r = 0; r < RC; ++r) tr.push_back(cr[static_cast<std::size_t>(r) * T + t]);
      const Verification vf = verification_of(tr, "confirmation of " + plan.targets[t].layer);
      const double err = (vf.mean - plan.targets[t].value) / plan.targets[t].value;
      const ordered_json c = {{"model_target", pooled[t].model_target},
                              {"rule", pooled[t].rule},
                              {"slope", pooled[t].slope},
                              {"slope_se", pooled[t].slope_se},
                              {"coded", std::vector<double>(chosen[t].data(), chosen[t].data() + chosen[t].size())},
                              {"settings", settings_json(plan, natural_of(plan, chosen[t]))},
                              {"predicted", fit.model.predict(chosen[t])},
                              {"verified", vf.mean},
                              {"verified_sd", vf.runs.size() > 1 ? ordered_json(vf.sd) : ordered_json(nullptr)},
                              {"verification_error", err},
                              {"verified_runs", vf.runs},
                              {"runs_not_finished", vf.not_finished}};
      sol[t]["confirmation"] = c;
      for (const char* key : {"coded", "settings", "predicted", "verified", "verified_sd", "verification_error", "verified_runs", "runs_not_finished"})
        sol[t][key] = c[key];
    }
  }
  params << "# Per-layer parameters calibrated by `trench-simulation calibrate --plan " << plan.path << "`\n"
         << "# (" << plan.test << ", " << plan.design << ", " << n * R << " DEM runs + " << vjobs.size() << " verification runs"
         << (refine_runs > 0 ? " + " + std::to_string(refine_runs) + " refinement runs" : std::string())
         << (confirm_runs > 0 ? " + " + std::to_string(confirm_runs) + " confirmation runs" : std::string())
         << "). Values of the calibrated [lab.soil] keys; the others are the base case's.\n";
  worst = 0;
  for (std::size_t t = 0; t < T; ++t) {
    const auto& s = sol[t];
    const double err = s["verification_error"].get<double>();
    worst = std::max(worst, std::abs(err));
    params << "\n[layers." << plan.targets[t].layer << "]   # target " << plan.response << " = " << fmt(plan.targets[t].value) << ", DEM "
           << fmt(s["verified"].get<double>()) << " (" << fmt(100 * err) << " %)\n";
    for (const auto& [key, val] : s["settings"].items()) params << key << " = " << fmt(val.get<double>()) << "\n";
  }

  // 4. the direct route: BOBYQA on the DEM response itself, per target, from the box centre.
  // Evaluation e (0-based) of target t runs replicate r with the seed base + 2000 + 100 t + e +
  // 10000 r; its best point is verified with the seeds base + 3000 + t + 10000 r.
  ordered_json direct = nullptr;
  long long direct_runs = 0;
  double direct_worst = 0;
  if (plan.direct) {
    std::ostringstream dcsv;
    dcsv << "layer,evaluation";
    for (const auto& f : plan.factors) dcsv << "," << f.key;
    dcsv << ",mean_" << plan.response << ",relative_error\n";
    ordered_json dsol = ordered_json::array();
    const int Rd = plan.direct_replicates;
    for (std::size_t t = 0; t < T; ++t) {
      const auto& tg = plan.targets[t];
      int e = 0;
      std::vector<double> means;
      auto objective = [&](const Eigen::VectorXd& x) {
        std::vector<PointJob> js;
        for (int r = 0; r < Rd; ++r)
          js.push_back(job_for("direct " + tg.layer + " eval " + std::to_string(e + 1) + (Rd > 1 ? "." + std::to_string(r + 1) : ""),
                               natural_of(plan, x), tg.layer, plan.base_seed + 2000 + 100 * static_cast<long long>(t) + e + 10000LL * r));
        const std::vector<PointResult> pr = evaluate(js);
        double m = 0;
        for (const auto& q : pr) m += q.response / Rd;
        means.push_back(m);
        const double rel = (m - tg.value) / tg.value;
        dcsv << tg.layer << "," << e + 1;
        for (double v : natural_of(plan, x)) dcsv << "," << fmt(v);
        dcsv << "," << fmt(m) << "," << fmt(rel) << "\n";
        ++e;
        direct_runs += Rd;
        return rel * rel;
      };
      calibration::DirectOptions o;
      o.lower = Eigen::VectorXd::Constant(k, -1);
      o.upper = Eigen::VectorXd::Constant(k, 1);
      o.max_evaluations = plan.direct_max_evaluations;
      o.stop_value = plan.direct_tolerance * plan.direct_tolerance;
      o.initial_step = 0.5;
      const calibration::DirectResult dres = calibration::bobyqa_minimise(objective, Eigen::VectorXd::Zero(k), o);
      const Eigen::VectorXd xb = dres.best_evaluation().x;
      std::vector<PointJob> vj;
      for (int r = 0; r < RV; ++r)
      {
        vj.push_back(job_for("direct verify " + tg.layer + (RV > 1 ? "." + std::to_string(r + 1) : ""), natural_of(plan, xb), tg.layer,
                             plan.base_seed + 3000 + static_cast<long long>(t) + 10000LL * r));
        vj.back().may_fail = true;
      }
      const std::vector<PointResult> vr = evaluate(vj);
      direct_runs += RV;
      const Verification vf = verification_of(vr, "direct verification of " + tg.layer);
      const std::vector<double>& runs = vf.runs;
      const double verified = vf.mean;
      const double err = (verified - tg.value) / tg.value;
      direct_worst = std::max(direct_worst, std::abs(err));
      const ordered_json nat = settings_json(plan, natural_of(plan, xb));
      dsol.push_back({{"layer", tg.layer},
                      {"target", tg.value},
                      {"evaluations", dres.history.size()},
                      {"dem_runs", static_cast<long long>(dres.history.size()) * Rd + RV},
                      {"stop", dres.stop},
                      {"coded", std::vector<double>(xb.data(), xb.data() + xb.size())},
                      {"settings", nat},
                      {"best_mean", means[dres.best]},
                      {"verified", verified},
                      {"verified_runs", runs},
                      {"verified_sd", runs.size() > 1 ? ordered_json(vf.sd) : ordered_json(nullptr)},
                      {"runs_not_finished", vf.not_finished},
                      {"verification_error", err}});
    }
    write_file_atomic(out_dir / "direct.csv", dcsv.str());
    direct = {{"optimiser", "NLopt LN_BOBYQA (Powell 2009), coded box [-1, 1]^k, start at the centre, initial radius 0.5"},
              {"objective", "((mean of replicates - target) / target)^2"},
              {"max_evaluations", plan.direct_max_evaluations},
              {"replicates", Rd},
              {"tolerance", plan.direct_tolerance},
              {"solutions", dsol},
              {"dem_runs", direct_runs},
              {"worst_verification_error", direct_worst}};
  }

  ordered_json j;
  j["plan"] = plan.path;
  j["test"] = plan.test;
  j["base_case"] = plan.base_case;
  j["response"] = plan.response;
  j["design"] = plan.design;
  j["runs"] = n * R;
  j["replicates"] = R;
  j["verify_replicates"] = RV;
  j["runs_cached"] = std::count_if(res.begin(), res.end(), [](const PointResult& r) { return r.cached; });
  ordered_json fj = ordered_json::array();
  for (const auto& f : plan.factors) fj.push_back({{"name", f.name}, {"key", f.key}, {"low", f.low}, {"high", f.high}});
  j["factors"] = fj;
  if (!stages["screen"].is_null()) j["screen"] = stages["screen"];
  if (!stages["ascent"].is_null()) j["ascent"] = stages["ascent"];
  j["fit"] = fit_j;
  if (!plan.layer_parameters.empty()) {
    ordered_json lf;
    for (const auto& [ln, kv] : plan.layer_fixed)
      for (const auto& [key, v] : kv) lf[ln][key] = v;
    j["layer_parameters"] = {{"file", plan.layer_parameters}, {"values", lf}};
  }
  j["solutions"] = sol;
  j["worst_verification_error"] = worst;
  j["bar"] = 0.03;
  j["bar_met"] = worst <= 0.03;
  if (plan.direct) {
    j["direct"] = direct;
    j["routes"] = ordered_json::array(
        {{{"route", "response surface"}, {"dem_runs", n * R + static_cast<long long>(vjobs.size()) + refine_runs + confirm_runs}, {"worst_verification_error", worst},
          {"bar_met", worst <= 0.03}},
         {{"route", "direct (BOBYQA)"}, {"dem_runs", direct_runs}, {"worst_verification_error", direct_worst},
          {"bar_met", direct_worst <= 0.03}}});
  }
  j["version"] = TRENCH_VERSION;

  md << "# Calibration report: " << plan.test << " (" << plan.response << ")\n\n"
     << "Plan `" << plan.path << "`, base case `" << plan.base_case << "`, " << plan.design << " design, "
     << j["runs"].get<long long>() << " DEM runs (" << j["runs_cached"].get<long long>() << " from the cache), quadratic fit in coded units.\n\n"
     << "| factor | key | low | high |\n|---|---|---|---|\n";
  for (const auto& f : plan.factors) md << "| " << f.name << " | `" << f.key << "` | " << fmt(f.low) << " | " << fmt(f.high) << " |\n";
  md << "\nEach design point is run " << R << " time(s), each verification " << RV << " time(s). Replicate r (from 0) of design run i "
     << "has the seed " << plan.base_seed << " + i + 10000 r (the replicates, and the centre points, are new packings); of "
     << "the verification of target t the seed " << plan.base_seed << " + 1000 + t + 10000 r. The fit uses every run; a "
     << "verification is the mean of its runs.\n";
  if (!plan.layer_parameters.empty()) {
    md << "\nEach layer's verification, refinement and direct-route runs also set that layer's values from `" << plan.layer_parameters
       << "` (the design runs keep the base case's, and the refinement corrects the fit's offset there):\n\n"
       << "| layer | fixed values |\n|---|---|\n";
    for (const auto& [ln, kv] : plan.layer_fixed) {
      std::string st;
      for (const auto& [key, v] : kv) st += (st.empty() ? "" : ", ") + key + " = " + fmt(v);
      md << "| " << ln << " | " << st << " |\n";
    }
  }
  md << stage_md.str();
  if (plan.screen) md << "\n## Response surface\n";
  md << "\nFit: R² " << fmt(fit.r2) << ", adjusted " << fmt(fit.adj_r2) << ", predicted " << fmt(fit.pred_r2) << ", model p "
     << fmt(fit.model_p);
  if (fit.lack_of_fit) md << ", lack of fit p " << fmt(fit.lack_of_fit->p);
  md << "; responses " << fmt(y.minCoeff()) << " to " << fmt(y.maxCoeff()) << ".\n\n"
     << "| layer | target | reachable in the box | settings | predicted | DEM verification | error |\n|---|---|---|---|---|---|---|\n";
  for (const auto& s : sol) {
    const std::string st = settings_text(s["settings"]);
    md << "| " << s["layer"].get<std::string>() << " | " << fmt(s["target"]) << " | " << (s["reachable_in_box"].get<bool>() ? "yes" : "no")
       << " | " << st << " | " << fmt(s["predicted"]) << " | " << fmt(s["verified"])
       << (s["verified_sd"].is_number() ? " ± " + fmt(s["verified_sd"].get<double>()) + " (sd of " + std::to_string(s["verified_runs"].size()) + ")" : "") << " | "
       << fmt(100 * s["verification_error"].get<double>()) << " % |\n";
  }
  auto not_finished_note = [&](const ordered_json& sols, const char* route) {
    for (const auto& x : sols)
      for (const auto& nf : (x.contains("unrefined") ? x["unrefined"] : x)["runs_not_finished"])
        md << "\nNot finished, left out of the " << route << " verification mean of " << x["layer"].get<std::string>() << ": `"
           << nf["run_dir"].get<std::string>() << "`: " << nf["error"].get<std::string>() << "\n";
  };
  if (plan.refine_steps > 0) {
    md << "\nThe table gives the solutions after " << plan.refine_steps << " bias-corrected refinement step(s) (" << refine_runs
       << " DEM runs): each step re-solves the fit, nearest the previous solution, for a corrected target and verifies there with "
          "new packings. Step 1 solves for the target plus the miss the DEM measured at the first solution; later steps fit the line "
          "DEM mean = a + b (fit's target) through all steps so far and solve it for the target (when 0.2 <= b <= 5; else the "
          "bias correction again), since a bias correction alone oscillates when the DEM responds more strongly than the fit.\n\n"
       << "| layer | step | fit solved for | rule | settings | DEM verification | error |\n|---|---|---|---|---|---|---|\n";
    for (const auto& x : sol) {
      auto row = [&](const std::string& step, const ordered_json& st, const std::string& solved_for) {
        const std::string set = settings_text(st["settings"]);
        md << "| " << x["layer"].get<std::string>() << " | " << step << " | " << solved_for << " | "
           << (st.contains("rule") ? st["rule"].get<std::string>() : std::string("the target")) << " | " << set << " | " << fmt(st["verified"])
           << " | " << fmt(100 * st["verification_error"].get<double>()) << " % |\n";
      };
      row("0 (response surface)", x["unrefined"], fmt(x["target"]));
      for (const auto& st : x["refinement"]) row(std::to_string(st["step"].get<int>()), st, fmt(st["model_target"]));
      for (const auto& st : x["refinement"])
        for (const auto& nf : st["runs_not_finished"])
          md << "\nNot finished, left out of refinement step " << st["step"].get<int>() << " of " << x["layer"].get<std::string>() << ": `"
             << nf["run_dir"].get<std::string>() << "`: " << nf["error"].get<std::string>() << "\n";
    }
  }
  if (plan.confirm_replicates > 0) {
    md << "\nConfirmation: every step above enters one pooled solution (none is selected, so none is favoured by its own "
          "noise): the line DEM mean = a + b (fit's target) of the layer's own steps (weights 1 / se^2) when its slope lies in "
          "[0.2, 5] and is known to 25 %, else the slope common to the layers (each with its own intercept) under the same test, "
          "else slope 1, through the layer's weighted mean step, solved for the target; the fit is solved for that target nearest "
          "the closest step and run with " << plan.confirm_replicates << " fresh packings (seeds " << plan.base_seed << " + 5000 + t + 10000 r). "
          "That mean is the calibration's verification (the table above).\n\n"
          "| layer | fit solved for | rule | settings | confirmation (mean ± sd) | error |\n|---|---|---|---|---|---|\n";
    for (const auto& x : sol) {
      const auto& c = x["confirmation"];
      md << "| " << x["layer"].get<std::string>() << " | " << fmt(c["model_target"]) << " | " << c["rule"].get<std::string>() << " | " << settings_text(c["settings"])
         << " | " << fmt(c["verified"])
         << (c["verified_sd"].is_number() ? " ± " + fmt(c["verified_sd"].get<double>()) : std::string()) << " (" << c["verified_runs"].size()
         << " runs) | " << fmt(100 * c["verification_error"].get<double>()) << " % |\n";
      for (const auto& nf : c["runs_not_finished"])
        md << "\nNot finished, left out of the confirmation of " << x["layer"].get<std::string>() << ": `" << nf["run_dir"].get<std::string>()
           << "`: " << nf["error"].get<std::string>() << "\n";
    }
  }
  not_finished_note(sol, "response surface's");
  md << "\nWorst verification error " << fmt(100 * worst) << " % (bar 3 %: " << (worst <= 0.03 ? "met" : "missed") << ").\n";
  if (plan.direct) {
    md << "\n## The direct route: BOBYQA on the DEM response\n\n"
       << direct["optimiser"].get<std::string>() << "; objective " << direct["objective"].get<std::string>() << ", each evaluation the mean of "
       << plan.direct_replicates << " DEM run(s), at most " << plan.direct_max_evaluations << " evaluations per target, stop at "
       << fmt(100 * plan.direct_tolerance) << " %. Every evaluation is in `direct.csv`.\n\n"
       << "| layer | target | evaluations | DEM runs | stop | settings | best mean | DEM verification | error |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : direct["solutions"]) {
      const std::string st = settings_text(s["settings"]);
      md << "| " << s["layer"].get<std::string>() << " | " << fmt(s["target"]) << " | " << s["evaluations"].get<long long>() << " | "
         << s["dem_runs"].get<long long>() << " | " << s["stop"].get<std::string>() << " | " << st << " | " << fmt(s["best_mean"]) << " | "
         << fmt(s["verified"])
         << (s["verified_sd"].is_number() ? " ± " + fmt(s["verified_sd"].get<double>()) + " (sd of " + std::to_string(s["verified_runs"].size()) + ")" : "")
         << " | " << fmt(100 * s["verification_error"].get<double>()) << " % |\n";
    }
    not_finished_note(direct["solutions"], "direct route's");
    md << "\n## The two routes\n\n| route | DEM runs | worst verification error | bar 3 % |\n|---|---|---|---|\n";
    for (const auto& r : j["routes"])
      md << "| " << r["route"].get<std::string>() << " | " << r["dem_runs"].get<long long>() << " | "
         << fmt(100 * r["worst_verification_error"].get<double>()) << " % | " << (r["bar_met"].get<bool>() ? "met" : "missed") << " |\n";
  }

  if (pictures) {
    const CalibrationPictures pics = pictures(out_dir, j, fit);
    j["pictures"] = pics.files;
    md << "\n## Figures\n\n";
    if (!pics.skipped.empty()) {
      j["pictures_skipped"] = pics.skipped;
      md << "Not drawn: " << pics.skipped << "\n";
    }
    const std::map<std::string, std::string> caption = {
        {"effects.png", "The fitted terms' |t| (coefficient over its standard error) in Pareto order; the dashed line is the two-sided 5 % critical value."},
        {"screen.png", "The Plackett–Burman screen: each candidate's |t| (effect over the dummies' RMS effect) in Pareto order; the dashed line is the critical value."},
        {"ascent.png", "The DEM response along the path of steepest ascent (or descent), the layers' targets marked."},
        {"verification.png", "Each layer's verification error at every step and by the direct route; the whiskers are the standard error of "
                             "the mean of its runs (sd / sqrt(n), over the target), against the bar."}};
    for (const auto& f : pics.files) {
      const auto it = caption.find(f);
      md << "![" << f << "](" << f << ")\n\n"
         << (it != caption.end() ? it->second
                                 : "The fitted response over the two factors with the largest linear |t|, the others at the layer's "
                                   "calibrated point (red); the black line is the target. A refined point lies off that line by the "
                                   "bias of the fit that the refinement corrects.")
         << "\n\n";
    }
  }
  calibration::write_json_atomic(out_dir, "calibration.json", j);
  write_file_atomic(out_dir / "parameters.toml", params.str());
  write_file_atomic(out_dir / "layers.toml", layers_fragment(plan, sol));
  write_file_atomic(out_dir / "REPORT.md", md.str());
  return j;
}

}  // namespace trench::apps
