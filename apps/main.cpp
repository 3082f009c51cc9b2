// trench-simulation: the one command (DESIGN.md §6). Thin: parsing and wiring only.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/case_reader.hpp"
#include "apps/cmd_bench.hpp"
#include "apps/cmd_doe.hpp"
#include "apps/cmd_scene.hpp"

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
  register_run(app);
  register_scene(app);
  register_bench(app);
  register_doe(app);
  try {
    app.parse(argc, argv);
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
