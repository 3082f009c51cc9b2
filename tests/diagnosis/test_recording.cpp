#include "diagnosis/recording.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace diagnosis;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {

// A fresh, empty folder under the system temp directory, removed at the end of the scope.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("trench-diag-" + std::to_string(::getpid()) + "-" + tag);
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void put(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// A recording with numbers that need all 17 digits, repeated x (standstill), a speed column,
// text that needs quoting, and a lab row without normal stress.
Recording sample_recording() {
  Recording r;
  Conditions& c = r.conditions;
  c.name = "field run \"3\", rig B\\east";
  c.source = "synthetic; tab\there";
  c.depth = 0.18;
  c.nominal_speed = 5.0 / 3.6;
  c.bin_length = 1.2;
  c.zone_x0 = 0.3;
  c.zone_x1 = 0.9;
  c.stations = {0.4, 0.6 + 1e-9, 0.8};
  c.noise_force = 12.5;
  c.noise_profile = 1.0 / 3.0 * 1e-3;
  ForceSeries& f = r.force;
  f.speed.emplace();
  for (int i = 0; i < 900; ++i) {
    const double x = (i < 5 ? 0.0 : (i - 5) * 1.1 / 894.0);
    f.x.push_back(x);
    f.t.push_back(0.1 + i * 1e-3 + 1e-13 * i * i);
    f.fx.push_back(1000.0 + 200.0 * std::sin(7.3 * x) + 1.0 / (i + 3.0));
    f.fz.push_back(-150.0 / 7.0 + std::cos(i * 0.37));
    f.speed->push_back(i < 5 ? 0.0 : 1.3888888888888888 + 1e-3 * std::sin(i * 0.1));
  }
  for (double s : c.stations) {
    StationProfile p;
    p.station_x = s;
    for (int j = 0; j <= 120; ++j) {
      const double y = -0.3 + j * 0.005;
      p.y.push_back(y);
      p.z.push_back(std::abs(y) < 0.08 ? -0.18 + 1e-4 * s : 0.02 * std::exp(-std::pow((std::abs(y) - 0.12) / 0.03, 2)));
    }
    r.profiles.push_back(p);
  }
  r.lab.push_back({"1", "direct_shear", 25.0, 31.5 / 3.0});
  r.lab.push_back({"top, loose \"A\"", "angle_of_repose", std::nullopt, 38.2});
  return r;
}

void require_equal(const Recording& a, const Recording& b) {
  const Conditions &x = a.conditions, &y = b.conditions;
  CHECK(x.name == y.name);
  CHECK(x.source == y.source);
  CHECK(x.depth == y.depth);
  CHECK(x.nominal_speed == y.nominal_speed);
  CHECK(x.bin_length == y.bin_length);
  CHECK(x.zone_x0 == y.zone_x0);
  CHECK(x.zone_x1 == y.zone_x1);
  CHECK(x.stations == y.stations);
  CHECK(x.noise_force == y.noise_force);
  CHECK(x.noise_profile == y.noise_profile);
  CHECK(a.force.x == b.force.x);
  CHECK(a.force.t == b.force.t);
  CHECK(a.force.fx == b.force.fx);
  CHECK(a.force.fz == b.force.fz);
  CHECK(a.force.speed == b.force.speed);
  REQUIRE(a.profiles.size() == b.profiles.size());
  for (std::size_t s = 0; s < a.profiles.size(); ++s) {
    CHECK(a.profiles[s].station_x == b.profiles[s].station_x);
    CHECK(a.profiles[s].y == b.profiles[s].y);
    CHECK(a.profiles[s].z == b.profiles[s].z);
  }
  REQUIRE(a.lab.size() == b.lab.size());
  for (std::size_t i = 0; i < a.lab.size(); ++i) {
    CHECK(a.lab[i].layer == b.lab[i].layer);
    CHECK(a.lab[i].test == b.lab[i].test);
    CHECK(a.lab[i].normal_stress == b.lab[i].normal_stress);
    CHECK(a.lab[i].value == b.lab[i].value);
  }
}

// A small valid recording as text, edited by each refusal case.
const char* kToml =
    "[recording]\n"                       // 1
    "name = \"t\"\n"                      // 2
    "[conditions]\n"                      // 3
    "depth_m = 0.18\n"                    // 4
    "nominal_speed_mps = 1.4\n"           // 5
    "bin_length_m = 1.0\n"                // 6
    "data_zone_m = [0.2, 0.8]\n"          // 7
    "stations_m = [0.3, 0.7]\n";          // 8

std::string force_csv() {
  std::string s = "x_m,t_s,fx_N,fz_N\n";
  for (int i = 0; i <= 10; ++i)
    s += std::to_string(0.1 * i) + "," + std::to_string(0.05 * i) + ",1000," + "-50\n";
  return s;
}

const char* kProfiles =
    "station_x_m,y_m,z_m\n"
    "0.3,-0.1,0.0\n"
    "0.3,0.0,-0.18\n"
    "0.3,0.1,0.01\n"
    "0.7,0.1,0.0\n"      // any row order: sorted by y on loading
    "0.7,-0.1,0.0\n"
    "0.7,0.0,-0.17\n";

struct Folder {
  TempDir dir;
  explicit Folder(const std::string& tag) : dir(tag) {
    put(dir.path / "recording.toml", kToml);
    put(dir.path / "force.csv", force_csv());
    put(dir.path / "profiles.csv", kProfiles);
  }
  std::string file(const char* name) const { return (dir.path / name).string(); }
  void set(const char* name, const std::string& text) const { put(dir.path / name, text); }
  Recording load() const { return load_recording(dir.path); }
};

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  REQUIRE(i != std::string::npos);
  return s.replace(i, from.size(), to);
}

}  // namespace

TEST_CASE("recording: the small text folder loads", "[diagnosis][recording]") {
  Folder f("ok");
  const Recording r = f.load();
  CHECK(r.conditions.name == "t");
  CHECK(r.conditions.depth == 0.18);
  CHECK(r.conditions.zone_x1 == 0.8);
  CHECK(!r.conditions.noise_force);
  CHECK(r.force.size() == 11);
  CHECK(!r.force.speed);
  REQUIRE(r.profiles.size() == 2);
  CHECK(r.profiles[1].station_x == 0.7);
  CHECK(r.profiles[1].y == std::vector<double>{-0.1, 0.0, 0.1});
  CHECK(r.profiles[1].z == std::vector<double>{0.0, -0.17, 0.0});
  CHECK(r.lab.empty());
  CHECK(find_station(r, 0.7 + 1e-7) == 1);
  CHECK(find_station(r, 0.5) == -1);

  // columns in any order, the optional speed column, lab.csv with an empty normal stress
  f.set("force.csv", "fz_N,speed_mps,t_s,x_m,fx_N\n-50,1.4,0,0,1000\n-50,1.4,0.1,0.3,1000\n"
                     "-50,1.4,0.2,0.5,1000\n-50,1.4,0.3,0.7,1000\n");
  f.set("lab.csv", "layer,test,normal_stress_kPa,value\n1,direct_shear,25,12.5\n\"2, deep\",aor,,35\n");
  const Recording q = f.load();
  CHECK(q.force.x == std::vector<double>{0, 0.3, 0.5, 0.7});
  REQUIRE(q.force.speed);
  CHECK(q.force.speed->at(2) == 1.4);
  REQUIRE(q.lab.size() == 2);
  CHECK(q.lab[1].layer == "2, deep");
  CHECK(!q.lab[1].normal_stress);
  CHECK(q.lab[0].normal_stress == 25.0);
}

TEST_CASE("recording: write and load round-trip exactly", "[diagnosis][recording]") {
  TempDir t("rt");
  const fs::path dir = t.path / "rec";
  const Recording r = sample_recording();
  write_recording(r, dir);
  const Recording q = load_recording(dir);
  require_equal(r, q);
  CHECK(fs::exists(dir / "lab.csv"));

  // writing again replaces the folder; nothing is left beside it
  Recording r2 = r;
  r2.lab.clear();
  r2.force.speed.reset();
  r2.conditions.noise_force.reset();
  r2.conditions.source.clear();
  write_recording(r2, dir);
  const Recording q2 = load_recording(dir);
  require_equal(r2, q2);
  CHECK(!fs::exists(dir / "lab.csv"));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(t.path)) {
    (void)e;
    ++entries;
  }
  CHECK(entries == 1);

  // an invalid recording is refused before anything is written
  Recording bad = r;
  bad.force.x[10] = bad.force.x[9] - 0.01;
  CHECK_THROWS_WITH(write_recording(bad, t.path / "bad"),
                    Contains("recording.force[10] 'x_m'") && Contains("non-decreasing"));
  CHECK(!fs::exists(t.path / "bad"));
  bad = r;
  bad.profiles[1].station_x = 0.6;
  CHECK_THROWS_WITH(validate_recording(bad), Contains("recording.profiles[1] 'station_x_m'"));
  bad = r;
  bad.conditions.depth = 180;
  CHECK_THROWS_WITH(validate_recording(bad), Contains("'depth_m'") && Contains("(0, 2] m"));
}

TEST_CASE("recording: recording.toml refusals name file, line and key", "[diagnosis][recording]") {
  Folder f("toml");
  const std::string toml = f.file("recording.toml");
  auto refuse = [&](const std::string& text, const std::string& what) {
    f.set("recording.toml", text);
    CHECK_THROWS_WITH(f.load(), Contains(what));
  };
  refuse(std::string(kToml) + "tool_depth = 3\n", toml + ":9:1: [conditions] unknown key 'tool_depth'");
  refuse(std::string(kToml) + "[rig]\nx = 1\n", toml + ":9:2: unknown key or table 'rig'");
  refuse(replace(kToml, "depth_m = 0.18\n", ""),
         toml + ":3:1: [conditions] key 'depth_m': expected a number (missing)");
  refuse(replace(kToml, "depth_m = 0.18", "depth_m = 180.0"),
         toml + ":4:11: [conditions] key 'depth_m': expected a tool depth in (0, 2] m (got 180");
  refuse(replace(kToml, "depth_m = 0.18", "depth_m = \"deep\""),
         toml + ":4:11: [conditions] key 'depth_m': expected a number (got");
  refuse(replace(kToml, "depth_m = 0.18", "depth_m = nan"), "key 'depth_m': expected a finite number");
  refuse(replace(kToml, "nominal_speed_mps = 1.4", "nominal_speed_mps = 25"),
         toml + ":5:21: [conditions] key 'nominal_speed_mps': expected a speed in (0, 20] m/s");
  refuse(replace(kToml, "[0.2, 0.8]", "[0.8, 0.2]"), toml + ":7:15: [conditions] key 'data_zone_m'");
  refuse(replace(kToml, "[0.2, 0.8]", "[0.2]"),
         toml + ":7:15: [conditions] key 'data_zone_m': expected an array of two numbers");
  refuse(replace(kToml, "[0.3, 0.7]", "[0.3, 1.7]"),
         toml + ":8:14: [conditions] key 'stations_m': station 2 = 1.7 m lies outside the bin [0, 1] m");
  refuse(replace(kToml, "[0.3, 0.7]", "[0.7, 0.3]"), "key 'stations_m': stations must be strictly increasing");
  refuse(replace(kToml, "name = \"t\"\n", ""), toml + ":1:1: [recording] key 'name': expected a string (missing)");
  refuse(replace(kToml, "[recording]\nname = \"t\"\n", ""), toml + ": missing table [recording]");
  refuse(std::string(kToml) + "[noise]\nprofile_m = 3.0\n",
         toml + ":10:13: [noise] key 'profile_m': expected a noise sd in (0, 2] m");
  refuse(std::string(kToml) + "[noise]\nforce_N = -1\n", "[noise] key 'force_N': expected a noise sd");
  refuse(replace(kToml, "depth_m = 0.18", "depth_m = = 0.18"), toml + ":4:");
  refuse(replace(kToml, "depth_m = 0.18", "depth_m = = 0.18"), "TOML syntax error");
  fs::remove(f.dir.path / "recording.toml");
  CHECK_THROWS_WITH(f.load(), Contains(toml + ": missing"));
}

TEST_CASE("recording: force.csv refusals name file, row and column", "[diagnosis][recording]") {
  Folder f("force");
  const std::string csv = f.file("force.csv");
  const std::string good = force_csv();
  auto refuse = [&](const std::string& text, const std::string& what) {
    f.set("force.csv", text);
    CHECK_THROWS_WITH(f.load(), Contains(what));
  };
  // data row 4 (line 5) is x = 0.3, t = 0.15
  refuse("x_m,t_s,fx_N\n0.3,0,1\n0.4,1,1\n0.5,2,1\n",
         csv + ": header row: the required column 'fz_N' is missing (expected x_m,t_s,fx_N,fz_N,[speed_mps])");
  refuse(replace(good, "x_m,t_s,fx_N,fz_N\n", "x_m,t_s,fx_N,fz_N,fy_N\n"),
         csv + ":2: expected 5 fields");
  {
    std::string s = "x_m,t_s,fx_N,fz_N,fy_N\n";
    for (int i = 0; i <= 10; ++i) s += std::to_string(0.1 * i) + "," + std::to_string(0.05 * i) + ",1,1,0\n";
    refuse(s, csv + ": header row: column 5 'fy_N' is not a known column (expected x_m,t_s,fx_N,fz_N,[speed_mps])");
  }
  refuse(replace(good, "0.300000,0.150000,1000", "0.300000,0.150000,nan"),
         csv + ":5: column 'fx_N' (3): NaN is not allowed");
  refuse(replace(good, "0.300000,0.150000,1000,-50", "0.300000,0.150000,1000,inf"),
         csv + ":5: column 'fz_N' (4): 'inf' is not finite");
  refuse(replace(good, "0.300000,0.150000,1000", "0.300000,0.150000,"), csv + ":5: column 'fx_N' (3): empty cell");
  refuse(replace(good, "0.300000,0.150000", "0.150000,0.150000"),
         csv + ":5: row 4, column 'x_m': travel x = 0.15 m is less than the previous row's 0.2 m");
  refuse(replace(good, "0.300000,0.150000", "0.300000,0.100000"),
         csv + ":5: row 4, column 't_s': time t = 0.1 s is not greater than the previous row's 0.1 s");
  refuse(replace(good, "0.300000,0.150000,1000", "0.300000,0.150000,2000000"),
         csv + ":5: row 4, column 'fx_N': |force| = 2e+06 N exceeds 1e+06 N");
  refuse(replace(good, "1.000000,0.500000", "1000.000000,0.500000"),
         csv + ":12: row 11, column 'x_m': travel x = 1000 m lies outside [-1, 2] m");
  refuse("x_m,t_s,fx_N,fz_N,speed_mps\n0.3,0,1,1,1.4\n0.4,1,1,1,5\n0.5,2,1,1,50\n",
         csv + ":4: row 3, column 'speed_mps': speed 50 m/s outside [0, 20] m/s");
  refuse("x_m,t_s,fx_N,fz_N\n0.0,0,1,1\n0.1,1,1,1\n0.9,2,1,1\n",
         csv + ": 0 force samples have x in the data zone [0.2, 0.8] m (" + f.file("recording.toml") +
             ":7:15: [conditions] key 'data_zone_m'); expected at least 3");
  refuse("x_m,t_s,fx_N,fz_N\n", csv + ": header but no data rows");
  fs::remove(f.dir.path / "force.csv");
  CHECK_THROWS_WITH(f.load(), Contains(csv + ": missing"));
}

TEST_CASE("recording: profiles.csv and lab.csv refusals", "[diagnosis][recording]") {
  Folder f("prof");
  const std::string csv = f.file("profiles.csv");
  auto refuse = [&](const char* file, const std::string& text, const std::string& what) {
    f.set(file, text);
    CHECK_THROWS_WITH(f.load(), Contains(what));
    f.set("profiles.csv", kProfiles);
    std::error_code ec;
    fs::remove(f.dir.path / "lab.csv", ec);
  };
  refuse("profiles.csv", replace(kProfiles, "0.3,0.0,-0.18", "0.3,0.0,-180"),
         csv + ":3: row 2, column 'z_m': z = -180 m outside [-2, 2] m (z in mm?)");
  refuse("profiles.csv", replace(kProfiles, "0.3,0.1,0.01", "0.3,100,0.01"),
         csv + ":4: row 3, column 'y_m': |y| = 100 m exceeds 20 m (y in mm?)");
  refuse("profiles.csv", "station_x_m,y_m,z_m\n0.3,-15,0\n0.3,15,0\n0.7,0,0\n0.7,1,0\n",
         csv + ":3: row 2, column 'y_m': the profile of station x = 0.3 m spans 30 m");
  refuse("profiles.csv", replace(kProfiles, "0.7,0.0,-0.17", "0.5,0.0,-0.17"),
         csv + ":7: row 6, column 'station_x_m': station x = 0.5 m is not listed in stations_m of recording.toml (0.3, 0.7)");
  refuse("profiles.csv", replace(kProfiles, "0.7,0.0,-0.17", "1.5,0.0,-0.17"),
         csv + ":7: row 6, column 'station_x_m': station x = 1.5 m lies outside the bin [0, 1] m");
  refuse("profiles.csv", replace(kProfiles, "0.7,0.0,-0.17", "0.7,0.1,-0.17"),
         csv + ":7: row 6, column 'y_m': y = 0.1 m repeats");
  refuse("profiles.csv", replace(kProfiles, "station_x_m,y_m,z_m", "station_x_m,y_m,height_m"),
         csv + ": header row: column 3 'height_m' is not a known column");
  refuse("profiles.csv", "station_x_m,y_m,z_m\n0.3,0,0\n0.3,1,0\n0.7,0,0\n",
         csv + ": station x = 0.7 m has 1 profile points; expected at least 2");
  f.set("recording.toml", replace(kToml, "[0.3, 0.7]", "[0.3, 0.5, 0.7]"));
  CHECK_THROWS_WITH(f.load(), Contains(f.file("recording.toml") +
                                       ":8:14: [conditions] key 'stations_m': station x = 0.5 m has no rows in " + csv));
  f.set("recording.toml", kToml);

  const std::string lab = f.file("lab.csv");
  refuse("lab.csv", "layer,test,normal_stress_kPa,value,unit\n1,shear,25,10,kPa\n",
         lab + ": header row: column 5 'unit' is not a known column");
  refuse("lab.csv", "layer,test,value\n1,shear,10\n", lab + ": header row: the required column 'normal_stress_kPa' is missing");
  refuse("lab.csv", "layer,test,normal_stress_kPa,value\n1,shear,25,10\n1,shear,50000,12\n",
         lab + ":3: row 2, column 'normal_stress_kPa': normal stress 50000 kPa outside [0, 10000] kPa");
  refuse("lab.csv", "layer,test,normal_stress_kPa,value\n,shear,25,10\n", lab + ":2: row 1, column 'layer'");
  refuse("lab.csv", "layer,test,normal_stress_kPa,value\n1,shear,25,nan\n", lab + ":2: column 'value' (4): NaN");
}
