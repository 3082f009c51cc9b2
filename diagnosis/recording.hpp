#pragma once
// A field or lab RECORDING of a trenching run (issue #7, "mismatch diagnosis"): the test
// conditions, the force trace along travel, the surface profiles across the track at stations,
// and optionally the lab tests of the soil. A recording is a folder:
//
//   recording.toml   test conditions (strict TOML: unknown tables and keys are errors)
//   force.csv        x_m,t_s,fx_N,fz_N[,speed_mps]     one row per force sample
//   profiles.csv     station_x_m,y_m,z_m               one row per profile point
//   lab.csv          layer,test,normal_stress_kPa,value   (optional)
//
// recording.toml:
//
//   [recording]
//   name = "field run 3"            # required, non-empty
//   source = "rig B, 2026-05-02"    # optional free text
//
//   [conditions]
//   depth_m = 0.18                  # tool depth below the original surface, m, in (0, 2]
//   nominal_speed_mps = 1.389       # field speed, m/s, in (0, 20]
//   bin_length_m = 1.2              # length of the bin (or track) used, m, in (0, 1000]
//   data_zone_m = [0.3, 0.9]        # travel range whose force counts, 0 <= x0 < x1 <= bin length
//   stations_m = [0.4, 0.6, 0.8]    # profile stations, strictly increasing, within [0, bin length]
//
//   [noise]                         # optional table, each key optional
//   force_N = 12.0                  # sd of one force sample's measurement noise, N, > 0
//   profile_m = 0.002               # sd of one profile point's measurement noise, m, > 0
//
// Frame and signs (DESIGN.md §5): x along travel, y across, z up, z = 0 the original free
// surface. fx_N is the draft (horizontal force resisting travel, > 0 when the soil holds the tool
// back, as coupling::TrenchRun's draft), fz_N the vertical force of the soil on the tool
// (> 0 upwards). x_m is the tool tip's travel position, t_s the time of the sample.
//
// "Units that cannot be right" (a value in mm given as m, kN as N, km/h as m/s) are refused by
// the bounds in `limits` below; every refusal names the file, the line (and data row) or key,
// and what was expected. CSV columns may come in any order; the optional ones are known, any
// other column is an error. Non-finite values (nan, inf) are refused everywhere.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace diagnosis {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Plausibility bounds (SI). A value outside them is refused, not clamped.
namespace limits {
inline constexpr double kMaxDepth = 2.0;            // m: depth_m in (0, 2]
inline constexpr double kMaxSpeed = 20.0;           // m/s: nominal speed in (0, 20], speed_mps in [0, 20]
inline constexpr double kMaxBinLength = 1000.0;     // m: bin_length_m in (0, 1000]
inline constexpr double kMaxForce = 1.0e6;          // N: |fx_N|, |fz_N| <= 1e6 (and noise force_N)
inline constexpr double kMaxAbsProfileZ = 2.0;      // m: z_m in [-2, 2]
inline constexpr double kMaxProfileYSpan = 20.0;    // m: max(y) - min(y) <= 20 at each station
inline constexpr double kMaxAbsProfileY = 20.0;     // m: |y_m| <= 20
inline constexpr double kTravelMargin = 1.0;        // force x_m in [-1 L, (1 + 1) L], L = bin length
inline constexpr double kMaxNormalStress = 1.0e4;   // kPa: lab normal_stress_kPa in [0, 1e4]
inline constexpr double kStationTolerance = 1e-6;   // m: a profiles.csv station matches a listed one
inline constexpr std::size_t kMinZoneSamples = 3;   // force samples with x in the data zone
inline constexpr std::size_t kMinProfilePoints = 2; // points per station
}  // namespace limits

struct Conditions {
  std::string name;                       // [recording] name
  std::string source;                     // [recording] source ("" when not given)
  double depth = 0;                       // m
  double nominal_speed = 0;               // m/s
  double bin_length = 0;                  // m
  double zone_x0 = 0, zone_x1 = 0;        // m, data zone (travel range whose force counts)
  std::vector<double> stations;           // m, strictly increasing
  std::optional<double> noise_force;      // N, sd of one sample's noise, when known
  std::optional<double> noise_profile;    // m, sd of one profile point's noise, when known
};

// Force samples, parallel arrays; x non-decreasing, t strictly increasing.
struct ForceSeries {
  std::vector<double> x;                  // m
  std::vector<double> t;                  // s
  std::vector<double> fx;                 // N, draft
  std::vector<double> fz;                 // N, vertical, up
  std::optional<std::vector<double>> speed;   // m/s, when recorded
  std::size_t size() const { return x.size(); }
};

// One surface profile across the track; y strictly increasing.
struct StationProfile {
  double station_x = 0;                   // m
  std::vector<double> y;                  // m
  std::vector<double> z;                  // m
};

struct LabRow {
  std::string layer;                      // free text (e.g. "1", "topsoil"), non-empty
  std::string test;                       // free text (e.g. "direct_shear"), non-empty
  std::optional<double> normal_stress;    // kPa; an empty cell where the test has none
  double value = 0;                       // in the unit the test implies (e.g. kPa, degrees)
};

struct Recording {
  Conditions conditions;
  ForceSeries force;
  std::vector<StationProfile> profiles;   // one per station, in the order of conditions.stations
  std::vector<LabRow> lab;                // empty when there is no lab.csv
};

// Loads and checks a recording folder. Throws RecordingError naming the file, the line (and
// data row, 1-based, the header being row 0) or key, and what was expected.
Recording load_recording(const std::filesystem::path& dir);

// Applies the checks of load_recording to data in memory (messages name the field and index).
void validate_recording(const Recording& rec);

// Validates, then writes the folder: into a temporary sibling folder first, which is then renamed
// into place (an existing folder of that name is replaced only once the new one is complete).
// Numbers are written in the shortest form that reads back to the same double (std::to_chars),
// so load_recording(write_recording(r)) == r exactly. lab.csv is written only when rec.lab is
// not empty.
void write_recording(const Recording& rec, const std::filesystem::path& dir);

// The readers of a recording's two CSV files on their own, as load_recording calls them (the
// fuzz harnesses call them directly, so that one execution does not parse the whole folder).
// read_profiles_csv checks its rows against the stations of c; stations_ref names the
// recording.toml key the stations came from in its errors. Both throw RecordingError.
std::vector<StationProfile> read_profiles_csv(const std::filesystem::path& path, const Conditions& c,
                                              const std::string& stations_ref);
std::vector<LabRow> read_lab_csv(const std::filesystem::path& path);

// Number of the profile belonging to station x (within limits::kStationTolerance), or -1.
int find_station(const Recording& rec, double station_x);

// ---------------------------------------------------------------------------------------------
// A SCALAR recording: what a field paper prints of one test (its mean draft, trench width, ridge
// height; perhaps the lab values of the soil), with no force trace and no profiles. A folder
// with recording.toml and optionally lab.csv (as above):
//
//   [recording]
//   name = "Hao et al. 2025, field test"   # required, non-empty
//   source = "Section 3.3"                  # optional
//   [conditions]
//   depth_m = 0.18                          # (0, 2]
//   nominal_speed_mps = 1.389               # (0, 20]
//   [scalars]                               # at least one of these keys, no other
//   draft_force_N = 1526.94                 # (0, 1e6]
//   trench_width_mm = 249.6                 # [1, 5000] (mm: 0.2496 would be metres)
//   ridge_height_mm = 52.8                  # (0, 2000]
//   [scalars.sd]                            # optional: sd of each value as measured (same keys, > 0,
//   draft_force_N = 120.0                   # at most 10 x the value)
//
// A folder is a scalar recording when its recording.toml has a [scalars] table.
struct ScalarQuantity {
  std::string key;                        // draft_force_N, trench_width_mm or ridge_height_mm
  double value = 0;                       // in the key's unit
  std::optional<double> sd;               // when given
};
struct ScalarRecording {
  std::string name, source;
  double depth = 0;                       // m
  double nominal_speed = 0;               // m/s
  std::vector<ScalarQuantity> quantities; // in the order draft, width, ridge (those given)
  std::vector<LabRow> lab;                // empty when there is no lab.csv
};
inline const std::vector<std::string>& scalar_keys() {
  static const std::vector<std::string> k = {"draft_force_N", "trench_width_mm", "ridge_height_mm"};
  return k;
}
// True when dir/recording.toml parses and has a [scalars] table (false for anything else: the
// loaders give the errors).
bool is_scalar_recording(const std::filesystem::path& dir);
// Loads and checks a scalar recording. Throws RecordingError naming the file, the line and key
// (or the lab.csv row), and what was expected.
ScalarRecording load_scalar_recording(const std::filesystem::path& dir);

}  // namespace diagnosis
