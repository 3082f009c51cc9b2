#include "apps/cmd_calibrate.hpp"

#include <chrono>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "apps/calibrate.hpp"
#include "apps/case_reader.hpp"

extern char** environ;

namespace trench::apps {

int& exit_code();

namespace {

namespace fs = std::filesystem;

double read_response(const fs::path& summary, const std::string& key) {
  std::ifstream f(summary);
  const nlohmann::json j = nlohmann::json::parse(f);
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(summary.string() + ": no number '" + key + "'");
  return j[key].get<double>();
}

// Runs the jobs as child processes of this executable, at most `workers` at once.
std::vector<PointResult> run_jobs(const std::vector<PointJob>& jobs, const CalibrationPlan& plan,
                                  const fs::path& out_dir, int workers) {
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  std::vector<PointResult> res(jobs.size());
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const fs::path dir = out_dir / "runs" / jobs[i].hash;
    res[i].run_dir = fs::relative(dir, out_dir).string();
    if (fs::exists(dir / "out" / "summary.json")) {
      res[i].response = read_response(dir / "out" / "summary.json", plan.response);
      res[i].cached = true;
      std::fprintf(stderr, "calibrate: %s: %s = %.6g (cached, %s)\n", jobs[i].label.c_str(), plan.response.c_str(),
                   res[i].response, res[i].run_dir.c_str());
    } else {
      todo.push_back(i);
    }
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  std::map<pid_t, std::pair<std::size_t, clock::time_point>> running;
  std::size_t next = 0, done = 0;
  std::vector<std::string> failed;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < workers) {
      const std::size_t i = todo[next++];
      const fs::path dir = out_dir / "runs" / jobs[i].hash;
      fs::create_directories(dir);
      fs::remove_all(dir / "out");
      fs::remove_all(dir / "out.partial");
      {
        std::ofstream f(dir / "case.toml");
        f << jobs[i].case_text;
        if (!f) throw std::runtime_error((dir / "case.toml").string() + ": cannot write");
      }
      const std::string log = (dir / "log.txt").string(), cs = (dir / "case.toml").string(), od = (dir / "out").string();
      std::vector<std::string> args = {exe.string(), "lab", plan.test, "--case", cs, "--out", od, "--no-pictures", "--threads", "1"};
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
      if (rc != 0) throw std::runtime_error("calibrate: cannot start " + exe.string() + " for " + jobs[i].label);
      running[pid] = {i, clock::now()};
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) throw std::runtime_error("calibrate: waitpid failed");
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto [i, start] = it->second;
    running.erase(it);
    ++done;
    const fs::path dir = out_dir / "runs" / jobs[i].hash;
    res[i].wall_seconds = std::chrono::duration<double>(clock::now() - start).count();
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(dir / "out" / "summary.json");
    if (!ok) {
      failed.push_back(jobs[i].label + " (see " + (dir / "log.txt").string() + ")");
      std::fprintf(stderr, "calibrate: %s FAILED (%s)\n", jobs[i].label.c_str(), (dir / "log.txt").c_str());
      continue;
    }
    res[i].response = read_response(dir / "out" / "summary.json", plan.response);
    const double el = std::chrono::duration<double>(clock::now() - t0).count();
    const double eta = el / static_cast<double>(done) * static_cast<double>(todo.size() - done);
    std::fprintf(stderr, "calibrate: [%zu/%zu] %s: %s = %.6g (%.0f s)  elapsed %.0f s  ETA %.0f s\n", done, todo.size(),
                 jobs[i].label.c_str(), plan.response.c_str(), res[i].response, res[i].wall_seconds, el, eta);
  }
  if (!failed.empty()) {
    std::string m = "calibrate: " + std::to_string(failed.size()) + " DEM run(s) failed:";
    for (const auto& f : failed) m += "\n  " + f;
    throw std::runtime_error(m + "\n(the runs that finished are cached: rerun the same command to go on)");
  }
  return res;
}

}  // namespace

int run_calibrate(const std::string& plan_path, const std::string& out_dir, int workers) {
  const CalibrationPlan plan = load_calibration_plan(plan_path);
  const int w = workers > 0 ? workers : plan.workers;
  const fs::path out(out_dir);
  fs::create_directories(out / "runs");
  std::fprintf(stderr, "calibrate: %s: %s design over %zu factors, %lld runs, %d at once; cache %s\n", plan_path.c_str(),
               plan.design.c_str(), plan.factors.size(), static_cast<long long>(plan_design(plan).rows()), w,
               (out / "runs").c_str());
  const nlohmann::ordered_json j =
      run_calibration(plan, out, [&](const std::vector<PointJob>& jobs) { return run_jobs(jobs, plan, out, w); });
  for (const auto& s : j["solutions"])
    std::fprintf(stderr, "calibrate: %s: target %.6g, settings %s, predicted %.6g, DEM %.6g (%+.2f %%)\n",
                 s["layer"].get<std::string>().c_str(), s["target"].get<double>(), s["settings"].dump().c_str(),
                 s["predicted"].get<double>(), s["verified"].get<double>(), 100 * s["verification_error"].get<double>());
  std::fprintf(stderr, "calibrate: worst verification error %.2f %% (bar 3 %%: %s); wrote %s\n",
               100 * j["worst_verification_error"].get<double>(), j["bar_met"].get<bool>() ? "met" : "missed", out_dir.c_str());
  return 0;
}

void register_calibrate(CLI::App& app) {
  auto* sub = app.add_subcommand("calibrate", "Calibration pipeline: a response-surface design of DEM lab tests, a quadratic "
                                               "fit, an inverse solve per layer target, DEM verification (cached, resumable)");
  auto* plan = new std::string;
  auto* out = new std::string("out/calibration");
  auto* workers = new int(0);
  sub->add_option("--plan", *plan, "calibration plan (TOML: [calibration], factors, targets)")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", *out, "output folder (its runs/ is the cache)");
  sub->add_option("--workers", *workers, "DEM runs at once (overrides the plan)")->check(CLI::Range(1, 256));
  sub->callback([=] { exit_code() = run_calibrate(*plan, *out, *workers); });
}

}  // namespace trench::apps
