// `trench-simulation doe screen|fit`: argument parsing only; the analysis is in calibration/.
#include "apps/cmd_doe.hpp"

#include "calibration/coding.hpp"
#include "calibration/csv.hpp"
#include "calibration/doe_report.hpp"
#include "calibration/terms.hpp"

#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace {

struct ScreenArgs {
  std::string data, response, dummies, factors, out;
  double alpha = 0.05;
};

struct FitArgs {
  std::string data, response, coding, model = "quadratic", factors, out;
};

// Runs `body`; on any error prints "doe NAME: error: ..." and makes the command exit with 2.
template <class F>
void guarded(const char* name, F&& body) {
  try {
    body();
  } catch (const CLI::Error&) {
    throw;
  } catch (const std::exception& e) {
    std::cerr << "doe " << name << ": error: " << e.what() << '\n';
    throw CLI::RuntimeError(2);
  }
}

}  // namespace

void register_doe(CLI::App& app) {
  CLI::App* doe = app.add_subcommand("doe", "Designs of experiments: screening and response-surface fits");
  doe->require_subcommand(1);

  auto sa = std::make_shared<ScreenArgs>();
  CLI::App* screen = doe->add_subcommand(
      "screen", "Main effects of a two-level (Plackett-Burman) design; t and p from dummy columns");
  screen->add_option("--data", sa->data, "CSV file with a header row")->required();
  screen->add_option("--response", sa->response, "Response column")->required();
  screen->add_option("--dummies", sa->dummies, "Comma-separated dummy columns, e.g. X8,X9,X10,X11")
      ->required();
  screen->add_option("--factors", sa->factors,
                     "Comma-separated factor columns (default: all but the response)");
  screen->add_option("--alpha", sa->alpha, "Significance level")->check(CLI::Range(1e-12, 0.999999));
  screen->add_option("--out", sa->out, "Output folder (screen.json)")->required();
  screen->callback([sa] {
    guarded("screen", [&] {
      calibration::ScreenRequest req;
      req.response = sa->response;
      req.dummies = calibration::split_list(sa->dummies);
      if (!sa->factors.empty()) req.factors = calibration::split_list(sa->factors);
      req.alpha = sa->alpha;
      const auto table = calibration::read_numeric_csv(sa->data);
      const auto result = calibration::run_screen(table, req);
      calibration::write_json_atomic(sa->out, "screen.json", calibration::screen_to_json(result, req));
      std::cout << "doe screen: wrote " << (std::filesystem::path(sa->out) / "screen.json").string()
                << '\n';
    });
  });

  auto fa = std::make_shared<FitArgs>();
  CLI::App* fit = doe->add_subcommand(
      "fit", "Least-squares response surface in coded units with ANOVA and lack of fit");
  fit->add_option("--data", fa->data, "CSV file with a header row")->required();
  fit->add_option("--response", fa->response, "Response column")->required();
  fit->add_option("--coding", fa->coding,
                  "Natural-unit columns as NAME=centre:half_range,... (others are already coded)");
  fit->add_option("--model", fa->model, "linear, interaction or quadratic")
      ->check(CLI::IsMember({"linear", "interaction", "quadratic"}));
  fit->add_option("--factors", fa->factors,
                  "Comma-separated factor columns (default: all but the response)");
  fit->add_option("--out", fa->out, "Output folder (fit.json)")->required();
  fit->callback([fa] {
    guarded("fit", [&] {
      calibration::FitRequest req;
      req.response = fa->response;
      req.model = calibration::parse_model_kind(fa->model);
      if (!fa->coding.empty()) req.coding = calibration::parse_coding_list(fa->coding);
      if (!fa->factors.empty()) req.factors = calibration::split_list(fa->factors);
      const auto table = calibration::read_numeric_csv(fa->data);
      const auto result = calibration::run_fit(table, req);
      calibration::write_json_atomic(fa->out, "fit.json", calibration::fit_to_json(result, req));
      std::cout << "doe fit: wrote " << (std::filesystem::path(fa->out) / "fit.json").string()
                << '\n';
    });
  });
}
