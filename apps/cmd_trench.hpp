#pragma once
#include <CLI/CLI.hpp>
#include <string>

namespace trench::apps {
// `trench-simulation [run] [--case F.toml] [--mesh F.stl] [--out D] [--resume] [--threads N]
// [--no-pictures]`: the trench run (apps/trench_case.hpp, coupling/trench_run.hpp). Without a case
// it runs the embedded cases/trench_default.toml with the embedded default shovel.
void register_trench(CLI::App& app);
// The process's command line, for the re-exec under xvfb-run when no X display is available.
void set_command_line(int argc, char** argv);

struct TrenchOptions {
  std::string case_path;   // empty = the embedded default
  std::string mesh_path;   // overrides [tool] mesh
  std::string out_dir = "out/trench";
  bool resume = false;
  int threads = 0;
  bool pictures = true;
  long long stop_after_steps = 0;   // tests: act as if interrupted (SIGINT) after this many run steps
};
// Returns 0 on success, 130 when interrupted (checkpoint written); throws on errors.
int run_trench(const TrenchOptions& o);
}  // namespace trench::apps
