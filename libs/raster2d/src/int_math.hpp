// Exact integer helpers shared by the raster2d sources (private header).
#pragma once

#include <cmath>
#include <cstdint>

namespace cgpipe::raster2d::detail {

__extension__ typedef __int128 i128;

// floor(a / b) and ceil(a / b) for b > 0.
inline i128 floor_div(i128 a, i128 b) {
  i128 q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
inline i128 ceil_div(i128 a, i128 b) {
  i128 q = a / b;
  return (a % b != 0 && a > 0) ? q + 1 : q;
}

// Largest integer s >= 0 with s² <= n (n >= 0), exact.
inline int64_t isqrt(i128 n) {
  if (n <= 0) return 0;
  int64_t s = int64_t(std::sqrt(static_cast<long double>(n)));
  while (s > 0 && i128(s) * s > n) --s;
  while (i128(s + 1) * (s + 1) <= n) ++s;
  return s;
}

}  // namespace cgpipe::raster2d::detail
