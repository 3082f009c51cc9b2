#pragma once
// The run cache of `calibrate` and `validate` (DESIGN.md §6, issue #23): every DEM run is a child
// process of this executable (runs/child_runs.hpp) with its own folder DIR under the command's
// OUT/runs/, named by the hash of what it runs:
//   DIR/case.toml          the case it runs (written atomically before the child starts)
//   DIR/log.txt            the child's stdout and stderr
//   DIR/out/               the child's output folder, summary.json in it
//   DIR/not_finished.txt   a run that may fail and ended by itself without finishing: its error line
//
// A cached run becomes visible only when complete. The child writes its outputs into a temporary
// sibling of DIR/out (DIR/.out.partial-PID for `lab`, DIR/out.partial for `run`; runs/run_output.hpp)
// and renames it to DIR/out when done, so DIR/out/summary.json exists only for a finished run; the
// not-finished mark is written (atomically) only after the child exited by itself. A child killed
// by a signal (Ctrl-C, SIGTERM, SIGKILL, the OOM killer) is an interrupted run: nothing is
// recorded, the command fails naming it, and the next run of the command recomputes it.
// Whatever an interrupted run left (partial output, an unfinished temporary folder, a half-written
// case file) is neither reused nor reported: look_up ignores it and prepare removes it.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace trench::runs {

inline constexpr const char* kNotFinished = "not_finished.txt";

enum class CacheState { none, finished, not_finished };

struct CacheEntry {
  CacheState state = CacheState::none;
  std::string error;   // not_finished: the recorded error line
};

/// What DIR holds: a finished run (DIR/out/summary.json), a run recorded as not finished (only
/// looked for when `may_fail`), or nothing reusable. A finished run wins over a mark.
CacheEntry look_up(const std::filesystem::path& dir, bool may_fail);

/// Makes DIR ready for a fresh run: removes DIR/out, the temporary output folders an interrupted
/// child may have left (out.partial, .out.partial-*), the not-finished mark and the log; writes
/// DIR/case.toml atomically with `case_text`.
void prepare(const std::filesystem::path& dir, const std::string& case_text);

/// The last "error: " line of a run's log, without the prefix ("did not finish" when there is none).
std::string log_error_line(const std::filesystem::path& log);
/// Writes DIR/kNotFinished with the error line of DIR/log.txt (atomically) and returns the line.
std::string record_not_finished(const std::filesystem::path& dir);

/// One run through the cache.
struct CachedJob {
  std::string label;                 // "verify surface", "trench 20 mm particles"
  std::filesystem::path dir;         // its cache folder
  std::string case_text;             // written as DIR/case.toml
  std::vector<std::string> args;     // the child's arguments after the executable
  double cost = 1;                   // relative expected run time (the costliest start first)
  bool may_fail = false;             // not finishing is a result (recorded, not re-run), not an error
};

enum class RunState {
  finished,       // DIR/out/summary.json is there
  not_finished,   // a may_fail run ended by itself without finishing (recorded; `error` says why)
  failed,         // a run that may not fail did not finish, or any run was interrupted (killed by a
                  // signal): nothing recorded, the next run of the command recomputes it
};

struct CachedRun {
  RunState state = RunState::failed;
  bool cached = false;          // found in the cache, not run now
  bool interrupted = false;     // failed: killed by a signal
  double wall_seconds = 0;      // of the child (0 when cached)
  std::string error;            // not_finished: the recorded error line
};

/// Called for each job found in the cache (progress empty) and as each child ends; may print.
using CachedDone = std::function<void(std::size_t, const CachedRun&, const std::string& progress)>;

/// Looks every job up in the cache (may_fail decides whether a mark counts; on_cached is called
/// for each one found) and prepares the folders of the others; returns one entry per job (the
/// ones still to run: state failed, cached false) and fills `todo` with their indices.
std::vector<CachedRun> resolve_cached(const std::vector<CachedJob>& jobs, std::vector<std::size_t>& todo,
                                      const CachedDone& on_cached = {});

/// Runs jobs[todo] with `exe`, `workers` at once, into their entries of `runs`, and records the
/// may_fail runs that ended by themselves without finishing. Never throws for a run that failed
/// (the caller names them); throws std::runtime_error when a process cannot start.
void run_pending(const std::filesystem::path& exe, const std::vector<CachedJob>& jobs, const std::vector<std::size_t>& todo,
                 int workers, std::vector<CachedRun>& runs, const CachedDone& on_done);

}  // namespace trench::runs
