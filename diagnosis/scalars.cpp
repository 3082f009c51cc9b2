#include "diagnosis/scalars.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include "common/text.hpp"

namespace diagnosis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using trench::text::fmt;

struct KeyInfo {
  const char* words;   // "draft force"
  const char* unit;    // "N"
  const char* f;       // printf format of a value
};
const KeyInfo& info(const std::string& key) {
  static const KeyInfo draft{"draft force", "N", "%.0f"}, width{"trench width", "mm", "%.1f"}, ridge{"ridge height", "mm", "%.1f"};
  if (key == "draft_force_N") return draft;
  if (key == "trench_width_mm") return width;
  if (key == "ridge_height_mm") return ridge;
  throw std::invalid_argument("diagnose_scalars: unknown quantity '" + key + "'");
}
std::string value_text(const std::string& key, double v) {
  if (!std::isfinite(v)) return "not produced";
  return fmt(info(key).f, v) + " " + info(key).unit;
}

double value_of(const ScalarSim& s, const std::string& key) {
  const auto it = s.q.find(key);
  return it == s.q.end() ? kNaN : it->second.value;
}

std::map<std::string, double> values(const ScalarSim& s, const ScalarRecording& rec) {
  std::map<std::string, double> out;
  for (const auto& q : rec.quantities) out[q.key] = value_of(s, q.key);
  return out;
}

// sum of z^2 over the quantities produced in `sim`, with the mismatches' noise; counts them
double misfit(const std::vector<ScalarMismatch>& mm, const std::map<std::string, double>& sim, int* produced = nullptr) {
  double s = 0;
  int n = 0;
  for (const auto& m : mm) {
    const auto it = sim.find(m.key);
    if (it == sim.end() || !std::isfinite(it->second) || !(m.noise > 0)) continue;
    const double z = (m.recorded - it->second) / m.noise;
    s += z * z;
    ++n;
  }
  if (produced) *produced = n;
  return s;
}

}  // namespace

ScalarDiagnosis diagnose_scalars(const ScalarRecording& rec, const ScalarSimulator& simulate, const ScalarSim& replicate,
                                 const std::vector<CandidateSpec>& candidates, const ScalarDiagnosisOptions& options) {
  return diagnose_scalars(rec, simulate, std::vector<ScalarSim>{replicate}, candidates, options);
}

ScalarDiagnosis diagnose_scalars(const ScalarRecording& rec, const ScalarSimulator& simulate,
                                 const std::vector<ScalarSim>& replicates, const std::vector<CandidateSpec>& candidates,
                                 const ScalarDiagnosisOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (rec.quantities.empty()) throw std::invalid_argument("diagnose_scalars: the recording has no quantity");
  if (replicates.empty()) throw std::invalid_argument("diagnose_scalars: at least one replicate of the base model is needed");
  ScalarDiagnosis d;
  const ScalarSim base = simulate({});
  ++d.simulations;
  for (const auto& q : rec.quantities)
    if (!base.q.count(q.key)) throw std::invalid_argument("diagnose_scalars: the simulation gives no '" + q.key + "'");
  const int K = 1 + static_cast<int>(replicates.size());
  d.realizations = K;

  // 1-2. noise and mismatches
  const double m = static_cast<double>(rec.quantities.size());
  const double tail = options.alpha / (2.0 * m);   // two-sided, Bonferroni
  boost::math::normal_distribution<double> N01;
  d.z_critical = boost::math::quantile(boost::math::complement(N01, tail));
  for (const auto& q : rec.quantities) {
    ScalarMismatch mm;
    mm.key = q.key;
    mm.recorded = q.value;
    const ScalarValue& b = base.q.at(q.key);
    mm.base_run = b.value;
    mm.realizations.push_back(b.value);
    for (const auto& r : replicates) mm.realizations.push_back(value_of(r, q.key));
    for (double v : mm.realizations) mm.produced_in += std::isfinite(v) ? 1 : 0;
    mm.replicate = mm.realizations[1];
    mm.n = b.n;
    mm.noise_within = std::isfinite(b.se) ? b.se : 0.0;
    const double sd = q.sd ? *q.sd : 0.0;
    d.recording_sd_given = d.recording_sd_given || q.sd.has_value();
    mm.dof = std::numeric_limits<double>::infinity();
    mm.sd_between = kNaN;
    double model = 0;   // the model value's noise
    if (K == 2) {
      mm.measured = std::isfinite(b.value);
      mm.simulated = b.value;
      mm.noise_replicate = std::isfinite(mm.replicate) && mm.measured ? std::abs(b.value - mm.replicate) / std::sqrt(2.0) : 0.0;
      model = std::max(mm.noise_within, mm.noise_replicate);
      mm.noise_one_run = model;
    } else {
      mm.measured = mm.produced_in == K;
      mm.simulated = kNaN;
      if (mm.measured) {
        double mean = 0;
        for (double v : mm.realizations) mean += v;
        mean /= K;
        double ss = 0;
        for (double v : mm.realizations) ss += (v - mean) * (v - mean);
        mm.simulated = mean;
        mm.sd_between = std::sqrt(ss / (K - 1));
        mm.noise_replicate = mm.sd_between / std::sqrt(static_cast<double>(K));
        model = mm.noise_replicate;
        mm.noise_one_run = mm.sd_between;   // measured directly: one run's value scatters by s
        const double a = model * model, bb = sd * sd;
        if (a > 0) mm.dof = (K - 1) * (a + bb) * (a + bb) / (a * a);
      }
    }
    mm.noise = std::sqrt(model * model + sd * sd);
    mm.z_critical = d.z_critical;
    if (std::isfinite(mm.dof)) {
      boost::math::students_t_distribution<double> T(mm.dof);
      mm.z_critical = boost::math::quantile(boost::math::complement(T, tail));
    }
    if (mm.measured) {
      mm.residual = q.value - mm.simulated;
      mm.relative = -mm.residual / q.value;   // simulated relative to recorded: (sim - rec) / rec
      mm.z = mm.noise > 0 ? mm.residual / mm.noise : kNaN;   // no noise estimate (one station, no replicate): unknown
      mm.significant = std::isfinite(mm.z) && std::abs(mm.z) > mm.z_critical;
    } else {
      mm.residual = mm.relative = mm.z = kNaN;
      mm.significant = true;   // a mismatch of kind
    }
    d.mismatches.push_back(mm);
  }
  // the model's values (K = 2: the base run; K >= 3: the realizations' means)
  std::map<std::string, double> model_values;
  for (const auto& mm : d.mismatches) model_values[mm.key] = mm.simulated;
  // a run on the base bin, as the model's value plus its change from the base run
  auto shifted = [&](const std::map<std::string, double>& run) {
    std::map<std::string, double> out;
    for (const auto& mm : d.mismatches) {
      const auto it = run.find(mm.key);
      const double v = it == run.end() ? kNaN : it->second;
      out[mm.key] = std::isfinite(mm.simulated) && std::isfinite(mm.base_run) && std::isfinite(v) ? mm.simulated + (v - mm.base_run) : kNaN;
    }
    return out;
  };
  d.base_misfit = misfit(d.mismatches, model_values);

  // the primary quantity: the draft when recorded and produced, else the produced one with the largest |z|
  const ScalarMismatch* primary = nullptr;
  for (const auto& mm : d.mismatches)
    if (mm.key == "draft_force_N" && mm.measured && std::isfinite(mm.z)) primary = &mm;
  if (!primary)
    for (const auto& mm : d.mismatches)
      if (mm.measured && std::isfinite(mm.z) && (!primary || std::abs(mm.z) > std::abs(primary->z))) primary = &mm;
  bool any_significant = false;
  for (const auto& mm : d.mismatches) any_significant = any_significant || mm.significant;
  if (primary) d.primary = primary->key;

  // 3. screen
  for (const CandidateSpec& c : candidates) {
    ScalarCandidate sc;
    sc.effect = c.effect;
    sc.describe = c.describe;
    sc.magnitude = c.magnitude;
    sc.unit = c.unit;
    sc.none = c.none;
    sc.probe = c.probe;
    sc.lower = c.lower;
    sc.upper = c.upper;
    sc.fixed = c.fixed;
    auto rule_out = [&](const std::string& why) {
      sc.why = why;
      d.log.push_back(c.effect + ": ruled out: " + why);
      d.candidates.push_back(sc);
    };
    if (!any_significant) {
      rule_out("not screened: nothing differs beyond the noise");
      continue;
    }
    if (!primary) {
      rule_out("not screened: the model produces none of the recorded quantities");
      continue;
    }
    if (c.place) {
      const Located none_located{};
      const std::string why = c.place(none_located, sc.fixed, sc.probe);
      if (!why.empty()) {
        rule_out(why + " (a scalar recording has no trace to locate in and no speed column)");
        continue;
      }
    }
    EffectSetting s{c.effect, sc.fixed};
    s.params[c.magnitude] = sc.probe;
    const ScalarSim at = simulate({s});
    ++d.simulations;
    sc.screened = true;
    sc.at_probe = values(at, rec);
    const double dp = sc.at_probe[primary->key] - primary->base_run;   // against the base run, on the same bin
    if (!std::isfinite(dp)) {
      rule_out("its probe run (" + c.magnitude + " = " + fmt("%.4g", sc.probe) + ") does not produce the " +
               info(primary->key).words);
      continue;
    }
    // the probe's change is the difference of two runs: sqrt 2 x one run's scatter (the same bin does
    // not pair away the trajectory's part: the field trench on one bin at 1 and 2 threads differs
    // by about 200 N of sd a run, as much as between bins)
    const double dp_noise = std::sqrt(2.0) * primary->noise_one_run;
    if (std::abs(dp) < dp_noise) {
      rule_out("its change of the " + std::string(info(primary->key).words) + " at the probe (" + fmt("%+.4g", dp) + " " +
               info(primary->key).unit + ") is within the noise of a difference of two runs (" + fmt("%.4g", dp_noise) +
               "): these data cannot see it");
      continue;
    }
    sc.scale = primary->residual / dp;
    sc.needed = sc.none + sc.scale * (sc.probe - sc.none);
    sc.extrapolated = sc.scale < 0 || sc.scale > 1;
    if (sc.needed < sc.lower || sc.needed > sc.upper) {
      const std::string away = sc.scale < 0 ? "it moves the " + std::string(info(primary->key).words) + " away from the recording at the probe (" +
                                                  fmt("%+.4g", dp) + " " + info(primary->key).unit + "); "
                                            : std::string();
      rule_out(away + "the magnitude that would match the " + std::string(info(primary->key).words) + ", " + c.magnitude + " = " +
               fmt("%.4g", sc.needed) + ", lies outside its bounds [" + fmt("%.4g", sc.lower) + ", " + fmt("%.4g", sc.upper) + "]");
      continue;
    }
    for (const auto& mm : d.mismatches) {
      const double b = mm.base_run, p = sc.at_probe[mm.key];
      sc.predicted[mm.key] = std::isfinite(mm.simulated) && std::isfinite(b) && std::isfinite(p) ? mm.simulated + sc.scale * (p - b) : kNaN;
    }
    sc.predicted_misfit = misfit(d.mismatches, sc.predicted);
    sc.consistent = true;
    d.log.push_back(c.effect + ": consistent: " + c.magnitude + " = " + fmt("%.4g", sc.needed) + " would match the " +
                    info(primary->key).words + " (linear from the probe " + fmt("%.4g", sc.probe) +
                    (sc.extrapolated ? ", extrapolated beyond it" : "") + ")");
    d.candidates.push_back(sc);
  }

  // 4. check the best consistent ones at their magnitude
  std::vector<ScalarCandidate*> order;
  for (auto& c : d.candidates)
    if (c.consistent) order.push_back(&c);
  std::stable_sort(order.begin(), order.end(),
                   [](const ScalarCandidate* a, const ScalarCandidate* b) { return a->predicted_misfit < b->predicted_misfit; });
  for (int k = 0; k < options.check_top && k < static_cast<int>(order.size()); ++k) {
    ScalarCandidate& c = *order[static_cast<std::size_t>(k)];
    EffectSetting s{c.effect, c.fixed};
    s.params[c.magnitude] = c.needed;
    c.at_needed = values(simulate({s}), rec);
    ++d.simulations;
    c.checked = true;
    c.checked_misfit = misfit(d.mismatches, shifted(c.at_needed));
    d.log.push_back(c.effect + ": checked at " + c.magnitude + " = " + fmt("%.4g", c.needed) + ": misfit " +
                    fmt("%.3g", d.base_misfit) + " -> " + fmt("%.3g", c.checked_misfit));
  }

  // 5. what can and cannot be concluded
  for (const auto& mm : d.mismatches) {
    const KeyInfo& k = info(mm.key);
    if (!mm.measured) {
      const std::string where =
          mm.produced_in == 0 ? std::string(d.realizations > 2 ? " in any of the " + std::to_string(d.realizations) + " realizations" : "")
                              : " in every realization (only " + std::to_string(mm.produced_in) + " of " + std::to_string(d.realizations) +
                                    " produce it, so it is not a prediction of the model)";
      d.conclusions.push_back("The " + std::string(k.words) + " is not produced by the model" + where + " (recorded " +
                              value_text(mm.key, mm.recorded) +
                              "): a mismatch of kind, not of degree (for the width and ridge: no trench opened at any station).");
    } else if (!std::isfinite(mm.z)) {
      d.conclusions.push_back("The " + std::string(k.words) + " is " + fmt("%.1f", 100 * std::abs(mm.relative)) + " % " +
                              (mm.relative > 0 ? "high" : "low") + " in the model (" + value_text(mm.key, mm.simulated) + " against " +
                              value_text(mm.key, mm.recorded) + "), but its noise cannot be estimated (" + std::to_string(mm.n) +
                              " sample(s) or station(s) in the model, none in the replicate): not tested, not used.");
    } else {
      d.conclusions.push_back(
          "The " + std::string(k.words) + " is " + fmt("%.1f", 100 * std::abs(mm.relative)) + " % " + (mm.relative > 0 ? "high" : "low") +
          " in the model (" + value_text(mm.key, mm.simulated) +
          (d.realizations > 2 ? ", the mean of " + std::to_string(d.realizations) + " realizations on bins of different seeds, sd " +
                                    fmt(k.f, mm.sd_between) + " " + k.unit + " between them"
                              : std::string()) +
          " against " + value_text(mm.key, mm.recorded) + "; z = " + fmt("%.1f", mm.z) + " against a noise of " + fmt(k.f, mm.noise) +
          " " + k.unit + (d.realizations > 2 ? " (the standard error of the mean" + std::string(d.recording_sd_given ? " and the recording's sd" : "") + ")" : std::string()) +
          ", " + (mm.significant ? "significant" : "within the noise") + " at " + fmt("%.2g", options.alpha) + " over the " +
          std::to_string(d.mismatches.size()) + " quantities" +
          (std::isfinite(mm.dof) ? " (Student's t, " + fmt("%.1f", mm.dof) + " degrees of freedom: |z| > " + fmt("%.2f", mm.z_critical) + ")" : std::string()) +
          (d.recording_sd_given ? "" : "; the recording gives no scatter, so the noise is the model's alone and the z is an upper bound") + ").");
    }
  }
  int consistent = 0;
  std::string names;
  for (const auto& c : d.candidates)
    if (c.consistent) {
      ++consistent;
      names += (names.empty() ? "" : ", ") + c.effect + " (" + c.magnitude + " = " + fmt("%.3g", c.needed) + ")";
    }
  int screened = 0, within_noise = 0;
  for (const auto& c : d.candidates) {
    screened += c.screened ? 1 : 0;
    within_noise += c.screened && c.why.find("within the noise") != std::string::npos ? 1 : 0;
  }
  // the mismatches of kind: which probe runs produce the quantity the base model does not
  for (const auto& mm : d.mismatches) {
    if (mm.measured || screened == 0) continue;
    std::string producers;
    for (const auto& c : d.candidates) {
      const auto it = c.at_probe.find(mm.key);
      if (c.screened && it != c.at_probe.end() && std::isfinite(it->second))
        producers += (producers.empty() ? "" : ", ") + c.effect + " (" + value_text(mm.key, it->second) + ")";
    }
    d.conclusions.push_back(producers.empty()
                                ? "None of the " + std::to_string(screened) + " candidates' probe runs produces a " + info(mm.key).words +
                                      " either: what is missing there is not among the candidates (or needs a larger magnitude, or the "
                                      "set-up itself differs)."
                                : "Probe runs that produce a " + std::string(info(mm.key).words) + ": " + producers + ".");
  }
  if (!any_significant) {
    d.conclusions.push_back("Nothing differs beyond the noise: no candidate was screened.");
  } else if (primary && !primary->significant) {
    d.conclusions.push_back("The " + std::string(info(primary->key).words) + "'s difference is within the model's own noise, so it needs no "
                            "candidate and cannot tell them apart" +
                            (within_noise > 0 ? " (" + std::to_string(within_noise) + " of the " + std::to_string(screened) +
                                                    " probes move it by less than that noise)"
                                              : std::string()) +
                            ".");
  } else if (consistent == 0) {
    d.conclusions.push_back("No candidate can explain the " + std::string(primary ? info(primary->key).words : "mismatch") +
                            " within its bounds: the missing physics is none of those screened (see the reasons).");
  } else {
    d.conclusions.push_back(std::to_string(consistent) + " candidate(s) can match the " + info(primary->key).words +
                            " at some magnitude within their bounds: " + names + ".");
  }
  d.conclusions.push_back(
      "Nothing is accepted. With " + std::to_string(d.mismatches.size()) + " number(s), " +
      std::to_string(std::count_if(d.mismatches.begin(), d.mismatches.end(), [](const ScalarMismatch& x) { return !x.measured; })) +
      " of them not produced by the model, a candidate with one free magnitude matches one number by construction, and nothing is "
      "left to test it on: the rule of the full diagnosis (an improvement that holds on data the fit never saw) cannot be applied. "
      "What would decide between the candidates: the force trace along the track (where the draft differs), the surface profiles "
      "(the trench's shape), or lab values the model was not calibrated to (a second normal stress in the shear test).");
  if (!rec.lab.empty())
    d.conclusions.push_back(
        "The recording's " + std::to_string(rec.lab.size()) +
        " lab value(s) are not compared here (the model's soil was calibrated to lab values: `trench-simulation validate` re-checks "
        "them). Candidates that change the soil everywhere (stratification, rolling resistance, bond spread) would move those lab "
        "values too; those acting only in the field (hard pan, patch, soil-tool adhesion, recorded speed) are not bounded by them.");
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

std::string scalar_diagnosis_json(const ScalarRecording& rec, const ScalarDiagnosis& d) {
  using nlohmann::ordered_json;
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  auto map = [&](const std::map<std::string, double>& m) {
    ordered_json o = ordered_json::object();
    for (const auto& [k, v] : m) o[k] = num(v);
    return o;
  };
  ordered_json j;
  j["recording"] = {{"name", rec.name}, {"source", rec.source}, {"kind", "scalar"}};
  ordered_json mm = ordered_json::array();
  for (const auto& m : d.mismatches) {
    mm.push_back({{"quantity", m.key},       {"recorded", m.recorded},       {"simulated", num(m.simulated)},
                  {"replicate", num(m.replicate)}, {"residual", num(m.residual)}, {"relative", num(m.relative)},
                  {"noise", m.noise},        {"noise_within_run", m.noise_within}, {"noise_replicate", m.noise_replicate},
                  {"z", num(m.z)},           {"produced", m.measured},       {"significant", m.significant},
                  {"samples_or_stations", m.n}});
    ordered_json& o = mm.back();
    o["base_run"] = num(m.base_run);
    ordered_json rv = ordered_json::array();
    for (double v : m.realizations) rv.push_back(num(v));
    o["realizations"] = rv;
    o["produced_in"] = m.produced_in;
    o["sd_between_realizations"] = num(m.sd_between);
    o["noise_one_run"] = m.noise_one_run;
    o["dof"] = num(m.dof);   // null: infinite (normal quantile)
    o["z_critical"] = m.z_critical;
  }
  j["mismatches"] = mm;
  j["primary"] = d.primary;
  j["z_critical"] = d.z_critical;
  j["realizations"] = d.realizations;
  j["recording_sd_given"] = d.recording_sd_given;
  j["accepted_effects"] = ordered_json::array();   // by design: see diagnosis/scalars.hpp, step 5
  ordered_json cons = ordered_json::array(), rej = ordered_json::array();
  for (const auto& c : d.candidates) {
    ordered_json o = {{"effect", c.effect}, {"describe", c.describe}, {"magnitude", c.magnitude}, {"unit", c.unit},
                      {"none", c.none},     {"probe", c.probe},       {"bounds", {c.lower, c.upper}}, {"screened", c.screened}};
    if (c.screened) o["at_probe"] = map(c.at_probe);
    if (c.consistent) {
      o["needed"] = c.needed;
      o["scale"] = c.scale;
      o["extrapolated"] = c.extrapolated;
      o["predicted"] = map(c.predicted);
      o["predicted_misfit"] = c.predicted_misfit;
      if (c.checked) {
        o["at_needed"] = map(c.at_needed);
        o["checked_misfit"] = c.checked_misfit;
      }
      cons.push_back(o);
    } else {
      o["why"] = c.why;
      rej.push_back(o);
    }
  }
  j["consistent_effects"] = cons;
  j["rejected_effects"] = rej;
  j["fit_before"] = {{"misfit_chi2", d.base_misfit}};
  j["conclusions"] = d.conclusions;
  j["simulations"] = d.simulations;
  j["seconds"] = d.seconds;
  j["log"] = d.log;
  return j.dump(2) + "\n";
}

std::string scalar_diagnosis_report_md(const ScalarRecording& rec, const ScalarDiagnosis& d) {
  std::ostringstream m;
  m << "# Diagnosis of a scalar recording: " << rec.name << "\n\n";
  if (!rec.source.empty()) m << "Source: " << rec.source << ".\n\n";
  m << "A scalar recording gives " << d.mismatches.size()
    << " number(s) and no force trace or profiles, so this diagnosis cannot locate along the track or hold data out; it says "
       "which candidates could explain the numbers and which cannot (diagnosis/scalars.hpp). "
    << d.simulations << " simulation(s), "
    << (d.realizations > 2 ? "the " + std::to_string(d.realizations - 1) + " replicates included" : std::string("the replicate included"))
    << ", " << fmt("%.0f", d.seconds) << " s.\n\n";
  m << "## What the numbers say\n\n";
  for (const auto& c : d.conclusions) m << "- " << c << "\n";
  const bool ens = d.realizations > 2;
  m << "\n## Quantities\n\n| quantity | recorded | model" << (ens ? " (mean of " + std::to_string(d.realizations) + " realizations)" : std::string())
    << " | " << (ens ? "sd between realizations" : "replicate (other bin)") << " | model − recorded | noise ("
    << (ens ? "within run / standard error of the mean" : "within run / replicate") << ") | z | significant |\n"
       "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& x : d.mismatches) {
    const KeyInfo& k = info(x.key);
    const std::string n = x.key == "draft_force_N" ? " (" + std::to_string(x.n) + " samples)" : " (" + std::to_string(x.n) + " station(s))";
    m << "| " << k.words << " | " << value_text(x.key, x.recorded) << " | " << value_text(x.key, x.simulated) << n << " | "
      << (ens ? (x.measured ? fmt(k.f, x.sd_between) + " " + k.unit : "produced in " + std::to_string(x.produced_in) + " of " + std::to_string(d.realizations))
              : value_text(x.key, x.replicate)) << " | "
      << (x.measured ? fmt("%+.1f %%", 100 * x.relative) : std::string("of kind")) << " | " << fmt(k.f, x.noise) << " " << k.unit
      << " (" << fmt(k.f, x.noise_within) << " / " << fmt(k.f, x.noise_replicate) << ") | "
      << (x.measured && std::isfinite(x.z) ? fmt("%.1f", x.z) : std::string("—")) << " | "
      << (x.significant ? "yes" : (x.measured && !std::isfinite(x.z) ? "not tested (no noise estimate)" : "no")) << " |\n";
  }
  if (ens) {
    m << "\nThe realizations (the base run's bin first, then the replicates' bins):\n\n";
    for (const auto& x : d.mismatches) {
      std::string v;
      for (double r : x.realizations) v += (v.empty() ? "" : ", ") + (std::isfinite(r) ? fmt(info(x.key).f, r) : std::string("—"));
      m << "- " << info(x.key).words << ": " << v << " " << info(x.key).unit << "\n";
    }
    m << "\nSignificance: |z| above the two-sided Student's t quantile (Bonferroni over the quantities; degrees of freedom "
         "from the realizations, Welch–Satterthwaite with the recording's sd): ";
    std::string th;
    for (const auto& x : d.mismatches)
      if (x.measured) th += (th.empty() ? "" : ", ") + std::string(info(x.key).words) + " " + fmt("%.2f", x.z_critical);
    m << (th.empty() ? std::string("no quantity produced") : th) << ".";
  } else {
    m << "\nSignificance: |z| > " << fmt("%.2f", d.z_critical) << " (two-sided, Bonferroni over the quantities).";
  }
  m << (d.recording_sd_given ? "" : " The recording gives no scatter: the noise is the model's own only.") << "\n\n";
  m << "## Candidates\n\n| effect | status | probe → " << (d.primary.empty() ? std::string("primary") : info(d.primary).words)
    << " | magnitude that would match | predicted at it | checked at it | why not |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& c : d.candidates) {
    std::string probe = "—", pred = "—", chk = "—";
    if (c.screened && !d.primary.empty()) probe = c.magnitude + " = " + fmt("%.4g", c.probe) + ": " + value_text(d.primary, c.at_probe.at(d.primary));
    if (c.consistent) {
      pred.clear();
      for (const auto& [k, v] : c.predicted) pred += (pred.empty() ? "" : "; ") + std::string(info(k).words) + " " + value_text(k, v);
      if (c.checked) {
        chk.clear();
        for (const auto& [k, v] : c.at_needed) chk += (chk.empty() ? "" : "; ") + std::string(info(k).words) + " " + value_text(k, v);
      }
    }
    m << "| " << c.effect << " (" << c.describe << ") | " << (c.consistent ? "consistent" : "ruled out") << " | " << probe << " | "
      << (c.consistent ? c.magnitude + " = " + fmt("%.4g", c.needed) + " " + c.unit + (c.extrapolated ? " (extrapolated)" : "") : std::string("—")) << " | " << pred << " | " << chk
      << " | " << (c.consistent ? "" : c.why) << " |\n";
  }
  m << "\nNo effect is accepted (see the last point above).\n";
  return m.str();
}

}  // namespace diagnosis
