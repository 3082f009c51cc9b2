#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "case_io/trench_case.hpp"
#include "coupling/job/trench_job.hpp"
#include "coupling/trench_run.hpp"

namespace trench::apps {
// `trench-simulation [run] [--case F.toml] [--mesh F.stl] [--out D] [--resume] [--threads N]
// [--no-pictures]`: the trench run (case_io/trench_case.hpp, coupling/trench_run.hpp). Without a case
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
  bool allow_large = false;         // --allow-large: build a bin beyond the available memory
  // tests
  std::size_t parallel_min = 0;     // > 0: fewest particles / near-tool particles for the threaded paths
  int raise_at_output = 0;          // > 0: raise this signal once force.csv is written
};
// Returns 0 on success, 130 when interrupted (checkpoint written); throws on errors. A SIGINT or
// SIGTERM while the outputs are being written does not stop them: they are completed and
// committed first (a --resume afterwards finds the run complete and returns 0).
int run_trench(const TrenchOptions& o);

// What `run` does once the case is read and the options applied (coupling/job/trench_job.hpp),
// shared by `run`, `synthesize` and `diagnose`.
using jobs::TrenchJob;
using jobs::run_trench_job;
// A job with what the command supplies: the embedded default shovel, the pictures
// (apps/trench_pictures.hpp) and the re-exec under xvfb-run when there is no X display.
TrenchJob new_trench_job();
}  // namespace trench::apps
