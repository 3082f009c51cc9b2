// A resumed trench run writes the same bytes as the uninterrupted one (issue #23): force.csv,
// profiles.csv and every number of summary.json but the wall-clock ones, after interruptions
// before the data zone, in it (a resumed run interrupted again), by a SIGTERM while the outputs
// are written, and by real SIGINT / SIGTERM sent to a child `trench-simulation run`; at 1 and 2
// threads (with the threaded paths forced on: the bin is smaller than their default thresholds).
//
// The set-up is the e2e test's (tests/apps/test_trench_e2e.cpp): a 0.24 x 0.20 x 0.08 m bin of
// 10 mm particles, three layers with JKR cohesion, a 70 mm shovel; a shorter track.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apps/cmd_trench.hpp"
#include "case_io/soil_bin_case.hpp"
#include "dem/hash.hpp"
#include "dem/soil_bin.hpp"
#include "tool/shovel.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

const char* kSoilBin = R"(
[soil_bin]
length = 0.24
width = 0.20
depth = 0.08
coarse_grain_diameter = 0.010
settle_speed = 0.02
resettle_time = 0.01
relax_time = 0.01
overfill_height = 0.012
form_bonds = false
threads = 1
seed = 3
[[soil_bin.layers]]
name = "surface"
top = 0.0
bottom = 0.02
[[soil_bin.layers]]
name = "middle"
top = 0.02
bottom = 0.05
[[soil_bin.layers]]
name = "deep"
top = 0.05
bottom = 0.08
)";

// Everything of summary.json that must not differ: all but the wall-clock times and the flag
// saying the run was resumed.
json comparable(json j) {
  j.erase("wall_seconds");
  j.erase("resumed");
  if (j.contains("simulation")) j["simulation"].erase("stage_seconds");
  return j;
}

struct Setup {
  fs::path dir, bin, mesh, case_file;
  Setup() {
    dir = fs::temp_directory_path() / ("trench_resume_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    tool::ShovelParams sp;
    sp.width = 0.07;
    sp.depth = 0.05;
    sp.share_length = 0.045;
    sp.wing_chord = 0.015;
    sp.thickness = 0.004;
    sp.edge_thickness = 0.0012;
    sp.shank_thickness = 0.007;
    sp.shank_offset = 0.012;
    sp.shank_length = 0.03;
    sp.shank_nose = 0.008;
    sp.shank_top = 0.06;
    sp.subdivisions = 2;
    mesh = dir / "shovel_small.stl";
    tool::write_stl_binary(mesh.string(), tool::make_shovel(sp));
    const fs::path sb_case = dir / "bin.toml";
    std::ofstream(sb_case) << kSoilBin;
    trench::cases::SoilBinCase sc;
    trench::cases::load_soil_bin_case(sb_case.string(), sc);
    dem::Simulation sim;
    dem::build_soil_bin(sc.spec, sim, nullptr);
    bin = dir / "soil_bin.bin";
    dem::save_soil_bin(bin.string(), sim, nullptr, sc.spec);
    std::ostringstream os;
    os << kSoilBin << R"(
[tool]
mesh = ")" << mesh.string() << R"("
depth = 0.045
[trench]
speed_kmh = 5.0
start_x = -0.003
accel_distance = 0.03
hold_distance = 0.07
decel_distance = 0.03
settle_after = 0.01
sample_interval = 0.001
soil_bin_file = ")" << bin.string() << R"("
[measure]
stations = 3
seed = 2
half_window = 0.015
[output]
pictures = false
log_every = 0.2
)";
    case_file = dir / "case.toml";
    std::ofstream(case_file) << os.str();
  }
  ~Setup() {
    if (!std::getenv("TRENCH_RESUME_KEEP")) fs::remove_all(dir);
  }
  trench::apps::TrenchOptions options(const std::string& name, int threads) const {
    trench::apps::TrenchOptions o;
    o.case_path = case_file.string();
    o.out_dir = (dir / name).string();
    o.pictures = false;
    o.threads = threads;
    if (threads > 1) o.parallel_min = 1;   // the threaded paths, in DEM and tool, for this small bin
    return o;
  }
};

Setup& setup() {
  static Setup s;
  return s;
}

struct Result {
  std::string force, profiles;
  json summary;
};
Result read_result(const fs::path& d) {
  REQUIRE(fs::exists(d / "summary.json"));
  return {slurp(d / "force.csv"), slurp(d / "profiles.csv"), json::parse(slurp(d / "summary.json"))};
}

void same_as(const Result& a, const Result& b) {
  CHECK(a.force.size() > 1000);
  CHECK(a.force == b.force);
  CHECK(a.profiles.size() > 100);
  CHECK(a.profiles == b.profiles);
  const json ca = comparable(a.summary), cb = comparable(b.summary);
  if (ca != cb) {
    // name the first differing entries
    const json d = json::diff(ca, cb);
    FAIL_CHECK("summary.json differs: " << d.dump().substr(0, 2000));
  }
  CHECK(ca == cb);
}

// The uninterrupted reference run, once per thread count.
const Result& reference(int threads) {
  static std::map<int, Result> refs;
  auto it = refs.find(threads);
  if (it != refs.end()) return it->second;
  Setup& S = setup();
  const auto o = S.options("ref" + std::to_string(threads), threads);
  REQUIRE(trench::apps::run_trench(o) == 0);
  Result r = read_result(o.out_dir);
  std::printf("trench resume: reference at %d thread(s): %lld steps, draft %.4f N\n", threads,
              r.summary["steps"].get<long long>(), r.summary["draft_force_N"].get<double>());
  CHECK_FALSE(r.summary["resumed"].get<bool>());
  return refs.emplace(threads, std::move(r)).first->second;
}

void interrupted_runs(int threads) {
  Setup& S = setup();
  const Result& ref = reference(threads);
  const long long steps = ref.summary["steps"].get<long long>();
  const long long zone_steps = ref.summary["data_zone"]["steps"].get<long long>();
  const long long before_zone = (steps - zone_steps) / 4;   // in the acceleration
  const long long in_zone = before_zone + zone_steps;        // well inside the data zone
  REQUIRE(before_zone > 10);
  const std::string name = "cut" + std::to_string(threads);
  // 1. interrupted before the data zone
  auto o = S.options(name, threads);
  o.stop_after_steps = before_zone;
  REQUIRE(trench::apps::run_trench(o) == 130);
  REQUIRE(fs::exists(o.out_dir + ".partial/checkpoint.bin"));
  REQUIRE_FALSE(fs::exists(o.out_dir));
  // 2. resumed and interrupted again in the data zone (the step count goes on over the resume)
  o.resume = true;
  o.stop_after_steps = in_zone;
  REQUIRE(trench::apps::run_trench(o) == 130);
  // 3. resumed and hit by a SIGTERM while the outputs are written: they are completed first
  o.stop_after_steps = 0;
  o.raise_at_output = SIGTERM;
  REQUIRE(trench::apps::run_trench(o) == 0);
  REQUIRE_FALSE(fs::exists(o.out_dir + ".partial"));
  REQUIRE_FALSE(fs::exists(fs::path(o.out_dir) / "checkpoint.bin"));
  // 4. a --resume now finds the run complete and leaves it as it is
  o.raise_at_output = 0;
  const std::string before = slurp(fs::path(o.out_dir) / "summary.json");
  REQUIRE(trench::apps::run_trench(o) == 0);
  CHECK(slurp(fs::path(o.out_dir) / "summary.json") == before);
  const Result r = read_result(o.out_dir);
  CHECK(r.summary["resumed"].get<bool>());
  same_as(r, ref);
}

// --- real signals through a child process -------------------------------------------------

struct Child {
  pid_t pid = -1;
  int err = -1;   // read end of its stderr
  std::string log;
};

Child spawn(const std::vector<std::string>& args) {
  int p[2];
  REQUIRE(::pipe(p) == 0);
  Child c;
  c.pid = ::fork();
  REQUIRE(c.pid >= 0);
  if (c.pid == 0) {
    ::dup2(p[1], 2);
    ::close(p[0]);
    ::close(p[1]);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  ::close(p[1]);
  c.err = p[0];
  return c;
}

// Reads the child's stderr until `what` appears (true) or it closes (false).
bool wait_for(Child& c, const std::string& what) {
  char buf[4096];
  while (c.log.find(what) == std::string::npos) {
    const ssize_t n = ::read(c.err, buf, sizeof buf);
    if (n <= 0) return false;
    c.log.append(buf, static_cast<std::size_t>(n));
  }
  return true;
}

int finish(Child& c) {
  char buf[4096];
  ssize_t n;
  while ((n = ::read(c.err, buf, sizeof buf)) > 0) c.log.append(buf, static_cast<std::size_t>(n));
  ::close(c.err);
  int status = 0;
  REQUIRE(::waitpid(c.pid, &status, 0) == c.pid);
  INFO(c.log);
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

void signalled_runs(int threads) {
  Setup& S = setup();
  const Result& ref = reference(threads);
  const fs::path out = S.dir / ("sig" + std::to_string(threads));
  const std::vector<std::string> base = {TRENCH_CLI, "run", "--case", S.case_file.string(), "--out", out.string(),
                                         "--no-pictures", "--threads", std::to_string(threads)};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  // the CLI has no hook for the threaded paths' thresholds: with 2 threads the child and the
  // reference would differ, so the signalled runs compare at 1 thread only (see the report)
  REQUIRE(threads == 1);
  // SIGINT once the run loop reports progress, then SIGTERM in the resumed run, then a resume to the end
  int k = 0;
  for (int sig : {SIGINT, SIGTERM}) {
    Child c = spawn(k == 0 ? base : with({"--resume"}));
    // a progress line of the trench loop (not of the start-up), then a little later the signal
    const bool running = wait_for(c, "\ntrench ");
    REQUIRE(running);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(c.pid, sig);
    const int rc = finish(c);
    INFO(c.log);
    REQUIRE(rc == 130);
    CHECK(c.log.find("checkpoint written") != std::string::npos);
    REQUIRE(fs::exists(out.string() + ".partial/checkpoint.bin"));
    ++k;
  }
  Child c = spawn(with({"--resume"}));
  REQUIRE(finish(c) == 0);
  const Result r = read_result(out);
  CHECK(r.summary["resumed"].get<bool>());
  same_as(r, ref);
}

}  // namespace

TEST_CASE("trench_resume_bit_for_bit_1_thread", "[trench][resume]") { interrupted_runs(1); }

TEST_CASE("trench_resume_bit_for_bit_2_threads", "[trench][resume]") { interrupted_runs(2); }

TEST_CASE("trench_resume_after_sigint_and_sigterm", "[trench][resume]") { signalled_runs(1); }

TEST_CASE("trench_resume_refuses_an_old_checkpoint", "[trench][resume]") {
  // a checkpoint of the previous format (trench-run-1, no rigid world or tool state) is refused
  // with a clear message, not resumed inexactly
  Setup& S = setup();
  auto o = S.options("old", 1);
  o.stop_after_steps = 20;
  REQUIRE(trench::apps::run_trench(o) == 130);
  const fs::path ck = o.out_dir + ".partial/checkpoint.bin";
  // rewrite its trench-run magic in place (same length) and fix the checksum
  std::string b = slurp(ck);
  const std::string from = "trench-run-2", to = "trench-run-1";
  const auto at = b.find(from);
  REQUIRE(at != std::string::npos);
  b.replace(at, from.size(), to);
  // the state file's checksum (dem/checkpoint.cpp: FNV-1a with its own basis) over the payload
  std::uint64_t len = 0;
  std::memcpy(&len, b.data() + 12, 8);
  const std::uint64_t h = dem::fnv1a(std::string_view(b).substr(20, len), 1469598103934665603ULL);
  std::memcpy(b.data() + 20 + len, &h, 8);
  std::ofstream(ck, std::ios::binary) << b;
  o.resume = true;
  o.stop_after_steps = 0;
  REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("older version") && Catch::Contains("without --resume"));
}
