// Shared by the AVX2 vertex and lighting paths (vertex_batch.cpp, lighting_batch.cpp; x86
// only): a packed-vec3 load compiled for AVX2 (target attribute), called from their AVX2 code,
// and the CPU check that guards them.
#pragma once

#include <immintrin.h>

// CGPIPE_AVX2_BEGIN ... CGPIPE_AVX2_END: every function between them is compiled for AVX2 (not
// "fma": each product rounds as the scalar one). gcc takes "#pragma GCC target"; clang ignores
// that pragma and takes "#pragma clang attribute" instead.
#ifdef __clang__
#define CGPIPE_AVX2_BEGIN _Pragma("clang attribute push(__attribute__((target(\"avx2\"))), apply_to = function)")
#define CGPIPE_AVX2_END _Pragma("clang attribute pop")
#else
#define CGPIPE_AVX2_BEGIN _Pragma("GCC push_options") _Pragma("GCC target(\"avx2\")")
#define CGPIPE_AVX2_END _Pragma("GCC pop_options")
#endif

namespace cgpipe::raster::detail {

// Eight packed vec3 (24 floats at p) as x, y, z vectors: four at a time with 128-bit loads and
// shuffles (cheaper than gathers on many CPUs).
__attribute__((target("avx2"))) inline void load_vec3x8(const float* p, __m256& x, __m256& y, __m256& z) {
  __m128 xs[2], ys[2], zs[2];
  for (int h = 0; h < 2; ++h) {
    const float* q = p + 12 * h;
    const __m128 a = _mm_loadu_ps(q), b = _mm_loadu_ps(q + 4), c = _mm_loadu_ps(q + 8);
    const __m128 t0 = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
    const __m128 t1 = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1
    xs[h] = _mm_shuffle_ps(a, t0, _MM_SHUFFLE(2, 0, 3, 0));
    ys[h] = _mm_shuffle_ps(t1, t0, _MM_SHUFFLE(3, 1, 2, 0));
    zs[h] = _mm_shuffle_ps(t1, c, _MM_SHUFFLE(3, 0, 3, 1));
  }
  x = _mm256_set_m128(xs[1], xs[0]);
  y = _mm256_set_m128(ys[1], ys[0]);
  z = _mm256_set_m128(zs[1], zs[0]);
}

// Whether the CPU runs AVX2 (checked once).
inline bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

}  // namespace cgpipe::raster::detail
