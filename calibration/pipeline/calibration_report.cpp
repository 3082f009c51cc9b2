// REPORT.md of `calibrate` (calibration/pipeline/calibrate.hpp): its text from calibration.json's
// content, and the figures section. One function per part (calibration/pipeline/stages.hpp).
#include <map>
#include <sstream>

#include "calibration/pipeline/stages.hpp"
#include "calibration/pipeline/support.hpp"

namespace trench::calibration_pipeline::stages {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace detail;

std::string report_md(const Context& c, const ordered_json& j, const std::string& screen_md, const Design& d,
                      const calibration::FitResult& fit, long long refine_runs, double worst) {
  const CalibrationPlan& plan = c.plan;
  const int R = c.R, RV = c.RV;
  const Eigen::VectorXd& y = d.y;
  const ordered_json direct = plan.direct ? j.at("direct") : ordered_json();
  std::ostringstream md;
  md << "# Calibration report: " << plan.test << " (" << plan.response << ")\n\n"
     << "Plan `" << plan.path << "`, base case `" << plan.base_case << "`, " << plan.design << " design, "
     << j["runs"].get<long long>() << " DEM runs (" << j["runs_cached"].get<long long>() << " from the cache), quadratic fit in coded units.\n\n"
     << "| factor | key | low | high |\n|---|---|---|---|\n";
  for (const auto& f : plan.factors) md << "| " << f.name << " | `" << f.key << "` | " << fmt10(f.low) << " | " << fmt10(f.high) << " |\n";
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
      for (const auto& [key, v] : kv) st += (st.empty() ? "" : ", ") + key + " = " + fmt10(v);
      md << "| " << ln << " | " << st << " |\n";
    }
  }
  md << screen_md;
  if (plan.screen) md << "\n## Response surface\n";
  md << "\nFit: R² " << fmt10(fit.r2) << ", adjusted " << fmt10(fit.adj_r2) << ", predicted " << fmt10(fit.pred_r2) << ", model p "
     << fmt10(fit.model_p);
  if (fit.lack_of_fit) md << ", lack of fit p " << fmt10(fit.lack_of_fit->p);
  md << "; responses " << fmt10(y.minCoeff()) << " to " << fmt10(y.maxCoeff()) << ".\n\n"
     << "| layer | target | reachable in the box | settings | predicted | DEM verification | error |\n|---|---|---|---|---|---|---|\n";
  for (const auto& s : j["solutions"]) {
    const std::string st = settings_text(s["settings"]);
    md << "| " << s["layer"].get<std::string>() << " | " << fmt10(s["target"]) << " | " << (s["reachable_in_box"].get<bool>() ? "yes" : "no")
       << " | " << st << " | " << fmt10(s["predicted"]) << " | " << fmt10(s["verified"])
       << (s["verified_sd"].is_number() ? " ± " + fmt10(s["verified_sd"].get<double>()) + " (sd of " + std::to_string(s["verified_runs"].size()) + ")" : "") << " | "
       << fmt10(100 * s["verification_error"].get<double>()) << " % |\n";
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
    for (const auto& x : j["solutions"]) {
      auto row = [&](const std::string& step, const ordered_json& st, const std::string& solved_for) {
        const std::string set = settings_text(st["settings"]);
        md << "| " << x["layer"].get<std::string>() << " | " << step << " | " << solved_for << " | "
           << (st.contains("rule") ? st["rule"].get<std::string>() : std::string("the target")) << " | " << set << " | " << fmt10(st["verified"])
           << " | " << fmt10(100 * st["verification_error"].get<double>()) << " % |\n";
      };
      row("0 (response surface)", x["unrefined"], fmt10(x["target"]));
      for (const auto& st : x["refinement"]) row(std::to_string(st["step"].get<int>()), st, fmt10(st["model_target"]));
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
    for (const auto& x : j["solutions"]) {
      const auto& c = x["confirmation"];
      md << "| " << x["layer"].get<std::string>() << " | " << fmt10(c["model_target"]) << " | " << c["rule"].get<std::string>() << " | " << settings_text(c["settings"])
         << " | " << fmt10(c["verified"])
         << (c["verified_sd"].is_number() ? " ± " + fmt10(c["verified_sd"].get<double>()) : std::string()) << " (" << c["verified_runs"].size()
         << " runs) | " << fmt10(100 * c["verification_error"].get<double>()) << " % |\n";
      for (const auto& nf : c["runs_not_finished"])
        md << "\nNot finished, left out of the confirmation of " << x["layer"].get<std::string>() << ": `" << nf["run_dir"].get<std::string>()
           << "`: " << nf["error"].get<std::string>() << "\n";
    }
  }
  not_finished_note(j["solutions"], "response surface's");
  md << "\nWorst verification error " << fmt10(100 * worst) << " % (bar 3 %: " << (worst <= 0.03 ? "met" : "missed") << ").\n";
  if (plan.direct) {
    md << "\n## The direct route: BOBYQA on the DEM response\n\n"
       << direct.at("optimiser").get<std::string>() << "; objective " << direct.at("objective").get<std::string>() << ", each evaluation the mean of "
       << plan.direct_replicates << " DEM run(s), at most " << plan.direct_max_evaluations << " evaluations per target, stop at "
       << fmt10(100 * plan.direct_tolerance) << " %. Every evaluation is in `direct.csv`.\n\n"
       << "| layer | target | evaluations | DEM runs | stop | settings | best mean | DEM verification | error |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& s : direct.at("solutions")) {
      const std::string st = settings_text(s["settings"]);
      md << "| " << s["layer"].get<std::string>() << " | " << fmt10(s["target"]) << " | " << s["evaluations"].get<long long>() << " | "
         << s["dem_runs"].get<long long>() << " | " << s["stop"].get<std::string>() << " | " << st << " | " << fmt10(s["best_mean"]) << " | "
         << fmt10(s["verified"])
         << (s["verified_sd"].is_number() ? " ± " + fmt10(s["verified_sd"].get<double>()) + " (sd of " + std::to_string(s["verified_runs"].size()) + ")" : "")
         << " | " << fmt10(100 * s["verification_error"].get<double>()) << " % |\n";
    }
    not_finished_note(direct.at("solutions"), "direct route's");
    md << "\n## The two routes\n\n| route | DEM runs | worst verification error | bar 3 % |\n|---|---|---|---|\n";
    for (const auto& r : j["routes"])
      md << "| " << r["route"].get<std::string>() << " | " << r["dem_runs"].get<long long>() << " | "
         << fmt10(100 * r["worst_verification_error"].get<double>()) << " % | " << (r["bar_met"].get<bool>() ? "met" : "missed") << " |\n";
  }
  return md.str();
}

void add_pictures(const PictureFn& pictures, const fs::path& out_dir, const calibration::FitResult& fit, ordered_json& j,
                  std::string& report) {
  std::ostringstream md;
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
      {"envelope.png", "Each layer's target envelope (line), the fitted strengths at its solution (grey) and the DEM's verified means "
                       "(whiskers: sd of the runs); the legend gives the line through the DEM's means."},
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
  report += md.str();
}

}  // namespace trench::calibration_pipeline::stages
