// BVH4 traversal kernels (internal): the 4-wide slab test (pbrt-v4's Bounds3::IntersectP
// with its widening of t_far, per lane, here 1 + 2 gamma(4): see kSlabWiden; single rays fold
// it into the inverse direction), nearest-hit traversal ordered by the children's entry
// distance, depth-first any-hit traversal in the binary tree's leaf order, and a 4-wide
// watertight triangle test that rejects only lanes the scalar test (intersect.cpp) rejects
// and completes the lanes it decides with the scalar test's own remaining operations (the
// scalar test itself only for edge functions exactly 0), so every hit is
// intersect_triangle's bit for bit.
#pragma once

// CGPIPE_BVH4_PORTABLE (defined before including) selects the portable F4 even where SSE2
// exists, in an inline namespace of its own (no clash with the SSE definitions elsewhere in
// the program): the tests run the portable kernels on x86 too.
#if (defined(__SSE2__) || defined(_M_X64)) && !defined(CGPIPE_BVH4_PORTABLE)
#include <emmintrin.h>
#define CGPIPE_BVH4_SSE 1
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "cgpipe/raytrace/bvh4.hpp"
#include "cgpipe/raytrace/intersect.hpp"

namespace cgpipe::raytrace::detail {
#ifdef CGPIPE_BVH4_PORTABLE
inline namespace portable {
#endif

#ifdef CGPIPE_BVH4_SSE
struct F4 {
  __m128 m;
  static F4 load(const float* p) { return {_mm_load_ps(p)}; }
  static F4 all(float x) { return {_mm_set1_ps(x)}; }
  friend F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.m, b.m)}; }
  friend F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.m, b.m)}; }
  friend F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.m, b.m)}; }
  // & | ^ combine comparison masks (the portable F4 does lane-wise logic); bit_and, bit_or
  // and bit_xor are bitwise on any values
  friend F4 operator&(F4 a, F4 b) { return {_mm_and_ps(a.m, b.m)}; }
  friend F4 operator|(F4 a, F4 b) { return {_mm_or_ps(a.m, b.m)}; }
  friend F4 operator^(F4 a, F4 b) { return {_mm_xor_ps(a.m, b.m)}; }
  friend F4 operator<(F4 a, F4 b) { return {_mm_cmplt_ps(a.m, b.m)}; }
  friend F4 operator>(F4 a, F4 b) { return {_mm_cmpgt_ps(a.m, b.m)}; }
  friend F4 operator<=(F4 a, F4 b) { return {_mm_cmple_ps(a.m, b.m)}; }
  friend F4 operator==(F4 a, F4 b) { return {_mm_cmpeq_ps(a.m, b.m)}; }
  // max/min returning `keep` when x is NaN (SSE returns the second operand when unordered).
  static F4 max_keep(F4 x, F4 keep) { return {_mm_max_ps(x.m, keep.m)}; }
  static F4 min_keep(F4 x, F4 keep) { return {_mm_min_ps(x.m, keep.m)}; }
  int mask() const { return _mm_movemask_ps(m); }
  int signs() const { return _mm_movemask_ps(m); }  // the lanes' sign bits
  static F4 bit_xor(F4 a, F4 b) { return {_mm_xor_ps(a.m, b.m)}; }
  static F4 bit_or(F4 a, F4 b) { return {_mm_or_ps(a.m, b.m)}; }
  static F4 bit_and(F4 a, F4 b) { return {_mm_and_ps(a.m, b.m)}; }
  void store(float* p) const { _mm_storeu_ps(p, m); }
  float hmin() const {  // the smallest lane (no NaN lanes)
    const __m128 a = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtss_f32(_mm_min_ps(a, _mm_shuffle_ps(a, a, _MM_SHUFFLE(1, 0, 3, 2))));
  }
  // For the hit completion (division correctly rounded as the scalar one: the same bits).
  static F4 loadu(const void* p) { return {_mm_loadu_ps(static_cast<const float*>(p))}; }
  void storeu(void* p) const { _mm_storeu_ps(static_cast<float*>(p), m); }
  // two floats (lanes 0, 1; 0 above), through __m64, which may alias anything
  static F4 load2(const void* p) { return {_mm_loadl_pi(_mm_setzero_ps(), static_cast<const __m64*>(p))}; }
  void store2(void* p) const { _mm_storel_pi(static_cast<__m64*>(p), m); }
  float hsum3() const {  // (lane 0 + lane 1) + lane 2
    return (_mm_cvtss_f32(m) + _mm_cvtss_f32(_mm_shuffle_ps(m, m, 1))) + _mm_cvtss_f32(_mm_movehl_ps(m, m));
  }
  friend F4 operator/(F4 a, F4 b) { return {_mm_div_ps(a.m, b.m)}; }
  static F4 abs(F4 a) { return {_mm_andnot_ps(_mm_set1_ps(-0.0f), a.m)}; }  // std::abs: the sign bit cleared
  template <int C>
  F4 broadcast() const {  // lane C in every lane
    return {_mm_shuffle_ps(m, m, _MM_SHUFFLE(C, C, C, C))};
  }
  static F4 set(float a, float b, float c, float d) { return {_mm_setr_ps(a, b, c, d)}; }
};
#else
struct F4 {  // portable fallback with the same semantics
  float v[4];
  static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static F4 all(float x) { return {{x, x, x, x}}; }
#define CGPIPE_F4_OP(op, expr)                  \
  friend F4 operator op(F4 a, F4 b) {           \
    F4 r;                                       \
    for (int i = 0; i < 4; ++i) r.v[i] = expr;  \
    return r;                                   \
  }
  static float bits(bool b) {
    uint32_t u = b ? 0xffffffffu : 0u;
    float f;
    __builtin_memcpy(&f, &u, 4);
    return f;
  }
  static bool on(float f) {
    uint32_t u;
    __builtin_memcpy(&u, &f, 4);
    return u != 0;
  }
  CGPIPE_F4_OP(+, a.v[i] + b.v[i])
  CGPIPE_F4_OP(-, a.v[i] - b.v[i])
  CGPIPE_F4_OP(*, a.v[i] * b.v[i])
  CGPIPE_F4_OP(/, a.v[i] / b.v[i])
  CGPIPE_F4_OP(&, bits(on(a.v[i]) && on(b.v[i])))
  CGPIPE_F4_OP(|, bits(on(a.v[i]) || on(b.v[i])))
  CGPIPE_F4_OP(^, bits(on(a.v[i]) != on(b.v[i])))
  CGPIPE_F4_OP(<, bits(a.v[i] < b.v[i]))
  CGPIPE_F4_OP(>, bits(a.v[i] > b.v[i]))
  CGPIPE_F4_OP(<=, bits(a.v[i] <= b.v[i]))
  CGPIPE_F4_OP(==, bits(a.v[i] == b.v[i]))
#undef CGPIPE_F4_OP
  static F4 max_keep(F4 x, F4 keep) {
    F4 r;
    for (int i = 0; i < 4; ++i) r.v[i] = x.v[i] > keep.v[i] ? x.v[i] : keep.v[i];
    return r;
  }
  static F4 min_keep(F4 x, F4 keep) {
    F4 r;
    for (int i = 0; i < 4; ++i) r.v[i] = x.v[i] < keep.v[i] ? x.v[i] : keep.v[i];
    return r;
  }
  int mask() const {
    int m = 0;
    for (int i = 0; i < 4; ++i) m |= on(v[i]) << i;
    return m;
  }
  int signs() const {
    int m = 0;
    for (int i = 0; i < 4; ++i) m |= int(std::signbit(v[i])) << i;
    return m;
  }
  template <class Op>
  static F4 bitwise(F4 a, F4 b, Op op) {
    F4 r;
    for (int i = 0; i < 4; ++i) {
      uint32_t x, y;
      __builtin_memcpy(&x, &a.v[i], 4);
      __builtin_memcpy(&y, &b.v[i], 4);
      x = op(x, y);
      __builtin_memcpy(&r.v[i], &x, 4);
    }
    return r;
  }
  static F4 bit_xor(F4 a, F4 b) { return bitwise(a, b, [](uint32_t x, uint32_t y) { return x ^ y; }); }
  static F4 bit_or(F4 a, F4 b) { return bitwise(a, b, [](uint32_t x, uint32_t y) { return x | y; }); }
  static F4 bit_and(F4 a, F4 b) { return bitwise(a, b, [](uint32_t x, uint32_t y) { return x & y; }); }
  void store(float* p) const {
    for (int i = 0; i < 4; ++i) p[i] = v[i];
  }
  float hmin() const { return std::min(std::min(v[0], v[1]), std::min(v[2], v[3])); }
  static F4 loadu(const void* p) {
    F4 r;
    __builtin_memcpy(r.v, p, 16);
    return r;
  }
  void storeu(void* p) const { __builtin_memcpy(p, v, 16); }
  static F4 load2(const void* p) {
    F4 r{{0, 0, 0, 0}};
    __builtin_memcpy(r.v, p, 8);
    return r;
  }
  void store2(void* p) const { __builtin_memcpy(p, v, 8); }
  float hsum3() const { return (v[0] + v[1]) + v[2]; }
  static F4 abs(F4 a) { return bit_and(a, bits_of(0x7fffffffu)); }
  template <int C>
  F4 broadcast() const {
    return all(v[C]);
  }
  static F4 set(float a, float b, float c, float d) { return {{a, b, c, d}}; }
  static F4 bits_of(uint32_t u) {
    float f;
    __builtin_memcpy(&f, &u, 4);
    return all(f);
  }
};
#endif

inline int first_lane(int mask) { return __builtin_ctz(unsigned(mask)); }

// The widening of a slab test's far distances (pbrt-v4's Bounds3::IntersectP, there
// 1 + 2 gamma(3)). An entry distance has three roundings (the subtraction, the division
// behind inv, the product), an exit distance four (the widening's own product as well), so
// entry <= exit exactly implies computed entry <= computed exit when w (1 - u)^4 >= (1 + u)^3,
// about 1 + 7u: 1 + 2 gamma(4) (1 + 8u in float) is, pbrt's 1 + 6u is not quite.
inline constexpr float kSlabWiden = 1 + 2 * gamma_bound(4);
static_assert(kSlabWiden == 1 + 0x1p-21f);  // 1 + 8u, u = 2^-24

// The per-ray constants of the 4-wide tests.
struct Ray4 {
  F4 o[3], inv[3];
  F4 inv_far[3];  // inv times kSlabWiden, for the far planes (hit_boxes)
  int neg[3];
  int kx, ky, kz;
  F4 sx, sy, sz;
  Ray4() = default;  // unset
  Ray4(glm::vec3 origin, glm::vec3 direction, const WatertightRay& wr) : Ray4(origin, direction) { shear(wr); }
  // The box-test part only: shear() must come before triangle_candidates (trees without
  // triangles never need it; a nearest-hit query sets it at its first pack with triangles).
  Ray4(glm::vec3 origin, glm::vec3 direction) {
    for (int a = 0; a < 3; ++a) {
      const float inv_d = 1.0f / direction[a];
      o[a] = F4::all(origin[a]);
      inv[a] = F4::all(inv_d);
      inv_far[a] = inv[a] * F4::all(kSlabWiden);  // lane by lane the float product inv_d * w
      neg[a] = inv_d < 0;
    }
    kx = ky = kz = 0;
  }
  void shear(const WatertightRay& wr) {
    kx = wr.kx, ky = wr.ky, kz = wr.kz;
    sx = F4::all(wr.sx), sy = F4::all(wr.sy), sz = F4::all(wr.sz);
  }
};

// Lanes whose child box the ray enters at some t in [0, t_max]; the entry distances in tn.
// A far distance is (far - o) * (inv * w), w = kSlabWiden, where pbrt computes
// ((far - o) * inv) * w: the same four roundings (subtraction, the division behind inv, two
// products) of the same exact value times w, so the bound of kSlabWiden holds as it is (a
// box the ray enters before t_max is never dropped; tested on grazing rays against exact
// arithmetic), and the widening multiply leaves the per-node chain that decides the next node
// (2-3% of a primary ray's time on the 1M sphere). t_max itself is not widened, as in pbrt: a
// box entered within rounding of t_max may be dropped (a hit there is no nearer than t_max to
// float precision). The entry distances are pbrt's.
inline int hit_boxes(const Bvh4Node& n, const Ray4& r, float t_max, float tn[4]) {
  F4 t0 = F4::all(0.0f), t1 = F4::all(t_max);
  for (int a = 0; a < 3; ++a) {
    const F4 near = F4::load(r.neg[a] ? n.hi[a] : n.lo[a]);
    const F4 far = F4::load(r.neg[a] ? n.lo[a] : n.hi[a]);
    t0 = F4::max_keep((near - r.o[a]) * r.inv[a], t0);
    t1 = F4::min_keep((far - r.o[a]) * r.inv_far[a], t1);
  }
  t0.store(tn);
  return (t0 <= t1).mask();
}

// What the 4-wide watertight test computed for its candidate lanes (stored only when there
// are candidates): a lane with no edge function exactly 0 (not in `zero`) is decided by
// finish_lane from these with intersect_triangle's own remaining operations; lanes in `zero`
// need the scalar test (its double fallback and tie rule).
struct LaneHits {
  alignas(16) float u[4], v[4], w[4], det[4], t_scaled[4];
  int zero;
};

// The watertight test's shear, edge functions and distance bound for four (ray, triangle)
// pairs lane by lane: vertices relative to the lane's ray origin in the ray's (kx, ky, kz)
// axis order, its shear (sx, sy, sz); the lanes that may hit with 0 < t < t_max.
inline int watertight_lanes(F4 Ax, F4 Ay, F4 Az, F4 Bx, F4 By, F4 Bz, F4 Cx, F4 Cy, F4 Cz, F4 sx, F4 sy, F4 sz,
                            F4 t_max, LaneHits& out) {
  const F4 ax = Ax - sx * Az, ay = Ay - sy * Az;
  const F4 bx = Bx - sx * Bz, by = By - sy * Bz;
  const F4 cx = Cx - sx * Cz, cy = Cy - sy * Cz;
  const F4 u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
  const F4 zero = F4::all(0.0f);
  const F4 any_zero = (u == zero) | (v == zero) | (w == zero);
  const F4 det = u + v + w;
  const F4 t_scaled = u * (sz * Az) + v * (sz * Bz) + w * (sz * Cz);
  const F4 limit = t_max * det;
  // The scalar test's conditions for lanes without a zero edge function, in fewer operations:
  // u, v, w of one sign (some negative and some positive otherwise: differing sign bits;
  // NaN lanes fail below), so det has that sign too (a sum of nonzero values of one sign);
  // then det > 0 ? 0 < t_scaled < limit : limit < t_scaled < 0 is the first form with
  // t_scaled and limit negated when det is negative (flipping their sign bits).
  const int mixed = F4::bit_or(F4::bit_xor(u, v), F4::bit_xor(u, w)).signs();
  const F4 det_sign = F4::bit_and(det, F4::all(-0.0f));
  const F4 ts = F4::bit_xor(t_scaled, det_sign), lim = F4::bit_xor(limit, det_sign);
  const int mask = any_zero.mask() | (~mixed & ((ts > zero) & (ts < lim)).mask());
  out.zero = any_zero.mask();
  if (mask) u.store(out.u), v.store(out.v), w.store(out.w), det.store(out.det), t_scaled.store(out.t_scaled);
  return mask;
}

// intersect_triangle's end for lane l of a watertight_lanes candidate outside LaneHits::zero
// (no edge function 0, so its double fallback and tie rule do not apply): the same range
// test against t_max (lower than or equal to the one the lanes were tested with), division
// and barycentrics, so the same hit bit for bit.
inline bool finish_lane(const LaneHits& h, int l, float t_max, TriangleHit& hit) {
  const float det = h.det[l], t_scaled = h.t_scaled[l];
  if (det > 0 ? (t_scaled <= 0 || t_scaled >= t_max * det) : (t_scaled >= 0 || t_scaled <= t_max * det))
    return false;
  const float inv = 1.0f / det;
  hit.t = t_scaled * inv;
  if (!(hit.t > 0) || !(hit.t < t_max)) return false;
  hit.b0 = h.u[l] * inv;
  hit.b1 = h.v[l] * inv;
  hit.b2 = h.w[l] * inv;
  return true;
}

// Lanes of a pack that may hold a triangle hit with 0 < t < t_max: every lane the scalar
// watertight test accepts (the same float operations in the same order), and the lanes
// with an edge function exactly 0, which the scalar test settles (double fallback, tie rule).
inline int triangle_candidates(const PrimPack4& p, const Ray4& r, float t_max, LaneHits& out) {
  if (p.flags & kPackNoTriangles) return out.zero = 0;
  const F4 Ax = F4::load(p.v[0][r.kx]) - r.o[r.kx], Ay = F4::load(p.v[0][r.ky]) - r.o[r.ky],
           Az = F4::load(p.v[0][r.kz]) - r.o[r.kz];
  const F4 Bx = F4::load(p.v[1][r.kx]) - r.o[r.kx], By = F4::load(p.v[1][r.ky]) - r.o[r.ky],
           Bz = F4::load(p.v[1][r.kz]) - r.o[r.kz];
  const F4 Cx = F4::load(p.v[2][r.kx]) - r.o[r.kx], Cy = F4::load(p.v[2][r.ky]) - r.o[r.ky],
           Cz = F4::load(p.v[2][r.kz]) - r.o[r.kz];
  return watertight_lanes(Ax, Ay, Az, Bx, By, Bz, Cx, Cy, Cz, r.sx, r.sy, r.sz, F4::all(t_max), out);
}

// Lane `lane`'s triangle of a pack against the single ray: finish_lane where the 4-wide test
// decided, else intersect_triangle on the lane's vertices.
inline bool pack_triangle_hit(const PrimPack4& p, int lane, const LaneHits& h, const WatertightRay& wr, float t_max,
                              TriangleHit& hit) {
  if (!(h.zero & (1 << lane))) return finish_lane(h, lane, t_max, hit);
  auto v = [&](int k) { return glm::vec3(p.v[k][0][lane], p.v[k][1][lane], p.v[k][2][lane]); };
  return intersect_triangle(wr, v(0), v(1), v(2), t_max, hit);
}

// Nearest-hit traversal. leaf(pack, best) tests a pack and lowers best on hits. The nearest
// hit child is visited next without a stack round trip; the others are pushed farthest first.
template <class Leaf>
inline void traverse_nearest(const Bvh4& b, const Ray4& r, float& best, Leaf&& leaf) {
  if (b.root == kBvh4Empty) return;
  struct Entry {
    uint32_t node;
    float t;
  };
  Entry stack[kBvh4Stack];
  int sp = 0;
  uint32_t node = b.root;
  for (;;) {
    while (!(node & kBvh4Leaf)) {
      const Bvh4Node& n = b.nodes[node];
      float tn[4];
      int mask = hit_boxes(n, r, best, tn);
      if (mask == 0) goto pop;
      int i = first_lane(mask);
      mask &= mask - 1;
      if (mask == 0) {  // one child
        node = n.child[i];
        continue;
      }
      int j = first_lane(mask);
      mask &= mask - 1;
      if (mask == 0) {  // two: the nearer next, the other on the stack
        if (tn[j] < tn[i]) std::swap(i, j);
        stack[sp++] = {n.child[j], tn[j]};
        node = n.child[i];
        continue;
      }
      // Three or four: insertion into the stack top, nearest on top, then pop it.
      const int base = sp;
      auto push = [&](int k) {
        const Entry c{n.child[k], tn[k]};
        int at = sp++;
        while (at > base && stack[at - 1].t < c.t) {
          stack[at] = stack[at - 1];
          --at;
        }
        stack[at] = c;
      };
      push(i);
      push(j);
      while (mask) {
        push(first_lane(mask));
        mask &= mask - 1;
      }
      node = stack[--sp].node;
    }
    for (uint32_t k = node & ~kBvh4Leaf;; ++k) {
      leaf(b.packs[k], best);
      if (b.packs[k].flags & kPackLast) break;
    }
  pop:
    for (;;) {
      if (sp == 0) return;
      const Entry e = stack[--sp];
      if (e.t <= best) {  // else the box test against the lowered best would fail
        node = e.node;
        break;
      }
    }
  }
}

// Any-hit traversal in depth-first child order (the binary tree's leaf order). leaf(pack)
// returns false to stop; the result is false when stopped.
template <class Leaf>
inline bool traverse_any(const Bvh4& b, const Ray4& r, float t_max, Leaf&& leaf) {
  if (b.root == kBvh4Empty) return true;
  uint32_t stack[kBvh4Stack];
  int sp = 0;
  stack[sp++] = b.root;
  while (sp > 0) {
    const uint32_t node = stack[--sp];
    if (node & kBvh4Leaf) {
      for (uint32_t k = node & ~kBvh4Leaf;; ++k) {
        if (!leaf(b.packs[k])) return false;
        if (b.packs[k].flags & kPackLast) break;
      }
      continue;
    }
    const Bvh4Node& n = b.nodes[node];
    float tn[4];
    const int mask = hit_boxes(n, r, t_max, tn);
    for (int i = 3; i >= 0; --i)
      if (mask & (1 << i)) stack[sp++] = n.child[i];
  }
  return true;
}

// ---- packets of four coherent rays (Wald et al., "Interactive Rendering with Coherent Ray
// Tracing", 2001, on the 4-wide tree): one node fetch and box test for four rays. Only for
// rays with the same direction signs and the same watertight axes (kx, ky, kz), so each lane
// does exactly the single-ray arithmetic.
struct Packet4 {
  F4 o[3], inv[3];  // per ray (lanes)
  int neg[3];       // shared
  int kx, ky, kz;   // shared
  F4 sx, sy, sz;    // per ray
};

// A node's near and far planes per axis for the packet's direction signs (four children
// each); packet_hit_box takes child C's from them.
struct PacketNode {
  F4 near[3], far[3];
  PacketNode(const Bvh4Node& n, const Packet4& p) {
    for (int a = 0; a < 3; ++a) {
      near[a] = F4::load(p.neg[a] ? n.hi[a] : n.lo[a]);
      far[a] = F4::load(p.neg[a] ? n.lo[a] : n.hi[a]);
    }
  }
};

// Rays (lanes) that enter child C's box within [0, t_max[lane]] (all ones); their entry
// distances in t0.
template <int C>
inline F4 packet_hit_box(const PacketNode& n, const Packet4& p, F4 t_max, F4& t0) {
  const F4 widen = F4::all(kSlabWiden);
  t0 = F4::all(0.0f);
  F4 tf = F4::all(std::numeric_limits<float>::infinity());
  // The widening multiplies the smallest far distance once: rounding is monotone, so
  // min(f_a * w) = min(f_a) * w, and NaN distances are skipped either way (t_max when all
  // are): the mask of widening each axis, with the same four roundings per exit distance as
  // hit_boxes (which widens inv instead; the two masks may differ in the last bit, both
  // conservative).
  for (int a = 0; a < 3; ++a) {
    t0 = F4::max_keep((n.near[a].template broadcast<C>() - p.o[a]) * p.inv[a], t0);
    tf = F4::min_keep((n.far[a].template broadcast<C>() - p.o[a]) * p.inv[a], tf);
  }
  return t0 <= F4::min_keep(tf * widen, t_max);
}

// Rays that may hit triangle `lane` of the pack: triangle_candidates with rays and
// triangles swapped (the same operations per lane; LaneHits lanes are rays).
inline int packet_triangle_candidates(const PrimPack4& pk, int lane, const Packet4& p, F4 t_max, LaneHits& out) {
  auto vtx = [&](int v, int axis) { return F4::all(pk.v[v][axis][lane]); };
  const F4 Ax = vtx(0, p.kx) - p.o[p.kx], Ay = vtx(0, p.ky) - p.o[p.ky], Az = vtx(0, p.kz) - p.o[p.kz];
  const F4 Bx = vtx(1, p.kx) - p.o[p.kx], By = vtx(1, p.ky) - p.o[p.ky], Bz = vtx(1, p.kz) - p.o[p.kz];
  const F4 Cx = vtx(2, p.kx) - p.o[p.kx], Cy = vtx(2, p.ky) - p.o[p.ky], Cz = vtx(2, p.kz) - p.o[p.kz];
  return watertight_lanes(Ax, Ay, Az, Bx, By, Bz, Cx, Cy, Cz, p.sx, p.sy, p.sz, t_max, out);
}

// Nearest-hit traversal of four rays together: a child is entered when any ray enters its
// box; children in order of the smallest entry distance. leaf(pack, best) lowers best[ray].
template <class Leaf>
inline void traverse_packet(const Bvh4& b, const Packet4& p, float best[4], Leaf&& leaf) {
  if (b.root == kBvh4Empty) return;
  struct Entry {
    uint32_t node;
    float t;
  };
  Entry stack[kBvh4Stack];
  int sp = 0;
  uint32_t node = b.root;
  auto max_best = [&] { return std::max(std::max(best[0], best[1]), std::max(best[2], best[3])); };
  for (;;) {
    while (!(node & kBvh4Leaf)) {
      const Bvh4Node& n = b.nodes[node];
      const F4 t_max = F4::load(best);
      const F4 inf = F4::all(std::numeric_limits<float>::infinity());
      Entry hit[4];
      int count = 0;
      const PacketNode pn(n, p);
      auto child = [&]<int C>() {
        if (n.child[C] == kBvh4Empty) return;
        F4 t0;
        const F4 rays = packet_hit_box<C>(pn, p, t_max, t0);
        if (!rays.mask()) return;
        // the smallest entry distance of the rays that enter (t0 is never NaN: max_keep from 0)
        const float tmin = F4::bit_xor(inf, F4::bit_and(rays, F4::bit_xor(t0, inf))).hmin();
        // insertion by distance, farthest first
        int at = count++;
        while (at > 0 && hit[at - 1].t < tmin) {
          hit[at] = hit[at - 1];
          --at;
        }
        hit[at] = {n.child[C], tmin};
      };
      child.template operator()<0>();
      child.template operator()<1>();
      child.template operator()<2>();
      child.template operator()<3>();
      if (count == 0) goto pop;
      for (int k = 0; k + 1 < count; ++k) stack[sp++] = hit[k];
      node = hit[count - 1].node;
    }
    for (uint32_t k = node & ~kBvh4Leaf;; ++k) {
      leaf(b.packs[k], best);
      if (b.packs[k].flags & kPackLast) break;
    }
  pop:
    for (;;) {
      if (sp == 0) return;
      const Entry e = stack[--sp];
      if (e.t <= max_best()) {
        node = e.node;
        break;
      }
    }
  }
}

#ifdef CGPIPE_BVH4_PORTABLE
}  // namespace portable
#endif
}  // namespace cgpipe::raytrace::detail
