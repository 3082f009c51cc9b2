// trench-simulation: the one command (DESIGN.md §6). Thin: parsing and wiring only.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "case_io/case_reader.hpp"
#include "apps/cmd_bench.hpp"
#include "apps/cmd_doe.hpp"
#include "apps/cmd_lab.hpp"
#include "apps/cmd_scene.hpp"
#include "apps/cmd_diagnose.hpp"
#include "apps/cmd_synthesize.hpp"
#include "apps/cmd_trench.hpp"
#include "apps/cmd_calibrate.hpp"
#include "apps/cmd_validate.hpp"
#include "apps/cmd_soil_bin.hpp"

namespace trench::apps {
int& exit_code() {
  static int code = 0;
  return code;
}
}  // namespace trench::apps

int main(int argc, char** argv) {
  using namespace trench::apps;
  CLI::App app{"trench-simulation: coupled DEM / rigid-body trenching simulator (version " TRENCH_VERSION ")"};
  app.set_version_flag("--version", TRENCH_VERSION);
  app.require_subcommand(0, 1);
  set_command_line(argc, argv);
  register_trench(app);   // `run`, the default
  register_scene(app);
  register_bench(app);
  register_doe(app);
  register_lab(app);
  register_calibrate(app);
  register_synthesize(app);
  register_diagnose(app);
  register_validate(app);
  register_soil_bin(app);
  // `trench-simulation --case F ...` (options, no subcommand) means `run --case F ...`
  std::vector<char*> args(argv, argv + argc);
  static char run_name[] = "run";
  if (argc > 1 && argv[1][0] == '-') {
    const std::string a1 = argv[1];
    if (a1 != "-h" && a1 != "--help" && a1 != "--version") args.insert(args.begin() + 1, run_name);
  }
  try {
    app.parse(static_cast<int>(args.size()), args.data());
    if (app.get_subcommands().empty()) {
      // no subcommand: `run` on the embedded default case
      char* args[] = {argv[0], const_cast<char*>("run")};
      CLI::App& a = app;
      a.parse(2, args);
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const trench::cases::CaseError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return exit_code();
}
