#pragma once
// Portable random numbers for building packings (the standard library's distributions differ
// between implementations, so a packing would depend on the platform).
//
// A splitmix64 stream (Steele, Lea and Flood 2014): the state advances by the golden-ratio
// increment and each output is the state through the splitmix64 finaliser. The start state is the
// seed through that finaliser too, xored with a domain constant, so that
//  - nearby seeds start at unrelated points of the 2^64 cycle (a start of seed * increment + c,
//    as before, made the stream of seed s + k the stream of seed s shifted by k draws: bins at
//    seeds 1 and 1001 shared all but 1000 of their numbers, and design points at seeds i and i + 1
//    all but one), and
//  - the same seed in two uses (a soil bin, a lab specimen) gives unrelated streams.
#include <cstdint>

namespace dem {

// The splitmix64 finaliser: a bijection of 64-bit words that mixes every input bit into every
// output bit.
std::uint64_t mix64(std::uint64_t z);

class PackingRng {
 public:
  // Domains in use (any constant will do; distinct ones keep the uses apart).
  static constexpr std::uint64_t kSoilBin = 0xD1B54A32D192ED03ULL;
  static constexpr std::uint64_t kLab = 0x7F4A7C15D1B54A32ULL;

  PackingRng(std::uint64_t seed, std::uint64_t domain) : s_(mix64(seed ^ domain)) {}
  std::uint64_t next();
  double uniform();   // [0, 1), 53 bits
  double normal();    // standard normal (Box-Muller, one value a call)

 private:
  std::uint64_t s_;
};

}  // namespace dem
