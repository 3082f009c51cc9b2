#pragma once
// DEM runs as child processes of this executable (`calibrate`, `validate`): at most `workers` at
// once, each with its output in DIR/out and its log in DIR/log.txt; a run succeeded when it
// exited 0 and wrote DIR/out/summary.json. A progress line (done/total, elapsed, ETA) per run.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace trench::apps {

struct ChildJob {
  std::string label;                 // "verify surface", "trench 20 mm particles"
  std::filesystem::path dir;         // the run folder (exists; DIR/out is written by the child)
  std::vector<std::string> args;     // after the executable: {"lab", "aor", "--case", ...}
  double cost = 1;                   // relative expected run time: the costliest start first
};

struct ChildOutcome {
  bool ok = false;
  double wall_seconds = 0;
};

/// The last "error: " line of a run's log, without the prefix ("did not finish" when there is none).
std::string log_error_line(const std::filesystem::path& log);

// A run that may fail (a verification or lab replicate) and did not finish leaves dir/kNotFinished
// with its log's error line; it is then not re-run (the DEM is deterministic for a seed and thread
// count, so the same case would end the same way). record_not_finished writes it and returns the
// line; recorded_not_finished reads it back (nullopt when the run has no such mark).
inline constexpr const char* kNotFinished = "not_finished.txt";
std::string record_not_finished(const std::filesystem::path& dir);
std::optional<std::string> recorded_not_finished(const std::filesystem::path& dir);

// Called in the parent as each run ends (ok or not) with its index and a progress suffix
// ("[3/8] ... elapsed 120 s  ETA 200 s"); may print.
using ChildDone = std::function<void(std::size_t, const ChildOutcome&, const std::string& progress)>;

// Runs the jobs with `exe` (normally /proc/self/exe), `workers` at once; never throws for a
// failed run (outcome.ok = false) but throws std::runtime_error when a process cannot start.
std::vector<ChildOutcome> run_children(const std::filesystem::path& exe, const std::vector<ChildJob>& jobs, int workers,
                                       const ChildDone& on_done);

// This executable (/proc/self/exe).
std::filesystem::path self_exe();

}  // namespace trench::apps
