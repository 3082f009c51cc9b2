#pragma once
// DEM runs as child processes of this executable (`calibrate`, `validate`; their cache is
// runs/run_cache.hpp): at most `workers` at
// once, each with its output in DIR/out and its log in DIR/log.txt; a run succeeded when it
// exited 0 and wrote DIR/out/summary.json. A progress line (done/total, elapsed, ETA) per run.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace trench::runs {

struct ChildJob {
  std::string label;                 // "verify surface", "trench 20 mm particles"
  std::filesystem::path dir;         // the run folder (exists; DIR/out is written by the child)
  std::vector<std::string> args;     // after the executable: {"lab", "aor", "--case", ...}
  double cost = 1;                   // relative expected run time: the costliest start first
};

struct ChildOutcome {
  bool ok = false;            // exited 0 and wrote DIR/out/summary.json
  bool interrupted = false;   // killed by a signal (not a run that ended by itself)
  double wall_seconds = 0;
};

// Called in the parent as each run ends (ok or not) with its index and a progress suffix
// ("[3/8] ... elapsed 120 s  ETA 200 s"); may print.
using ChildDone = std::function<void(std::size_t, const ChildOutcome&, const std::string& progress)>;

// Runs the jobs with `exe` (normally /proc/self/exe), `workers` at once; never throws for a
// failed run (outcome.ok = false) but throws std::runtime_error when a process cannot start.
std::vector<ChildOutcome> run_children(const std::filesystem::path& exe, const std::vector<ChildJob>& jobs, int workers,
                                       const ChildDone& on_done);

// This executable (/proc/self/exe).
std::filesystem::path self_exe();

}  // namespace trench::runs
