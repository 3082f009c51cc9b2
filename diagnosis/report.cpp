// The diagnosis's written forms (issue #22: the report writers in a file of their own): the
// one-paragraph verdict, the JSON and the Markdown report of a Diagnosis (diagnosis/diagnose.hpp).
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "diagnosis/diagnose.hpp"
#include "diagnosis/format.hpp"

namespace diagnosis {

namespace {
nlohmann::json region_json(const Region& r, bool profile) {
  nlohmann::json j = {{profile ? "y_from_m" : "x_from_m", r.from},
                      {profile ? "y_to_m" : "x_to_m", r.to},
                      {"z_score", r.z},
                      {"p_adjusted", r.p_adjusted}};
  if (profile) {
    j["mean_residual_mm"] = r.mean_residual_mm();
    j["surface_z_min_m"] = r.z_min;
    j["surface_z_max_m"] = r.z_max;
  } else {
    j["mean_residual_N"] = r.mean_residual;
    j["relative_percent"] = std::isfinite(r.relative) ? nlohmann::json(r.relative_percent()) : nlohmann::json(nullptr);
  }
  return j;
}
nlohmann::json sys_json(const SystematicResidual& s, double scale) {
  return {{"systematic", scale * s.rms}, {"raw_block_rms", scale * s.raw_rms}, {"noise_block_rms", scale * s.noise_rms},
          {"chi2", s.chi2}, {"blocks", s.blocks}, {"p_noise", s.p_noise}};
}
nlohmann::json fit_json(const FitSummary& f) {
  return {{"rms_draft_N", f.rms_fx}, {"rms_vertical_N", f.rms_fz}, {"rms_profile_mm", 1e3 * f.rms_profile},
          {"chi2", f.chi2}, {"force_samples", f.n_force}, {"profile_points", f.n_profile},
          {"systematic_draft_N", sys_json(f.sys_fx, 1)}, {"systematic_profile_mm", sys_json(f.sys_profile, 1e3)},
          {"heldout_systematic_draft_N", sys_json(f.sys_fx_held, 1)},
          {"heldout_systematic_profile_mm", sys_json(f.sys_profile_held, 1e3)},
          {"heldout_systematic_pooled", {{"chi2", f.sys_held.chi2}, {"blocks", f.sys_held.blocks}, {"p_noise", f.sys_held.p_noise}}}};
}
std::string layer_sentence(const std::map<std::string, double>& ld) {
  double tot = 0;
  for (const auto& [k, v] : ld) tot += std::abs(v);
  if (!(tot > 0)) return "";
  std::string best;
  double bv = -1;
  for (const auto& [k, v] : ld)
    if (std::abs(v) > bv) { bv = std::abs(v); best = k; }
  return "; in the model the draft is carried " + fmt(100 * bv / tot, 2) + " % by the " + best + " layer";
}
}  // namespace

std::string diagnosis_verdict(const Diagnosis& d) {
  const bool located = !d.located_base.force.regions.empty() || !d.located_base.profile.regions.empty();
  const std::size_t nu = d.unexplained.force.regions.size() + d.unexplained.profile.regions.size();
  std::string names;
  for (const AcceptedEffect& a : d.accepted) names += (names.empty() ? "" : ", ") + a.setting.name;
  if (!located && d.accepted.empty()) return "no mismatch beyond the noise was located; nothing is accepted.";
  std::string v;
  if (!d.accepted.empty()) v = "explained by " + names + (nu ? "; " : ".");
  if (nu) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "located but unexplained: %zu mismatch%s (%zu in the draft, %zu in the profile) remain%s, and no "
                  "candidate explains %s",
                  nu, nu == 1 ? "" : "es", d.unexplained.force.regions.size(), d.unexplained.profile.regions.size(),
                  nu == 1 ? "s" : "", nu == 1 ? "it" : "them");
    v += buf;
    v += d.accepted.empty() ? "; nothing is accepted." : ".";
  } else if (d.accepted.empty()) {
    v = "the located mismatch does not stand against the held-out data; nothing is accepted.";
  }
  return v;
}

std::string diagnosis_json(const Recording& rec, const Diagnosis& d) {
  nlohmann::json j;
  j["recording"] = rec.conditions.name;
  // the draft's regions, then the profile's, each with its kind
  auto regions = [](const auto& located) {
    nlohmann::json a = nlohmann::json::array();
    for (const Region& r : located.force.regions) {
      auto e = region_json(r, false);
      e["kind"] = "draft along travel";
      a.push_back(e);
    }
    for (const Region& r : located.profile.regions) {
      auto e = region_json(r, true);
      e["kind"] = "surface profile across the track";
      a.push_back(e);
    }
    return a;
  };
  j["mismatches"] = regions(d.located_base);
  j["layer_draft_base_N"] = d.located_base.layer_draft_sim;
  nlohmann::json acc = nlohmann::json::array();
  for (const AcceptedEffect& a : d.accepted)
    acc.push_back({{"effect", a.setting.name}, {"parameters", a.setting.params}, {"fitted", a.magnitude},
                   {"value", a.value}, {"sd", std::isfinite(a.sd) ? nlohmann::json(a.sd) : nlohmann::json(nullptr)},
                   {"unit", a.unit}, {"p_fit", a.p_fit}, {"p_heldout", a.p_heldout},
                   {"chi2_before", a.chi2_before}, {"chi2_after", a.chi2_after},
                   {"heldout_systematic_fall", {{"chi2_before", a.heldout_fall.chi2_base}, {"chi2_after", a.heldout_fall.chi2_model},
                                                {"blocks", a.heldout_fall.blocks}, {"z", a.heldout_fall.z},
                                                {"p", a.heldout_fall.p_value}}}});
  j["accepted_effects"] = acc;
  nlohmann::json rej = nlohmann::json::array();
  for (const RejectedEffect& r : d.rejected) rej.push_back({{"effect", r.effect}, {"why", r.why}, {"explained", r.explained}});
  j["rejected_effects"] = rej;
  j["unexplained_mismatches"] = regions(d.unexplained);
  j["withdrawn_effects"] = d.withdrawn;
  j["verdict"] = diagnosis_verdict(d);
  j["systematic_blocks"] = {{"draft_samples_per_block", d.block_force}, {"profile_points_per_block", d.block_profile}};
  j["fit_before"] = fit_json(d.fit_before);
  j["fit_after"] = fit_json(d.fit_after);
  j["noise"] = {{"draft_sd_N", d.sigma_force},
                {"draft_rho", d.rho_force},
                {"profile_sd_mm", 1e3 * d.sigma_profile},
                {"estimated_from", d.ensemble > 1 ? "ensemble" : d.noise_from_replicate ? "replicate" : "residual"}};
  j["simulations"] = d.simulations;
  j["runs_per_simulation"] = d.ensemble;
  j["dem_runs"] = d.simulations * d.ensemble;
  j["seconds"] = d.seconds;
  j["log"] = d.log;
  return j.dump(2) + "\n";
}

std::string diagnosis_report_md(const Recording& rec, const Diagnosis& d) {
  std::ostringstream os;
  os << "# Diagnosis of \"" << rec.conditions.name << "\"\n\n";
  os << "## Where the simulation disagrees\n\n";
  if (d.located_base.force.regions.empty() && d.located_base.profile.regions.empty())
    os << "Nowhere significant: the base model's draft and profiles agree with the recording within its noise "
       << "(draft sd " << fmt(d.sigma_force) << " N, profile sd " << fmt(1e3 * d.sigma_profile) << " mm"
       << (d.ensemble > 1 ? ", the scatter of one soil bin about the mean of the base model's " + std::to_string(d.ensemble) +
                                 " bins plus measurement noise"
           : d.noise_from_replicate ? std::string(", the scatter between two soil bins of the base model plus measurement noise")
                                    : std::string())
       << ").\n";
  for (const Region& r : d.located_base.force.regions)
    os << "- The draft force is " << fmt(std::abs(r.relative_percent()), 3) << " % " << (r.mean_residual > 0 ? "higher" : "lower")
       << " in the recording than in the model between x = " << fmt(r.from) << " and " << fmt(r.to) << " m ("
       << fmt(r.mean_residual, 4) << " N, z = " << fmt(r.z) << ", adjusted p = " << fmt(r.p_adjusted, 2) << ")"
       << layer_sentence(d.located_base.layer_draft_sim) << ".\n";
  for (const Region& r : d.located_base.profile.regions)
    os << "- The surface is " << fmt(std::abs(r.mean_residual_mm())) << " mm " << (r.mean_residual > 0 ? "higher" : "lower")
       << " in the recording between y = " << fmt(r.from) << " and " << fmt(r.to) << " m (surface between z = "
       << fmt(1e3 * r.z_min) << " and " << fmt(1e3 * r.z_max) << " mm; z = " << fmt(r.z) << ").\n";
  os << "\n**Verdict:** " << diagnosis_verdict(d) << "\n";
  os << "\n## What explains it\n\n";
  if (d.accepted.empty()) os << "No candidate effect improves the fit significantly on both halves of the data.\n";
  for (const AcceptedEffect& a : d.accepted) {
    os << "- **" << a.describe << "** (`" << a.setting.name << "`): " << a.magnitude << " = " << fmt(a.value, 4);
    if (std::isfinite(a.sd)) os << " ± " << fmt(a.sd, 2);
    if (a.unit != "-" && !a.unit.empty()) os << " " << a.unit;
    for (const auto& [k, v] : a.setting.params)
      if (k != a.magnitude) os << ", " << k << " = " << fmt(v, 4);
    os << ". Chi-square " << fmt(a.chi2_before, 5) << " → " << fmt(a.chi2_after, 5) << " (F test p = " << fmt(a.p_fit, 2)
       << " on the fit half); held-out systematic residual: chi-square of the block means " << fmt(a.heldout_fall.chi2_base, 4)
       << " → " << fmt(a.heldout_fall.chi2_model, 4) << " on " << a.heldout_fall.blocks << " blocks (z = " << fmt(a.heldout_fall.z, 3)
       << ", p = " << fmt(a.p_heldout, 2) << ").\n";
  }
  if (d.ensemble > 1)
    os << "\nEvery model here is the mean of " << d.ensemble << " runs on " << d.ensemble
       << " bins of different seeds (the recording is one realization, so its own scatter, about "
       << fmt(d.sigma_force / std::sqrt(1 + 1.0 / d.ensemble)) << " N a sample, stays in every residual).\n";
  os << "\nDraft residual RMS " << fmt(d.fit_before.rms_fx, 4) << " N → " << fmt(d.fit_after.rms_fx, 4)
     << " N; profile residual RMS " << fmt(1e3 * d.fit_before.rms_profile) << " mm → " << fmt(1e3 * d.fit_after.rms_profile)
     << " mm (raw: reported, never the criterion; it cannot fall below one realization's own scatter).\n";
  os << "\nSystematic residual (block means of the residual over blocks of " << d.block_force << " draft samples and "
     << d.block_profile << " points of the station-averaged profile, several correlation lengths of the noise, net of "
     << "their expected noise): draft " << fmt(d.fit_before.sys_fx.rms, 4) << " N → " << fmt(d.fit_after.sys_fx.rms, 4)
     << " N over all the data, " << fmt(d.fit_before.sys_fx_held.rms, 4) << " N → " << fmt(d.fit_after.sys_fx_held.rms, 4)
     << " N on the held-out half; profile " << fmt(1e3 * d.fit_before.sys_profile.rms) << " mm → "
     << fmt(1e3 * d.fit_after.sys_profile.rms) << " mm, held-out " << fmt(1e3 * d.fit_before.sys_profile_held.rms) << " mm → "
     << fmt(1e3 * d.fit_after.sys_profile_held.rms) << " mm. Held-out block means against their noise: chi-square "
     << fmt(d.fit_before.sys_held.chi2, 4) << " → " << fmt(d.fit_after.sys_held.chi2, 4) << " on " << d.fit_after.sys_held.blocks
     << " blocks (noise alone: p = " << fmt(d.fit_before.sys_held.p_noise, 2) << " → " << fmt(d.fit_after.sys_held.p_noise, 2)
     << ").\n";
  if (!d.unexplained.force.regions.empty() || !d.unexplained.profile.regions.empty()) {
    os << "\n## Located but unexplained\n\n"
       << "These mismatches remain against the final model, and no candidate explains them (none is fitted to them: "
       << "a candidate that only moves the model toward the recording is not an explanation):\n\n";
    for (const Region& r : d.unexplained.force.regions)
      os << "- The draft force is " << fmt(std::abs(r.relative_percent()), 3) << " % " << (r.mean_residual > 0 ? "higher" : "lower")
         << " in the recording between x = " << fmt(r.from) << " and " << fmt(r.to) << " m (" << fmt(r.mean_residual, 4)
         << " N, z = " << fmt(r.z) << ").\n";
    for (const Region& r : d.unexplained.profile.regions)
      os << "- The surface is " << fmt(std::abs(r.mean_residual_mm())) << " mm " << (r.mean_residual > 0 ? "higher" : "lower")
         << " in the recording between y = " << fmt(r.from) << " and " << fmt(r.to) << " m (surface between z = "
         << fmt(1e3 * r.z_min) << " and " << fmt(1e3 * r.z_max) << " mm; z = " << fmt(r.z) << ").\n";
    os << "\nEvery candidate tried, and why it does not explain them: see the next section.\n";
  }
  os << "\n## Candidates not accepted\n\n";
  if (d.rejected.empty()) os << "None.\n";
  for (const RejectedEffect& r : d.rejected) os << "- `" << r.effect << "`: " << r.why << ".\n";
  os << "\n## Cost\n\n" << d.simulations << " simulations";
  if (d.ensemble > 1)
    os << ", each the mean of " << d.ensemble << " runs on the same " << d.ensemble << " bins of different seeds ("
       << d.simulations * d.ensemble << " DEM runs)";
  os << " in " << fmt(d.seconds, 4) << " s.\n\n## Decisions\n\n";
  for (const std::string& l : d.log) os << "- " << l << "\n";
  return os.str();
}


}  // namespace diagnosis
