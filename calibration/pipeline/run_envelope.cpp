// run_envelope_calibration (calibration/pipeline/calibrate.hpp): the calibration of a strength
// envelope (issue #19 §2). The design is run_calibration's (same points, seeds and cache); each
// normal stress gets its own quadratic fit; a layer's solution is the point of the box whose
// predicted strengths come closest to the layer's target line in relative least squares
// (calibration::envelope_solve), verified by fresh DEM runs at every stress; the direct route
// minimises the same misses on the DEM itself.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "calibration/direct_search.hpp"
#include "calibration/doe_report.hpp"
#include "calibration/envelope_solve.hpp"
#include "calibration/pipeline/calibrate.hpp"
#include "calibration/pipeline/stages.hpp"
#include "calibration/pipeline/support.hpp"
#include "lab/fit.hpp"
#include "runs/run_output.hpp"

namespace trench::calibration_pipeline {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace detail;

EnvelopeLine envelope_line(const std::vector<double>& sigma_kPa, const std::vector<double>& tau_kPa) {
  const lab::MohrCoulomb m = lab::fit_mohr_coulomb(sigma_kPa, tau_kPa);   // any unit, the same for both
  return {m.cohesion, m.friction_angle_deg, m.r2};
}

namespace {

// The finished runs of one point and their mean and sd at each stress.
struct EnvelopeRuns {
  std::vector<std::vector<double>> runs;   // per finished run, its strengths
  std::vector<std::string> run_dirs;
  std::vector<double> mean, sd;
  ordered_json not_finished = ordered_json::array();
};

EnvelopeRuns envelope_runs(const std::vector<PointResult>& rs, std::size_t M, const std::string& what) {
  EnvelopeRuns v;
  for (const auto& q : rs) {
    if (q.failed) {
      v.not_finished.push_back({{"run_dir", q.run_dir}, {"error", q.error}});
      continue;
    }
    std::vector<double> x;
    for (std::size_t m = 0; m < M; ++m) x.push_back(response_of(q, m));
    v.runs.push_back(x);
    v.run_dirs.push_back(q.run_dir);
  }
  if (v.runs.empty()) throw std::runtime_error("calibrate: no run of the " + what + " finished (see " + rs.front().run_dir + "/log.txt)");
  const double n = static_cast<double>(v.runs.size());
  v.mean.assign(M, 0.0);
  v.sd.assign(M, 0.0);
  for (const auto& x : v.runs)
    for (std::size_t m = 0; m < M; ++m) v.mean[m] += x[m] / n;
  for (const auto& x : v.runs)
    for (std::size_t m = 0; m < M; ++m) v.sd[m] += (x[m] - v.mean[m]) * (x[m] - v.mean[m]) / std::max(1.0, n - 1);
  for (double& s : v.sd) s = std::sqrt(s);
  return v;
}

ordered_json target_json(const CalibrationPlan& plan, const CalibrationTarget& tg) {
  ordered_json t = {{"normal_stress_kPa", plan.envelope_kPa}, {"shear_strength_kPa", tg.envelope}};
  if (std::isfinite(tg.cohesion_kPa)) {
    t["cohesion_kPa"] = tg.cohesion_kPa;
    t["friction_angle_deg"] = tg.friction_angle_deg;
  } else {
    const EnvelopeLine l = envelope_line(plan.envelope_kPa, tg.envelope);
    t["line_through_the_points"] = {{"cohesion_kPa", l.cohesion_kPa}, {"friction_angle_deg", l.friction_angle_deg}, {"r2", l.r2}};
  }
  return t;
}

// The verification of one solution against its target: per stress and the worst miss.
void add_verification(const CalibrationPlan& plan, const CalibrationTarget& tg, const EnvelopeRuns& v, ordered_json& j) {
  std::vector<double> err;
  double worst = 0;
  for (std::size_t m = 0; m < tg.envelope.size(); ++m) {
    err.push_back((v.mean[m] - tg.envelope[m]) / tg.envelope[m]);
    worst = std::max(worst, std::abs(err.back()));
  }
  const EnvelopeLine l = envelope_line(plan.envelope_kPa, v.mean);
  j["verified"] = v.mean;
  j["verified_sd"] = v.runs.size() > 1 ? ordered_json(v.sd) : ordered_json(nullptr);
  j["verification_errors"] = err;
  j["verification_error"] = worst;   // the worst over the stresses
  j["verified_line"] = {{"cohesion_kPa", l.cohesion_kPa}, {"friction_angle_deg", l.friction_angle_deg}, {"r2", l.r2}};
  j["verified_runs"] = v.runs;
  j["runs_not_finished"] = v.not_finished;
  j["verification_runs"] = v.run_dirs;
}

std::string list_text(const ordered_json& a, double scale = 1.0) {
  std::string s;
  for (const auto& x : a) s += (s.empty() ? "" : " / ") + fmt10(scale * x.get<double>());
  return s;
}

std::string report(const CalibrationPlan& plan, const ordered_json& j, const std::vector<calibration::FitResult>& fits) {
  std::ostringstream md;
  md << "# Calibration report: shear strength envelope\n\n"
     << "Plan `" << plan.path << "`, base case `" << plan.base_case << "`, " << plan.design << " design, "
     << j["runs"].get<long long>() << " DEM runs (" << j["runs_cached"].get<long long>() << " from the cache); every run shears "
     << "the specimen at each normal stress of " << list_text(j["envelope_kPa"]) << " kPa, and each stress has its own "
     << "quadratic fit in coded units.\n\n| factor | key | low | high |\n|---|---|---|---|\n";
  for (const auto& f : plan.factors) md << "| " << f.name << " | `" << f.key << "` | " << fmt10(f.low) << " | " << fmt10(f.high) << " |\n";
  md << "\n| normal stress (kPa) | R² | adjusted | predicted | lack of fit p | strengths (kPa) |\n|---|---|---|---|---|---|\n";
  for (std::size_t m = 0; m < fits.size(); ++m) {
    const auto& f = fits[m];
    md << "| " << plan.envelope_keys[m] << " | " << fmt10(f.r2) << " | " << fmt10(f.adj_r2) << " | " << fmt10(f.pred_r2) << " | "
       << (f.lack_of_fit ? fmt10(f.lack_of_fit->p) : std::string("-")) << " | "
       << fmt10(j["design_range"][m][0].get<double>()) << " to " << fmt10(j["design_range"][m][1].get<double>()) << " |\n";
  }
  md << "\nEach layer's solution minimises the sum over the stresses of ((fit - target) / target)² in the coded box "
     << "(`calibration/envelope_solve.hpp`) and is verified by the mean of " << plan.verify_replicates << " fresh DEM run(s) "
     << "(seeds " << plan.base_seed << " + 1000 + t + 10000 r). The bar: every stress within "
     << fmt10(100 * j["bar"].get<double>()) << " % of the target line.\n\n"
     << "| layer | target c, φ | settings | fit's miss (RMS) | stress (kPa) | target (kPa) | predicted | DEM | error |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  auto rows = [&](const ordered_json& s, bool direct) {
    const auto& t = s["target"];
    std::string cphi;
    if (t.contains("cohesion_kPa")) cphi = fmt10(t["cohesion_kPa"].get<double>()) + " kPa, " + fmt10(t["friction_angle_deg"].get<double>()) + "°";
    else cphi = "points (line " + fmt10(t["line_through_the_points"]["cohesion_kPa"].get<double>()) + " kPa, " +
                fmt10(t["line_through_the_points"]["friction_angle_deg"].get<double>()) + "°)";
    for (std::size_t m = 0; m < plan.envelope_kPa.size(); ++m) {
      const bool first = m == 0;
      md << "| " << (first ? s["layer"].get<std::string>() : "") << " | " << (first ? cphi : "") << " | "
         << (first ? settings_text(s["settings"]) : "") << " | "
         << (first ? (direct ? std::string("(direct)") : fmt10(100 * std::sqrt(s["fit_objective"].get<double>() / plan.envelope_kPa.size())) + " %")
                   : std::string())
         << " | " << plan.envelope_keys[m] << " | " << fmt10(t["shear_strength_kPa"][m].get<double>()) << " | "
         << (direct ? fmt10(s["best_mean"][m].get<double>()) + " (best mean)" : fmt10(s["predicted"][m].get<double>())) << " | "
         << fmt10(s["verified"][m].get<double>())
         << (s["verified_sd"].is_array() ? " ± " + fmt10(s["verified_sd"][m].get<double>()) : std::string()) << " | "
         << fmt10(100 * s["verification_errors"][m].get<double>()) << " % |\n";
    }
  };
  for (const auto& s : j["solutions"]) rows(s, false);
  md << "\nThe DEM's envelope at each solution (least-squares line through the verified means) against the target:\n\n"
     << "| layer | route | target c (kPa) | target φ (°) | DEM c (kPa) | DEM φ (°) | R² | worst error | bar |\n|---|---|---|---|---|---|---|---|---|\n";
  auto line_row = [&](const ordered_json& s, const char* route) {
    const auto& t = s["target"];
    const ordered_json tl = t.contains("cohesion_kPa") ? ordered_json{{"c", t["cohesion_kPa"]}, {"p", t["friction_angle_deg"]}}
                                                       : ordered_json{{"c", t["line_through_the_points"]["cohesion_kPa"]},
                                                                      {"p", t["line_through_the_points"]["friction_angle_deg"]}};
    const double w = s["verification_error"].get<double>();
    md << "| " << s["layer"].get<std::string>() << " | " << route << " | " << fmt10(tl["c"].get<double>()) << " | " << fmt10(tl["p"].get<double>())
       << " | " << fmt10(s["verified_line"]["cohesion_kPa"].get<double>()) << " | " << fmt10(s["verified_line"]["friction_angle_deg"].get<double>())
       << " | " << fmt10(s["verified_line"]["r2"].get<double>()) << " | " << fmt10(100 * w) << " % | "
       << (w <= j["bar"].get<double>() ? "met" : "missed") << " |\n";
  };
  for (const auto& s : j["solutions"]) line_row(s, "response surface");
  if (j.contains("direct"))
    for (const auto& s : j["direct"]["solutions"]) line_row(s, "direct");
  for (const auto& s : j["solutions"])
    if (s["on_boundary"].get<bool>())
      md << "\nThe solution of " << s["layer"].get<std::string>() << " lies on the box's boundary: the target may lie outside the "
         << "factors' ranges (widen them, or add a factor that moves the envelope's slope).\n";
  for (const char* route : {"solutions", "direct"}) {
    const ordered_json& sols = std::string(route) == "direct" ? (j.contains("direct") ? j["direct"]["solutions"] : ordered_json::array()) : j[route];
    for (const auto& s : sols)
      for (const auto& nf : s["runs_not_finished"])
        md << "\nNot finished, left out of the mean of " << s["layer"].get<std::string>() << ": `" << nf["run_dir"].get<std::string>()
           << "`: " << nf["error"].get<std::string>() << "\n";
  }
  if (j.contains("direct")) {
    const auto& d = j["direct"];
    md << "\n## The direct route\n\n" << d["optimiser"].get<std::string>() << "; objective " << d["objective"].get<std::string>()
       << ", each evaluation the mean of " << plan.direct_replicates << " DEM run(s), at most " << plan.direct_max_evaluations
       << " evaluations per layer, stop at an RMS miss of " << fmt10(100 * plan.direct_tolerance) << " %. Every evaluation is in `direct.csv`.\n\n"
       << "| layer | target c, φ | settings | evaluations | stop | stress (kPa) | target (kPa) | best mean | DEM | error |\n"
          "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : d["solutions"]) {
      for (std::size_t m = 0; m < plan.envelope_kPa.size(); ++m) {
        const bool first = m == 0;
        md << "| " << (first ? s["layer"].get<std::string>() : "") << " | | " << (first ? settings_text(s["settings"]) : "") << " | "
           << (first ? std::to_string(s["evaluations"].get<long long>()) : "") << " | " << (first ? s["stop"].get<std::string>() : "") << " | "
           << plan.envelope_keys[m] << " | " << fmt10(s["target"]["shear_strength_kPa"][m].get<double>()) << " | "
           << fmt10(s["best_mean"][m].get<double>()) << " | " << fmt10(s["verified"][m].get<double>()) << " | "
           << fmt10(100 * s["verification_errors"][m].get<double>()) << " % |\n";
      }
    }
    md << "\n| route | DEM runs | worst verification error | bar " << fmt10(100 * j["bar"].get<double>()) << " % |\n|---|---|---|---|\n";
    for (const auto& r : j["routes"])
      md << "| " << r["route"].get<std::string>() << " | " << r["dem_runs"].get<long long>() << " | "
         << fmt10(100 * r["worst_verification_error"].get<double>()) << " % | " << (r["bar_met"].get<bool>() ? "met" : "missed") << " |\n";
  }
  return md.str();
}

}  // namespace

ordered_json run_envelope_calibration(const CalibrationPlan& plan, const fs::path& out_dir, const Evaluator& evaluate,
                                      const PictureFn& pictures) {
  using namespace stages;
  if (!plan.envelope()) throw std::invalid_argument("run_envelope_calibration: the plan has no envelope_kPa");
  fs::create_directories(out_dir);
  const Context c(plan, evaluate);
  const std::size_t M = plan.responses(), T = c.T;
  const int RV = c.RV;
  constexpr double kBar = 0.05;
  std::vector<std::string> names;
  for (const auto& f : plan.factors) names.push_back(f.name);

  // 1. the design (every run gives all M strengths), 2. one fit per stress
  const Design d = run_design(c, out_dir);
  std::vector<calibration::FitResult> fits;
  std::vector<calibration::PolynomialModel> models;
  ordered_json fits_json = ordered_json::array(), range = ordered_json::array();
  for (std::size_t m = 0; m < M; ++m) {
    const Eigen::VectorXd y = d.Y.col(static_cast<Eigen::Index>(m));
    fits.push_back(calibration::fit_polynomial(d.X, y, calibration::ModelKind::quadratic, names));
    models.push_back(fits.back().model);
    calibration::FitRequest freq;
    freq.response = plan.response + " at " + plan.envelope_keys[m] + " kPa";
    fits_json.push_back({{"normal_stress_kPa", plan.envelope_kPa[m]}, {"fit", calibration::fit_to_json(fits.back(), freq)}});
    range.push_back({y.minCoeff(), y.maxCoeff()});
  }

  // 3. each layer's least-squares solution, verified at every stress
  std::vector<calibration::EnvelopeSolution> es;
  std::vector<PointJob> vjobs;
  for (const auto& tg : plan.targets) es.push_back(calibration::envelope_solve(models, tg.envelope));
  for (int r = 0; r < RV; ++r)
    for (std::size_t t = 0; t < T; ++t) {
      vjobs.push_back(c.job_for("verify " + plan.targets[t].layer + (RV > 1 ? "." + std::to_string(r + 1) : ""), natural_of(plan, es[t].x),
                                plan.targets[t].layer, plan.base_seed + 1000 + static_cast<long long>(t) + 10000LL * r));
      vjobs.back().may_fail = true;
    }
  const std::vector<PointResult> vres = c.evaluate(vjobs);
  ordered_json sol = ordered_json::array();
  double worst = 0;
  for (std::size_t t = 0; t < T; ++t) {
    const auto& tg = plan.targets[t];
    std::vector<PointResult> tr;
    for (int r = 0; r < RV; ++r) tr.push_back(vres[static_cast<std::size_t>(r) * T + t]);
    const EnvelopeRuns v = envelope_runs(tr, M, "verification of " + tg.layer);
    ordered_json j = {{"layer", tg.layer},
                      {"target", target_json(plan, tg)},
                      {"coded", std::vector<double>(es[t].x.data(), es[t].x.data() + es[t].x.size())},
                      {"settings", settings_json(plan, natural_of(plan, es[t].x))},
                      {"predicted", es[t].predicted},
                      {"fit_objective", es[t].objective},
                      {"fit_worst_miss", es[t].worst_relative_miss},
                      {"on_boundary", es[t].on_boundary}};
    add_verification(plan, tg, v, j);
    worst = std::max(worst, j["verification_error"].get<double>());
    sol.push_back(j);
  }
  const long long verify_runs = static_cast<long long>(vjobs.size());

  // 4. the direct route: BOBYQA on the mean relative squared miss over the stresses (evaluation e
  // of target t, replicate r: seed base + 2000 + 100 t + e + 10000 r; its verification base + 3000 + t + 10000 r)
  ordered_json direct = nullptr;
  long long direct_runs = 0;
  double direct_worst = 0;
  if (plan.direct) {
    std::ostringstream dcsv;
    dcsv << "layer,evaluation";
    for (const auto& f : plan.factors) dcsv << "," << f.key;
    for (const auto& at : plan.envelope_keys) dcsv << ",mean_" << plan.response << "_at_" << at;
    dcsv << ",rms_relative_error\n";
    ordered_json dsol = ordered_json::array();
    const int Rd = plan.direct_replicates;
    for (std::size_t t = 0; t < T; ++t) {
      const auto& tg = plan.targets[t];
      int e = 0;
      std::vector<std::vector<double>> means;
      auto objective = [&](const Eigen::VectorXd& x) {
        const std::vector<double> mean = direct_evaluation(c, t, e, x);
        double f = 0;
        for (std::size_t m = 0; m < M; ++m) f += std::pow((mean[m] - tg.envelope[m]) / tg.envelope[m], 2) / static_cast<double>(M);
        means.push_back(mean);
        dcsv << tg.layer << "," << e + 1;
        for (double v : natural_of(plan, x)) dcsv << "," << fmt10(v);
        for (double v : mean) dcsv << "," << fmt10(v);
        dcsv << "," << fmt10(std::sqrt(f)) << "\n";
        ++e;
        direct_runs += Rd;
        return f;
      };
      const DirectSearch ds = direct_search(c, t, objective);
      const calibration::DirectResult& dres = ds.result;
      const Eigen::VectorXd& xb = ds.best;
      const std::vector<PointResult>& vr = ds.verification;
      direct_runs += RV;
      const EnvelopeRuns v = envelope_runs(vr, M, "direct verification of " + tg.layer);
      ordered_json j = {{"layer", tg.layer},
                        {"target", target_json(plan, tg)},
                        {"evaluations", dres.history.size()},
                        {"dem_runs", static_cast<long long>(dres.history.size()) * Rd + RV},
                        {"stop", dres.stop},
                        {"coded", std::vector<double>(xb.data(), xb.data() + xb.size())},
                        {"settings", settings_json(plan, natural_of(plan, xb))},
                        {"best_mean", means[dres.best]},
                        {"on_boundary", false}};
      add_verification(plan, tg, v, j);
      direct_worst = std::max(direct_worst, j["verification_error"].get<double>());
      dsol.push_back(j);
    }
    write_file_atomic(out_dir / "direct.csv", dcsv.str());
    direct = {{"optimiser", "NLopt LN_BOBYQA (Powell 2009), coded box [-1, 1]^k, start at the centre, initial radius 0.5"},
              {"objective", "mean over the stresses of ((mean of replicates - target) / target)^2"},
              {"max_evaluations", plan.direct_max_evaluations},
              {"replicates", Rd},
              {"tolerance", plan.direct_tolerance},
              {"solutions", dsol},
              {"dem_runs", direct_runs},
              {"worst_verification_error", direct_worst}};
  }

  ordered_json j;
  j["plan"] = plan.path;
  j["mode"] = "envelope";
  j["test"] = plan.test;
  j["base_case"] = plan.base_case;
  j["response"] = plan.response;
  j["envelope_kPa"] = plan.envelope_kPa;
  j["design"] = plan.design;
  j["runs"] = c.n * c.R;
  j["replicates"] = c.R;
  j["verify_replicates"] = RV;
  j["runs_cached"] = std::count_if(d.res.begin(), d.res.end(), [](const PointResult& r) { return r.cached; });
  j["factors"] = factors_json(plan);
  j["fits"] = fits_json;
  j["design_range"] = range;
  if (!plan.layer_parameters.empty()) j["layer_parameters"] = layer_parameters_json(plan);
  j["solutions"] = sol;
  j["worst_verification_error"] = worst;
  j["bar"] = kBar;
  j["bar_met"] = worst <= kBar;
  if (plan.direct) {
    j["direct"] = direct;
    j["routes"] = ordered_json::array(
        {{{"route", "response surface"}, {"dem_runs", c.n * c.R + verify_runs}, {"worst_verification_error", worst}, {"bar_met", worst <= kBar}},
         {{"route", "direct (BOBYQA)"}, {"dem_runs", direct_runs}, {"worst_verification_error", direct_worst},
          {"bar_met", direct_worst <= kBar}}});
  }
  j["version"] = TRENCH_VERSION;

  std::string md = report(plan, j, fits);
  // the pictures get the fit at the stress nearest 100 kPa (the paper's single response)
  std::size_t near = 0;
  for (std::size_t m = 1; m < M; ++m)
    if (std::abs(plan.envelope_kPa[m] - 100) < std::abs(plan.envelope_kPa[near] - 100)) near = m;
  if (pictures) add_pictures(pictures, out_dir, fits[near], j, md);

  std::ostringstream params;
  params << "# Per-layer parameters calibrated to a shear strength envelope by `trench-simulation calibrate --plan " << plan.path << "`\n"
         << "# (" << plan.design << ", " << c.n * c.R << " DEM runs + " << verify_runs << " verification runs, normal stresses "
         << list_text(j["envelope_kPa"]) << " kPa). Values of the calibrated [lab.soil] keys; the others are the base case's.\n";
  for (const auto& s : sol) {
    params << "\n[layers." << s["layer"].get<std::string>() << "]   # DEM c = " << fmt10(s["verified_line"]["cohesion_kPa"].get<double>())
           << " kPa, phi = " << fmt10(s["verified_line"]["friction_angle_deg"].get<double>()) << " deg; worst miss "
           << fmt10(100 * s["verification_error"].get<double>()) << " %\n";
    for (const auto& [key, val] : s["settings"].items()) params << key << " = " << fmt10(val.get<double>()) << "\n";
  }
  calibration::write_json_atomic(out_dir, "calibration.json", j);
  write_file_atomic(out_dir / "parameters.toml", params.str());
  write_file_atomic(out_dir / "layers.toml", layers_fragment(plan, sol));
  write_file_atomic(out_dir / "REPORT.md", md);
  return j;
}

}  // namespace trench::calibration_pipeline
