// The run cache that `calibrate` and `validate` share (runs/run_cache.hpp, issue #23): a cached run
// becomes visible only when complete. The "DEM runs" here are /bin/sh scripts that act like the
// child `lab`/`run` commands: they write their output into a temporary sibling of DIR/out and
// rename it when done, or are killed half-way (SIGKILL, as by Ctrl-C or the OOM killer).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "runs/run_cache.hpp"

namespace fs = std::filesystem;
using namespace trench::runs;

namespace {

struct Dir {
  fs::path p;
  Dir() {
    p = fs::temp_directory_path() / ("trench_run_cache_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~Dir() { fs::remove_all(p); }
};

std::string read(const fs::path& f) {
  std::ifstream s(f);
  std::stringstream ss;
  ss << s.rdbuf();
  return ss.str();
}

// The child: `sh -c SCRIPT sh DIR`; $1 is the run folder.
const char* kInterrupted =   // half of its output written, then killed
    "mkdir -p \"$1/.out.partial-$$\" && printf 'lab: filling\\n' && printf '{\"angle_deg\": 2' > \"$1/.out.partial-$$/summary.json\" && "
    "mkdir -p \"$1/out.partial\" && printf 'ckpt' > \"$1/out.partial/checkpoint.bin\" && kill -KILL $$";
const char* kFinishes =   // writes its output and renames it into place
    "mkdir -p \"$1/.out.partial-$$\" && printf '{\"angle_deg\": 27.5}' > \"$1/.out.partial-$$/summary.json\" && "
    "mv \"$1/.out.partial-$$\" \"$1/out\"";
const char* kDoesNotFinish = "printf 'error: lab: fill did not settle after 400000 steps\\n'; exit 1";

std::vector<CachedJob> jobs_in(const fs::path& root, const char* script) {
  std::vector<CachedJob> jobs;
  for (const auto& [label, may_fail] : {std::pair<std::string, bool>{"verify surface", true}, {"design 1", false}}) {
    const fs::path dir = root / "runs" / (label == "design 1" ? "h_design" : "h_verify");
    jobs.push_back({label, dir, "[lab]\nlabel = \"" + label + "\"\n", {"-c", script, "sh", dir.string()}, 1.0, may_fail});
  }
  return jobs;
}

}  // namespace

TEST_CASE("run_cache_an_interrupted_child_run_is_neither_reused_nor_reported_and_is_recomputed", "[runs][issue23]") {
  Dir d;
  std::vector<std::size_t> todo;
  int reported = 0;
  auto count = [&](std::size_t, const CachedRun&, const std::string&) { ++reported; };

  // 1. both runs are killed half-way
  std::vector<CachedJob> jobs = jobs_in(d.p, kInterrupted);
  std::vector<CachedRun> runs = resolve_cached(jobs, todo, count);
  REQUIRE(todo.size() == 2);
  CHECK(read(jobs[0].dir / "case.toml") == jobs[0].case_text);
  run_pending("/bin/sh", jobs, todo, 2, runs, {});
  for (std::size_t i = 0; i < 2; ++i) {
    INFO(jobs[i].label);
    CHECK(runs[i].state == RunState::failed);   // not "did not finish": an interruption is no result
    CHECK(runs[i].interrupted);
    CHECK_FALSE(fs::exists(jobs[i].dir / kNotFinished));
    CHECK_FALSE(fs::exists(jobs[i].dir / "out"));
    CHECK(look_up(jobs[i].dir, jobs[i].may_fail).state == CacheState::none);
  }
  // what the interrupted runs left behind
  bool partial = false;
  for (const auto& e : fs::directory_iterator(jobs[0].dir)) partial |= e.path().filename().string().rfind(".out.partial-", 0) == 0;
  CHECK(partial);
  CHECK(fs::exists(jobs[0].dir / "out.partial" / "checkpoint.bin"));

  // 2. the next run of the command: nothing reused or reported, the leftovers removed, both recomputed
  jobs = jobs_in(d.p, kFinishes);
  runs = resolve_cached(jobs, todo, count);
  CHECK(reported == 0);
  REQUIRE(todo.size() == 2);
  for (const auto& e : fs::directory_iterator(jobs[0].dir))
    CHECK(e.path().filename().string().rfind(".out.partial-", 0) != 0);
  CHECK_FALSE(fs::exists(jobs[0].dir / "out.partial"));
  run_pending("/bin/sh", jobs, todo, 2, runs, {});
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(runs[i].state == RunState::finished);
    CHECK_FALSE(runs[i].cached);
    CHECK(read(jobs[i].dir / "out" / "summary.json") == "{\"angle_deg\": 27.5}");
  }

  // 3. and only now from the cache
  runs = resolve_cached(jobs, todo, count);
  CHECK(todo.empty());
  CHECK(reported == 2);
  CHECK(runs[0].cached);
  CHECK(runs[0].state == RunState::finished);
}

TEST_CASE("run_cache_a_run_that_ends_by_itself_unfinished_is_recorded_only_when_it_may_fail", "[runs]") {
  Dir d;
  std::vector<std::size_t> todo;
  std::vector<CachedJob> jobs = jobs_in(d.p, kDoesNotFinish);
  std::vector<CachedRun> runs = resolve_cached(jobs, todo);
  run_pending("/bin/sh", jobs, todo, 1, runs, {});
  CHECK(runs[0].state == RunState::not_finished);
  CHECK_FALSE(runs[0].interrupted);
  CHECK(runs[0].error == "lab: fill did not settle after 400000 steps");
  CHECK(read(jobs[0].dir / kNotFinished) == "lab: fill did not settle after 400000 steps\n");
  CHECK(runs[1].state == RunState::failed);   // a design run may not fail: nothing recorded
  CHECK_FALSE(runs[1].interrupted);
  CHECK_FALSE(fs::exists(jobs[1].dir / kNotFinished));
  // the next run: the mark is the cached result of the may_fail run, the other one is run again
  runs = resolve_cached(jobs, todo);
  REQUIRE(todo.size() == 1);
  CHECK(todo[0] == 1);
  CHECK(runs[0].cached);
  CHECK(runs[0].state == RunState::not_finished);
  CHECK(runs[0].error == "lab: fill did not settle after 400000 steps");
}

TEST_CASE("run_cache_look_up_takes_only_a_renamed_output_folder", "[runs][issue23]") {
  Dir d;
  const fs::path dir = d.p / "runs" / "h";
  fs::create_directories(dir / ".out.partial-123");
  fs::create_directories(dir / "out.partial");
  std::ofstream(dir / "case.toml") << "[lab]\nlay";   // half-written by an older version
  std::ofstream(dir / ".out.partial-123" / "summary.json") << "{\"angle_deg\": 27.5}";   // complete, but never renamed
  std::ofstream(dir / "out.partial" / "summary.json") << "{\"angle_deg\": 27.5}";
  CHECK(look_up(dir, true).state == CacheState::none);
  fs::create_directories(dir / "out");   // an output folder without its summary
  CHECK(look_up(dir, true).state == CacheState::none);
  prepare(dir, "[lab]\nlayer = \"surface\"\n");
  CHECK(fs::is_empty(dir) == false);
  CHECK_FALSE(fs::exists(dir / ".out.partial-123"));
  CHECK_FALSE(fs::exists(dir / "out.partial"));
  CHECK_FALSE(fs::exists(dir / "out"));
  CHECK(read(dir / "case.toml") == "[lab]\nlayer = \"surface\"\n");
  std::ofstream(dir / kNotFinished) << "a mark\n";
  CHECK(look_up(dir, false).state == CacheState::none);   // a mark counts only for a run that may fail
  CHECK(look_up(dir, true).state == CacheState::not_finished);
  CHECK(look_up(dir, true).error == "a mark");
}
