#pragma once
// Two small text utilities every library of the project uses (issue #22: one of each): a file's
// bytes, and a number written with printf's conversions. Header-only, no dependencies.
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace trench::text {

// The file's bytes, or nothing when it cannot be opened or read (the caller names the file in its
// own error type).
inline std::optional<std::string> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) return std::nullopt;
  return s.str();
}

// One number through a printf conversion for a double, e.g. fmt("%.3g", v).
inline std::string fmt(const char* printf_format, double v) {
  char b[64];
  std::snprintf(b, sizeof b, printf_format, v);
  return b;
}

// One number with `significant` significant digits (printf's %.*g; the same text as an ostream
// with setprecision(significant)).
inline std::string fmt(double v, int significant = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", significant, v);
  return b;
}

}  // namespace trench::text
