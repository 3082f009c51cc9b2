#include "validation/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "case_io/case_reader.hpp"
#include "case_io/lab_case.hpp"
#include "case_io/trench_case.hpp"
#include "validation/earthmoving.hpp"
#include "validation/support.hpp"

namespace trench::validation {

namespace fs = std::filesystem;
using cases::CaseError;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using namespace detail;

namespace {

using cases::read_text;

std::string resolve(const std::string& plan, const std::string& rel) {
  return (fs::path(plan).parent_path() / rel).lexically_normal().string();
}

std::vector<double> per_layer(cases::TableReader& r, const std::string& key, bool required, const std::string& what) {
  if (!r.has(key)) {
    if (required) r.fail(key, what);
    return {};
  }
  std::vector<double> v = r.numbers(key, {});
  if (v.size() != 3) r.fail(key, what);
  for (double x : v)
    if (!(std::isfinite(x) && x > 0)) r.fail(key, what);
  return v;
}

// Replaces, in `dst`, every key of `src` (tables merged key by key; any other value replaced).
void merge_into(toml::table& dst, const toml::table& src) {
  for (const auto& [k, v] : src) {
    if (const toml::table* st = v.as_table()) {
      toml::table* dt = dst[k].as_table();
      if (!dt) {
        dst.insert_or_assign(k, toml::table{});
        dt = dst[k].as_table();
      }
      merge_into(*dt, *st);
    } else {
      dst.insert_or_assign(k, v);
    }
  }
}

std::string to_text(const toml::table& t) {
  std::ostringstream s;
  s << toml::toml_formatter(t, toml::toml_formatter::default_flags & ~toml::format_flags::allow_literal_strings);
  s << '\n';
  return s.str();
}

double get_number(const toml::table& t, const std::string& path, double def) {
  const auto n = t.at_path(path);
  if (!n) return def;
  if (auto v = n.value<double>()) return *v;
  return def;
}

struct Sizes {
  double mean = 2.5e-3, std = 0.25e-3, truncation = 2.0, coarse = 0;
  double d() const { return coarse > 0 ? coarse : mean; }
  double sd() const { return coarse > 0 ? std * coarse / mean : std; }
};

// The particle sizes of a case's `table` ("soil_bin" of a trench case, "lab" of a lab case).
Sizes sizes_of(const toml::table& t, const std::string& table) {
  Sizes s;
  s.mean = get_number(t, table + ".particle_diameter_mean", s.mean);
  s.std = get_number(t, table + ".particle_diameter_std", s.std);
  s.truncation = get_number(t, table + ".truncation", s.truncation);
  s.coarse = get_number(t, table + ".coarse_grain_diameter", 0);
  return s;
}

}  // namespace

namespace detail {

// The trench case as parsed, its includes expanded (what every trench run of the plan starts from).
toml::table expanded_trench(const ValidationPlan& plan) {
  toml::table t;
  try {
    t = toml::parse(plan.trench_text, plan.trench_case);
  } catch (const toml::parse_error& e) {
    throw CaseError(plan.trench_case + ": " + std::string(e.description()));
  }
  cases::expand_includes(t, plan.trench_case);
  return t;
}

// soil_bin.seed of a trench case table (the soil bin's default, 1, when it has none).
long long soil_bin_seed(const toml::table& t) { return t.at_path("soil_bin.seed").value_or(1LL); }

}  // namespace detail

ValidationPlan load_validation_plan(const std::string& path) {
  ValidationPlan p;
  p.path = path;
  toml::table root = cases::parse_file(path);
  cases::TableReader top(root, path, "top level");
  const toml::table* vt = top.subtable("validation");
  if (!vt) throw CaseError(path + ": missing [validation] table");
  const toml::table* ft = top.subtable("field");
  if (!ft) throw CaseError(path + ": missing [field] table (the field measurements)");
  const toml::table* pt = top.subtable("paper");
  const toml::table* tt = top.subtable("targets");
  if (!tt) throw CaseError(path + ": missing [targets] table (the lab targets per layer)");
  const toml::array* va = top.array_of_tables("variants");
  top.finish();

  cases::TableReader r(*vt, path, "validation");
  auto file_key = [&](const std::string& key, std::string& resolved, std::string& text) {
    resolved = resolve(path, r.string(key));
    std::error_code fs_ec;   // non-throwing: an over-long name is a bad value, not a crash
    if (!fs::is_regular_file(resolved, fs_ec))
      r.fail(key, "a file relative to the plan: " + resolved.substr(0, 200) + (resolved.size() > 200 ? "..." : "") +
                      " does not exist" + (fs_ec ? " (" + fs_ec.message() + ")" : ""));
    text = read_text(resolved);
    (void)cases::parse_file(resolved);   // its syntax, with file and line, before any text is derived from it
  };
  file_key("trench_case", p.trench_case, p.trench_text);
  file_key("aor_case", p.aor_case, p.aor_text);
  file_key("shear_case", p.shear_case, p.shear_text);
  p.normal_stress_kPa = r.numbers("normal_stress_kPa", p.normal_stress_kPa);
  if (p.normal_stress_kPa.empty()) r.fail("normal_stress_kPa", "a list of normal stresses > 0 (kPa)");
  for (double s : p.normal_stress_kPa)
    if (!(std::isfinite(s) && s > 0)) r.fail("normal_stress_kPa", "normal stresses > 0 (kPa)");
  p.verify_stress_kPa = r.positive("verify_stress_kPa", p.verify_stress_kPa);
  bool listed = false;
  for (double s : p.normal_stress_kPa) listed = listed || std::abs(s - p.verify_stress_kPa) < 1e-9;
  if (!listed) r.fail("verify_stress_kPa", "one of normal_stress_kPa");
  if (r.has("shear_speed")) p.shear_speed = r.positive("shear_speed");
  p.lab_replicates = r.integer_in("lab_replicates", p.lab_replicates, 1, 20, "runs per lab test, new packings");
  p.verify_replicates = r.integer_in("verify_replicates", p.lab_replicates, 1, 200, "runs per lab verification, new packings");
  p.trench_replicates = r.integer_in("trench_replicates", p.trench_replicates, 1, 64, "bins of the field trench (other soil_bin seeds)");
  p.workers = r.integer_in("workers", p.workers, 1, 256);
  p.field_bound = r.positive("field_bound", p.field_bound);
  p.lab_bound = r.positive("lab_bound", p.lab_bound);
  if (p.field_bound >= 1) r.fail("field_bound", "a relative error in (0, 1), e.g. 0.10");
  if (p.lab_bound >= 1) r.fail("lab_bound", "a relative error in (0, 1), e.g. 0.03");
  p.rake_deg = r.positive("rake_deg", p.rake_deg);
  if (p.rake_deg > 90) r.fail("rake_deg", "a rake angle in (0, 90] degrees");
  r.finish();

  cases::TableReader f(*ft, path, "field");
  p.field_draft_N = f.positive("draft_force_N");
  p.field_width_mm = f.positive("trench_width_mm");
  p.field_ridge_mm = f.positive("ridge_height_mm");
  f.finish();
  if (pt) {
    cases::TableReader q(*pt, path, "paper");
    p.paper_draft_N = q.positive("draft_force_N", 0.0);
    p.paper_draft_error = q.non_negative("draft_force_error", 0.0);
    p.paper_width_error = q.non_negative("trench_width_error", 0.0);
    p.paper_ridge_error = q.non_negative("ridge_height_error", 0.0);
    p.paper_shear_errors = per_layer(q, "shear_errors", false, "three relative errors > 0, top-down layers");
    q.finish();
  }
  cases::TableReader tr(*tt, path, "targets");
  p.aor_targets = per_layer(tr, "aor_deg", true, "three angles of repose (deg), top-down layers");
  p.shear_targets = per_layer(tr, "shear_kPa", true, "three shear strengths (kPa), top-down layers");
  tr.finish();

  std::set<std::string> labels;
  if (va) {
    int k = 0;
    for (const auto& node : *va) {
      const toml::table& vtab = *node.as_table();
      const std::string where = "variants[" + std::to_string(k++) + "]";
      cases::TableReader vr(vtab, path, where);
      ValidationVariant v;
      v.label = vr.string("label");
      if (v.label.empty() || !labels.insert(v.label).second) vr.fail("label", "a non-empty label of its own");
      v.kind = vr.string("kind");
      if (v.kind != "particle size" && v.kind != "bin width" && v.kind != "evidence")
        vr.fail("kind", "\"particle size\", \"bin width\" or \"evidence\"");
      for (const auto& [key, val] : vtab) {
        const std::string ks(key.str());
        if (ks == "label" || ks == "kind") continue;
        if (!val.is_table()) vr.fail(ks, "a table of the trench case's keys to replace (e.g. soil_bin = { width = 0.8 })");
        (void)vr.subtable(ks);
        v.overrides.insert_or_assign(key, *val.as_table());
      }
      vr.finish();
      if (v.overrides.empty()) vr.fail("label", "a variant that changes something (soil_bin = { ... })");
      p.variants.push_back(std::move(v));
    }
  }
  // every run's case must load: errors now, not after an hour of DEM
  const std::string main = trench_run_text(p, nullptr);
  for (const auto& v : p.variants) (void)trench_run_text(p, &v);
  if (p.trench_replicates > 1) (void)trench_run_text(p, nullptr, p.trench_replicates - 1);
  if (trench_layers(main).size() != 3)
    throw CaseError(p.trench_case + ": validation needs the three layers of the field soil (surface, middle, deep)");
  for (std::size_t L = 0; L < 3; ++L) {
    (void)lab_run_text(p, "aor", main, L);
    (void)lab_run_text(p, "shear", main, L);
    (void)lab_run_text(p, "shear", main, L, 0, true);
  }
  return p;
}

std::string trench_run_text(const ValidationPlan& plan, const ValidationVariant* variant, int bin) {
  if (bin < 0 || (bin > 0 && variant)) throw std::invalid_argument("trench_run_text: bins are of the main run, r >= 0");
  toml::table t = expanded_trench(plan);   // the run's case is self-contained
  if (variant) merge_into(t, variant->overrides);
  long long bin_seed = 0;
  if (bin > 0) {
    toml::table* sb = t["soil_bin"].as_table();
    if (!sb) throw CaseError(plan.trench_case + ": no [soil_bin] table (the bins of the field trench change its seed)");
    bin_seed = soil_bin_seed(t) + kTrenchBinSeedStep * bin;
    sb->insert_or_assign("seed", bin_seed);
  }
  const fs::path dir = fs::absolute(fs::path(plan.trench_case)).parent_path();
  for (const char* key : {"tool.mesh", "trench.soil_bin_file"}) {
    const auto n = t.at_path(key);
    if (auto s = n.value<std::string>(); s && !fs::path(*s).is_absolute()) {
      const std::string abs = (dir / *s).lexically_normal().string();
      const std::string k(key);
      t[k.substr(0, k.find('.'))].as_table()->insert_or_assign(k.substr(k.find('.') + 1), abs);
    }
  }
  const std::string what = variant ? variant->label
                                   : bin > 0 ? "field trench, bin " + std::to_string(bin + 1) + " (soil_bin.seed " + std::to_string(bin_seed) + ")"
                                             : std::string("field trench");
  std::string text = "# validation run: " + what + ", from " + plan.trench_case + "\n" + to_text(t);
  cases::TrenchCase tc;
  try {
    cases::load_trench_case_text(text, plan.trench_case, dir.string(), tc);
  } catch (const std::exception& e) {
    throw CaseError(plan.path + ": " + (variant ? "variant '" + variant->label + "'" : std::string("trench_case")) +
                    " does not give a valid trench case: " + e.what());
  }
  return text;
}

std::vector<LayerSlice> trench_layers(const std::string& trench_text) {
  const toml::table t = toml::parse(trench_text);
  std::vector<LayerSlice> out;
  if (const toml::array* la = t.at_path("soil_bin.layers").as_array()) {
    for (const auto& n : *la) {
      const toml::table& L = *n.as_table();
      LayerSlice s;
      s.name = L["name"].value_or(std::string());
      s.top = L["top"].value_or(0.0);
      s.bottom = L["bottom"].value_or(0.0);
      out.push_back(s);
    }
  }
  if (out.empty()) out = {{"surface", 0, 0.06}, {"middle", 0.06, 0.15}, {"deep", 0.15, 0.21}};
  // a paper layer without top/bottom keeps the paper's depths
  const std::vector<LayerSlice> paper = {{"surface", 0, 0.06}, {"middle", 0.06, 0.15}, {"deep", 0.15, 0.21}};
  for (auto& s : out)
    for (const auto& q : paper)
      if (s.name == q.name && s.bottom <= 0) s = q;
  return out;
}

std::string lab_run_text(const ValidationPlan& plan, const std::string& test, const std::string& trench_text,
                         std::size_t layer, int replicate, bool verification) {
  const toml::table tt = toml::parse(trench_text);
  toml::table lab = toml::parse(test == "aor" ? plan.aor_text : plan.shear_text, test == "aor" ? plan.aor_case : plan.shear_case);
  const std::string base_path = test == "aor" ? plan.aor_case : plan.shear_case;
  if (tt.at_path("soil_bin.steel"))
    throw CaseError(plan.trench_case + ": [soil_bin.steel] is not carried into the lab tests by validate (the lab "
                    "tests use the default steel); remove it or extend validation/plan.cpp");
  const Sizes ts = sizes_of(tt, "soil_bin"), ls = sizes_of(lab, "lab");
  const double ratio = ts.d() / ls.d();
  toml::table& L = *lab["lab"].as_table();
  for (const char* k : {"particle_diameter_mean", "particle_diameter_std", "truncation", "coarse_grain_diameter"}) L.erase(k);
  L.insert_or_assign("particle_diameter_mean", ts.d());
  L.insert_or_assign("particle_diameter_std", ts.sd());
  L.insert_or_assign("truncation", ts.truncation);
  L.insert_or_assign("threads", 1);
  L.insert_or_assign("seed", L["seed"].value_or(1LL) + kLabSeedOffset + 10000LL * replicate);

  // the layer: its paper base and its parameters
  const std::vector<LayerSlice> layers = trench_layers(trench_text);
  if (layer >= layers.size()) throw CaseError(plan.trench_case + ": no layer " + std::to_string(layer));
  toml::table soil;
  std::string based_on = layers[layer].name;
  if (const toml::array* la = tt.at_path("soil_bin.layers").as_array()) {
    const toml::table& src = *(*la)[layer].as_table();
    based_on = src["based_on"].value_or(based_on);
    for (const auto& [k, v] : src) {
      const std::string ks(k.str());
      if (ks == "name" || ks == "top" || ks == "bottom" || ks == "material" || ks == "moisture" || ks == "based_on") continue;
      // the angle-of-repose test forms no bonds (lab/aor.cpp): its case, and so its cache key,
      // leaves the bond parameters out, so a recalibration of the bonds does not re-run it
      if (test == "aor" && ks.rfind("bond", 0) == 0) continue;
      soil.insert_or_assign(k, v);
    }
  }
  if (based_on != "surface" && based_on != "middle" && based_on != "deep")
    throw CaseError(plan.trench_case + ": layer '" + layers[layer].name + "' needs based_on = a paper layer for the lab tests");
  L.insert_or_assign("layer", based_on);
  L.insert_or_assign("soil", soil);   // replaces the base case's [lab.soil]: the soil is the trench's

  const std::vector<std::string> lengths =
      test == "aor" ? std::vector<std::string>{"cylinder_diameter", "cylinder_height", "fill_height", "slab", "bin", "max_gap"}
                    : std::vector<std::string>{"box_diameter", "ring_height", "specimen_height", "max_displacement"};
  toml::table* T = L[test].as_table();
  if (!T) throw CaseError(base_path + ": no [lab." + test + "] table");
  for (const auto& k : lengths)
    if (auto v = (*T)[k].value<double>()) T->insert_or_assign(k, *v * ratio);
  if (test == "shear") {
    toml::array s;
    if (verification) s.push_back(plan.verify_stress_kPa);
    else
      for (double x : plan.normal_stress_kPa) s.push_back(x);
    T->insert_or_assign("normal_stress_kPa", s);
    if (plan.shear_speed > 0 && !verification) T->insert_or_assign("shear_speed", plan.shear_speed);
    const bool bonds = tt.at_path("soil_bin.form_bonds").value_or(true);
    T->insert_or_assign("bonds", bonds);
  }
  char head[256];
  std::snprintf(head, sizeof head, "# validation lab run: %s%s, layer %s of %s at %.4g mm (base %s, lengths x %.4g), replicate %d\n",
                test.c_str(), verification && test == "shear" ? " (verification)" : "", layers[layer].name.c_str(), plan.trench_case.c_str(), 1e3 * ts.d(), base_path.c_str(), ratio,
                replicate + 1);
  const std::string text = head + to_text(lab);
  // it must be a valid lab case
  try {
    cases::check_lab_case_text(text, test, "validate");
  } catch (const std::exception& e) {
    throw CaseError(plan.path + ": the " + test + " test of layer '" + layers[layer].name + "' is not a valid lab case: " + e.what());
  }
  return text;
}

}  // namespace trench::validation
