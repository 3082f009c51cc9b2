#pragma once
// Small numeric kernels for the contact loop.
#include <cstdint>
#include <cstring>

namespace dem {

// x^(-1/3) for a positive, finite, normal x, to within 1e-15 relative, with multiplications
// only (no division: the contact loop is limited by the divider; glibc's cbrt took a fifth of the
// JKR benchmark's time): start from the bit pattern
// (bits' = b - bits/3, within 3.5 % of the root), then four Newton steps on r^-3 - x,
// r <- r (4 - x r^3) / 3 (quadratic convergence: 3.4e-2 -> 2.4e-3 -> 1.1e-5 -> 2.6e-10 -> 1e-15).
// x^(1/3) = x r^2.
inline double inv_cbrt_positive(double x) {
  std::uint64_t i;
  std::memcpy(&i, &x, sizeof i);
  i = 0x553EF0FF289DD796ull - i / 3;
  double r;
  std::memcpy(&r, &i, sizeof r);
  constexpr double third = 1.0 / 3.0;
  for (int k = 0; k < 4; ++k) r = r * (4.0 - x * r * (r * r)) * third;
  return r;
}

}  // namespace dem
