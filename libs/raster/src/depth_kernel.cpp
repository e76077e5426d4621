// The AVX2 depth-box kernel (depth_kernel.hpp). Compiled for AVX2 only in this function
// (target attribute) and called only when the CPU reports AVX2.
#include "depth_kernel.hpp"

#include <atomic>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define CGPIPE_DEPTH_KERNEL_X86 1
#endif

namespace cgpipe::raster::detail {

namespace {
std::atomic<bool> g_enabled{true};
}

bool depth_box_kernel_available() {
#ifdef CGPIPE_DEPTH_KERNEL_X86
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  return has_avx2 && g_enabled.load(std::memory_order_relaxed);
#else
  return false;
#endif
}

void set_depth_box_kernel(bool enabled) { g_enabled.store(enabled, std::memory_order_relaxed); }

#ifdef CGPIPE_DEPTH_KERNEL_X86
namespace {

#define CGPIPE_AVX2 __attribute__((target("avx2"), always_inline)) inline

// The per-triangle constants of the kernel.
struct Consts {
  __m256i below[3];  // bias - 1: E >= bias <=> E > bias - 1
  __m256 ia, z0, z1, z2;
  __m256i idv;
};

CGPIPE_AVX2 __m256i covered8(const __m256i e[3], const Consts& c) {
  const __m256i a = _mm256_and_si256(_mm256_cmpgt_epi32(e[0], c.below[0]), _mm256_cmpgt_epi32(e[1], c.below[1]));
  return _mm256_and_si256(a, _mm256_cmpgt_epi32(e[2], c.below[2]));
}

// The scalar loops' operations: float(E)·ia per lane, then l0·z0 + l1·z1 + l2·z2 left to
// right without fused multiply-adds, clamped as (zf < 0 ? 0 : zf) and (1 < zf ? 1 : zf)
// (max_ps / min_ps with the constant first keep -0 and NaN alike).
CGPIPE_AVX2 __m256 depths8(const __m256i e[3], const Consts& c) {
  const __m256 l0 = _mm256_mul_ps(_mm256_cvtepi32_ps(e[0]), c.ia);
  const __m256 l1 = _mm256_mul_ps(_mm256_cvtepi32_ps(e[1]), c.ia);
  const __m256 l2 = _mm256_mul_ps(_mm256_cvtepi32_ps(e[2]), c.ia);
  const __m256 zf = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(l0, c.z0), _mm256_mul_ps(l1, c.z1)), _mm256_mul_ps(l2, c.z2));
  return _mm256_min_ps(_mm256_set1_ps(1.0f), _mm256_max_ps(_mm256_setzero_ps(), zf));
}

// The lanes that pass the depth test (strict less; reverse: or equal where cur != ~0u).
CGPIPE_AVX2 __m256i passing8(__m256 zf, __m256 d, __m256i cur, __m256i cov, bool reverse) {
  __m256i pass = _mm256_castps_si256(_mm256_cmp_ps(zf, d, _CMP_LT_OQ));
  if (reverse) {
    const __m256i tie = _mm256_andnot_si256(_mm256_cmpeq_epi32(cur, _mm256_set1_epi32(-1)),
                                            _mm256_castps_si256(_mm256_cmp_ps(zf, d, _CMP_EQ_OQ)));
    pass = _mm256_or_si256(pass, tie);
  }
  return _mm256_and_si256(pass, cov);
}

CGPIPE_AVX2 __m256i blend_i(__m256i a, __m256i b, __m256i m) {
  return _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(a), _mm256_castsi256_ps(b), _mm256_castsi256_ps(m)));
}

CGPIPE_AVX2 int count8(__m256i m) { return __builtin_popcount(unsigned(_mm256_movemask_ps(_mm256_castsi256_ps(m)))); }

CGPIPE_AVX2 int box_body(const int32_t e0[3], const int32_t sx[3], const int32_t sy[3], const int32_t bias[3],
                         float ia, const float z[3], int n, int rows, int own, float* depth, size_t stride,
                         uint32_t* ids, uint32_t id, bool reverse) {
  Consts c;
  for (int i = 0; i < 3; ++i) c.below[i] = _mm256_set1_epi32(bias[i] - 1);
  c.ia = _mm256_set1_ps(ia);
  c.z0 = _mm256_set1_ps(z[0]);
  c.z1 = _mm256_set1_ps(z[1]);
  c.z2 = _mm256_set1_ps(z[2]);
  c.idv = _mm256_set1_epi32(int32_t(id));
  const __m256i none = _mm256_set1_epi32(-1);
  int covered = 0;
  // Wrapping 32-bit arithmetic throughout: exact wherever the true value fits (every pixel
  // of the box).
  if (n <= 4) {
    // Narrow boxes (most triangles of a dense mesh): two rows per vector, lanes 0-3 row y
    // and 4-7 row y + 1.
    const __m256i col = _mm256_setr_epi32(0, 1, 2, 3, 0, 1, 2, 3);
    const __m256i second = _mm256_setr_epi32(0, 0, 0, 0, -1, -1, -1, -1);
    __m256i row[3], step2[3];
    for (int i = 0; i < 3; ++i) {
      const __m256i syv = _mm256_set1_epi32(sy[i]);
      row[i] = _mm256_add_epi32(_mm256_add_epi32(_mm256_set1_epi32(e0[i]),
                                                 _mm256_mullo_epi32(col, _mm256_set1_epi32(sx[i]))),
                                _mm256_and_si256(second, syv));
      step2[i] = _mm256_add_epi32(syv, syv);
    }
    const __m256i in_box = _mm256_cmpgt_epi32(_mm256_set1_epi32(n), col);
    const bool whole = own >= 4;  // four pixels of every row are the caller's
    for (int y = 0; y < rows; y += 2) {
      const bool two = y + 1 < rows;
      __m256i cov = _mm256_and_si256(covered8(row, c), two ? in_box : _mm256_andnot_si256(second, in_box));
      if (!_mm256_testz_si256(cov, cov)) {
        covered += count8(cov);
        const __m256 zf = depths8(row, c);
        float* const r0 = depth + size_t(y) * stride;
        float* const r1 = r0 + stride;
        const __m128i clo = _mm256_castsi256_si128(cov), chi = _mm256_extracti128_si256(cov, 1);
        const __m128 dlo = whole ? _mm_loadu_ps(r0) : _mm_maskload_ps(r0, clo);
        const __m128 dhi = !two ? _mm_setzero_ps() : whole ? _mm_loadu_ps(r1) : _mm_maskload_ps(r1, chi);
        const __m256 d = _mm256_insertf128_ps(_mm256_castps128_ps256(dlo), dhi, 1);
        uint32_t* const i0 = ids ? ids + size_t(y) * stride : nullptr;
        uint32_t* const i1 = i0 ? i0 + stride : nullptr;
        __m256i cur = none;
        if (i0) {
          const __m128i lo = whole ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(i0))
                                   : _mm_maskload_epi32(reinterpret_cast<const int*>(i0), clo);
          const __m128i hi = !two    ? _mm_setzero_si128()
                             : whole ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(i1))
                                     : _mm_maskload_epi32(reinterpret_cast<const int*>(i1), chi);
          cur = _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
        }
        const __m256i pass = passing8(zf, d, cur, cov, reverse);
        if (!_mm256_testz_si256(pass, pass)) {
          const __m128i plo = _mm256_castsi256_si128(pass), phi = _mm256_extracti128_si256(pass, 1);
          if (whole) {
            const __m256 nd = _mm256_blendv_ps(d, zf, _mm256_castsi256_ps(pass));
            _mm_storeu_ps(r0, _mm256_castps256_ps128(nd));
            if (two) _mm_storeu_ps(r1, _mm256_extractf128_ps(nd, 1));
            if (i0) {
              const __m256i ni = blend_i(cur, c.idv, pass);
              _mm_storeu_si128(reinterpret_cast<__m128i*>(i0), _mm256_castsi256_si128(ni));
              if (two) _mm_storeu_si128(reinterpret_cast<__m128i*>(i1), _mm256_extracti128_si256(ni, 1));
            }
          } else {
            _mm_maskstore_ps(r0, plo, _mm256_castps256_ps128(zf));
            if (two) _mm_maskstore_ps(r1, phi, _mm256_extractf128_ps(zf, 1));
            if (i0) {
              _mm_maskstore_epi32(reinterpret_cast<int*>(i0), plo, _mm256_castsi256_si128(c.idv));
              if (two) _mm_maskstore_epi32(reinterpret_cast<int*>(i1), phi, _mm256_castsi256_si128(c.idv));
            }
          }
        }
      }
      for (int i = 0; i < 3; ++i) row[i] = _mm256_add_epi32(row[i], step2[i]);
    }
    return covered;
  }
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i row[3], step8[3], stepy[3];
  for (int i = 0; i < 3; ++i) {
    row[i] = _mm256_add_epi32(_mm256_set1_epi32(e0[i]), _mm256_mullo_epi32(lane, _mm256_set1_epi32(sx[i])));
    step8[i] = _mm256_set1_epi32(int32_t(uint32_t(sx[i]) * 8u));
    stepy[i] = _mm256_set1_epi32(sy[i]);
  }
  for (int y = 0; y < rows; ++y) {
    __m256i e[3] = {row[0], row[1], row[2]};
    float* const drow = depth + size_t(y) * stride;
    uint32_t* const irow = ids ? ids + size_t(y) * stride : nullptr;
    for (int k = 0; k < n; k += 8) {
      const __m256i cov = _mm256_and_si256(covered8(e, c), _mm256_cmpgt_epi32(_mm256_set1_epi32(n - k), lane));
      if (!_mm256_testz_si256(cov, cov)) {
        covered += count8(cov);
        const __m256 zf = depths8(e, c);
        // Eight pixels the caller owns: plain loads, and the old values stored back where the
        // test fails (masked moves are slow on some CPUs); else masked loads and stores.
        const bool whole = k + 8 <= own;
        const __m256 d = whole ? _mm256_loadu_ps(drow + k) : _mm256_maskload_ps(drow + k, cov);
        __m256i cur = none;
        if (irow)
          cur = whole ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(irow + k))
                      : _mm256_maskload_epi32(reinterpret_cast<const int*>(irow + k), cov);
        const __m256i pass = passing8(zf, d, cur, cov, reverse);
        if (!_mm256_testz_si256(pass, pass)) {
          if (whole) {
            _mm256_storeu_ps(drow + k, _mm256_blendv_ps(d, zf, _mm256_castsi256_ps(pass)));
            if (irow) _mm256_storeu_si256(reinterpret_cast<__m256i*>(irow + k), blend_i(cur, c.idv, pass));
          } else {
            _mm256_maskstore_ps(drow + k, pass, zf);
            if (irow) _mm256_maskstore_epi32(reinterpret_cast<int*>(irow + k), pass, c.idv);
          }
        }
      }
      for (int i = 0; i < 3; ++i) e[i] = _mm256_add_epi32(e[i], step8[i]);
    }
    for (int i = 0; i < 3; ++i) row[i] = _mm256_add_epi32(row[i], stepy[i]);
  }
  return covered;
}

}  // namespace

__attribute__((target("avx2"))) int depth_box_avx2(const int32_t e0[3], const int32_t sx[3], const int32_t sy[3],
                                                   const int32_t bias[3], float ia, const float z[3], int n, int rows,
                                                   int own, float* depth, size_t stride, uint32_t* ids, uint32_t id,
                                                   bool reverse) {
  return box_body(e0, sx, sy, bias, ia, z, n, rows, own, depth, stride, ids, id, reverse);
}

__attribute__((target("avx2"))) uint32_t depth_tile_avx2(const DepthTri* tris, const uint64_t* bins, uint32_t from,
                                                         uint32_t count, int tx0, int ty0, int tx1, int ty1,
                                                         float* depth, size_t stride, uint32_t* ids,
                                                         uint64_t* fragments) {
  constexpr int64_t kOne = int64_t(1) << kDepthSubpixelBits, kHalf = kOne / 2, kLimit = int64_t(1) << 31;
  uint64_t covered = 0;
  uint32_t i = from;
  for (; i < count; ++i) {
    const DepthTri& d = tris[uint32_t(bins[i] & 0xffffffffu)];
    const int x0 = d.xmin > tx0 ? d.xmin : tx0, x1 = d.xmax < tx1 - 1 ? d.xmax : tx1 - 1;
    const int y0 = d.ymin > ty0 ? d.ymin : ty0, y1 = d.ymax < ty1 - 1 ? d.ymax : ty1 - 1;
    const int n = x1 - x0 + 1, rows = y1 - y0 + 1;
    if (n <= 0 || rows <= 0) continue;
    if (n * rows >= kDepthTileMaxBox) break;  // the caller's loops (hierarchical z)
    // The edge functions of rasterizer.hpp's setup_edge_functions at the box's first pixel
    // center, and whether they fit in 32 bits over the box (linear: extreme at the corners).
    const int64_t px0 = int64_t(x0) * kOne + kHalf, py0 = int64_t(y0) * kOne + kHalf;
    const int64_t wx = int64_t(n - 1) * kOne, wy = int64_t(rows - 1) * kOne;
    int32_t e0[3], sx[3], sy[3], bias[3];
    bool fits = true;
    for (int k = 0; k < 3; ++k) {
      const int j = k == 2 ? 0 : k + 1, l = k == 0 ? 2 : k - 1;  // edge k: vertex j -> vertex l
      const int64_t dx = int64_t(d.x[l]) - d.x[j], dy = int64_t(d.y[l]) - d.y[j];
      const int64_t v = dx * (py0 - d.y[j]) - dy * (px0 - d.x[j]);
      const int64_t ex = -dy * wx, ey = dx * wy;
      const int64_t lo = v + (ex < 0 ? ex : 0) + (ey < 0 ? ey : 0), hi = v + (ex > 0 ? ex : 0) + (ey > 0 ? ey : 0);
      fits = fits && lo > -kLimit && hi < kLimit;
      e0[k] = int32_t(uint32_t(uint64_t(v)));
      sx[k] = int32_t(uint32_t(uint64_t(-dy * kOne)));
      sy[k] = int32_t(uint32_t(uint64_t(dx * kOne)));
      bias[k] = dy < 0 || (dy == 0 && dx < 0) ? 0 : 1;
    }
    if (!fits) break;
    const size_t at = size_t(y0) * stride + size_t(x0);
    covered += uint64_t(box_body(e0, sx, sy, bias, d.inv_area, d.z, n, rows, tx1 - x0, depth + at, stride,
                                 ids ? ids + at : nullptr, d.id, false));
  }
  *fragments += covered;
  return i;
}
#else
int depth_box_avx2(const int32_t*, const int32_t*, const int32_t*, const int32_t*, float, const float*, int, int, int,
                   float*, size_t, uint32_t*, uint32_t, bool) {
  return 0;  // never called: depth_box_kernel_available() is false
}
uint32_t depth_tile_avx2(const DepthTri*, const uint64_t*, uint32_t from, uint32_t, int, int, int, int, float*, size_t,
                         uint32_t*, uint64_t*) {
  return from;  // never called
}
#endif

}  // namespace cgpipe::raster::detail
