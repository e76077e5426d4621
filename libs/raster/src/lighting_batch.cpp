// Gouraud's per-vertex normals and lighting; see lighting_batch.hpp.
#include "cgpipe/raster/lighting_batch.hpp"

#include <glm/geometric.hpp>

#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

#include "avx2_load.hpp"
#define CGPIPE_LIGHT_AVX2 1
#endif

namespace cgpipe::raster {

namespace {

void light_scalar(const VertexLighting& l, const glm::vec3* world, const glm::vec3* normals, const uint8_t* used,
                  size_t n, glm::vec3* normal_out, LightingResult* front, LightingResult* back) {
  for (size_t i = 0; i < n; ++i) {
    if (!used[i]) continue;
    glm::vec3 nrm = l.normal_from_object * normals[i];
    const float len = glm::length(nrm);
    nrm = len > 0 ? nrm / len : glm::vec3(0);
    normal_out[i] = nrm;
    front[i] = evaluate_lighting({world[i], nrm, l.eye}, l.material, l.lights, l.reflection);
    if (back) back[i] = evaluate_lighting({world[i], -nrm, l.eye}, l.material, l.lights, l.reflection);
  }
}

// power() (lighting.cpp) computes these exponents exactly by the same multiplications in
// every lane; others call std::pow.
bool exact_exponent(float e) { return e == 0.0f || e == 1.0f || (e > 1.0f && e <= 256.0f && e == float(int(e))); }

bool exponents_ok(const VertexLighting& l) {
  if (l.material.ks != glm::vec3(0.0f) && !exact_exponent(l.material.shininess)) return false;
  for (const LightSource& L : l.lights)
    if (L.type == LightType::Spot && L.cos_cutoff > -1.0f && !exact_exponent(L.exponent)) return false;
  return true;
}

#if CGPIPE_LIGHT_AVX2
CGPIPE_AVX2_BEGIN


struct V3 {
  __m256 x, y, z;
};

inline __m256 add(__m256 a, __m256 b) { return _mm256_add_ps(a, b); }
inline __m256 sub(__m256 a, __m256 b) { return _mm256_sub_ps(a, b); }
inline __m256 mul(__m256 a, __m256 b) { return _mm256_mul_ps(a, b); }
inline __m256 bc(float v) { return _mm256_set1_ps(v); }
inline V3 bc3(glm::vec3 v) { return {bc(v.x), bc(v.y), bc(v.z)}; }
inline V3 add3(V3 a, V3 b) { return {add(a.x, b.x), add(a.y, b.y), add(a.z, b.z)}; }
inline V3 sub3(V3 a, V3 b) { return {sub(a.x, b.x), sub(a.y, b.y), sub(a.z, b.z)}; }
inline V3 scale3(V3 a, __m256 s) { return {mul(a.x, s), mul(a.y, s), mul(a.z, s)}; }
// -a (the sign flipped, as glm's unary minus: -(+0) = -0).
inline V3 neg3(V3 a) {
  const __m256 sign = _mm256_set1_ps(-0.0f);
  return {_mm256_xor_ps(a.x, sign), _mm256_xor_ps(a.y, sign), _mm256_xor_ps(a.z, sign)};
}
// glm::dot: (x·x' + y·y') + z·z'.
inline __m256 dot3(V3 a, V3 b) { return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z)); }
// m ? b : a, per lane.
inline __m256 sel(__m256 a, __m256 b, __m256 m) { return _mm256_blendv_ps(a, b, m); }
inline V3 sel3(V3 a, V3 b, __m256 m) { return {sel(a.x, b.x, m), sel(a.y, b.y, m), sel(a.z, b.z, m)}; }
// std::max(v, 0.0f) = v < 0 ? 0 : v (a NaN stays).
inline __m256 max0(__m256 v) { return sel(v, _mm256_setzero_ps(), _mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_LT_OQ)); }
inline __m256 gt0(__m256 v) { return _mm256_cmp_ps(v, _mm256_setzero_ps(), _CMP_GT_OQ); }

// power(b, e) for an exact_exponent e.
inline __m256 power8(__m256 b, float e) {
  if (e == 0.0f) return bc(1.0f);
  if (e == 1.0f) return b;
  unsigned k = unsigned(e);
  __m256 r = bc(1.0f), x = b;
  for (;;) {
    if (k & 1u) r = mul(r, x);
    k >>= 1;
    if (k == 0) return r;
    x = mul(x, x);
  }
}

// evaluate_lighting of eight points p with normals n (no shadows), its branches as lane masks.
void evaluate8(const VertexLighting& l, V3 p, V3 n, V3& mod, V3& unmod) {
  const SurfaceMaterial& m = l.material;
  const __m256 zero = _mm256_setzero_ps();
  mod = {zero, zero, zero};
  unmod = bc3(m.ke);
  const bool specular = m.ks != glm::vec3(0.0f);
  // v = normalize(eye - p) (n where p is the eye): computed up front, the same value the
  // scalar loop computes at its first specular light.
  V3 v = n;
  if (specular) {
    const V3 d = sub3(bc3(l.eye), p);
    const __m256 vlen = _mm256_sqrt_ps(dot3(d, d));
    v = sel3(n, scale3(d, _mm256_div_ps(bc(1.0f), vlen)), gt0(vlen));
  }
  for (const LightSource& L : l.lights) {
    if (L.type == LightType::Ambient) {
      mod = add3(mod, bc3(m.ka * L.diffuse));
      continue;
    }
    V3 lv;
    __m256 att = bc(1.0f);
    if (L.type == LightType::Directional) {
      lv = bc3(-L.direction);
    } else {
      const V3 d = sub3(bc3(L.position), p);
      const __m256 dist = _mm256_sqrt_ps(dot3(d, d));
      lv = sel3(n, scale3(d, _mm256_div_ps(bc(1.0f), dist)), gt0(dist));
      const __m256 denom = add(add(bc(L.attenuation.x), mul(bc(L.attenuation.y), dist)),
                               mul(mul(bc(L.attenuation.z), dist), dist));
      att = sel(zero, _mm256_div_ps(bc(1.0f), denom), gt0(denom));
    }
    __m256 spot = bc(1.0f);
    if (L.type == LightType::Spot && L.cos_cutoff > -1.0f) {
      const __m256 c = dot3(neg3(lv), bc3(L.direction));
      spot = sel(zero, power8(max0(c), L.exponent), _mm256_cmp_ps(c, bc(L.cos_cutoff), _CMP_GE_OQ));
    }
    const __m256 k = mul(mul(att, spot), bc(1.0f));  // att · spot · s, s = 1
    const __m256 active = _mm256_cmp_ps(k, zero, _CMP_NEQ_UQ);  // the scalar loop skips k == 0
    if (_mm256_testz_ps(active, active)) continue;
    const __m256 ndotl = dot3(n, lv);
    const __m256 lambert = max0(ndotl);
    const V3 term = {mul(mul(mul(k, bc(m.kd.x)), bc(L.diffuse.x)), lambert),
                     mul(mul(mul(k, bc(m.kd.y)), bc(L.diffuse.y)), lambert),
                     mul(mul(mul(k, bc(m.kd.z)), bc(L.diffuse.z)), lambert)};
    mod = sel3(mod, add3(mod, term), active);
    if (!specular || L.specular == glm::vec3(0.0f)) continue;
    const __m256 lit = _mm256_and_ps(active, gt0(ndotl));
    if (_mm256_testz_ps(lit, lit)) continue;
    __m256 base;
    if (l.reflection == Reflection::BlinnPhong) {
      const V3 h = add3(lv, v);
      const __m256 hl = _mm256_sqrt_ps(dot3(h, h));
      const V3 hn = sel3(n, scale3(h, _mm256_div_ps(bc(1.0f), hl)), gt0(hl));
      base = max0(dot3(n, hn));
    } else {
      const V3 refl = sub3(scale3(n, mul(bc(2.0f), ndotl)), lv);  // reflect(-l, n)
      base = max0(dot3(refl, v));
    }
    const __m256 spec = power8(base, m.shininess);
    const V3 sterm = {mul(mul(mul(k, bc(m.ks.x)), bc(L.specular.x)), spec),
                      mul(mul(mul(k, bc(m.ks.y)), bc(L.specular.y)), spec),
                      mul(mul(mul(k, bc(m.ks.z)), bc(L.specular.z)), spec)};
    unmod = sel3(unmod, add3(unmod, sterm), lit);
  }
}

void store8(const V3& mod, const V3& unmod, const uint8_t* used, LightingResult* out) {
  alignas(32) float b[6][8];
  _mm256_store_ps(b[0], mod.x);
  _mm256_store_ps(b[1], mod.y);
  _mm256_store_ps(b[2], mod.z);
  _mm256_store_ps(b[3], unmod.x);
  _mm256_store_ps(b[4], unmod.y);
  _mm256_store_ps(b[5], unmod.z);
  for (int j = 0; j < 8; ++j)
    if (used[j]) out[j] = {{b[0][j], b[1][j], b[2][j]}, {b[3][j], b[4][j], b[5][j]}};
}

size_t light_avx2(const VertexLighting& l, const glm::vec3* world, const glm::vec3* normals, const uint8_t* used,
                  size_t n, glm::vec3* normal_out, LightingResult* front, LightingResult* back) {
  const glm::mat3& N = l.normal_from_object;
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t any;
    std::memcpy(&any, used + i, 8);
    if (!any) continue;
    V3 on;
    detail::load_vec3x8(&normals[i].x, on.x, on.y, on.z);
    // glm's mat3 · vec3: (m0·x + m1·y) + m2·z per row.
    V3 nrm;
    nrm.x = add(add(mul(bc(N[0][0]), on.x), mul(bc(N[1][0]), on.y)), mul(bc(N[2][0]), on.z));
    nrm.y = add(add(mul(bc(N[0][1]), on.x), mul(bc(N[1][1]), on.y)), mul(bc(N[2][1]), on.z));
    nrm.z = add(add(mul(bc(N[0][2]), on.x), mul(bc(N[1][2]), on.y)), mul(bc(N[2][2]), on.z));
    const __m256 len = _mm256_sqrt_ps(dot3(nrm, nrm));
    const __m256 pos = gt0(len), zero = _mm256_setzero_ps();
    nrm = {sel(zero, _mm256_div_ps(nrm.x, len), pos), sel(zero, _mm256_div_ps(nrm.y, len), pos),
           sel(zero, _mm256_div_ps(nrm.z, len), pos)};
    alignas(32) float bx[8], by[8], bz[8];
    _mm256_store_ps(bx, nrm.x);
    _mm256_store_ps(by, nrm.y);
    _mm256_store_ps(bz, nrm.z);
    for (int j = 0; j < 8; ++j)
      if (used[i + size_t(j)]) normal_out[i + size_t(j)] = {bx[j], by[j], bz[j]};
    V3 p;
    detail::load_vec3x8(&world[i].x, p.x, p.y, p.z);
    V3 mod, unmod;
    evaluate8(l, p, nrm, mod, unmod);
    store8(mod, unmod, used + i, front + i);
    if (back) {
      evaluate8(l, p, neg3(nrm), mod, unmod);
      store8(mod, unmod, used + i, back + i);
    }
  }
  return i;
}
CGPIPE_AVX2_END

using detail::cpu_has_avx2;
#endif

}  // namespace

bool light_vertices_simd(const VertexLighting& l) {
#if CGPIPE_LIGHT_AVX2
  return cpu_has_avx2() && exponents_ok(l);
#else
  (void)l;
  return false;
#endif
}

void light_vertices(const VertexLighting& l, const glm::vec3* world, const glm::vec3* normals, const uint8_t* used,
                    size_t n, glm::vec3* normal_out, LightingResult* front, LightingResult* back, VertexPath path) {
  size_t done = 0;
#if CGPIPE_LIGHT_AVX2
  if (path == VertexPath::Auto && light_vertices_simd(l)) done = light_avx2(l, world, normals, used, n, normal_out, front, back);
#endif
  if (done < n)
    light_scalar(l, world + done, normals + done, used + done, n - done, normal_out + done, front + done,
                 back ? back + done : nullptr);
}

}  // namespace cgpipe::raster
