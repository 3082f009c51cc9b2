#include "runs/child_runs.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <map>
#include <numeric>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace trench::runs {

namespace fs = std::filesystem;

fs::path self_exe() { return fs::read_symlink("/proc/self/exe"); }

std::vector<ChildOutcome> run_children(const fs::path& exe, const std::vector<ChildJob>& jobs, int workers,
                                       const ChildDone& on_done) {
  std::vector<ChildOutcome> out(jobs.size());
  std::vector<std::size_t> order(jobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return jobs[a].cost > jobs[b].cost; });
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  std::map<pid_t, std::pair<std::size_t, clock::time_point>> running;
  std::size_t next = 0, done = 0;
  double cost_total = 0, cost_done = 0;
  for (const auto& j : jobs) cost_total += std::max(j.cost, 1e-9);
  const int w = std::max(1, workers);
  while (next < order.size() || !running.empty()) {
    while (next < order.size() && static_cast<int>(running.size()) < w) {
      const std::size_t i = order[next++];
      const ChildJob& job = jobs[i];
      const std::string log = (job.dir / "log.txt").string();
      std::vector<std::string> args = job.args;
      args.insert(args.begin(), exe.string());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t fa;
      posix_spawn_file_actions_init(&fa);
      posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&fa, 1, 2);
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&fa);
      if (rc != 0) throw std::runtime_error("cannot start " + exe.string() + " for " + job.label);
      running[pid] = {i, clock::now()};
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) throw std::runtime_error("waitpid failed while waiting for DEM runs");
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto [i, start] = it->second;
    running.erase(it);
    ++done;
    ChildOutcome& o = out[i];
    o.wall_seconds = std::chrono::duration<double>(clock::now() - start).count();
    o.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(jobs[i].dir / "out" / "summary.json");
    o.interrupted = WIFSIGNALED(status);
    // percent and ETA by the jobs' estimated costs (a trench run counts many lab tests)
    const double el = std::chrono::duration<double>(clock::now() - t0).count();
    cost_done += std::max(jobs[i].cost, 1e-9);
    const double frac = cost_total > 0 ? std::min(1.0, cost_done / cost_total) : 1.0;
    const double eta = frac > 0 ? el / frac * (1 - frac) : 0.0;
    char p[200];
    std::snprintf(p, sizeof p, "[%zu/%zu, %.0f %%] (%.0f s)  elapsed %.0f s  ETA %.0f s", done, jobs.size(), 100 * frac, o.wall_seconds, el, eta);
    if (on_done) on_done(i, o, p);
  }
  return out;
}

}  // namespace trench::runs
