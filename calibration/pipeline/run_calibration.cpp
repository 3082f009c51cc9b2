// run_calibration (calibration/pipeline/calibrate.hpp): the stages in order, one function each
// (calibration/pipeline/stages.hpp); the report's text is calibration_report.cpp.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/direct_search.hpp"
#include "calibration/doe_report.hpp"
#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/stages.hpp"
#include "calibration/pipeline/support.hpp"
#include "runs/run_output.hpp"

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace detail;

namespace stages {

Context::Context(const CalibrationPlan& p, const Evaluator& e)
    : plan(p), evaluate(e), D(plan_design(p)), n(static_cast<int>(D.rows())), k(static_cast<int>(p.factors.size())),
      R(p.replicates), RV(p.verify_replicates), T(p.targets.size()) {}

PointJob Context::job_for(const std::string& label, const std::vector<double>& v, const std::string& layer, long long seed) const {
  std::vector<std::pair<std::string, double>> kv;
  for (std::size_t q = 0; q < plan.factors.size(); ++q) kv.emplace_back(plan.factors[q].key, v.at(q));
  return make_point_job(plan, label, kv, layer, seed);
}

Design run_design(const Context& c, const fs::path& out_dir) {
  const CalibrationPlan& plan = c.plan;
  const int n = c.n, k = c.k, R = c.R;
  const Eigen::MatrixXd& D = c.D;
  std::vector<PointJob> jobs;
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i)
      jobs.push_back(c.job_for("design " + std::to_string(i + 1) + (R > 1 ? "." + std::to_string(r + 1) : ""),
                               natural_of(plan, D.row(i).transpose()), "", plan.base_seed + i + 10000LL * r));
  Design d;
  d.res = c.evaluate(jobs);
  const std::size_t M = plan.responses();
  d.X.resize(n * R, k);
  d.Y.resize(n * R, static_cast<Eigen::Index>(M));
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i) {
      d.X.row(r * n + i) = D.row(i);
      for (std::size_t m = 0; m < M; ++m)
        d.Y(r * n + i, static_cast<Eigen::Index>(m)) = response_of(d.res[static_cast<std::size_t>(r * n + i)], m);
    }
  d.y = d.Y.col(0);

  std::ostringstream csv;
  csv << "run,replicate";
  for (const auto& f : plan.factors) csv << "," << f.name << "_coded";
  for (const auto& f : plan.factors) csv << "," << f.key;
  if (plan.envelope())
    for (const auto& at : plan.envelope_keys) csv << "," << plan.response << "_at_" << at;
  else
    csv << "," << plan.response;
  csv << ",cached,wall_s,run_dir\n";
  for (int r = 0; r < R; ++r)
    for (int i = 0; i < n; ++i) {
      csv << i + 1 << "," << r + 1;
      for (int j = 0; j < k; ++j) csv << "," << fmt10(D(i, j));
      for (double v : natural_of(plan, D.row(i).transpose())) csv << "," << fmt10(v);
      const auto& rr = d.res[static_cast<std::size_t>(r * n + i)];
      for (std::size_t m = 0; m < M; ++m) csv << "," << fmt10(d.Y(r * n + i, static_cast<Eigen::Index>(m)));
      csv << "," << (rr.cached ? 1 : 0) << "," << fmt10(rr.wall_seconds) << "," << rr.run_dir << "\n";
    }
  write_file_atomic(out_dir / "design.csv", csv.str());
  return d;
}

// (replicate r of target t: seed base + 1000 + t + 10000 r)
Solutions verify_solutions(const Context& c, const calibration::FitResult& fit) {
  const CalibrationPlan& plan = c.plan;
  const std::size_t T = c.T;
  const int RV = c.RV;
  Solutions s;
  std::vector<PointJob> vjobs;
  for (const auto& tg : plan.targets) s.inv.push_back(calibration::inverse_solve(fit.model, tg.value));
  for (int r = 0; r < RV; ++r)
    for (std::size_t t = 0; t < T; ++t) {
      vjobs.push_back(c.job_for("verify " + plan.targets[t].layer + (RV > 1 ? "." + std::to_string(r + 1) : ""),
                                natural_of(plan, s.inv[t].closest.x), plan.targets[t].layer,
                                plan.base_seed + 1000 + static_cast<long long>(t) + 10000LL * r));
      vjobs.back().may_fail = true;
    }
  const std::vector<PointResult> vres = c.evaluate(vjobs);
  s.verify_runs = vjobs.size();

  for (std::size_t t = 0; t < plan.targets.size(); ++t) {
    const auto& tg = plan.targets[t];
    const auto& ir = s.inv[t];
    const std::vector<double> v = natural_of(plan, ir.closest.x);
    std::vector<PointResult> tr;
    for (int r = 0; r < RV; ++r) tr.push_back(vres[static_cast<std::size_t>(r) * T + t]);
    const Verification vf = verification_of(tr, "verification of " + tg.layer);
    const double err = (vf.mean - tg.value) / tg.value;
    ordered_json j;
    j["layer"] = tg.layer;
    j["target"] = tg.value;
    j["reachable_in_box"] = ir.reachable();
    j["solutions_found"] = ir.solutions.size();
    j["coded"] = std::vector<double>(ir.closest.x.data(), ir.closest.x.data() + ir.closest.x.size());
    j["settings"] = settings_json(plan, v);
    j["predicted"] = ir.closest.predicted;
    j["verified"] = vf.mean;
    j["verification_error"] = err;
    j["verified_runs"] = vf.runs;
    j["verified_sd"] = vf.runs.size() > 1 ? ordered_json(vf.sd) : ordered_json(nullptr);
    j["runs_not_finished"] = vf.not_finished;
    j["verification_runs"] = vf.run_dirs;
    s.sol.push_back(j);
  }
  return s;
}

Steps first_steps(const Context& c, const Solutions& s) {
  Steps st;
  st.path.resize(c.T);
  st.x.resize(c.T);
  for (std::size_t t = 0; t < c.T; ++t) {
    const auto& sol = s.sol[t];
    const std::size_t nr = sol["verified_runs"].size();
    const double se = sol["verified_sd"].is_number() && nr > 1 ? sol["verified_sd"].get<double>() / std::sqrt(static_cast<double>(nr)) : 0.0;
    st.path[t].push_back({c.plan.targets[t].value, sol["verified"].get<double>(), se});
    st.x[t].push_back(s.inv[t].closest.x);
  }
  return st;
}

// The fit's miss at a solution, measured by the DEM, is taken as a local bias; step s re-solves the
// fit for target + (sum of the misses so far), nearest the previous solution, and verifies there
// (replicate r of target t: seed base + 4000 + 10 s + t + 10000 r). The last step is the
// calibration; every step is kept in the report.
long long refine(const Context& c, const calibration::FitResult& fit, Solutions& s, Steps& steps) {
  const CalibrationPlan& plan = c.plan;
  if (plan.refine_steps <= 0) return 0;
  const std::size_t T = c.T;
  const int RV = c.RV;
  ordered_json& sol = s.sol;
  long long refine_runs = 0;
  std::vector<Eigen::VectorXd> x(T);
  for (std::size_t t = 0; t < T; ++t) {
    x[t] = s.inv[t].closest.x;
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
      const calibration::RefineStep rs = calibration::next_model_target(steps.path[t], plan.targets[t].value);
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
        rj.push_back(c.job_for(label, natural_of(plan, x[t]), plan.targets[t].layer,
                               plan.base_seed + 4000 + 10LL * step + static_cast<long long>(t) + 10000LL * r));
        rj.back().may_fail = true;
      }
    const std::vector<PointResult> rr = c.evaluate(rj);
    refine_runs += static_cast<long long>(rj.size());
    for (std::size_t t = 0; t < T; ++t) {
      std::vector<PointResult> tr;
      for (int r = 0; r < RV; ++r) tr.push_back(rr[static_cast<std::size_t>(r) * T + t]);
      const Verification vf = verification_of(tr, "refinement " + std::to_string(step) + " of " + plan.targets[t].layer);
      const ordered_json nat = settings_json(plan, natural_of(plan, x[t]));
      const double err = (vf.mean - plan.targets[t].value) / plan.targets[t].value;
      steps.path[t].push_back({model_target[t], vf.mean, vf.runs.size() > 1 ? vf.sd / std::sqrt(static_cast<double>(vf.runs.size())) : 0.0});
      steps.x[t].push_back(x[t]);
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
  return refine_runs;
}

// The pooled solution of every step so far (the first solution and the refinement steps, none
// selected: calibration::pooled_model_targets), re-solved nearest the step whose model target is
// closest, and run with `confirm_replicates` fresh packings (replicate r of target t: seed base +
// 5000 + t + 10000 r); that mean is the calibration's verification.
long long confirm(const Context& c, const calibration::FitResult& fit, Solutions& s, const Steps& steps) {
  const CalibrationPlan& plan = c.plan;
  if (plan.confirm_replicates <= 0) return 0;
  const std::size_t T = c.T;
  const auto& path = steps.path;
  std::vector<double> targets(T);
  for (std::size_t t = 0; t < T; ++t) targets[t] = plan.targets[t].value;
  const std::vector<calibration::RefineStep> pooled = calibration::pooled_model_targets(path, targets);
  std::vector<Eigen::VectorXd> chosen(T);
  for (std::size_t t = 0; t < T; ++t) {
    std::size_t near = 0;
    for (std::size_t q = 1; q < path[t].size(); ++q)
      if (std::abs(path[t][q].model_target - pooled[t].model_target) < std::abs(path[t][near].model_target - pooled[t].model_target)) near = q;
    calibration::InverseOptions io;
    io.anchor = steps.x[t][near];
    chosen[t] = calibration::inverse_solve(fit.model, pooled[t].model_target, io).closest.x;
  }
  const int RC = plan.confirm_replicates;
  std::vector<PointJob> cj;
  for (int r = 0; r < RC; ++r)
    for (std::size_t t = 0; t < T; ++t) {
      cj.push_back(c.job_for("confirm " + plan.targets[t].layer + (RC > 1 ? "." + std::to_string(r + 1) : ""), natural_of(plan, chosen[t]),
                             plan.targets[t].layer, plan.base_seed + 5000 + static_cast<long long>(t) + 10000LL * r));
      cj.back().may_fail = true;
    }
  const std::vector<PointResult> cr = c.evaluate(cj);
  for (std::size_t t = 0; t < T; ++t) {
    std::vector<PointResult> tr;
    for (int r = 0; r < RC; ++r) tr.push_back(cr[static_cast<std::size_t>(r) * T + t]);
    const Verification vf = verification_of(tr, "confirmation of " + plan.targets[t].layer);
    const double err = (vf.mean - plan.targets[t].value) / plan.targets[t].value;
    const ordered_json cf = {{"model_target", pooled[t].model_target},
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
    s.sol[t]["confirmation"] = cf;
    for (const char* key : {"coded", "settings", "predicted", "verified", "verified_sd", "verification_error", "verified_runs", "runs_not_finished"})
      s.sol[t][key] = cf[key];
  }
  return static_cast<long long>(cj.size());
}

std::string parameters_toml(const Context& c, const Solutions& s, long long refine_runs, long long confirm_runs, double& worst) {
  const CalibrationPlan& plan = c.plan;
  std::ostringstream params;
  params << "# Per-layer parameters calibrated by `trench-simulation calibrate --plan " << plan.path << "`\n"
         << "# (" << plan.test << ", " << plan.design << ", " << c.n * c.R << " DEM runs + " << s.verify_runs << " verification runs"
         << (refine_runs > 0 ? " + " + std::to_string(refine_runs) + " refinement runs" : std::string())
         << (confirm_runs > 0 ? " + " + std::to_string(confirm_runs) + " confirmation runs" : std::string())
         << "). Values of the calibrated [lab.soil] keys; the others are the base case's.\n";
  worst = 0;
  for (std::size_t t = 0; t < c.T; ++t) {
    const auto& sol = s.sol[t];
    const double err = sol["verification_error"].get<double>();
    worst = std::max(worst, std::abs(err));
    params << "\n[layers." << plan.targets[t].layer << "]   # target " << plan.response << " = " << fmt10(plan.targets[t].value) << ", DEM "
           << fmt10(sol["verified"].get<double>()) << " (" << fmt10(100 * err) << " %)\n";
    for (const auto& [key, val] : sol["settings"].items()) params << key << " = " << fmt10(val.get<double>()) << "\n";
  }
  return params.str();
}

// Evaluation e (0-based) of target t runs replicate r with the seed base + 2000 + 100 t + e +
// 10000 r; its best point is verified with the seeds base + 3000 + t + 10000 r.
Direct run_direct(const Context& c, const fs::path& out_dir) {
  const CalibrationPlan& plan = c.plan;
  Direct out;
  if (!plan.direct) return out;
  const int RV = c.RV;
  std::ostringstream dcsv;
  dcsv << "layer,evaluation";
  for (const auto& f : plan.factors) dcsv << "," << f.key;
  dcsv << ",mean_" << plan.response << ",relative_error\n";
  ordered_json dsol = ordered_json::array();
  const int Rd = plan.direct_replicates;
  for (std::size_t t = 0; t < c.T; ++t) {
    const auto& tg = plan.targets[t];
    int e = 0;
    std::vector<double> means;
    auto objective = [&](const Eigen::VectorXd& x) {
      const double m = direct_evaluation(c, t, e, x).front();
      means.push_back(m);
      const double rel = (m - tg.value) / tg.value;
      dcsv << tg.layer << "," << e + 1;
      for (double v : natural_of(plan, x)) dcsv << "," << fmt10(v);
      dcsv << "," << fmt10(m) << "," << fmt10(rel) << "\n";
      ++e;
      out.runs += Rd;
      return rel * rel;
    };
    const DirectSearch ds = direct_search(c, t, objective);
    const calibration::DirectResult& dres = ds.result;
    const Eigen::VectorXd& xb = ds.best;
    const std::vector<PointResult>& vr = ds.verification;
    out.runs += RV;
    const Verification vf = verification_of(vr, "direct verification of " + tg.layer);
    const std::vector<double>& runs = vf.runs;
    const double verified = vf.mean;
    const double err = (verified - tg.value) / tg.value;
    out.worst = std::max(out.worst, std::abs(err));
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
  out.json = {{"optimiser", "NLopt LN_BOBYQA (Powell 2009), coded box [-1, 1]^k, start at the centre, initial radius 0.5"},
              {"objective", "((mean of replicates - target) / target)^2"},
              {"max_evaluations", plan.direct_max_evaluations},
              {"replicates", Rd},
              {"tolerance", plan.direct_tolerance},
              {"solutions", dsol},
              {"dem_runs", out.runs},
              {"worst_verification_error", out.worst}};
  return out;
}

std::vector<double> direct_evaluation(const Context& c, std::size_t t, int e, const Eigen::VectorXd& x) {
  const CalibrationPlan& plan = c.plan;
  const auto& tg = plan.targets[t];
  const int Rd = plan.direct_replicates;
  std::vector<PointJob> js;
  for (int r = 0; r < Rd; ++r)
    js.push_back(c.job_for("direct " + tg.layer + " eval " + std::to_string(e + 1) + (Rd > 1 ? "." + std::to_string(r + 1) : ""),
                           natural_of(plan, x), tg.layer, plan.base_seed + 2000 + 100 * static_cast<long long>(t) + e + 10000LL * r));
  std::vector<double> mean(plan.responses(), 0.0);
  for (const auto& q : c.evaluate(js))
    for (std::size_t m = 0; m < mean.size(); ++m) mean[m] += response_of(q, m) / Rd;
  return mean;
}

DirectSearch direct_search(const Context& c, std::size_t t, const std::function<double(const Eigen::VectorXd&)>& objective) {
  const CalibrationPlan& plan = c.plan;
  const auto& tg = plan.targets[t];
  calibration::DirectOptions o;
  o.lower = Eigen::VectorXd::Constant(c.k, -1);
  o.upper = Eigen::VectorXd::Constant(c.k, 1);
  o.max_evaluations = plan.direct_max_evaluations;
  o.stop_value = plan.direct_tolerance * plan.direct_tolerance;
  o.initial_step = 0.5;
  DirectSearch ds;
  ds.result = calibration::bobyqa_minimise(objective, Eigen::VectorXd::Zero(c.k), o);
  ds.best = ds.result.best_evaluation().x;
  std::vector<PointJob> vj;
  for (int r = 0; r < c.RV; ++r) {
    vj.push_back(c.job_for("direct verify " + tg.layer + (c.RV > 1 ? "." + std::to_string(r + 1) : ""), natural_of(plan, ds.best), tg.layer,
                           plan.base_seed + 3000 + static_cast<long long>(t) + 10000LL * r));
    vj.back().may_fail = true;
  }
  ds.verification = c.evaluate(vj);
  return ds;
}

ordered_json calibration_json(const Context& c, const ordered_json& screen_stages, const Design& d, const ordered_json& fit_json,
                              const Solutions& s, double worst, const Direct& direct, long long refine_runs, long long confirm_runs) {
  const CalibrationPlan& plan = c.plan;
  const int n = c.n, R = c.R;
  ordered_json j;
  j["plan"] = plan.path;
  j["test"] = plan.test;
  j["base_case"] = plan.base_case;
  j["response"] = plan.response;
  j["design"] = plan.design;
  j["runs"] = n * R;
  j["replicates"] = R;
  j["verify_replicates"] = c.RV;
  j["runs_cached"] = std::count_if(d.res.begin(), d.res.end(), [](const PointResult& r) { return r.cached; });
  j["factors"] = factors_json(plan);
  if (!screen_stages["screen"].is_null()) j["screen"] = screen_stages["screen"];
  if (!screen_stages["ascent"].is_null()) j["ascent"] = screen_stages["ascent"];
  j["fit"] = fit_json;
  if (!plan.layer_parameters.empty()) j["layer_parameters"] = layer_parameters_json(plan);
  j["solutions"] = s.sol;
  j["worst_verification_error"] = worst;
  j["bar"] = 0.03;
  j["bar_met"] = worst <= 0.03;
  if (plan.direct) {
    j["direct"] = direct.json;
    j["routes"] = ordered_json::array(
        {{{"route", "response surface"}, {"dem_runs", n * R + static_cast<long long>(s.verify_runs) + refine_runs + confirm_runs},
          {"worst_verification_error", worst}, {"bar_met", worst <= 0.03}},
         {{"route", "direct (BOBYQA)"}, {"dem_runs", direct.runs}, {"worst_verification_error", direct.worst},
          {"bar_met", direct.worst <= 0.03}}});
  }
  j["version"] = TRENCH_VERSION;
  return j;
}

}  // namespace stages

ordered_json run_calibration(const CalibrationPlan& plan, const fs::path& out_dir, const Evaluator& evaluate,
                             const PictureFn& pictures) {
  using namespace stages;
  if (plan.envelope()) return run_envelope_calibration(plan, out_dir, evaluate, pictures);
  fs::create_directories(out_dir);
  const Context c(plan, evaluate);
  std::vector<std::string> names;
  for (const auto& f : plan.factors) names.push_back(f.name);

  // 0. the screen and the ascent (optional), reported before the response surface
  std::ostringstream screen_md;
  const ordered_json screen_stages = run_screen_and_ascent(plan, out_dir, evaluate, screen_md);
  // 1. the design
  const Design d = run_design(c, out_dir);
  // 2. the response surface
  const calibration::FitResult fit = calibration::fit_polynomial(d.X, d.y, calibration::ModelKind::quadratic, names);
  calibration::FitRequest freq;
  freq.response = plan.response;
  const ordered_json fit_json = calibration::fit_to_json(fit, freq);
  // 3. the solutions and their verification, the refinement and the confirmation
  Solutions s = verify_solutions(c, fit);
  Steps steps = first_steps(c, s);
  const long long refine_runs = refine(c, fit, s, steps);
  const long long confirm_runs = confirm(c, fit, s, steps);
  double worst = 0;
  const std::string params = parameters_toml(c, s, refine_runs, confirm_runs, worst);
  // 4. the direct route
  const Direct direct = run_direct(c, out_dir);

  ordered_json j = calibration_json(c, screen_stages, d, fit_json, s, worst, direct, refine_runs, confirm_runs);
  std::string md = report_md(c, j, screen_md.str(), d, fit, refine_runs, worst);
  if (pictures) add_pictures(pictures, out_dir, fit, j, md);
  calibration::write_json_atomic(out_dir, "calibration.json", j);
  write_file_atomic(out_dir / "parameters.toml", params);
  write_file_atomic(out_dir / "layers.toml", layers_fragment(plan, s.sol));
  write_file_atomic(out_dir / "REPORT.md", md);
  return j;
}

}  // namespace trench::calibration_pipeline
