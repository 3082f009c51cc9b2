#include "diagnosis/recording.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <system_error>
#include <type_traits>
#include <unistd.h>

#include "case_io/toml_guard.hpp"   // header-only, as toml++ itself
#include "calibration/csv.hpp"
#include "common/text.hpp"
#include "diagnosis/recording_detail.hpp"

namespace diagnosis {

using namespace recording_detail;

namespace {

namespace fs = std::filesystem;
using calibration::CsvError;
using calibration::CsvTable;

// ---------------------------------------------------------------------------------------------
// Strict TOML: each table's keys are consumed by name; finish() refuses the rest.
std::string src(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

using trench_toml::got_text;   // case_io/toml_guard.hpp

class Keys {
 public:
  Keys(const toml::table& t, std::string file, std::string table)
      : t_(t), file_(std::move(file)), table_(std::move(table)) {}

  std::string at(const std::string& key) const {
    const toml::node* n = t_.get(key);
    return src(file_, n ? n->source() : t_.source()) + ": [" + table_ + "] key '" + key + "'";
  }
  [[noreturn]] void bad(const std::string& key, const std::string& expected) const {
    std::string msg = at(key) + ": expected " + expected;
    if (const toml::node* n = t_.get(key)) {
      msg += " (got " + got_text(*n) + ")";
    } else {
      msg += " (missing)";
    }
    fail(msg);
  }
  bool has(const std::string& key) const { return t_.contains(key); }
  const toml::node* get(const std::string& key) {
    used_.insert(key);
    return t_.get(key);
  }
  double number(const std::string& key) {
    const toml::node* n = get(key);
    if (!n) bad(key, "a number");
    auto d = n->value<double>();
    if (!d || !(n->is_floating_point() || n->is_integer())) bad(key, "a number");
    if (!std::isfinite(*d)) bad(key, "a finite number");
    return *d;
  }
  std::optional<double> opt_number(const std::string& key) {
    if (!has(key)) return std::nullopt;
    return number(key);
  }
  std::string string(const std::string& key, bool required) {
    const toml::node* n = get(key);
    if (!n) {
      if (required) bad(key, "a string");
      return {};
    }
    auto s = n->value_exact<std::string>();
    if (!s) bad(key, "a string");
    return *s;
  }
  std::vector<double> numbers(const std::string& key, const std::string& expected) {
    const toml::node* n = get(key);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a) bad(key, expected);
    std::vector<double> out;
    for (const auto& e : *a) {
      auto d = e.value<double>();
      if (!d || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*d)) bad(key, expected);
      out.push_back(*d);
    }
    return out;
  }
  void finish() const {
    for (const auto& [k, v] : t_) {
      std::string key(k.str());
      if (!used_.count(key))
        fail(src(file_, k.source().begin.line ? k.source() : v.source()) + ": [" + table_ +
             "] unknown key '" + key + "'");
    }
  }

 private:
  const toml::table& t_;
  std::string file_, table_;
  std::set<std::string> used_;
};

struct ConditionsFile {
  Conditions c;
  std::map<std::string, std::string> where;   // key -> "file:line:col: [table] key 'k'"
};

// recording.toml parsed, or a RecordingError naming the file (missing, unreadable, syntax).
toml::table parse_recording_toml(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::is_regular_file(path)) fail(file + ": missing (a recording folder needs recording.toml)");
  try {
    const std::optional<std::string> read = trench::text::read_file(file);
    if (!read) throw std::runtime_error("cannot open or read it");
    const std::string& text = *read;
    // toml++ 3.3.0 must not see what it cannot read safely (case_io/toml_guard.hpp)
    if (const std::string bad = trench_toml::guard(text); !bad.empty()) fail(file + ":" + bad);
    return toml::parse(text, file);
  } catch (const RecordingError&) {
    throw;
  } catch (const toml::parse_error& e) {
    fail(src(file, e.source()) + ": TOML syntax error: " + std::string(e.description()));
  } catch (const std::exception& e) {
    fail(file + ": cannot read: " + e.what());
  }
}

// The table `name` of `in` (null when absent and not required).
const toml::table* sub_table(const toml::table& in, const char* name, bool required, const std::string& file) {
  const toml::node* n = in.get(name);
  if (!n) {
    if (required) fail(file + ": missing table [" + std::string(name) + "]");
    return nullptr;
  }
  const toml::table* t = n->as_table();
  if (!t) fail(src(file, n->source()) + ": '" + name + "' must be a table [" + name + "]");
  return t;
}

// Refuses a top-level key or table not in `allowed`; `expected` says what is.
void only_tables(const toml::table& root, const std::set<std::string>& allowed, const std::string& file, const std::string& expected) {
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (!allowed.count(key))
      fail(src(file, k.source().begin.line ? k.source() : v.source()) + ": unknown key or table '" + key + "' (" + expected + ")");
  }
}

ConditionsFile read_conditions(const fs::path& path) {
  const std::string file = path.string();
  const toml::table root = parse_recording_toml(path);
  ConditionsFile out;
  Conditions& c = out.c;
  auto table = [&](const char* name, bool required) { return sub_table(root, name, required, file); };
  only_tables(root, {"recording", "conditions", "noise"}, file, "expected [recording], [conditions], [noise]");
  {
    Keys r(*table("recording", true), file, "recording");
    c.name = r.string("name", true);
    c.source = r.string("source", false);
    out.where["name"] = r.at("name");
    r.finish();
  }
  {
    Keys k(*table("conditions", true), file, "conditions");
    c.depth = k.number("depth_m");
    c.nominal_speed = k.number("nominal_speed_mps");
    c.bin_length = k.number("bin_length_m");
    const auto zone = k.numbers("data_zone_m", "an array of two numbers [x0, x1] in m");
    if (zone.size() != 2) k.bad("data_zone_m", "an array of two numbers [x0, x1] in m");
    c.zone_x0 = zone[0];
    c.zone_x1 = zone[1];
    c.stations = k.numbers("stations_m", "an array of station positions along travel, m");
    for (const char* key : {"depth_m", "nominal_speed_mps", "bin_length_m", "data_zone_m", "stations_m"})
      out.where[key] = k.at(key);
    k.finish();
  }
  if (const toml::table* t = table("noise", false)) {
    Keys k(*t, file, "noise");
    c.noise_force = k.opt_number("force_N");
    c.noise_profile = k.opt_number("profile_m");
    out.where["force_N"] = k.at("force_N");
    out.where["profile_m"] = k.at("profile_m");
    k.finish();
  }
  check_conditions(c, [&](const std::string& key) { return out.where[key]; });
  return out;
}

// ---------------------------------------------------------------------------------------------
// CSV files: required and optional columns by name, any order, nothing else.
struct Columns {
  std::map<std::string, std::size_t> idx;
  bool has(const std::string& n) const { return idx.count(n) != 0; }
  std::size_t operator[](const std::string& n) const { return idx.at(n); }
};

Columns columns(const CsvTable& t, const std::vector<std::string>& required,
                const std::vector<std::string>& optional) {
  Columns c;
  auto list = [&] {
    std::string s;
    for (const auto& r : required) s += (s.empty() ? "" : ",") + r;
    for (const auto& o : optional) s += ",[" + o + "]";
    return s;
  };
  for (std::size_t i = 0; i < t.cols(); ++i) {
    const std::string& h = t.header()[i];
    const bool known = std::find(required.begin(), required.end(), h) != required.end() ||
                       std::find(optional.begin(), optional.end(), h) != optional.end();
    if (!known)
      fail(t.source() + ": header row: column " +
           std::to_string(i + 1) + " '" + h + "' is not a known column (expected " + list() + ")");
    c.idx[h] = i;
  }
  for (const auto& r : required)
    if (!c.has(r))
      fail(t.source() + ": header row: the required column '" +
           r + "' is missing (expected " + list() + ")");
  return c;
}

CsvTable read_table(const fs::path& p) {
  try {
    return calibration::read_csv(p);
  } catch (const CsvError& e) {
    fail(e.what());
  }
}

double cell(const CsvTable& t, std::size_t row, std::size_t col) {
  try {
    return t.number(row, col);
  } catch (const CsvError& e) {
    fail(std::string(e.what()) + " (data row " + std::to_string(row + 1) + ")");
  }
}

RowLoc csv_loc(const CsvTable& t) {
  return [&t](std::size_t row, const std::string& col) {
    return t.source() + ":" + std::to_string(t.line_of_row(row)) + ": row " +
           std::to_string(row + 1) + ", column '" + col + "'";
  };
}

ForceSeries read_force(const fs::path& path, const Conditions& c, const std::string& zone_ref) {
  if (!fs::is_regular_file(path)) fail(path.string() + ": missing (a recording folder needs force.csv)");
  const CsvTable t = read_table(path);
  const Columns col = columns(t, {"x_m", "t_s", "fx_N", "fz_N"}, {"speed_mps"});
  ForceSeries f;
  const std::size_t n = t.rows();
  f.x.resize(n);
  f.t.resize(n);
  f.fx.resize(n);
  f.fz.resize(n);
  if (col.has("speed_mps")) f.speed.emplace(n);
  for (std::size_t r = 0; r < n; ++r) {
    f.x[r] = cell(t, r, col["x_m"]);
    f.t[r] = cell(t, r, col["t_s"]);
    f.fx[r] = cell(t, r, col["fx_N"]);
    f.fz[r] = cell(t, r, col["fz_N"]);
    if (f.speed) (*f.speed)[r] = cell(t, r, col["speed_mps"]);
  }
  check_force(f, c, csv_loc(t), zone_ref, t.source());
  return f;
}

std::vector<StationProfile> read_profiles(const fs::path& path, const Conditions& c,
                                          const std::string& stations_ref) {
  if (!fs::is_regular_file(path))
    fail(path.string() + ": missing (a recording folder needs profiles.csv)");
  const CsvTable t = read_table(path);
  const Columns col = columns(t, {"station_x_m", "y_m", "z_m"}, {});
  const RowLoc at = csv_loc(t);
  struct Pt {
    double y, z;
    std::size_t row;
  };
  std::vector<std::vector<Pt>> pts(c.stations.size());
  std::string listed;
  for (double s : c.stations) listed += (listed.empty() ? "" : ", ") + num(s);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const double sx = cell(t, r, col["station_x_m"]);
    const double y = cell(t, r, col["y_m"]);
    const double z = cell(t, r, col["z_m"]);
    if (sx < 0 || sx > c.bin_length)
      fail(at(r, "station_x_m") + ": station x = " + num(sx) + " m lies outside the bin [0, " +
           num(c.bin_length) + "] m (x in mm?)");
    std::size_t s = 0;
    while (s < c.stations.size() && std::abs(c.stations[s] - sx) > limits::kStationTolerance) ++s;
    if (s == c.stations.size())
      fail(at(r, "station_x_m") + ": station x = " + num(sx) +
           " m is not listed in stations_m of recording.toml (" + listed + ")");
    check_point(y, z, at, r);
    pts[s].push_back({y, z, r});
  }
  std::vector<StationProfile> out(c.stations.size());
  for (std::size_t s = 0; s < c.stations.size(); ++s) {
    if (pts[s].empty())
      fail(stations_ref + ": station x = " + num(c.stations[s]) + " m has no rows in " + t.source());
    std::stable_sort(pts[s].begin(), pts[s].end(), [](const Pt& a, const Pt& b) { return a.y < b.y; });
    StationProfile& p = out[s];
    p.station_x = c.stations[s];
    for (const Pt& q : pts[s]) {
      p.y.push_back(q.y);
      p.z.push_back(q.z);
    }
    // the later row in the file names a duplicate
    auto row_of = [&](std::size_t j) {
      if (j > 0 && pts[s][j].y == pts[s][j - 1].y) return std::max(pts[s][j].row, pts[s][j - 1].row);
      return pts[s][j].row;
    };
    check_station_points(p.y, p.station_x, at, row_of, t.source());
  }
  return out;
}

std::vector<LabRow> read_lab(const fs::path& path) {
  const CsvTable t = read_table(path);
  const Columns col = columns(t, {"layer", "test", "normal_stress_kPa", "value"}, {});
  const RowLoc at = csv_loc(t);
  std::vector<LabRow> out(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    LabRow& l = out[r];
    l.layer = t.text(r, col["layer"]);
    l.test = t.text(r, col["test"]);
    if (!t.text(r, col["normal_stress_kPa"]).empty())
      l.normal_stress = cell(t, r, col["normal_stress_kPa"]);
    l.value = cell(t, r, col["value"]);
    check_lab_row(l, at, r);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::vector<StationProfile> read_profiles_csv(const fs::path& path, const Conditions& c,
                                              const std::string& stations_ref) {
  return read_profiles(path, c, stations_ref);
}

std::vector<LabRow> read_lab_csv(const fs::path& path) { return read_lab(path); }

Recording load_recording(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir.string() + ": not a recording folder (no such directory)");
  if (is_scalar_recording(dir))
    fail((dir / "recording.toml").string() + ": a scalar recording ([scalars]: numbers, no force trace or profiles); "
         "load it with load_scalar_recording (`diagnose` does so by itself)");
  Recording rec;
  const ConditionsFile cf = read_conditions(dir / "recording.toml");
  rec.conditions = cf.c;
  rec.force = read_force(dir / "force.csv", rec.conditions, cf.where.at("data_zone_m"));
  rec.profiles = read_profiles_csv(dir / "profiles.csv", rec.conditions, cf.where.at("stations_m"));
  if (fs::exists(dir / "lab.csv")) rec.lab = read_lab_csv(dir / "lab.csv");
  return rec;
}

void validate_recording(const Recording& rec) {
  const Conditions& c = rec.conditions;
  check_conditions(c, [](const std::string& key) { return "recording.conditions '" + key + "'"; });
  check_force(rec.force, c,
              [](std::size_t i, const std::string& col) {
                return "recording.force[" + std::to_string(i) + "] '" + col + "'";
              },
              "conditions data_zone_m", "recording.force");
  if (rec.profiles.size() != c.stations.size())
    fail("recording.profiles: " + std::to_string(rec.profiles.size()) + " profiles for " +
         std::to_string(c.stations.size()) + " stations (expected one per station)");
  for (std::size_t s = 0; s < rec.profiles.size(); ++s) {
    const StationProfile& p = rec.profiles[s];
    const std::string name = "recording.profiles[" + std::to_string(s) + "]";
    if (p.station_x != c.stations[s])
      fail(name + " 'station_x_m': " + num(p.station_x) + " m, expected station " +
           num(c.stations[s]) + " m (profiles in the order of conditions.stations)");
    if (p.y.size() != p.z.size()) fail(name + ": y and z of different lengths");
    RowLoc at = [&name](std::size_t j, const std::string& col) {
      return name + " point " + std::to_string(j) + " '" + col + "'";
    };
    for (std::size_t j = 0; j < p.y.size(); ++j) check_point(p.y[j], p.z[j], at, j);
    check_station_points(p.y, p.station_x, at, [](std::size_t j) { return j; }, name);
  }
  for (std::size_t r = 0; r < rec.lab.size(); ++r)
    check_lab_row(rec.lab[r],
                  [](std::size_t i, const std::string& col) {
                    return "recording.lab[" + std::to_string(i) + "] '" + col + "'";
                  },
                  r);
}

bool is_scalar_recording(const fs::path& dir) {
  try {
    const std::optional<std::string> text_read = trench::text::read_file((dir / "recording.toml").string());
    if (!text_read) return false;
    const std::string& text = *text_read;
    if (!trench_toml::guard(text).empty()) return false;   // load_*recording says why
    const toml::table root = toml::parse(text);
    return root.get("scalars") != nullptr;
  } catch (const std::exception&) {
    return false;
  }
}

ScalarRecording load_scalar_recording(const fs::path& dir) {
  if (!fs::is_directory(dir)) fail(dir.string() + ": not a recording folder (no such directory)");
  const fs::path path = dir / "recording.toml";
  const std::string file = path.string();
  const toml::table root = parse_recording_toml(path);
  auto table = [&](const toml::table& in, const char* name, bool required) { return sub_table(in, name, required, file); };
  only_tables(root, {"recording", "conditions", "scalars"}, file, "a scalar recording has [recording], [conditions], [scalars]");
  ScalarRecording out;
  {
    Keys r(*table(root, "recording", true), file, "recording");
    out.name = r.string("name", true);
    if (out.name.empty()) r.bad("name", "a non-empty name");
    out.source = r.string("source", false);
    r.finish();
  }
  {
    Keys k(*table(root, "conditions", true), file, "conditions");
    out.depth = k.number("depth_m");
    if (!(out.depth > 0 && out.depth <= limits::kMaxDepth)) k.bad("depth_m", "a tool depth in (0, 2] m");
    out.nominal_speed = k.number("nominal_speed_mps");
    if (!(out.nominal_speed > 0 && out.nominal_speed <= limits::kMaxSpeed))
      k.bad("nominal_speed_mps", "a speed in (0, 20] m/s (5 km/h is 1.389 m/s)");
    k.finish();
  }
  const toml::table& st = *table(root, "scalars", true);
  struct Bound {
    double lo, hi;
    bool lo_open;   // (lo, hi] rather than [lo, hi]
    const char* expected;
  };
  const std::map<std::string, Bound> bound = {
      {"draft_force_N", {0.0, limits::kMaxForce, true, "a draft force in (0, 1e6] N"}},
      {"trench_width_mm", {1.0, 5000.0, false, "a trench width in [1, 5000] mm (in mm, not m)"}},
      {"ridge_height_mm", {0.0, 2000.0, true, "a ridge height in (0, 2000] mm (in mm, not m)"}}};
  Keys k(st, file, "scalars");
  const toml::table* sd = nullptr;
  if (st.get("sd")) {
    sd = table(st, "sd", false);
    k.get("sd");
  }
  for (const std::string& key : scalar_keys()) {
    if (!k.has(key)) continue;
    ScalarQuantity q;
    q.key = key;
    q.value = k.number(key);
    const Bound& b = bound.at(key);
    if (!((b.lo_open ? q.value > b.lo : q.value >= b.lo) && q.value <= b.hi)) k.bad(key, b.expected);
    out.quantities.push_back(q);
  }
  k.finish();
  if (out.quantities.empty())
    fail(src(file, st.source()) + ": [scalars] needs at least one of draft_force_N, trench_width_mm, ridge_height_mm");
  if (sd) {
    Keys s(*sd, file, "scalars.sd");
    for (ScalarQuantity& q : out.quantities) {
      if (!s.has(q.key)) continue;
      const double v = s.number(q.key);
      if (!(v > 0 && v <= 10 * q.value)) s.bad(q.key, "a standard deviation > 0 and at most 10 x the value");
      q.sd = v;
    }
    s.finish();   // an sd for a quantity that is not given is an unknown key here
  }
  if (fs::exists(dir / "lab.csv")) out.lab = read_lab_csv(dir / "lab.csv");
  for (const char* f : {"force.csv", "profiles.csv"})
    if (fs::exists(dir / f))
      fail((dir / f).string() + ": a scalar recording (recording.toml has [scalars]) takes no " + f +
           "; remove [scalars] to diagnose the trace, or the file to diagnose the numbers");
  return out;
}

int find_station(const Recording& rec, double station_x) {
  for (std::size_t s = 0; s < rec.profiles.size(); ++s)
    if (std::abs(rec.profiles[s].station_x - station_x) <= limits::kStationTolerance)
      return static_cast<int>(s);
  return -1;
}

}  // namespace diagnosis
