// The paper's first two stages of a calibration (Hao et al., Sections 3.1): a Plackett-Burman
// screen of the candidate parameters, the effects tested against the dummy columns, and the path
// of steepest ascent from its first-order model toward the targets. Part of `calibrate`
// (calibration/pipeline/calibrate.hpp); the response surface that follows uses the plan's [[calibration.factors]],
// which the report checks against the screen's significant factors and the ascent's best point.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "calibration/pipeline/calibrate.hpp"
#include "runs/run_output.hpp"
#include "calibration/designs.hpp"
#include "calibration/screening.hpp"

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {
std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
double natural(const CalibrationFactor& f, double coded) { return f.centre() + coded * f.half_range(); }

}  // namespace

ordered_json run_screen_and_ascent(const CalibrationPlan& plan, const fs::path& out_dir, const Evaluator& evaluate, std::ostream& md) {
  ordered_json out = {{"screen", nullptr}, {"ascent", nullptr}};
  if (!plan.screen) return out;
  auto job_for = [&](const std::string& label, const std::vector<std::pair<std::string, double>>& kv, long long seed) {
    PointJob j = make_point_job(plan, label, kv, "", seed);
    j.may_fail = true;
    return j;
  };
  // 1. the screen: Plackett-Burman rows, the first k columns the candidates, the rest dummies
  const Eigen::MatrixXd pb = calibration::plackett_burman(plan.screen_runs);
  const int N = static_cast<int>(pb.rows()), C = static_cast<int>(pb.cols()), k = static_cast<int>(plan.screen_factors.size());
  const int R = plan.screen_replicates;
  std::vector<PointJob> jobs;
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < N; ++i) {
      std::vector<std::pair<std::string, double>> kv;
      for (int j = 0; j < k; ++j) kv.emplace_back(plan.screen_factors[static_cast<std::size_t>(j)].key, natural(plan.screen_factors[static_cast<std::size_t>(j)], pb(i, j)));
      jobs.push_back(job_for("screen " + std::to_string(i + 1) + (R > 1 ? "." + std::to_string(r + 1) : ""), kv,
                             plan.base_seed + 6000 + i + 10000LL * r));
    }
  const std::vector<PointResult> res = evaluate(jobs);
  std::vector<std::string> names;
  for (const auto& f : plan.screen_factors) names.push_back(f.name);
  std::vector<std::string> dummies;
  for (int j = k; j < C; ++j) dummies.push_back("D" + std::to_string(j - k + 1)), names.push_back(dummies.back());
  Eigen::VectorXd y(N);
  std::ostringstream csv;
  csv << "run";
  for (const auto& n : names) csv << "," << n;
  csv << ",mean_" << plan.response << ",runs\n";
  ordered_json not_finished = ordered_json::array();
  for (int i = 0; i < N; ++i) {
    std::vector<PointResult> rs;
    for (int r = 0; r < R; ++r) rs.push_back(res[static_cast<std::size_t>(r * N + i)]);
    const Verification vf = verification_of(rs, "screen row " + std::to_string(i + 1));
    for (const auto& nf : vf.not_finished) not_finished.push_back(nf);
    const std::vector<double>& runs = vf.runs;
    y[i] = vf.mean;
    csv << i + 1;
    for (int j = 0; j < C; ++j) csv << "," << g(pb(i, j));
    csv << "," << g(y[i]) << "," << runs.size() << "\n";
  }
  write_file_atomic(out_dir / "screen.csv", csv.str());
  const calibration::ScreeningResult sc = calibration::screen_two_level(pb, y, names, dummies, plan.screen_alpha);
  ordered_json sf = ordered_json::array(), sd = ordered_json::array(), significant = ordered_json::array();
  std::set<std::string> sig_keys;
  for (int j = 0; j < k; ++j) {
    const auto& e = sc.factors[static_cast<std::size_t>(j)];
    const auto& f = plan.screen_factors[static_cast<std::size_t>(j)];
    sf.push_back({{"name", f.name}, {"key", f.key}, {"low", f.low}, {"high", f.high}, {"effect", e.effect}, {"t", e.t}, {"p", e.p},
                  {"significant", e.significant}});
    if (e.significant) significant.push_back(f.name), sig_keys.insert(f.key);
  }
  for (const auto& e : sc.dummies) sd.push_back({{"name", e.name}, {"effect", e.effect}});
  std::set<std::string> rsm_keys;
  for (const auto& f : plan.factors) rsm_keys.insert(f.key);
  std::vector<std::string> sig_not_rsm, rsm_not_sig;
  for (const auto& key : sig_keys)
    if (!rsm_keys.count(key)) sig_not_rsm.push_back(key);
  for (const auto& f : plan.factors) {
    bool screened = false;
    for (const auto& c : plan.screen_factors) screened = screened || c.key == f.key;
    if (screened && !sig_keys.count(f.key)) rsm_not_sig.push_back(f.key);
  }
  out["screen"] = {{"design", "Plackett-Burman " + std::to_string(N) + " runs, " + std::to_string(C) + " columns"},
                   {"replicates", R},
                   {"dem_runs", N * R},
                   {"alpha", plan.screen_alpha},
                   {"mean", sc.mean},
                   {"effect_std_error", sc.effect_std_error},
                   {"df", sc.df},
                   {"factors", sf},
                   {"dummies", sd},
                   {"significant", significant},
                   {"significant_not_in_response_surface", sig_not_rsm},
                   {"response_surface_not_significant", rsm_not_sig},
                   {"runs_not_finished", not_finished}};
  md << "\n## Screen: Plackett–Burman (" << N << " runs × " << R << ")\n\n"
     << "The candidates at two levels in the first " << k << " columns, the other " << C - k << " columns dummies: the error of an "
     << "effect is the RMS of the dummies' effects (" << g(sc.effect_std_error) << ", df " << sc.df << "); every row is the mean of "
     << R << " DEM run(s) (seeds " << plan.base_seed << " + 6000 + row + 10000 r). Rows in `screen.csv`.\n\n"
     << "| factor | key | low | high | effect | t | p | significant (p < " << g(plan.screen_alpha) << ") |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : sf)
    md << "| " << e["name"].get<std::string>() << " | `" << e["key"].get<std::string>() << "` | " << g(e["low"]) << " | " << g(e["high"])
       << " | " << g(e["effect"]) << " | " << g(e["t"]) << " | " << g(e["p"]) << " | " << (e["significant"].get<bool>() ? "**yes**" : "no")
       << " |\n";
  for (const auto& nf : not_finished)
    md << "\nNot finished, left out of its row's mean: `" << nf["run_dir"].get<std::string>() << "`: " << nf["error"].get<std::string>() << "\n";
  md << "\nThe response surface's factors ";
  if (sig_not_rsm.empty() && rsm_not_sig.empty()) md << "are the screen's significant ones.\n";
  else {
    if (!sig_not_rsm.empty()) {
      md << "leave out significant candidate(s):";
      for (const auto& s : sig_not_rsm) md << " `" << s << "`";
      md << (rsm_not_sig.empty() ? ".\n" : "; and ");
    }
    if (!rsm_not_sig.empty()) {
      md << "include candidate(s) the screen did not find significant:";
      for (const auto& s : rsm_not_sig) md << " `" << s << "`";
      md << ".\n";
    }
  }

  // 2. the ascent: from the centre along the first-order model of the significant factors
  if (!plan.ascent) return out;
  double tmean = 0;
  for (const auto& t : plan.targets) tmean += t.value / static_cast<double>(plan.targets.size());
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(k);
  int lead = -1;
  const bool named = !plan.ascent_factors.empty();
  for (int j = 0; j < k; ++j) {
    const std::string& name = plan.screen_factors[static_cast<std::size_t>(j)].name;
    const bool on = named ? std::find(plan.ascent_factors.begin(), plan.ascent_factors.end(), name) != plan.ascent_factors.end()
                          : sc.factors[static_cast<std::size_t>(j)].significant;
    if (on && sc.factors[static_cast<std::size_t>(j)].coefficient != 0) {
      grad[j] = sc.factors[static_cast<std::size_t>(j)].coefficient;
      if (lead < 0 || std::abs(grad[j]) > std::abs(grad[lead])) lead = j;
    }
  }
  if (lead < 0) {
    out["ascent"] = {{"skipped", "no candidate is significant: the screen gives no direction"}};
    md << "\n## Path of steepest ascent\n\nSkipped: no candidate is significant, so the screen gives no direction.\n";
    return out;
  }
  const bool up = tmean > sc.mean;
  const Eigen::MatrixXd path =
      calibration::steepest_ascent_path(grad, Eigen::VectorXd::Zero(k), lead, plan.ascent_lead_step, plan.ascent_steps - 1, up);
  const int S = static_cast<int>(path.rows()), RA = plan.ascent_replicates;
  std::vector<PointJob> aj;
  std::vector<std::vector<std::pair<std::string, double>>> settings(static_cast<std::size_t>(S));
  std::vector<std::string> clipped;
  for (int s = 0; s < S; ++s)
    for (int j = 0; j < k; ++j) {
      const auto& f = plan.screen_factors[static_cast<std::size_t>(j)];
      double v = natural(f, path(s, j));
      // a path may leave a key's admissible range (friction < 0): it stops at the bound
      const double lo_bound = f.low < 0 ? f.low : 0.0;
      if (v < lo_bound) {
        v = lo_bound;
        clipped.push_back("step " + std::to_string(s) + " " + f.key);
      }
      settings[static_cast<std::size_t>(s)].emplace_back(f.key, v);
    }
  for (int r = 0; r < RA; ++r)
    for (int s = 0; s < S; ++s)
      aj.push_back(job_for("ascent " + std::to_string(s) + (RA > 1 ? "." + std::to_string(r + 1) : ""), settings[static_cast<std::size_t>(s)],
                           plan.base_seed + 7000 + s + 10000LL * r));
  const std::vector<PointResult> ar = evaluate(aj);
  ordered_json steps = ordered_json::array(), anf = ordered_json::array();
  std::ostringstream acsv;
  acsv << "step";
  for (const auto& f : plan.screen_factors) acsv << "," << f.key;
  acsv << ",mean_" << plan.response;
  for (const auto& t : plan.targets) acsv << ",error_" << t.layer;
  acsv << "\n";
  std::vector<int> best_for(plan.targets.size(), 0);
  std::vector<double> best_err(plan.targets.size(), 1e300);
  int best = 0;
  double best_mean_abs = 1e300;
  for (int s = 0; s < S; ++s) {
    std::vector<PointResult> rs;
    for (int r = 0; r < RA; ++r) rs.push_back(ar[static_cast<std::size_t>(r * S + s)]);
    const Verification vf = verification_of(rs, "ascent step " + std::to_string(s));
    for (const auto& nf : vf.not_finished) anf.push_back(nf);
    const std::vector<double>& runs = vf.runs;
    const double m = vf.mean;
    ordered_json set, errs;
    for (const auto& [key, v] : settings[static_cast<std::size_t>(s)]) set[key] = v;
    double mean_abs = 0;
    acsv << s;
    for (const auto& [key, v] : settings[static_cast<std::size_t>(s)]) acsv << "," << g(v);
    acsv << "," << g(m);
    for (std::size_t t = 0; t < plan.targets.size(); ++t) {
      const double e = (m - plan.targets[t].value) / plan.targets[t].value;
      errs[plan.targets[t].layer] = e;
      acsv << "," << g(e);
      mean_abs += std::abs(e) / static_cast<double>(plan.targets.size());
      if (std::abs(e) < best_err[t]) best_err[t] = std::abs(e), best_for[t] = s;
    }
    acsv << "\n";
    if (mean_abs < best_mean_abs) best_mean_abs = mean_abs, best = s;
    steps.push_back({{"step", s}, {"coded", std::vector<double>(path.row(s).data(), path.row(s).data() + k)}, {"settings", set},
                     {"mean", m}, {"runs", runs}, {"errors", errs}});
  }
  (void)path;
  write_file_atomic(out_dir / "ascent.csv", acsv.str());
  // where the best step lies in the response surface's box
  ordered_json in_box = ordered_json::object();
  bool inside = true, comparable = true;
  for (const auto& f : plan.factors) {
    const auto& st = steps[static_cast<std::size_t>(best)]["settings"];
    if (!st.contains(f.key)) {
      comparable = false;
      continue;
    }
    const double c = (st[f.key].get<double>() - f.centre()) / f.half_range();
    in_box[f.name] = c;
    inside = inside && std::abs(c) <= 1 + 1e-9;
  }
  ordered_json bf = ordered_json::object();
  for (std::size_t t = 0; t < plan.targets.size(); ++t) bf[plan.targets[t].layer] = best_for[t];
  std::vector<std::string> on_path;
  for (int j = 0; j < k; ++j)
    if (grad[j] != 0) on_path.push_back(plan.screen_factors[static_cast<std::size_t>(j)].name);
  out["ascent"] = {{"lead", plan.screen_factors[static_cast<std::size_t>(lead)].name},
                   {"factors", on_path},
                   {"factors_from", named ? "the plan" : "the screen's significant ones"},
                   {"direction", up ? "ascent" : "descent"},
                   {"toward", tmean},
                   {"lead_step", plan.ascent_lead_step},
                   {"replicates", RA},
                   {"dem_runs", S * RA},
                   {"steps", steps},
                   {"clipped", clipped},
                   {"best_step_per_target", bf},
                   {"best_step", best},
                   {"best_step_in_response_surface_box", {{"coded", in_box}, {"inside", inside && comparable}, {"all_factors_on_the_path", comparable}}},
                   {"runs_not_finished", anf}};
  md << "\n## Path of steepest " << (up ? "ascent" : "descent") << "\n\n"
     << "From the screen's centre along its first-order model of " << (named ? "the factors the plan names" : "the significant factors")
     << " (coefficients = effect / 2), "
     << (up ? "up" : "down") << " toward the targets' mean " << g(tmean) << " (the screen's mean is " << g(sc.mean) << "); the lead factor "
     << plan.screen_factors[static_cast<std::size_t>(lead)].name << " moves " << g(plan.ascent_lead_step) << " coded units a step. Each step is the mean of "
     << RA << " DEM run(s) (seeds " << plan.base_seed << " + 7000 + step + 10000 r); `ascent.csv`.\n\n| step |";
  for (const auto& f : plan.screen_factors) md << " " << f.key << " |";
  md << " " << plan.response << " |";
  for (const auto& t : plan.targets) md << " error vs " << t.layer << " |";
  md << "\n|---|";
  for (std::size_t q = 0; q < plan.screen_factors.size() + 1 + plan.targets.size(); ++q) md << "---|";
  md << "\n";
  for (const auto& st : steps) {
    md << "| " << st["step"].get<int>() << " |";
    for (const auto& f : plan.screen_factors) md << " " << g(st["settings"][f.key]) << " |";
    md << " " << g(st["mean"]) << " |";
    for (const auto& t : plan.targets) md << " " << g(100 * st["errors"][t.layer].get<double>()) << " % |";
    md << "\n";
  }
  if (!clipped.empty()) md << "\nHeld at the key's bound (0): " << clipped.size() << " setting(s) on the path.\n";
  for (const auto& nf : anf)
    md << "\nNot finished, left out of its step's mean: `" << nf["run_dir"].get<std::string>() << "`: " << nf["error"].get<std::string>() << "\n";
  {
    // curvature: the centre (step 0) against the mean of the screen's corner rows
    const double c0 = steps[0]["mean"].get<double>(), d = c0 - sc.mean;
    out["ascent"]["centre_minus_screen_mean"] = d;
    if (std::abs(d) > 2 * sc.effect_std_error)
      md << "\nThe screen's centre (step 0) reads " << g(c0) << " against its rows' mean " << g(sc.mean) << ": " << g(d)
         << ", more than twice an effect's standard error (" << g(sc.effect_std_error)
         << "), so the response is curved here and a first-order path does not describe it.\n";
  }
  md << "\nBest step by mean |error| over the targets: " << best << ". ";
  if (!comparable) md << "Not every response-surface factor is on the path, so its box is not compared with that step.\n";
  else {
    md << "In the response surface's coded units that step lies at";
    for (const auto& [name, c] : in_box.items()) md << " " << name << " = " << g(c.get<double>());
    md << ": " << (inside ? "inside the box." : "**outside** the box (the box was not centred on the path).") << "\n";
  }
  return out;
}

}  // namespace trench::calibration_pipeline
