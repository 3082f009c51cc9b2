#include "runs/run_cache.hpp"

#include <fstream>
#include <system_error>

#include "runs/child_runs.hpp"
#include "runs/run_output.hpp"

namespace trench::runs {

namespace fs = std::filesystem;

std::string log_error_line(const fs::path& log) {
  std::string e = "did not finish";
  std::ifstream f(log);
  for (std::string line; std::getline(f, line);)
    if (line.rfind("error: ", 0) == 0) e = line.substr(7);
  return e;
}

std::string record_not_finished(const fs::path& dir) {
  const std::string e = log_error_line(dir / "log.txt");
  write_file_atomic(dir / kNotFinished, e + "\n");
  return e;
}

CacheEntry look_up(const fs::path& dir, bool may_fail) {
  CacheEntry c;
  std::error_code ec;
  if (fs::is_regular_file(dir / "out" / "summary.json", ec)) {
    c.state = CacheState::finished;
    return c;
  }
  if (!may_fail) return c;
  std::ifstream f(dir / kNotFinished);
  if (!f) return c;
  std::getline(f, c.error);
  c.state = CacheState::not_finished;
  return c;
}

void prepare(const fs::path& dir, const std::string& case_text) {
  fs::create_directories(dir);
  fs::remove_all(dir / "out");
  fs::remove_all(dir / "out.partial");
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".out.partial-", 0) == 0 || n.rfind(".out.old-", 0) == 0) fs::remove_all(e.path());
  }
  fs::remove(dir / kNotFinished);
  fs::remove(dir / "log.txt");
  write_file_atomic(dir / "case.toml", case_text);
}

std::vector<CachedRun> resolve_cached(const std::vector<CachedJob>& jobs, std::vector<std::size_t>& todo,
                                      const CachedDone& on_cached) {
  std::vector<CachedRun> runs(jobs.size());
  todo.clear();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const CacheEntry c = look_up(jobs[i].dir, jobs[i].may_fail);
    if (c.state == CacheState::none) {
      prepare(jobs[i].dir, jobs[i].case_text);
      todo.push_back(i);
      continue;
    }
    CachedRun& r = runs[i];
    r.cached = true;
    r.state = c.state == CacheState::finished ? RunState::finished : RunState::not_finished;
    r.error = c.error;
    if (on_cached) on_cached(i, r, "");
  }
  return runs;
}

void run_pending(const fs::path& exe, const std::vector<CachedJob>& jobs, const std::vector<std::size_t>& todo, int workers,
                 std::vector<CachedRun>& runs, const CachedDone& on_done) {
  std::vector<ChildJob> children;
  for (const std::size_t i : todo) children.push_back({jobs[i].label, jobs[i].dir, jobs[i].args, jobs[i].cost});
  run_children(exe, children, workers, [&](std::size_t k, const ChildOutcome& o, const std::string& progress) {
    const std::size_t i = todo[k];
    CachedRun& r = runs[i];
    r.cached = false;
    r.wall_seconds = o.wall_seconds;
    r.interrupted = o.interrupted;
    if (o.ok) {
      r.state = RunState::finished;
    } else if (jobs[i].may_fail && !o.interrupted) {
      r.state = RunState::not_finished;
      r.error = record_not_finished(jobs[i].dir);
    } else {
      r.state = RunState::failed;
    }
    if (on_done) on_done(i, r, progress);
  });
}

}  // namespace trench::runs
