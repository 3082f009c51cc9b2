#pragma once
// FNV-1a, 64 bit: checksums of state files (dem/checkpoint.cpp) and names and cache keys that
// reveal nothing of what they hash (diagnosis recordings, calibration runs).
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace dem {

inline constexpr std::uint64_t kFnvOffsetBasis = 14695981039346656037ULL;   // the published basis

inline std::uint64_t fnv1a(std::string_view s, std::uint64_t basis = kFnvOffsetBasis) {
  std::uint64_t h = basis;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;   // FNV prime
  }
  return h;
}

/// fnv1a(text) as 16 lower-case hex digits.
inline std::string fnv1a_hex(std::string_view text) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return b;
}

}  // namespace dem
