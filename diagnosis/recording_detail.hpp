#pragma once
// What the recording files share (split of recording.cpp, issue #22): recording.cpp (the readers,
// validate_recording), recording_checks.cpp (the checks both apply) and recording_write.cpp. Not
// part of the interface (diagnosis/recording.hpp).
#include <charconv>
#include <cstddef>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "diagnosis/recording.hpp"

namespace diagnosis::recording_detail {

// Shortest text that reads back to the same double (std::to_chars, C++17 round-trip guarantee).
inline std::string num(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) return "?";
  return std::string(buf, p);
}

[[noreturn]] inline void fail(const std::string& what) { throw RecordingError(what); }

// Checks shared by load_recording (locations are file:line) and validate_recording (locations
// are field names). Each takes locator functions that return the message prefix; each throws
// RecordingError (recording_checks.cpp).
using KeyLoc = std::function<std::string(const std::string& key)>;
using RowLoc = std::function<std::string(std::size_t row, const std::string& column)>;

void check_conditions(const Conditions& c, const KeyLoc& at);
// Values already known to be finite (CSV conversion refuses the rest); in memory they are checked.
void check_force(const ForceSeries& f, const Conditions& c, const RowLoc& at,
                 const std::string& zone_ref, const std::string& file);
// One profile point: bounds on z and |y|.
void check_point(double y, double z, const RowLoc& at, std::size_t row);
// A station's sorted points: count, strictly increasing y, span.
void check_station_points(const std::vector<double>& y, double station, const RowLoc& at,
                          const std::function<std::size_t(std::size_t)>& row_of,
                          const std::string& file);
void check_lab_row(const LabRow& r, const RowLoc& at, std::size_t row);

}  // namespace diagnosis::recording_detail
