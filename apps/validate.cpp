#include "apps/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "apps/case_reader.hpp"
#include "apps/lab_case.hpp"
#include "apps/trench_case.hpp"
#include "validation/earthmoving.hpp"

namespace trench::apps {

namespace fs = std::filesystem;
using cases::CaseError;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CaseError(path + ": cannot read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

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

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double dnum(const json& j, double def = std::nan("")) { return j.is_number() ? j.get<double>() : def; }

std::string pct(double e) {
  if (!std::isfinite(e)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f %%", 100 * e);
  return b;
}
std::string fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The mean and the sample standard deviation of `x` (sd NaN below two values, mean NaN when empty;
// a NaN in x makes both NaN).
struct MeanSd {
  double mean = std::nan(""), sd = std::nan("");
};
MeanSd mean_sd(const std::vector<double>& x) {
  MeanSd r;
  if (x.empty()) return r;
  const double n = static_cast<double>(x.size());
  r.mean = 0;
  for (double xi : x) r.mean += xi / n;
  if (x.size() > 1) {
    double ss = 0;
    for (double xi : x) ss += (xi - r.mean) * (xi - r.mean);
    r.sd = std::sqrt(ss / (n - 1));
  }
  return r;
}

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

// The median over a trench run's stations of the surface on the centre line above the original
// surface (NaN when the summary has none: runs made before it was written).
double median_centre_height_mm(const json& run) {
  std::vector<double> h;
  for (const auto& st : run.value("stations", json::array()))
    if (const double x = dnum(st.value("centre_height_mm", json())); std::isfinite(x)) h.push_back(x);
  if (h.empty()) return std::nan("");
  std::sort(h.begin(), h.end());
  const std::size_t n = h.size();
  return n % 2 ? h[n / 2] : 0.5 * (h[n / 2 - 1] + h[n / 2]);
}

// What the convergence table and the bins' table show of one trench run's summary.
ojson trench_row(const json& s) {
  return {{"particles", s.value("particles", json())},
          {"bonds", s.value("bonds", json::object()).value("formed", json())},
          {"draft_force_N", s.value("draft_force_N", json())},
          {"draft_force_std_N", s.value("draft_force_std_N", json())},
          {"trench_width_mm", s.value("trench_width_mm", json())},
          {"ridge_height_mm", s.value("ridge_height_mm", json())},
          {"valid_stations", s.value("valid_stations", json())},
          {"centre_height_median_mm", num(median_centre_height_mm(s))},
          {"wall_seconds", s.value("wall_seconds", json())}};
}

// "lo–hi N (±x % of the field value)" over the bins' drafts.
std::string bins_span(const ojson& bins, double field) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& b : bins)
    if (b["draft_force_N"].is_number()) {
      lo = std::min(lo, b["draft_force_N"].get<double>());
      hi = std::max(hi, b["draft_force_N"].get<double>());
    }
  if (!(lo <= hi)) return "n/a";
  return fmt("%.0f", lo) + "–" + fmt("%.0f N", hi) + " (" + pct((hi - lo) / field) + " of the field value)";
}

}  // namespace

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
                    "tests use the default steel); remove it or extend apps/validate.cpp");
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
  // it must be a valid lab case: write it where the base lives is not needed, the reader takes a path
  const fs::path tmp = fs::temp_directory_path() / ("trench-validate-" + std::to_string(::getpid()) + "-" + test + ".toml");
  {
    std::ofstream o(tmp);
    o << text;
  }
  try {
    cases::LabCase lc;
    cases::load_lab_case(tmp.string(), lc, test);
  } catch (const std::exception& e) {
    fs::remove(tmp);
    throw CaseError(plan.path + ": the " + test + " test of layer '" + layers[layer].name + "' is not a valid lab case: " + e.what());
  }
  fs::remove(tmp);
  return text;
}

json mean_lab_summary(const std::vector<json>& runs, const std::string& test, double verify_stress_kPa) {
  if (runs.empty()) throw std::invalid_argument("mean_lab_summary: no runs");
  json m = runs.front();
  auto mean_of = [&](auto get) {
    double s = 0;
    int n = 0;
    for (const auto& r : runs) {
      const double v = get(r);
      if (!std::isfinite(v)) return std::nan("");
      s += v;
      ++n;
    }
    return s / n;
  };
  auto put = [&](json& dst, const std::string& key, double v) { dst[key] = num(v); };
  std::vector<double> resp;
  char vk[32];
  std::snprintf(vk, sizeof vk, "%g", verify_stress_kPa);
  if (test == "aor") {
    put(m, "angle_deg", mean_of([](const json& r) { return dnum(r.value("angle_deg", json())); }));
    for (const auto& r : runs) resp.push_back(dnum(r.value("angle_deg", json())));
  } else {
    json st = json::object();
    const json first = runs.front().value("shear_strength_kPa", json::object());  // a named copy: items() of a temporary dangles
    for (const auto& item : first.items()) {
      const std::string k = item.key();
      st[k] = num(mean_of([&](const json& r) { return dnum(r.value("shear_strength_kPa", json::object()).value(k, json())); }));
    }
    m["shear_strength_kPa"] = st;
    for (const char* k : {"cohesion_kPa", "friction_angle_deg", "mohr_coulomb_r2"})
      put(m, k, mean_of([&](const json& r) { return dnum(r.value(k, json())); }));
    for (const auto& r : runs) resp.push_back(dnum(r.value("shear_strength_kPa", json::object()).value(vk, json())));
  }
  m["replicates"] = resp;
  m["replicate_sd"] = num(mean_sd(resp).sd);
  return m;
}

ojson assemble_validation(const ValidationPlan& plan, const ValidationInputs& in) {
  ojson v;
  v["version"] = TRENCH_VERSION;
  v["plan"] = plan.path;
  if (plan.bins_from_command_line) v["bins_option"] = plan.trench_replicates;
  v["quick"] = in.quick;
  v["bounds"] = {{"field", plan.field_bound}, {"lab", plan.lab_bound}};

  // field quantities
  const json& t = in.trench;
  struct Q {
    const char *name, *key, *unit;
    double field, paper_err;
  };
  const Q qs[] = {{"draft force", "draft_force_N", "N", plan.field_draft_N, plan.paper_draft_error},
                  {"trench width", "trench_width_mm", "mm", plan.field_width_mm, plan.paper_width_error},
                  {"ridge height", "ridge_height_mm", "mm", plan.field_ridge_mm, plan.paper_ridge_error}};
  // each quantity is the mean over the bins that produced it; it is within the bound only when
  // every bin produced it (a trench that opens in some bins only is not a prediction) and the mean
  // is within the bound; `decided` says whether the bound lies outside the mean's 95 % interval
  const std::vector<json> bins = in.trench_bins.empty() ? std::vector<json>{t} : in.trench_bins;
  ojson field = ojson::array();
  bool field_ok = true;
  for (const Q& q : qs) {
    std::vector<double> x;
    ojson per_bin = ojson::array();
    for (const auto& b : bins) {
      const double e = dnum(b.value(q.key, json()));
      per_bin.push_back(std::isfinite(e) ? ojson(e) : ojson(nullptr));
      if (std::isfinite(e)) x.push_back(e);
    }
    const auto [e, sd] = mean_sd(x);
    const double se = sd / std::sqrt(static_cast<double>(x.size()));   // NaN with sd below two bins
    const bool every_bin = x.size() == bins.size();
    const double err = (e - q.field) / q.field;
    const bool within = every_bin && std::isfinite(err) && std::abs(err) <= plan.field_bound;
    field_ok = field_ok && within;
    ojson row = {{"quantity", q.name}, {"key", q.key}, {"unit", q.unit}, {"field", q.field}, {"engine", num(e)},
                 {"error", num(err)}, {"abs_error", num(std::abs(err))}, {"paper_error", num(q.paper_err)},
                 {"within_bound", within}, {"within_5_percent", every_bin && std::isfinite(err) && std::abs(err) <= 0.05},
                 {"bins", bins.size()}, {"bins_measured", x.size()}, {"per_bin", per_bin},
                 {"sd_between_bins", num(sd)}, {"se_of_mean", num(se)}};
    if (std::isfinite(se) && every_bin) {
      const double lo = (e - 1.96 * se - q.field) / q.field, hi = (e + 1.96 * se - q.field) / q.field;
      row["error_95_interval"] = {lo, hi};
      const bool inside = std::abs(lo) <= plan.field_bound && std::abs(hi) <= plan.field_bound;
      const bool outside = lo > plan.field_bound || hi < -plan.field_bound;
      row["decided"] = inside ? "within the bound" : outside ? "outside the bound" : "not decided by these bins";
    }
    if (std::string(q.key) == "draft_force_N") row["engine_std"] = num(dnum(t.value("draft_force_std_N", json())));
    field.push_back(row);
  }
  v["field"] = field;
  v["field_within_bound"] = field_ok;

  // lab verifications and Mohr-Coulomb
  char vk[32];
  std::snprintf(vk, sizeof vk, "%g", plan.verify_stress_kPa);
  ojson lab = ojson::array(), mc = ojson::array();
  bool lab_ok = true;
  for (std::size_t k = 0; k < in.layers.size(); ++k) {
    const double a = dnum(in.aor[k].value("angle_deg", json()));
    const double ea = (a - plan.aor_targets[k]) / plan.aor_targets[k];
    const json& sv = k < in.shear_verify.size() ? in.shear_verify[k] : in.shear[k];
    const double s = dnum(sv.value("shear_strength_kPa", json::object()).value(vk, json()));
    const double es = (s - plan.shear_targets[k]) / plan.shear_targets[k];
    const bool oka = std::isfinite(ea) && std::abs(ea) <= plan.lab_bound, oks = std::isfinite(es) && std::abs(es) <= plan.lab_bound;
    lab_ok = lab_ok && oka && oks;
    lab.push_back({{"layer", in.layers[k].name}, {"test", "angle of repose"}, {"unit", "deg"}, {"target", plan.aor_targets[k]},
                   {"engine", num(a)}, {"runs", in.aor[k].value("replicates", json::array())},
                   {"engine_sd_over_runs", in.aor[k].value("replicate_sd", json())},
                   {"error", num(ea)}, {"paper_error", nullptr}, {"within_bound", oka}});
    lab.push_back({{"layer", in.layers[k].name}, {"test", std::string("shear strength at ") + vk + " kPa"}, {"unit", "kPa"},
                   {"target", plan.shear_targets[k]}, {"engine", num(s)}, {"runs", sv.value("replicates", json::array())},
                   {"engine_sd_over_runs", sv.value("replicate_sd", json())}, {"error", num(es)},
                   {"paper_error", k < plan.paper_shear_errors.size() ? json(plan.paper_shear_errors[k]) : json(nullptr)},
                   {"within_bound", oks}});
    ojson strengths = ojson::object();
    const json st = in.shear[k].value("shear_strength_kPa", json::object());
    for (const auto& [key, val] : st.items()) strengths[key] = val;
    mc.push_back({{"layer", in.layers[k].name},
                  {"cohesion_kPa", in.shear[k].value("cohesion_kPa", json())},
                  {"friction_angle_deg", in.shear[k].value("friction_angle_deg", json())},
                  {"r2", in.shear[k].value("mohr_coulomb_r2", json())},
                  {"shear_strength_kPa", strengths}});
  }
  v["lab"] = lab;
  v["lab_within_bound"] = lab_ok;
  v["lab_runs_not_finished"] = in.lab_not_finished;
  v["lab_conditions"] = {{"verify_replicates", plan.verify_replicates},
                         {"verify_stress_kPa", plan.verify_stress_kPa},
                         {"verification_shear_speed", in.shear_verify.empty() ? "as the Mohr-Coulomb runs" : "the lab case's own"},
                         {"mohr_coulomb_replicates", plan.lab_replicates},
                         {"mohr_coulomb_shear_speed_mps", plan.shear_speed > 0 ? ojson(plan.shear_speed) : ojson(nullptr)}};
  v["mohr_coulomb"] = mc;

  // the universal earthmoving equation with this engine's own c and phi, averaged over the
  // tool's depth by layer thickness; unit weight from the bin's layers; soil-steel friction from
  // the lab soil (the trench's own)
  {
    const double d = in.tool_depth_m;
    double wsum = 0, c = 0, phi = 0, rho = 0, mu = 0, tau_target = 0;
    const json bl = t.value("soil_bin", json::object()).value("layers", json::array());
    bool ok = true;
    for (std::size_t k = 0; k < in.layers.size(); ++k) {
      const double w = std::max(0.0, std::min(d, in.layers[k].bottom) - in.layers[k].top);
      if (w <= 0) continue;
      const double ck = dnum(in.shear[k].value("cohesion_kPa", json())), pk = dnum(in.shear[k].value("friction_angle_deg", json()));
      double rk = std::nan("");
      for (const auto& b : bl)
        if (b.value("name", std::string()) == in.layers[k].name)
          rk = dnum(b.contains("bulk_density_kg_m3") ? b["bulk_density_kg_m3"] : b.value("bulk_density", json()));
      const double mk = dnum(in.shear[k].value("soil", json::object()).value("soil_steel", json::object()).value("static_friction", json()));
      ok = ok && std::isfinite(ck) && std::isfinite(pk) && std::isfinite(rk) && std::isfinite(mk);
      wsum += w;
      c += w * ck;
      phi += w * pk;
      rho += w * rk;
      mu += w * mk;
      tau_target += w * (k < plan.shear_targets.size() ? plan.shear_targets[k] : std::nan(""));
    }
    ojson em;
    if (ok && wsum > 0) {
      c /= wsum;
      phi /= wsum;
      rho /= wsum;
      mu /= wsum;
      validation::EarthmovingInput ei;
      ei.width_m = in.tool_width_m;
      ei.depth_m = d;
      ei.rake_deg = plan.rake_deg;
      ei.unit_weight_N_m3 = rho * 9.81;
      ei.cohesion_Pa = std::max(0.0, c * 1e3);
      ei.adhesion_Pa = 0;
      ei.friction_deg = std::max(0.0, phi);
      ei.tool_friction_deg = std::atan(mu) * 180 / M_PI;
      ei.surcharge_Pa = 0;
      em["inputs"] = {{"width_m", ei.width_m},
                      {"depth_m", ei.depth_m},
                      {"rake_deg", ei.rake_deg},
                      {"unit_weight_N_m3", ei.unit_weight_N_m3},
                      {"bulk_density_kg_m3", rho},
                      {"cohesion_kPa", c},
                      {"friction_angle_deg", phi},
                      {"tool_friction_deg", ei.tool_friction_deg},
                      {"adhesion_kPa", 0.0},
                      {"surcharge_kPa", 0.0},
                      {"averaging", "layer values weighted by their thickness within the tool's depth"}};
      try {
        for (const auto& [name, r] : {std::pair<std::string, validation::EarthmovingResult>{"2d", validation::mckyes_2d(ei)},
                                      {"3d", validation::mckyes_ali_3d(ei)}}) {
          em[name] = {{"model", r.model},   {"beta_deg", r.beta_deg}, {"rupture_distance_m", r.rupture_distance_m},
                      {"N_gamma", r.N_gamma}, {"N_c", r.N_c},         {"N_q", r.N_q},
                      {"N_ca", r.N_ca},       {"total_N", r.total_N}, {"draft_N", r.draft_N},
                      {"vertical_N", r.vertical_N},
                      {"error_vs_field", (r.draft_N - plan.field_draft_N) / plan.field_draft_N}};
        }
        // which split of the targets' own strength at the verify stress into cohesion and friction
        // the field draft asks for (the lab targets fix one point of the envelope, not its slope)
        tau_target /= wsum;
        if (std::isfinite(tau_target) && tau_target > 0 && plan.field_draft_N > 0) {
          ojson env = {{"sigma_ref_kPa", plan.verify_stress_kPa},
                       {"tau_ref_kPa", tau_target},
                       {"tau_ref_from", "the lab targets at the verify stress, weighted by layer thickness within the tool's depth"},
                       {"target_draft_N", plan.field_draft_N}};
          for (const bool three_d : {false, true}) {
            const auto e = validation::envelope_for_draft(ei, plan.verify_stress_kPa * 1e3, tau_target * 1e3, plan.field_draft_N, three_d);
            ojson r = {{"found", e.found},
                       {"draft_at_zero_friction_N", e.draft_at_zero_friction_N},
                       {"draft_at_zero_cohesion_N", e.draft_at_zero_cohesion_N}};
            if (e.found) {
              r["friction_angle_deg"] = e.friction_deg;
              r["cohesion_kPa"] = e.cohesion_Pa / 1e3;
              r["beta_deg"] = e.result.beta_deg;
              r["draft_N"] = e.result.draft_N;
            } else {
              r["why"] = e.why;
            }
            env[three_d ? "3d" : "2d"] = r;
          }
          em["envelope_for_field_draft"] = env;
        }
      } catch (const std::exception& e) {
        em["error"] = e.what();
      }
    } else {
      em["error"] = "no Mohr-Coulomb line, bulk density or soil-steel friction for some layer (see mohr_coulomb)";
    }
    v["earthmoving"] = em;
  }

  // convergence: the main run and the variants
  ojson conv = ojson::array();
  auto conv_row = [&](const std::string& label, const std::string& kind, const json& s) {
    const json sb = s.value("params", json::object()).value("soil_bin", json::object());
    ojson row = {{"label", label},
                 {"kind", kind},
                 {"particle_diameter_mm", num(1e3 * dnum(sb.value("mean_diameter_m", json())))},
                 {"bin_width_m", num(dnum(sb.value("width_m", json())))},
                 {"bin_length_m", num(dnum(sb.value("length_m", json())))}};
    row.update(trench_row(s));
    conv.push_back(row);
  };
  conv_row(bins.size() > 1 ? "field trench (bin 1)" : "field trench", "main", t);
  for (std::size_t k = 0; k < plan.variants.size() && k < in.variants.size(); ++k)
    conv_row(plan.variants[k].label, plan.variants[k].kind, in.variants[k]);
  v["convergence"] = conv;
  ojson fb = ojson::array();
  const long long seed0 = soil_bin_seed(expanded_trench(plan));   // as trench_run_text numbers the bins
  for (std::size_t k = 0; k < bins.size(); ++k) {
    ojson row = {{"bin", k + 1}, {"soil_bin_seed", seed0 + kTrenchBinSeedStep * static_cast<long long>(k)}};
    row.update(trench_row(bins[k]));
    fb.push_back(row);
  }
  v["field_bins"] = fb;

  v["bar_met"] = field_ok && lab_ok;
  v["dem_runs"] = in.dem_runs;
  v["wall_seconds"] = in.wall_seconds;
  return v;
}

std::vector<std::string> validation_failures(const json& v) {
  std::vector<std::string> out;
  const double fb = v.at("bounds").at("field").get<double>(), lb = v.at("bounds").at("lab").get<double>();
  for (const auto& q : v.at("field")) {
    const double e = dnum(q.value("error", json()));
    if (!(std::isfinite(e) && std::abs(e) <= fb))
      out.push_back(q.value("quantity", std::string("?")) + ": " + fmt("%.4g", dnum(q.value("engine", json()))) + " " +
                    q.value("unit", std::string()) + " vs field " + fmt("%.4g", dnum(q.value("field", json()))) + " (" + pct(e) +
                    ", bound " + fmt("%.0f %%", 100 * fb) + ")");
  }
  for (const auto& q : v.at("lab")) {
    const double e = dnum(q.value("error", json()));
    if (!(std::isfinite(e) && std::abs(e) <= lb))
      out.push_back(q.value("layer", std::string("?")) + " " + q.value("test", std::string("?")) + ": " +
                    fmt("%.4g", dnum(q.value("engine", json()))) + " vs target " + fmt("%.4g", dnum(q.value("target", json()))) +
                    " (" + pct(e) + ", bound " + fmt("%.0f %%", 100 * lb) + ")");
  }
  return out;
}

std::string validation_report(const ojson& v, const std::vector<std::string>& figures) {
  std::ostringstream m;
  const double fb = v["bounds"]["field"].get<double>(), lb = v["bounds"]["lab"].get<double>();
  m << "# Validation against the field" << (v["quick"].get<bool>() ? " (quick, reduced)" : "") << "\n\n";
  m << "Generated by `trench-simulation validate" << (v["quick"].get<bool>() ? " --quick" : "") << " --plan " << v["plan"].get<std::string>()
    << (v.contains("bins_option") ? " --bins " + std::to_string(v["bins_option"].get<int>()) : std::string())
    << "` (version " << v["version"].get<std::string>() << "): " << v["dem_runs"].get<int>() << " DEM runs";
  if (v.contains("dem_wall_seconds_summed"))
    m << " taking " << fmt("%.0f", v["dem_wall_seconds_summed"].get<double>()) << " s of wall time summed over the runs";
  const int cached = v.contains("runs_cached") ? v["runs_cached"].get<int>() : 0;
  m << "; this invocation took " << fmt("%.0f", v["wall_seconds"].get<double>()) << " s"
    << (cached > 0 ? " (" + std::to_string(cached) + " run(s) came from the cache of an earlier one)" : std::string())
    << ". Every number below is as measured by that "
    << "command; nothing is edited by hand. Field values and the paper's errors: Hao et al. 2025 (../shared/seed/), Section 3.3.\n\n";

  m << "## Field quantities (bound " << fmt("%.0f %%", 100 * fb) << ")\n\n";
  m << "| quantity | field | this engine | error | paper's error | within " << fmt("%.0f %%", 100 * fb) << " | within 5 % |\n";
  m << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& q : v["field"]) {
    const std::string u = q["unit"].get<std::string>();
    const int nbins = q.value("bins", 1), nmeas = q.value("bins_measured", q["engine"].is_number() ? 1 : 0);
    std::string eng = q["engine"].is_number() ? fmt("%.1f ", q["engine"].get<double>()) + u : "not measured (no trench found)";
    if (nbins > 1) {
      eng += q["engine"].is_number() ? " (mean of " + std::to_string(nmeas) + " of " + std::to_string(nbins) + " bins" +
                                           (q["se_of_mean"].is_number() ? ", SE " + fmt("%.1f", q["se_of_mean"].get<double>()) : std::string()) + ")"
                                     : " in any of " + std::to_string(nbins) + " bins";
    } else if (q.contains("engine_std") && q["engine_std"].is_number()) {
      eng += " (± " + fmt("%.0f", q["engine_std"].get<double>()) + " along the track)";
    }
    m << "| " << q["quantity"].get<std::string>() << " | " << fmt("%.2f ", q["field"].get<double>()) << u << " | " << eng << " | "
      << pct(dnum(q["error"])) << " | " << (q["paper_error"].is_number() ? fmt("%.2f %%", 100 * q["paper_error"].get<double>()) : "n/a")
      << " | " << (q["within_bound"].get<bool>() ? "yes" : "**no**") << " | " << (q["within_5_percent"].get<bool>() ? "yes" : "no") << " |\n";
  }
  std::vector<std::string> in5, miss;
  for (const auto& q : v["field"]) {
    if (q["within_5_percent"].get<bool>()) in5.push_back(q["quantity"].get<std::string>());
    if (!q["within_bound"].get<bool>()) miss.push_back(q["quantity"].get<std::string>() + " (" + pct(dnum(q["error"])) + ")");
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
    return s.empty() ? std::string("none") : s;
  };
  m << "\nWithin 5 %: " << join(in5) << ". Outside " << fmt("%.0f %%", 100 * fb) << ": " << join(miss) << ".\n\n";
  if (v.contains("field_bins") && v["field_bins"].size() > 1) {
    const auto& bins = v["field_bins"];
    m << "Each field quantity is the mean over " << bins.size() << " bins: the field trench case as written and on "
      << bins.size() - 1 << " other packings (soil_bin.seed + " << kTrenchBinSeedStep << " r), the same tool, track and stations. "
      << "One bin's draft is one realization of a chaotic packing: its mean over the data zone carries a within-run error of a few "
         "hundred newtons (the trace is strongly autocorrelated), so one bin cannot decide a 10 % bound. SE is the standard error "
         "of the mean over the bins (their standard deviation / √n). A quantity counts as within the bound only when every bin "
         "produced it.\n\n";
    for (const auto& q : v["field"]) {
      if (!q.contains("error_95_interval")) continue;
      m << "- " << q["quantity"].get<std::string>() << ": error " << pct(dnum(q["error"])) << ", 95 % interval "
        << pct(q["error_95_interval"][0].get<double>()) << " … " << pct(q["error_95_interval"][1].get<double>()) << ", sd between bins "
        << fmt("%.1f ", dnum(q["sd_between_bins"])) << q["unit"].get<std::string>() << ": " << q["decided"].get<std::string>() << ".\n";
    }
    m << "\n| bin | soil_bin.seed | particles | bonds | draft (N) | ± along the track | trench width (mm) | ridge height (mm) | valid stations | "
         "surface on the centre line (mm above the original, median of stations) | wall (s) |\n"
      << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& b : bins)
      m << "| " << b["bin"].get<int>() << " | " << b["soil_bin_seed"].get<long long>() << " | " << fmt("%.0f", dnum(b["particles"])) << " | "
        << fmt("%.0f", dnum(b["bonds"])) << " | " << fmt("%.1f", dnum(b["draft_force_N"])) << " | " << fmt("%.0f", dnum(b["draft_force_std_N"]))
        << " | " << fmt("%.1f", dnum(b["trench_width_mm"])) << " | " << fmt("%.1f", dnum(b["ridge_height_mm"])) << " | "
        << fmt("%.0f", dnum(b["valid_stations"])) << " | " << fmt("%+.0f", dnum(b.value("centre_height_median_mm", json())))
        << " | " << fmt("%.0f", dnum(b["wall_seconds"])) << " |\n";
    m << "\n";
    // no bin opened a trench: where the soil over the track is
    int open = 0, lifted = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& b : bins) {
      open += dnum(b["valid_stations"], 0) > 0 ? 1 : 0;
      const double h = dnum(b.value("centre_height_median_mm", json()));
      if (std::isfinite(h) && h > 0) {
        ++lifted;
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    }
    if (open == 0 && lifted == static_cast<int>(bins.size()))
      m << "No bin opened a trench at any station, and in every bin the surface on the centre line stands " << fmt("%.0f", lo) << "–"
        << fmt("%.0f mm", hi) << " above the original surface (median of the stations): the soil over the track was lifted "
        << "over the cut, not cut and thrown aside (the cross-section figure).\n\n";

  }

  m << "## Lab verifications with the trench's own parameters and particle size (bound " << fmt("%.0f %%", 100 * lb) << ")\n\n";
  if (v.contains("lab_conditions")) {
    const auto& lc = v["lab_conditions"];
    m << "Each verification is the mean of " << lc["verify_replicates"].get<int>() << " run(s), each a new packing and none of the calibration's (seeds at offset " << kLabSeedOffset
      << " of each 10000); the shear "
      << "strength at " << fmt("%g", lc["verify_stress_kPa"].get<double>()) << " kPa is measured at "
      << lc["verification_shear_speed"].get<std::string>() << " shear speed, one normal stress per specimen, as the calibration "
      << "verified it. The Mohr–Coulomb lines below come from separate specimens ("
      << lc["mohr_coulomb_replicates"].get<int>() << " run(s) a stress"
      << (lc["mohr_coulomb_shear_speed_mps"].is_number() ? ", at " + fmt("%g m/s", lc["mohr_coulomb_shear_speed_mps"].get<double>()) : std::string())
      << ").\n\n";
  }
  m << "| layer | test | target | this engine (mean ± sd of runs) | error | paper's error | within " << fmt("%.0f %%", 100 * lb) << " |\n";
  m << "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& q : v["lab"])
    m << "| " << q["layer"].get<std::string>() << " | " << q["test"].get<std::string>() << " | " << fmt("%.2f ", q["target"].get<double>())
      << q["unit"].get<std::string>() << " | " << fmt("%.2f ", dnum(q["engine"])) << q["unit"].get<std::string>()
      << (q.contains("engine_sd_over_runs") && q["engine_sd_over_runs"].is_number()
              ? " ± " + fmt("%.2f", q["engine_sd_over_runs"].get<double>()) + " (" + std::to_string(q["runs"].size()) + " runs)"
              : std::string())
      << " | "
      << pct(dnum(q["error"])) << " | " << (q["paper_error"].is_number() ? fmt("%.2f %%", 100 * q["paper_error"].get<double>()) : "not printed")
      << " | " << (q["within_bound"].get<bool>() ? "yes" : "**no**") << " |\n";

  if (v.contains("lab_runs_not_finished"))
    for (const auto& nf : v["lab_runs_not_finished"])
      m << "\nNot finished, left out of its mean: " << nf["run"].get<std::string>() << " (`" << nf["dir"].get<std::string>() << "`): "
        << nf["error"].get<std::string>() << "\n";
  m << "\n## Mohr–Coulomb lines from this engine's shear tests\n\n| layer | shear strength (kPa) at normal stress (kPa) | cohesion c (kPa) | friction angle φ (°) | R² |\n| --- | --- | --- | --- | --- |\n";
  for (const auto& q : v["mohr_coulomb"]) {
    std::string st;
    for (const auto& [k, x] : q["shear_strength_kPa"].items()) st += (st.empty() ? "" : ", ") + fmt("%.1f", dnum(x)) + " @ " + k;
    m << "| " << q["layer"].get<std::string>() << " | " << st << " | " << fmt("%.1f", dnum(q["cohesion_kPa"])) << " | "
      << fmt("%.1f", dnum(q["friction_angle_deg"])) << " | " << fmt("%.3f", dnum(q["r2"])) << " |\n";
  }

  m << "\n## Analytical cross-check: the universal earthmoving equation\n\n";
  const auto& em = v["earthmoving"];
  if (em.contains("2d")) {
    const auto& i = em["inputs"];
    m << "Inputs (" << i["averaging"].get<std::string>() << "): width " << fmt("%.3f m", dnum(i["width_m"])) << ", depth "
      << fmt("%.3f m", dnum(i["depth_m"])) << ", rake α = " << fmt("%.1f°", dnum(i["rake_deg"])) << ", γ = "
      << fmt("%.0f N/m³", dnum(i["unit_weight_N_m3"])) << " (bulk density " << fmt("%.0f kg/m³", dnum(i["bulk_density_kg_m3"]))
      << " of the bin), c = " << fmt("%.2f kPa", dnum(i["cohesion_kPa"])) << ", φ = " << fmt("%.1f°", dnum(i["friction_angle_deg"]))
      << ", δ = atan(μ soil–steel) = " << fmt("%.1f°", dnum(i["tool_friction_deg"])) << ", adhesion and surcharge 0.\n\n";
    m << "| model | failure plane β | N_γ | N_c | N_q | draft H | vertical V | error vs field |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const char* k : {"2d", "3d"}) {
      const auto& r = em[k];
      m << "| " << r["model"].get<std::string>() << " | " << fmt("%.1f°", dnum(r["beta_deg"])) << " | " << fmt("%.3f", dnum(r["N_gamma"]))
        << " | " << fmt("%.3f", dnum(r["N_c"])) << " | " << fmt("%.3f", dnum(r["N_q"])) << " | " << fmt("%.0f N", dnum(r["draft_N"]))
        << " | " << fmt("%.0f N", dnum(r["vertical_N"])) << " | " << pct(dnum(r["error_vs_field"])) << " |\n";
    }
    const double dem = dnum(v["field"][0]["engine"]), field = v["field"][0]["field"].get<double>();
    m << "| DEM (this engine) | | | | | " << fmt("%.0f N", dem) << " | | " << pct((dem - field) / field) << " |\n";
    m << "| field | | | | | " << fmt("%.0f N", field) << " | | |\n\n";
    for (const char* k : {"2d", "3d"})
      if (dnum(em[k]["beta_deg"]) > 89.9)
        m << "Note: the " << em[k]["model"].get<std::string>() << " least force lies at the edge of its range (β = 90°"
          << (std::string(k) == "3d" ? ", where the side crescents vanish: cos ρ = cot α / (cot α + cot β) = 1" : "")
          << "): the mechanism degenerates there, so this value is the force of a vertical failure plane, not an interior "
             "minimum; read it with care.\n\n";
    if (em.contains("envelope_for_field_draft")) {
      const auto& e = em["envelope_for_field_draft"];
      m << "**Which envelope the field draft asks for.** The lab targets fix the shear strength at one normal stress ("
        << fmt("%.1f kPa", dnum(e["tau_ref_kPa"])) << " at " << fmt("%.0f kPa", dnum(e["sigma_ref_kPa"]))
        << ", the targets weighted as above), not how it splits into cohesion and friction: every line τ = c + σ tan φ "
           "through that point has c = τ_ref − σ_ref tan φ. Along those lines the equation's draft falls as φ rises (the tool "
           "works the soil at a few kPa of overburden, where c dominates); the field draft picks one:\n\n"
           "| model | φ | c | draft along the lines (φ = 0 … c = 0) |\n| --- | --- | --- | --- |\n";
      for (const char* k : {"2d", "3d"}) {
        if (!e.contains(k)) continue;
        const auto& r = e[k];
        const bool found = r["found"].get<bool>();
        m << "| " << em[k]["model"].get<std::string>() << " | " << (found ? fmt("%.1f°", dnum(r["friction_angle_deg"])) : std::string("none"))
          << " | " << (found ? fmt("%.1f kPa", dnum(r["cohesion_kPa"])) : std::string("none")) << " | "
          << fmt("%.0f", dnum(r["draft_at_zero_friction_N"])) << " … " << fmt("%.0f N", dnum(r["draft_at_zero_cohesion_N"])) << " |\n";
      }
      m << "| this engine's shear tests | " << fmt("%.1f°", dnum(i["friction_angle_deg"])) << " | " << fmt("%.1f kPa", dnum(i["cohesion_kPa"]))
        << " | |\n\nThis is a reading of the field number, not a calibration: nothing in the model is set from it.\n\n";
    }
    m << validation::earthmoving_formula_markdown() << "\n";
  } else {
    m << "Not computed: " << em.value("error", std::string("?")) << "\n\n";
  }

  m << "## Convergence: particle size and bin width\n\n";
  m << "| run | kind | particle d (mm) | bin width (m) | particles | bonds | draft (N) | trench width (mm) | ridge height (mm) | valid stations | wall (s) |\n";
  m << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& c : v["convergence"])
    m << "| " << c["label"].get<std::string>() << " | " << c["kind"].get<std::string>() << " | " << fmt("%.1f", dnum(c["particle_diameter_mm"]))
      << " | " << fmt("%.2f", dnum(c["bin_width_m"])) << " | " << fmt("%.0f", dnum(c["particles"])) << " | " << fmt("%.0f", dnum(c["bonds"]))
      << " | " << fmt("%.0f", dnum(c["draft_force_N"])) << " ± " << fmt("%.0f", dnum(c["draft_force_std_N"])) << " | "
      << fmt("%.1f", dnum(c["trench_width_mm"])) << " | " << fmt("%.1f", dnum(c["ridge_height_mm"])) << " | "
      << fmt("%.0f", dnum(c["valid_stations"])) << " | " << fmt("%.0f", dnum(c["wall_seconds"])) << " |\n";
  m << "\n(± is the standard deviation of the draft along the data zone, not an uncertainty of the mean.)\n\n";

  m << "## What the evidence points to\n\n";
  {
    const double d1 = dnum(v["convergence"][0]["draft_force_N"]);   // bin 1, beside the variants (one bin each)
    const double d0 = dnum(v["field"][0]["engine"]);                  // the mean over the bins
    double lo = d1, hi = d1;
    for (const auto& c : v["convergence"])
      if (c["kind"].get<std::string>() != "evidence" && c["draft_force_N"].is_number()) {
        lo = std::min(lo, c["draft_force_N"].get<double>());
        hi = std::max(hi, c["draft_force_N"].get<double>());
      }
    const double field = v["field"][0]["field"].get<double>();
    m << "- Discretisation and walls: over the particle sizes and bin widths above the draft spans " << fmt("%.0f", lo) << "–"
      << fmt("%.0f N", hi) << " (" << pct((hi - lo) / field) << " of the field value), against a miss of "
      << pct((d0 - field) / field) << " for the main run"
      << (v.contains("field_bins") && v["field_bins"].size() > 1
              ? " (the mean of its bins); its bins alone span " + bins_span(v["field_bins"], field) +
                    ", so a variant of one bin differs from the main run by its realization as much as by its particle size or width"
              : std::string())
      << ".\n";
    for (const auto& c : v["convergence"])
      if (c["kind"].get<std::string>() == "evidence")
        m << "- Evidence run '" << c["label"].get<std::string>() << "': draft " << fmt("%.0f N", dnum(c["draft_force_N"])) << " ("
          << pct((dnum(c["draft_force_N"]) - field) / field) << "), trench width " << fmt("%.1f mm", dnum(c["trench_width_mm"]))
          << ", ridge height " << fmt("%.1f mm", dnum(c["ridge_height_mm"])) << ", " << fmt("%.0f", dnum(c["valid_stations"]))
          << " valid stations.\n";
    {
      // no trench: which runs opened one, with and without bonds
      int bonded = 0, bonded_open = 0, unbonded = 0, unbonded_open = 0;
      ojson counted = v["convergence"];
      if (v.contains("field_bins"))
        for (std::size_t k = 1; k < v["field_bins"].size(); ++k) counted.push_back(v["field_bins"][k]);   // bin 1 is convergence[0]
      for (const auto& c : counted) {
        const bool open = dnum(c["valid_stations"]) > 0;
        if (dnum(c["bonds"]) > 0) {
          ++bonded;
          bonded_open += open ? 1 : 0;
        } else if (c["bonds"].is_number()) {
          ++unbonded;
          unbonded_open += open ? 1 : 0;
        }
      }
      if (bonded > 0 && bonded_open == 0)
        m << "- No trench is found in any of the " << bonded << " bonded run(s) (every bin, particle size and bin width above)"
          << (unbonded_open > 0 ? ", while " + std::to_string(unbonded_open) + " of " + std::to_string(unbonded) + " unbonded run(s) open one"
                                : std::string())
          << ": the bonded soil is not cut locally round the tool (see the cross-section figure). The shear tests measure its "
             "strength at 50–150 kPa of normal stress; the tool works the soil near the free surface, where that strength is "
             "not measured.\n";
    }
    if (em.contains("3d")) {
      const bool degenerate = dnum(em["3d"]["beta_deg"]) > 89.9;
      const char* k = degenerate ? "2d" : "3d";
      const double a = dnum(em[k]["draft_N"]);
      m << "- The earthmoving equation with this engine's own c and φ gives " << fmt("%.0f N", a) << " (" << (degenerate ? "2D; the 3D minimum is degenerate, see above" : "3D")
        << ") against the DEM's " << fmt("%.0f N", d0) << " and the field's " << fmt("%.0f N", field) << ": "
        << (std::abs(a - d0) <= 0.25 * d0 ? "the DEM draft is consistent (within 25 %) with the strength of its own soil in the shear box"
                                          : "the DEM draft and the strength of its own soil in the shear box disagree by more than 25 %")
        << "; " << (std::abs(a - field) <= 0.1 * field ? "and that strength predicts the field draft within 10 %" : "that strength predicts the field draft " + pct((a - field) / field)) << ".\n";
    }
    if (em.contains("envelope_for_field_draft") && em["envelope_for_field_draft"].contains("2d") &&
        em["envelope_for_field_draft"]["2d"]["found"].get<bool>() && em.contains("inputs")) {
      const auto& e = em["envelope_for_field_draft"];
      m << "- Through the same shear strength at " << fmt("%.0f kPa", dnum(e["sigma_ref_kPa"])) << " the field draft needs (2D equation) φ = "
        << fmt("%.1f°", dnum(e["2d"]["friction_angle_deg"])) << " and c = " << fmt("%.1f kPa", dnum(e["2d"]["cohesion_kPa"]))
        << "; this engine's soil has φ = " << fmt("%.1f°", dnum(em["inputs"]["friction_angle_deg"])) << " and c = "
        << fmt("%.1f kPa", dnum(em["inputs"]["cohesion_kPa"]))
        << ". The lab targets fix one point of the envelope; its slope is not measured in the paper, and the DEM draft follows "
           "the cohesion. A target at a second normal stress (or the field soil's c and φ) is the data that would decide it.\n";
    }
    int lab_miss = 0;
    for (const auto& q : v["lab"]) lab_miss += q["within_bound"].get<bool>() ? 0 : 1;
    m << "- Lab verifications outside " << fmt("%.0f %%", 100 * lb) << ": " << lab_miss << " of " << v["lab"].size()
      << (lab_miss ? " — the soil the trench uses does not reproduce all lab targets at its particle size, so a field miss cannot be blamed on the tool alone." : ".") << "\n";
  }
  m << "\n## Figures (the field trench run)\n\n";
  for (const auto& f : figures) m << "![" << f << "](" << f << ")\n\n";
  m << "Bar (issue #6): every field quantity within " << fmt("%.0f %%", 100 * fb) << " and every lab verification within "
    << fmt("%.0f %%", 100 * lb) << ": **" << (v["bar_met"].get<bool>() ? "met" : "missed") << "**.\n";
  return m.str();
}

}  // namespace trench::apps
