#include "dem/random.hpp"

#include <cmath>
#include <numbers>

namespace dem {

namespace {
constexpr std::uint64_t kIncrement = 0x9E3779B97F4A7C15ULL;
}

std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

std::uint64_t PackingRng::next() { return mix64(s_ += kIncrement); }

double PackingRng::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double PackingRng::normal() {
  double u1 = uniform();
  while (u1 <= 0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace dem
