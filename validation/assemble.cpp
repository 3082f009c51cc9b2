// validation.json (validation/validate.hpp): the lab means, the field and lab comparisons,
// Mohr-Coulomb, the earthmoving draft, convergence and the bars, and their checks.
#include "validation/validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "validation/earthmoving.hpp"
#include "validation/support.hpp"

namespace trench::validation {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using namespace detail;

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
      out.push_back(q.value("quantity", std::string("?")) + ": " + fmt_or_na("%.4g", dnum(q.value("engine", json()))) + " " +
                    q.value("unit", std::string()) + " vs field " + fmt_or_na("%.4g", dnum(q.value("field", json()))) + " (" + pct(e) +
                    ", bound " + fmt_or_na("%.0f %%", 100 * fb) + ")");
  }
  for (const auto& q : v.at("lab")) {
    const double e = dnum(q.value("error", json()));
    if (!(std::isfinite(e) && std::abs(e) <= lb))
      out.push_back(q.value("layer", std::string("?")) + " " + q.value("test", std::string("?")) + ": " +
                    fmt_or_na("%.4g", dnum(q.value("engine", json()))) + " vs target " + fmt_or_na("%.4g", dnum(q.value("target", json()))) +
                    " (" + pct(e) + ", bound " + fmt_or_na("%.0f %%", 100 * lb) + ")");
  }
  return out;
}

}  // namespace trench::validation
