// The vertex stage's transform; see vertex_batch.hpp.
#include "cgpipe/raster/vertex_batch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpipe/raster/rasterizer.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

#include "avx2_load.hpp"
#define CGPIPE_VERTEX_AVX2 1
#endif

namespace cgpipe::raster {

namespace {

void transform_scalar(const VertexTransform& t, const glm::vec3* positions, size_t n, const VertexOutputs& out) {
  for (size_t i = 0; i < n; ++i) {
    const glm::vec4 w = t.world_from_object * glm::vec4(positions[i], 1.0f);
    const glm::vec3 world = glm::vec3(w) / w.w;
    out.world[i] = world;
    const glm::vec4 cv = t.clip_from_world * glm::vec4(world, 1.0f);
    out.clip[i] = cv;
    const uint8_t code = uint8_t(clip_outcode(cv, t.volume));
    out.outcode[i] = code;
    const bool ok = code == 0 && std::isfinite(cv.w);
    out.win_ok[i] = ok;
    if (ok) {
      const glm::vec3 win = window_from_clip(t.viewport, cv);  // perspective divide + viewport
      out.win[i] = {to_fixed(win.x), to_fixed(win.y), std::clamp(win.z, 0.0f, 1.0f), 1.0f / cv.w};
    }
  }
}

#if CGPIPE_VERTEX_AVX2
CGPIPE_AVX2_BEGIN
// Eight vertices per step. Each product and sum is the one glm's mat4 · vec4 does, in its
// order: (m0·x + m1·y) + (m2·z + m3·w) with w = 1 (m3·1 = m3 exactly); the compare
// predicates keep the scalar NaN behaviour (a NaN distance is outside, NaN depth stays NaN
// through std::clamp, NaN coordinates go to -kMaxWindowCoord in to_fixed).

inline __m256 row(const __m256 (&m)[4][4], int r, __m256 x, __m256 y, __m256 z) {
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(m[0][r], x), _mm256_mul_ps(m[1][r], y)),
                       _mm256_add_ps(_mm256_mul_ps(m[2][r], z), m[3][r]));
}

// to_fixed, eight at a time.
inline __m256i to_fixed8(__m256 v) {
  const __m256 max_coord = _mm256_set1_ps(kMaxWindowCoord), min_coord = _mm256_set1_ps(-kMaxWindowCoord);
  v = _mm256_blendv_ps(v, min_coord, _mm256_cmp_ps(v, min_coord, _CMP_NGT_UQ));  // !(v > -max), NaN too
  v = _mm256_blendv_ps(v, max_coord, _mm256_cmp_ps(v, max_coord, _CMP_GT_OQ));
  return _mm256_cvtps_epi32(_mm256_mul_ps(v, _mm256_set1_ps(float(kSubpixelOne))));  // exact, rounded to nearest even
}

// Stores eight 4-vectors (a[k], b[k], c[k], d[k]) at dst.
inline void transpose_store(__m256 a, __m256 b, __m256 c, __m256 d, float* dst) {
  const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpackhi_ps(a, b);
  const __m256 t2 = _mm256_unpacklo_ps(c, d), t3 = _mm256_unpackhi_ps(c, d);
  const __m256 v0 = _mm256_shuffle_ps(t0, t2, 0x44), v1 = _mm256_shuffle_ps(t0, t2, 0xee);
  const __m256 v2 = _mm256_shuffle_ps(t1, t3, 0x44), v3 = _mm256_shuffle_ps(t1, t3, 0xee);
  _mm_storeu_ps(dst + 0, _mm256_castps256_ps128(v0));
  _mm_storeu_ps(dst + 4, _mm256_castps256_ps128(v1));
  _mm_storeu_ps(dst + 8, _mm256_castps256_ps128(v2));
  _mm_storeu_ps(dst + 12, _mm256_castps256_ps128(v3));
  _mm_storeu_ps(dst + 16, _mm256_extractf128_ps(v0, 1));
  _mm_storeu_ps(dst + 20, _mm256_extractf128_ps(v1, 1));
  _mm_storeu_ps(dst + 24, _mm256_extractf128_ps(v2, 1));
  _mm_storeu_ps(dst + 28, _mm256_extractf128_ps(v3, 1));
}

size_t transform_avx2(const VertexTransform& t, const glm::vec3* positions, size_t n, const VertexOutputs& out) {
  __m256 M[4][4], C[4][4];
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      M[c][r] = _mm256_set1_ps(t.world_from_object[c][r]);
      C[c][r] = _mm256_set1_ps(t.clip_from_world[c][r]);
    }
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f);
  const __m256 gx = _mm256_set1_ps(t.volume.guard_x), gy = _mm256_set1_ps(t.volume.guard_y);
  const __m256 vpx = _mm256_set1_ps(t.viewport.x), vpy = _mm256_set1_ps(t.viewport.y);
  const __m256 vpw = _mm256_set1_ps(t.viewport.width), vph = _mm256_set1_ps(t.viewport.height);
  const __m256 vpn = _mm256_set1_ps(t.viewport.depth_near);
  const __m256 vpd = _mm256_set1_ps(t.viewport.depth_far - t.viewport.depth_near);
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  const __m256 flt_max = _mm256_set1_ps(std::numeric_limits<float>::max());
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    __m256 x, y, z;
    detail::load_vec3x8(&positions[i].x, x, y, z);
    const __m256 hw = row(M, 3, x, y, z);
    const __m256 wx = _mm256_div_ps(row(M, 0, x, y, z), hw), wy = _mm256_div_ps(row(M, 1, x, y, z), hw),
                 wz = _mm256_div_ps(row(M, 2, x, y, z), hw);
    alignas(32) float bx[8], by[8], bz[8];
    _mm256_store_ps(bx, wx);
    _mm256_store_ps(by, wy);
    _mm256_store_ps(bz, wz);
    for (int k = 0; k < 8; ++k) out.world[i + size_t(k)] = {bx[k], by[k], bz[k]};
    const __m256 cx = row(C, 0, wx, wy, wz), cy = row(C, 1, wx, wy, wz), cz = row(C, 2, wx, wy, wz),
                 cw = row(C, 3, wx, wy, wz);
    transpose_store(cx, cy, cz, cw, &out.clip[i].x);
    // Outcode bits (clip_outcode): near w + z, far w - z, left gx·w + x, right gx·w - x,
    // bottom gy·w + y, top gy·w - y; a bit where !(distance >= 0).
    const __m256 gxw = _mm256_mul_ps(gx, cw), gyw = _mm256_mul_ps(gy, cw);
    const __m256 d[6] = {_mm256_add_ps(cw, cz),  _mm256_sub_ps(cw, cz),  _mm256_add_ps(gxw, cx),
                         _mm256_sub_ps(gxw, cx), _mm256_add_ps(gyw, cy), _mm256_sub_ps(gyw, cy)};
    __m256i code = _mm256_setzero_si256();
    for (int k = 0; k < 6; ++k)
      code = _mm256_or_si256(code, _mm256_and_si256(_mm256_castps_si256(_mm256_cmp_ps(d[k], zero, _CMP_NGE_UQ)),
                                                    _mm256_set1_epi32(1 << k)));
    const __m256 finite = _mm256_cmp_ps(_mm256_and_ps(cw, abs_mask), flt_max, _CMP_LE_OQ);
    const __m256i ok =
        _mm256_and_si256(_mm256_cmpeq_epi32(code, _mm256_setzero_si256()), _mm256_castps_si256(finite));
    alignas(32) int32_t bc[8], bo[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(bc), code);
    _mm256_store_si256(reinterpret_cast<__m256i*>(bo), ok);
    for (int k = 0; k < 8; ++k) {
      out.outcode[i + size_t(k)] = uint8_t(bc[k]);
      out.win_ok[i + size_t(k)] = bo[k] ? 1 : 0;
    }
    if (_mm256_testz_si256(ok, ok)) continue;
    // window_from_clip: vp.x + ((x / w + 1) · 0.5) · width, likewise y, z (then clamped).
    const __m256 inv_w = _mm256_div_ps(one, cw);
    const __m256 sx = _mm256_add_ps(vpx, _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(cx, inv_w), one), half), vpw));
    const __m256 sy = _mm256_add_ps(vpy, _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(cy, inv_w), one), half), vph));
    __m256 sz = _mm256_add_ps(vpn, _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(cz, inv_w), one), half), vpd));
    sz = _mm256_blendv_ps(sz, zero, _mm256_cmp_ps(sz, zero, _CMP_LT_OQ));  // std::clamp(z, 0, 1)
    sz = _mm256_blendv_ps(sz, one, _mm256_cmp_ps(one, sz, _CMP_LT_OQ));
    transpose_store(_mm256_castsi256_ps(to_fixed8(sx)), _mm256_castsi256_ps(to_fixed8(sy)), sz, inv_w,
                    reinterpret_cast<float*>(&out.win[i]));
  }
  return i;
}
CGPIPE_AVX2_END

using detail::cpu_has_avx2;
#endif

}  // namespace

bool vertex_simd_available() {
#if CGPIPE_VERTEX_AVX2
  return cpu_has_avx2();
#else
  return false;
#endif
}

void transform_vertices(const VertexTransform& t, const glm::vec3* positions, size_t n, const VertexOutputs& out,
                        VertexPath path) {
  size_t done = 0;
#if CGPIPE_VERTEX_AVX2
  if (path == VertexPath::Auto && cpu_has_avx2()) done = transform_avx2(t, positions, n, out);
#endif
  if (done < n)
    transform_scalar(t, positions + done, n - done,
                     {out.world + done, out.clip + done, out.outcode + done, out.win_ok + done, out.win + done});
}

}  // namespace cgpipe::raster
