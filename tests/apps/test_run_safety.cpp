// Runs that cannot finish and the file system (issue #23): the size estimate printed before a
// soil bin is built and the refusal beyond the available memory, without allocating; output
// folders that are not runs of this program left alone; an unwritable output folder and a full
// disk answered with a clear error, an earlier result untouched. The full disk and the read-only
// folder use small tmpfs mounts and need root (they are skipped with a message otherwise).
#include <catch2/catch.hpp>

#include <sys/mount.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "apps/cmd_trench.hpp"
#include "runs/run_estimate.hpp"
#include "runs/run_output.hpp"
#include "case_io/soil_bin_case.hpp"
#include "dem/soil_bin.hpp"
#include "tool/shovel.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// peak resident memory of this process so far, bytes (VmHWM)
double peak_rss() {
  std::ifstream f("/proc/self/status");
  std::string k;
  while (f >> k) {
    if (k == "VmHWM:") {
      double kb = 0;
      f >> kb;
      return kb * 1024;
    }
    std::string rest;
    std::getline(f, rest);
  }
  return 0;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("run_safety_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A tmpfs of `size` at `dir` (root only); false when it cannot be mounted.
struct Tmpfs {
  fs::path dir;
  bool ok = false;
  Tmpfs(const fs::path& d, const std::string& opts) : dir(d) {
    fs::create_directories(d);
    ok = ::geteuid() == 0 && ::mount("tmpfs", d.c_str(), "tmpfs", 0, opts.c_str()) == 0;
  }
  void remount_ro() { REQUIRE(::mount("tmpfs", dir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0); }
  ~Tmpfs() {
    if (ok) ::umount2(dir.c_str(), MNT_DETACH);
  }
};

// A small trench case on a prebuilt small bin (the e2e set-up, 10 mm particles).
struct SmallCase {
  fs::path dir, case_file;
  SmallCase() {
    dir = scratch("case");
    const char* bin_toml = R"(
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
seed = 3
[[soil_bin.layers]]
name = "surface"
top = 0.0
bottom = 0.04
[[soil_bin.layers]]
name = "deep"
top = 0.04
bottom = 0.08
)";
    std::ofstream(dir / "bin.toml") << bin_toml;
    trench::cases::SoilBinCase sc;
    trench::cases::load_soil_bin_case((dir / "bin.toml").string(), sc);
    dem::Simulation sim;
    dem::build_soil_bin(sc.spec, sim, nullptr);
    dem::save_soil_bin((dir / "bin.bin").string(), sim, nullptr, sc.spec);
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
    sp.subdivisions = 1;
    tool::write_stl_binary((dir / "shovel.stl").string(), tool::make_shovel(sp));
    std::ostringstream os;
    os << bin_toml << "[tool]\nmesh = \"" << (dir / "shovel.stl").string() << "\"\ndepth = 0.03\n"
       << "[trench]\nspeed_kmh = 5.0\nstart_x = -0.003\naccel_distance = 0.03\nhold_distance = 0.05\n"
       << "decel_distance = 0.03\nsettle_after = 0.005\nsoil_bin_file = \"" << (dir / "bin.bin").string() << "\"\n"
       << "[measure]\nstations = 2\nseed = 2\nhalf_window = 0.015\n[output]\npictures = false\n";
    case_file = dir / "case.toml";
    std::ofstream(case_file) << os.str();
  }
  trench::apps::TrenchOptions options(const fs::path& out) const {
    trench::apps::TrenchOptions o;
    o.case_path = case_file.string();
    o.out_dir = out.string();
    o.pictures = false;
    return o;
  }
};

SmallCase& small_case() {
  static SmallCase c;
  return c;
}

// An earlier, complete run folder of this program.
void earlier_run(const fs::path& d) {
  fs::create_directories(d);
  std::ofstream(d / "summary.json") << "{\"complete\": true, \"draft_force_N\": 1.5}\n";
  std::ofstream(d / trench::kRunMarker) << "trench-simulation run folder\n";
}

}  // namespace

// --- runs that cannot finish ---------------------------------------------------------------

TEST_CASE("run_estimate_paper_bin_is_about_ten_million_particles", "[safety][estimate]") {
  const dem::SoilBinSpec spec = dem::SoilBinSpec::paper_defaults();
  const trench::RunEstimate e = trench::estimate_soil_bin_run(spec, 0.5);
  std::printf("paper bin estimate: %s\n", e.text().c_str());
  CHECK(e.particles > 5e6);
  CHECK(e.particles < 2e7);
  CHECK(e.bytes > 1e9);
  CHECK(e.dt > 0);
  CHECK(e.seconds > 3600);   // hours, not seconds
}

TEST_CASE("run_trench_case_of_only_soil_bin_prints_the_estimate_and_is_refused_beyond_memory", "[safety][estimate]") {
  // the paper's bin from a case that is only [soil_bin], on a machine with 4 GiB available
  const fs::path d = scratch("only_bin");
  std::ofstream(d / "case.toml") << "[soil_bin]\nthreads = 2\n";
  ::setenv("TRENCH_MEM_AVAILABLE", std::to_string(4.0 * 1024 * 1024 * 1024).c_str(), 1);
  trench::apps::TrenchOptions o;
  o.case_path = (d / "case.toml").string();
  o.out_dir = (d / "out").string();
  o.pictures = false;
  const double rss0 = peak_rss();
  REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("particles") && Catch::Contains("available") &&
                                                       Catch::Contains("--allow-large"));
  ::unsetenv("TRENCH_MEM_AVAILABLE");
  CHECK(peak_rss() - rss0 < 64e6);            // nothing allocated for the particles
  CHECK_FALSE(fs::exists(d / "out.partial"));   // nor anything written
  CHECK_FALSE(fs::exists(d / "out"));
}

TEST_CASE("run_trench_case_asking_for_1e8_particles_is_refused_without_allocating", "[safety][estimate]") {
  // the paper's layers in a 10 x 4 m bin of 2.5 mm particles (about 7e8 particles), and a 16 x 3 m
  // one of 5 mm (about 1e8): both refused on the machine's real available memory
  for (const char* bin : {"length = 10.0\nwidth = 4.0\n", "length = 16.0\nwidth = 3.0\ncoarse_grain_diameter = 0.005\n"}) {
    const fs::path d = scratch("huge");
    std::ofstream(d / "case.toml") << "[soil_bin]\n" << bin;
    trench::cases::TrenchCase tc;
    trench::cases::load_trench_case((d / "case.toml").string(), tc);
    const trench::RunEstimate e = trench::estimate_soil_bin_run(tc.spec, 1.0);
    INFO(e.text());
    CHECK(e.particles > 0.9e8);
    trench::apps::TrenchOptions o;
    o.case_path = (d / "case.toml").string();
    o.out_dir = (d / "out").string();
    o.pictures = false;
    const double rss0 = peak_rss();
    REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("more memory than this machine has available"));
    CHECK(peak_rss() - rss0 < 64e6);
    CHECK_FALSE(fs::exists(d / "out.partial"));
  }
}

// --- the file system --------------------------------------------------------------------------

TEST_CASE("output_folder_that_is_not_a_run_is_left_alone", "[safety][fs]") {
  const fs::path d = scratch("not_a_run");
  std::ofstream(d / "precious.txt") << "keep me\n";
  // the trench run refuses it before any work
  auto o = small_case().options(d);
  REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("not a run of trench-simulation"));
  CHECK(slurp(d / "precious.txt") == "keep me\n");
  CHECK_FALSE(fs::exists(d.string() + ".partial"));
  // so do the commands with a RunOutput (soil-bin, lab, scene, diagnose)
  REQUIRE_THROWS_WITH(trench::RunOutput(d), Catch::Contains("not a run of trench-simulation"));
  CHECK(slurp(d / "precious.txt") == "keep me\n");
  // a file in the way
  const fs::path f = d / "afile";
  std::ofstream(f) << "x";
  REQUIRE_THROWS_WITH(trench::RunOutput(f), Catch::Contains("not a folder"));
  // DIR.partial that is not an unfinished run
  const fs::path out2 = scratch("p") / "out";
  fs::create_directories(out2.string() + ".partial");
  std::ofstream(out2.string() + ".partial/notes.txt") << "mine\n";
  REQUIRE_THROWS_WITH(trench::apps::run_trench(small_case().options(out2)), Catch::Contains("not an unfinished run"));
  CHECK(slurp(out2.string() + ".partial/notes.txt") == "mine\n");
}

TEST_CASE("run_replaces_an_earlier_run_and_an_empty_folder", "[safety][fs]") {
  const fs::path d = scratch("earlier") / "out";
  earlier_run(d);
  REQUIRE(trench::apps::run_trench(small_case().options(d)) == 0);
  CHECK(slurp(d / "summary.json").find("\"draft_force_N\": 1.5") == std::string::npos);   // the new run
  CHECK(fs::exists(d / trench::kRunMarker));
  CHECK(fs::exists(d / "force.csv"));
  for (const auto& e : fs::directory_iterator(d.parent_path()))   // no aside copy left
    CHECK(e.path().filename().string().find(".old-") == std::string::npos);
  // an empty folder is fine too (RunOutput)
  const fs::path e = scratch("empty") / "out";
  fs::create_directories(e);
  {
    trench::RunOutput ro(e);
    trench::write_file_atomic(ro.file("a.txt"), "a\n");
    ro.commit();
  }
  CHECK(slurp(e / "a.txt") == "a\n");
}

TEST_CASE("full_disk_is_a_clear_error_and_loses_no_earlier_result", "[safety][fs]") {
  const fs::path m = scratch("full") / "mnt";
  Tmpfs t(m, "size=16k");
  if (!t.ok) {
    WARN("skipped: cannot mount a tmpfs (needs root and mount rights) for the full-disk test");
    return;
  }
  // 1. write_file_atomic: the old file stays, no temporary left
  std::ofstream(m / "kept.txt") << "old\n";
  REQUIRE_THROWS_WITH(trench::write_file_atomic(m / "kept.txt", std::string(64 * 1024, 'x')),
                      Catch::Contains("No space left on device") && Catch::Contains("kept.txt"));
  CHECK(slurp(m / "kept.txt") == "old\n");
  CHECK_FALSE(fs::exists(m / "kept.txt.tmp"));
  fs::remove(m / "kept.txt");
  // 2. a trench run whose outputs do not fit, over an earlier run: clear error, earlier run intact
  const fs::path out = m / "out";
  earlier_run(out);
  const std::string before = slurp(out / "summary.json");
  REQUIRE_THROWS_WITH(trench::apps::run_trench(small_case().options(out)), Catch::Contains("No space left on device"));
  CHECK(slurp(out / "summary.json") == before);
  // 3. a checkpoint that does not fit (interrupted after 5 steps): clear error, earlier run intact
  fs::remove_all(out.string() + ".partial");
  auto o = small_case().options(out);
  o.stop_after_steps = 5;
  REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("No space left on device"));
  CHECK(slurp(out / "summary.json") == before);
  CHECK_FALSE(fs::exists(out.string() + ".partial/checkpoint.bin.tmp"));
}

TEST_CASE("unwritable_output_folder_is_a_clear_error_before_any_work", "[safety][fs]") {
  const fs::path m = scratch("ro") / "mnt";
  Tmpfs t(m, "size=64k");
  if (t.ok) {
    earlier_run(m / "out");
    t.remount_ro();
  } else if (::geteuid() != 0) {
    fs::permissions(m, fs::perms::owner_read | fs::perms::owner_exec);   // permissions bind a non-root user
  } else {
    WARN("skipped: root ignores permissions and no read-only tmpfs can be mounted here");
    return;
  }
  REQUIRE_THROWS_WITH(trench::apps::run_trench(small_case().options(m / "out")),
                      Catch::Contains("cannot") && Catch::Contains(m.string()));
  // refused up front, before any work: with a case whose soil-bin state file is missing, a check
  // made after loading the bin would report the missing file instead (no timing involved)
  {
    std::ifstream in(small_case().case_file);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string bin = (small_case().dir / "bin.bin").string();
    text.replace(text.find(bin), bin.size(), (small_case().dir / "missing.bin").string());
    const fs::path c = scratch("ro_case") / "case.toml";
    std::ofstream(c) << text;
    auto o = small_case().options(m / "out");
    o.case_path = c.string();
    REQUIRE_THROWS_WITH(trench::apps::run_trench(o), Catch::Contains("cannot") && Catch::Contains(m.string()) &&
                                                         !Catch::Contains("missing.bin"));
  }
  REQUIRE_THROWS_WITH(trench::RunOutput(m / "other"), Catch::Contains("cannot"));
  if (t.ok) CHECK(fs::exists(m / "out" / "summary.json"));
  if (!t.ok) fs::permissions(m, fs::perms::owner_all);
}
