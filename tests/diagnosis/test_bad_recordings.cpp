// Bad recordings (issue #23), table-driven: each entry edits one file of a small valid recording
// folder (recording.toml, force.csv, profiles.csv, lab.csv, or a scalar recording) and names what
// the one-line RecordingError must say: the file, the line (and data row) or key, and what was
// expected.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "diagnosis/recording.hpp"
#include "tests/support/bad_input.hpp"

namespace fs = std::filesystem;
using bad_input::Entry;

namespace {
const std::string kToml =
    "[recording]\n"                       // 1
    "name = \"t\"\n"                      // 2
    "[conditions]\n"                      // 3
    "depth_m = 0.18\n"                    // 4
    "nominal_speed_mps = 1.4\n"           // 5
    "bin_length_m = 1.0\n"                // 6
    "data_zone_m = [0.2, 0.8]\n"          // 7
    "stations_m = [0.3, 0.7]\n"           // 8
    "[noise]\n"                           // 9
    "force_N = 10.0\n";                   // 10

const std::string kForce =
    "x_m,t_s,fx_N,fz_N\n"                 // 1
    "0.0,0.0,1000,-50\n"                  // 2
    "0.2,0.1,1000,-50\n"                  // 3
    "0.4,0.2,1000,-50\n"                  // 4
    "0.6,0.3,1000,-50\n"                  // 5
    "0.8,0.4,1000,-50\n"                  // 6
    "1.0,0.5,1000,-50\n";                 // 7

const std::string kProfiles =
    "station_x_m,y_m,z_m\n"               // 1
    "0.3,-0.1,0.0\n"                      // 2
    "0.3,0.0,-0.18\n"                     // 3
    "0.3,0.1,0.01\n"                      // 4
    "0.7,-0.1,0.0\n"                      // 5
    "0.7,0.0,-0.17\n"                     // 6
    "0.7,0.1,0.0\n";                      // 7

const std::string kLab =
    "layer,test,normal_stress_kPa,value\n"   // 1
    "surface,angle_of_repose_deg,,28.3\n"    // 2
    "surface,shear_strength_kPa,100,63.3\n"; // 3

const std::string kScalar =
    "[recording]\n"                       // 1
    "name = \"paper\"\n"                  // 2
    "[conditions]\n"                      // 3
    "depth_m = 0.18\n"                    // 4
    "nominal_speed_mps = 1.389\n"         // 5
    "[scalars]\n"                         // 6
    "draft_force_N = 1526.9\n"            // 7
    "trench_width_mm = 249.6\n"           // 8
    "[scalars.sd]\n"                      // 9
    "draft_force_N = 120.0\n";            // 10

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

struct Folder {
  fs::path dir;
  explicit Folder(const std::string& tag) {
    dir = fs::temp_directory_path() / ("trench_bad_rec_" + std::to_string(::getpid()) + "_" + tag);
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

template <class Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const diagnosis::RecordingError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("bad recordings: one line naming the file, the line or key, and what was expected",
          "[diagnosis][recording][bad_input]") {
  Folder f("trace");
  struct FileEntry {
    const char* file;   // the file the entry edits
    Entry e;
  };
  const std::vector<FileEntry> list = {
      {"recording.toml", {"[conditions] not a table", kToml.substr(0, kToml.find("[noise]")), "conditions = 3\n[recording]\nname = \"t\"\n",
                          {":1:", "'conditions' must be a table [conditions]"}}},
      {"recording.toml", {"empty name", "name = \"t\"", "name = \"\"", {":2:", "'name'", "expected a non-empty name"}}},
      {"recording.toml", {"name not a string", "name = \"t\"", "name = 3", {":2:", "'name'", "expected a string"}}},
      {"recording.toml", {"depth in mm", "depth_m = 0.18", "depth_m = 180", {":4:", "'depth_m'", "expected a tool depth in (0, 2] m"}}},
      {"recording.toml", {"speed in km/h", "nominal_speed_mps = 1.4", "nominal_speed_mps = 5.0e1",
                          {":5:", "'nominal_speed_mps'", "expected a speed in (0, 20] m/s"}}},
      {"recording.toml", {"bin length zero", "bin_length_m = 1.0", "bin_length_m = 0.0", {":6:", "'bin_length_m'", "expected a length in (0, 1000]"}}},
      {"recording.toml", {"data zone of text", "data_zone_m = [0.2, 0.8]", "data_zone_m = [\"a\", \"b\"]",
                          {":7:", "'data_zone_m'", "expected an array of two numbers [x0, x1] in m"}}},
      {"recording.toml", {"data zone reversed", "data_zone_m = [0.2, 0.8]", "data_zone_m = [0.8, 0.2]",
                          {":7:", "'data_zone_m'", "expected [x0, x1] with 0 <= x0 < x1 <= bin_length_m"}}},
      {"recording.toml", {"no stations", "stations_m = [0.3, 0.7]", "stations_m = []", {":8:", "'stations_m'", "expected at least one station"}}},
      {"recording.toml", {"noise sd negative", "force_N = 10.0", "force_N = -10.0", {":10:", "[noise]", "'force_N'", "expected a noise sd"}}},
      {"recording.toml", {"unknown noise key", "force_N = 10.0", "force_N = 10.0\nforce = 1", {":11:", "[noise] unknown key 'force'"}}},
      {"recording.toml", {"unknown table", "", "[rig]\nname = \"b\"\n", {":11:", "unknown key or table 'rig'"}}},
      {"recording.toml", {"syntax error", "depth_m = 0.18", "depth_m = 0.18.1", {":4:", "TOML syntax error"}}},
      {"force.csv", {"column missing", "x_m,t_s,fx_N,fz_N", "x_m,t_s,fx_N,fy_N",
                     {"header row", "'fy_N' is not a known column", "expected x_m,t_s,fx_N,fz_N,[speed_mps]"}}},
      {"force.csv", {"column repeated", "x_m,t_s,fx_N,fz_N", "x_m,t_s,fx_N,fx_N", {":1:", "header column 4 'fx_N' repeats column 3"}}},
      {"force.csv", {"header without a name", "x_m,t_s,fx_N,fz_N", "x_m,,fx_N,fz_N", {":1:", "header column 2 has no name"}}},
      {"force.csv", {"a short row", "0.4,0.2,1000,-50", "0.4,0.2,1000", {":4:", "expected 4 fields (as in the header), found 3"}}},
      {"force.csv", {"unterminated quote", "0.4,0.2,1000,-50", "0.4,\"0.2,1000,-50", {":4:", "field 2: unterminated quoted field"}}},
      {"force.csv", {"text after a quote", "0.4,0.2,1000,-50", "0.4,\"0.2\"x,1000,-50", {":4:", "field 2: text after a closing quote"}}},
      {"force.csv", {"a word for a number", "0.4,0.2,1000,-50", "0.4,0.2,heavy,-50", {":4:", "column 'fx_N'"}}},
      {"force.csv", {"infinite force", "0.4,0.2,1000,-50", "0.4,0.2,1000,-inf", {":4:", "column 'fz_N'", "not finite"}}},
      {"force.csv", {"kN as N", "0.4,0.2,1000,-50", "0.4,0.2,1000000000,-50", {":4:", "row 3, column 'fx_N'", "exceeds 1e+06 N"}}},
      {"force.csv", {"time going back", "0.4,0.2,1000,-50", "0.4,0.05,1000,-50",
                     {":4:", "row 3, column 't_s'", "is not greater than the previous row's"}}},
      {"force.csv", {"travel going back", "0.4,0.2,1000,-50", "0.1,0.2,1000,-50",
                     {":4:", "row 3, column 'x_m'", "is less than the previous row's"}}},
      {"force.csv", {"only a header", kForce.substr(18), "", {"header but no data rows"}}},
      {"force.csv", {"empty file", kForce, "", {"empty file (no header row)"}}},
      {"profiles.csv", {"z in mm", "0.3,0.0,-0.18", "0.3,0.0,-180", {":3:", "row 2, column 'z_m'", "outside [-2, 2] m"}}},
      {"profiles.csv", {"station not listed", "0.7,0.0,-0.17", "0.5,0.0,-0.17",
                        {":6:", "row 5, column 'station_x_m'", "is not listed in stations_m"}}},
      {"profiles.csv", {"y repeated", "0.7,0.0,-0.17", "0.7,0.1,-0.17", {"column 'y_m'", "repeats"}}},
      {"profiles.csv", {"a station without rows", "0.7,-0.1,0.0\n0.7,0.0,-0.17\n0.7,0.1,0.0\n", "",
                        {"recording.toml:8:", "'stations_m'", "station x = 0.7 m has no rows in"}}},
      {"lab.csv", {"a header column the rows lack", "layer,test,normal_stress_kPa,value", "layer,test,normal_stress_kPa,value,unit",
                   {":2:", "expected 5 fields (as in the header), found 4"}}},
      {"lab.csv", {"unknown column", "layer,test,normal_stress_kPa,value\nsurface,angle_of_repose_deg,,28.3\nsurface,shear_strength_kPa,100,63.3\n",
                   "layer,test,normal_stress_kPa,value,unit\nsurface,angle_of_repose_deg,,28.3,deg\n",
                   {"header row", "column 5 'unit' is not a known column"}}},
      {"lab.csv", {"empty layer", "surface,angle_of_repose_deg", ",angle_of_repose_deg", {":2:", "row 1, column 'layer'", "expected a non-empty one-line text"}}},
      {"lab.csv", {"stress in Pa", "surface,shear_strength_kPa,100,", "surface,shear_strength_kPa,100000,",
                   {":3:", "row 2, column 'normal_stress_kPa'", "outside [0, 10000] kPa"}}},
      {"lab.csv", {"value missing", "100,63.3", "100,", {":3:", "column 'value'", "empty cell"}}},
  };
  for (const auto& [file, e] : list) {
    put(f.dir / "recording.toml", kToml);
    put(f.dir / "force.csv", kForce);
    put(f.dir / "profiles.csv", kProfiles);
    put(f.dir / "lab.csv", kLab);
    REQUIRE(error_of([&] { (void)diagnosis::load_recording(f.dir); }).empty());   // the base is valid
    const std::string text = std::string(file) == "recording.toml" ? kToml
                           : std::string(file) == "force.csv"      ? kForce
                           : std::string(file) == "profiles.csv"   ? kProfiles
                                                                   : kLab;
    put(f.dir / file, bad_input::apply(text, e));
    const std::string named = std::string(file) == "profiles.csv" && e.what == "a station without rows"
                                  ? (f.dir / "recording.toml").string()   // the station is listed there
                                  : (f.dir / file).string();
    bad_input::check_message(e, named, error_of([&] { (void)diagnosis::load_recording(f.dir); }));
  }
}

TEST_CASE("bad scalar recordings: one line naming the file, the key, and what was expected",
          "[diagnosis][recording][bad_input]") {
  Folder f("scalar");
  const std::string toml = (f.dir / "recording.toml").string();
  put(f.dir / "lab.csv", kLab);
  put(f.dir / "recording.toml", kScalar);
  REQUIRE(error_of([&] { (void)diagnosis::load_scalar_recording(f.dir); }).empty());
  const std::vector<Entry> list = {
      {"width in m", "trench_width_mm = 249.6", "trench_width_mm = 0.2496", {":8:", "[scalars]", "'trench_width_mm'", "expected a trench width in [1, 5000] mm"}},
      {"negative draft", "draft_force_N = 1526.9", "draft_force_N = -1526.9", {":7:", "'draft_force_N'", "expected a draft force in (0, 1e6] N"}},
      {"unknown scalar", "trench_width_mm = 249.6", "trench_width_mm = 249.6\ndepth_mm = 180", {":9:", "[scalars] unknown key 'depth_mm'"}},
      {"no scalars", "draft_force_N = 1526.9\ntrench_width_mm = 249.6\n[scalars.sd]\ndraft_force_N = 120.0\n", "",
       {":6:", "[scalars] needs at least one of draft_force_N, trench_width_mm, ridge_height_mm"}},
      {"sd of an absent quantity", "draft_force_N = 120.0", "ridge_height_mm = 5.0", {":10:", "[scalars.sd] unknown key 'ridge_height_mm'"}},
      {"sd ten times the value", "draft_force_N = 120.0", "draft_force_N = 20000.0",
       {":10:", "'draft_force_N'", "expected a standard deviation > 0 and at most 10 x the value"}},
      {"sd not a table", "[scalars.sd]\ndraft_force_N = 120.0\n", "sd = 3\n", {":9:", "'sd' must be a table [sd]"}},
      {"depth missing", "depth_m = 0.18\n", "", {"[conditions]", "'depth_m'", "(missing)"}},
      {"a trace table in a scalar recording", "", "[noise]\nforce_N = 1\n", {":11:", "unknown key or table 'noise'"}},
  };
  for (const Entry& e : list) {
    put(f.dir / "recording.toml", bad_input::apply(kScalar, e));
    bad_input::check_message(e, toml, error_of([&] { (void)diagnosis::load_scalar_recording(f.dir); }));
  }
  // a scalar recording with a force trace is refused, naming the trace file
  put(f.dir / "recording.toml", kScalar);
  put(f.dir / "force.csv", kForce);
  bad_input::check_message({"force.csv beside [scalars]", "", "", {"a scalar recording (recording.toml has [scalars]) takes no force.csv"}},
                           (f.dir / "force.csv").string(), error_of([&] { (void)diagnosis::load_scalar_recording(f.dir); }));
}
