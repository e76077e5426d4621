// Binned SAH build: per node, the centroid bounds are cut into `nb` equal bins on each axis
// (Embree's mapping: bin = floor((c - lo) * 0.99 nb / extent)), primitives counted into them,
// and the cheapest of the nb - 1 planes per axis chosen by sweeping prefix/suffix boxes; the
// partition swaps what a two-pointer partition swaps without its data-dependent branches (the
// left count is known from the bins), then takes the children's centroid boxes (their boxes
// come from the bins). Primitive references (box; +inf, index and single
// flag in the fourth lanes; 32 bytes) are read contiguously with 4-wide SSE min/max; a bin
// keeps its count in its low corner's fourth lane (the min keeps it, an integer add counts),
// and big nodes bin even and odd references into two sets (no store-to-load chain when
// neighbours share a bin). Centroids are kept doubled (lo + hi) so no multiply is needed
// (scaling by 2 is exact: the bins are those of the centroids). Big subtrees build their
// halves in parallel, each into its own node array, concatenated afterwards (left subtree
// first), so the result is the same for any thread count.
#include "cgpipe/raytrace/bvh.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define CGPIPE_BVH_BUILD_SSE 1
#endif

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/default_init.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"

namespace cgpipe::raytrace {
namespace {

constexpr int kSahDepth = 64;  // + at most 32 median levels: depth < kMaxBvhDepth
constexpr int kMaxBins = 64;
constexpr int64_t kPrepChunk = 1 << 15;  // references made (and ids read back) in chunks of this many
constexpr uint32_t kTwoSets = 256;  // nodes of at least this many references bin into two sets (1M sphere: 128-1024 alike)
constexpr float kBinScale = 0.99f;  // Embree's: the last bin is not the only one to hold the max centroid
constexpr float kInf = std::numeric_limits<float>::infinity();
// A bin counts its references in its low corner's fourth lane as integer bits added to those
// of 1.0f, so the lane stays a normal float through min (a denormal count would be flushed to
// zero where the caller runs with denormals-are-zero, e.g. -ffast-math programs): counts below
// 2^30 stay finite (0x3f800000 + 2^30 - 1 = FLT_MAX's bits), hence kMaxPrimitives.
constexpr uint32_t kCountBias = 0x3f800000u;
constexpr size_t kMaxPrimitives = size_t(1) << 30;

// Four floats: xyz and a lane that carries primitive data (ignored by every result).
#ifdef CGPIPE_BVH_BUILD_SSE
struct F4 {
  __m128 m;
  static F4 load(const float* p) { return {_mm_load_ps(p)}; }
  static F4 all(float x) { return {_mm_set1_ps(x)}; }
  static F4 xyz0(float x, float y, float z) { return {_mm_set_ps(0, z, y, x)}; }
  static F4 xyzw(float x, float y, float z, float w) { return {_mm_set_ps(w, z, y, x)}; }
  void store(float* p) const { _mm_store_ps(p, m); }
  friend F4 operator+(F4 a, F4 b) { return {_mm_add_ps(a.m, b.m)}; }
  friend F4 operator-(F4 a, F4 b) { return {_mm_sub_ps(a.m, b.m)}; }
  friend F4 operator*(F4 a, F4 b) { return {_mm_mul_ps(a.m, b.m)}; }
  friend F4 min(F4 a, F4 b) { return {_mm_min_ps(a.m, b.m)}; }
  friend F4 max(F4 a, F4 b) { return {_mm_max_ps(a.m, b.m)}; }
  // xyz of a, lane 3 zero (the primitive data there would be a denormal in arithmetic).
  F4 xyz() const { return {_mm_and_ps(m, _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)))}; }
  // Lane 3 read and incremented as an integer (a bin's count; lanes 0-2 unchanged).
  F4 inc_w() const { return {_mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(m), _mm_set_epi32(1, 0, 0, 0)))}; }
  uint32_t w_bits() const { return uint32_t(_mm_cvtsi128_si32(_mm_shuffle_epi32(_mm_castps_si128(m), 0xff))); }
  F4 lo_w_sum(F4 o) const {  // min of xyz, lane 3 the two counts' sum (one kCountBias off)
    const __m128 mask = _mm_castsi128_ps(_mm_set_epi32(-1, 0, 0, 0));
    const __m128i both = _mm_add_epi32(_mm_castps_si128(m), _mm_castps_si128(o.m));
    const __m128 sum = _mm_castsi128_ps(_mm_sub_epi32(both, _mm_set_epi32(int32_t(kCountBias), 0, 0, 0)));
    return {_mm_or_ps(_mm_andnot_ps(mask, _mm_min_ps(m, o.m)), _mm_and_ps(mask, sum))};
  }
  // The bin per lane: clamp(f, 0, top) truncated; NaN (0 * inf for a zero extent) is bin 0.
  void bins(F4 top, int32_t out[4]) const {
    const __m128 f = _mm_min_ps(_mm_max_ps(m, _mm_setzero_ps()), top.m);
    _mm_store_si128(reinterpret_cast<__m128i*>(out), _mm_cvttps_epi32(f));
  }
};
#else
struct F4 {
  float v[4];
  static F4 load(const float* p) { return {{p[0], p[1], p[2], p[3]}}; }
  static F4 all(float x) { return {{x, x, x, x}}; }
  static F4 xyz0(float x, float y, float z) { return {{x, y, z, 0}}; }
  static F4 xyzw(float x, float y, float z, float w) { return {{x, y, z, w}}; }
  void store(float* p) const { std::memcpy(p, v, sizeof v); }
  template <class Op>
  static F4 map(F4 a, F4 b, Op op) {
    return {{op(a.v[0], b.v[0]), op(a.v[1], b.v[1]), op(a.v[2], b.v[2]), op(a.v[3], b.v[3])}};
  }
  friend F4 operator+(F4 a, F4 b) { return map(a, b, [](float x, float y) { return x + y; }); }
  friend F4 operator-(F4 a, F4 b) { return map(a, b, [](float x, float y) { return x - y; }); }
  friend F4 operator*(F4 a, F4 b) { return map(a, b, [](float x, float y) { return x * y; }); }
  // As minps/maxps: the second operand unless the first is strictly smaller (greater).
  friend F4 min(F4 a, F4 b) { return map(a, b, [](float x, float y) { return x < y ? x : y; }); }
  friend F4 max(F4 a, F4 b) { return map(a, b, [](float x, float y) { return x > y ? x : y; }); }
  F4 xyz() const { return {{v[0], v[1], v[2], 0}}; }
  F4 lo_w_sum(F4 o) const {  // min of xyz, lane 3 the two counts' sum (one kCountBias off)
    F4 r = min(*this, o);
    uint32_t a, b;
    std::memcpy(&a, &v[3], 4), std::memcpy(&b, &o.v[3], 4), a += b - kCountBias, std::memcpy(&r.v[3], &a, 4);
    return r;
  }
  F4 inc_w() const {
    F4 r = *this;
    uint32_t w;
    std::memcpy(&w, &r.v[3], 4), ++w, std::memcpy(&r.v[3], &w, 4);
    return r;
  }
  uint32_t w_bits() const {
    uint32_t w;
    std::memcpy(&w, &v[3], 4);
    return w;
  }
  void bins(F4 top, int32_t out[4]) const {
    for (int i = 0; i < 4; ++i) {
      const float f = v[i] > 0 ? v[i] : 0;
      out[i] = int32_t(f < top.v[i] ? f : top.v[i]);
    }
  }
};
#endif

// A primitive's box with its index and single flag in the fourth lanes: the build reads and
// partitions these contiguously instead of going through `order`. The low corner's fourth
// lane is +inf, so a bin's min keeps the count it holds there.
struct alignas(16) PrimRef {
  float lo[3];
  float inf;     // +inf
  float hi[3];
  uint32_t tag;  // index | single << 31 (single: intersected alone, BvhOptions::first_single)
  F4 vlo() const { return F4::load(lo); }
  F4 vhi() const { return F4::load(hi); }
  F4 centroid2() const { return (vlo() + vhi()).xyz(); }  // 2 x Bbox3f::center()
  uint32_t id() const { return tag & 0x7fffffffu; }
  uint32_t single() const { return tag >> 31; }
};
static_assert(sizeof(PrimRef) == 32);

// Half the surface area of the box [lo, hi] (xyz lanes); empty boxes are never asked.
float half_area(F4 lo, F4 hi) {
  alignas(16) float d[4];
  (hi - lo).store(d);
  return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

struct Bounds2 {  // a node's box and its doubled centroids' box, and how many singles it holds
  F4 lo = F4::all(kInf), hi = F4::all(-kInf), clo = F4::all(kInf), chi = F4::all(-kInf);
  uint32_t singles = 0;
  void add(F4 a, F4 b, uint32_t single) {
    const F4 c = (a + b).xyz();
    lo = min(lo, a), hi = max(hi, b), clo = min(clo, c), chi = max(chi, c);
    singles += single;
  }
  void add(const PrimRef& p) { add(p.vlo(), p.vhi(), p.single()); }
};

Bounds2 bounds_of(const PrimRef* r, uint32_t n) {
  Bounds2 g;
  for (uint32_t i = 0; i < n; ++i) g.add(r[i]);
  return g;
}

struct Bin {
  F4 lo, hi;  // lo's fourth lane: kCountBias + the count (integer bits)
  uint32_t count() const { return lo.w_bits() - kCountBias; }
};

struct Split {
  float cost;
  int axis = -1, pos = 0;  // left: bins <= pos on axis
  uint32_t left_count = 0;
  F4 llo, lhi, rlo, rhi;   // the sides' boxes (unions of their bins' boxes)
};

// A subtree built by one task: its nodes depth-first; a node whose halves were built in
// parallel is marked pad = kHasParts, with its halves at parts[offset] and parts[offset + 1].
struct Part {
  std::vector<BvhNode> nodes;
  std::vector<std::unique_ptr<Part>> parts;
};
constexpr uint8_t kHasParts = 1;

struct Builder {
  PrimRef* refs;
  uint32_t* scratch;  // as many as refs: a node of refs[begin, end) uses scratch[begin, end)
  BvhOptions opt;
  // leaf_block = 2^block_shift (when pow2): the sweeps' block counts shift instead of dividing.
  bool pow2 = (opt.leaf_block & (opt.leaf_block - 1)) == 0;
  uint32_t block_shift = uint32_t(__builtin_ctz(uint32_t(opt.leaf_block)));
  uint32_t parallel_threshold = 0;  // opt.parallel_threshold, or the automatic one (build_bvh)

  // The nodes to reserve for a part of n references: its whole tree when it is built in one
  // piece, else its root (the halves go to parts of their own).
  size_t part_nodes(uint32_t n) const {
    return n > parallel_threshold ? 1 : 2 * size_t(n) / size_t(opt.leaf_block) + 1;
  }

  // The intersection cost of n primitives of which s are singles.
  float blocks(uint32_t n, uint32_t s) const {
    return float((n - s + uint32_t(opt.leaf_block) - 1) / uint32_t(opt.leaf_block) + s);
  }

  // Per-bin boxes and counts of one node's primitives on each axis (kSingles: and the singles).
  template <bool kSingles>
  struct Bins {
    Bin box[3][kMaxBins];
    uint32_t scnt[kSingles ? 3 : 1][kSingles ? kMaxBins : 1];
    void clear(int nbins) {
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < nbins; ++b) {
          box[a][b] = {F4::xyzw(kInf, kInf, kInf, 1.0f), F4::all(-kInf)};  // 1.0f: kCountBias
          if constexpr (kSingles) scnt[a][b] = 0;
        }
    }
    void add(const PrimRef* r, uint32_t begin, uint32_t end, F4 clo, F4 scale, F4 top) {
      for (uint32_t i = begin; i < end; ++i) {
        const PrimRef& p = r[i];
        const F4 lo = p.vlo(), hi = p.vhi();
        alignas(16) int32_t bi[4];
        (((lo + hi).xyz() - clo) * scale).bins(top, bi);
        for (int a = 0; a < 3; ++a) {
          Bin& b = box[a][bi[a]];
          b.lo = min(b.lo, lo).inc_w(), b.hi = max(b.hi, hi);  // lane 3: count < inf, + 1
          if constexpr (kSingles) scnt[a][bi[a]] += p.single();
        }
      }
    }
    // Even references into these bins, odd ones into `odd` (two sets: consecutive references
    // in one bin do not wait for each other's store), then odd merged in.
    void add2(const PrimRef* r, uint32_t begin, uint32_t end, F4 clo, F4 scale, F4 top, Bins& odd, int nbins) {
      static_assert(!kSingles);
      uint32_t i = begin;
      for (; i + 1 < end; i += 2) {
        const F4 lo0 = r[i].vlo(), hi0 = r[i].vhi(), lo1 = r[i + 1].vlo(), hi1 = r[i + 1].vhi();
        alignas(16) int32_t b0[4], b1[4];
        (((lo0 + hi0).xyz() - clo) * scale).bins(top, b0);
        (((lo1 + hi1).xyz() - clo) * scale).bins(top, b1);
        for (int a = 0; a < 3; ++a) {
          Bin& x = box[a][b0[a]];
          x.lo = min(x.lo, lo0).inc_w(), x.hi = max(x.hi, hi0);
          Bin& y = odd.box[a][b1[a]];
          y.lo = min(y.lo, lo1).inc_w(), y.hi = max(y.hi, hi1);
        }
      }
      if (i < end) add(r, i, end, clo, scale, top);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < nbins; ++b) {
          Bin& x = box[a][b];
          const Bin& y = odd.box[a][b];
          x.lo = x.lo.lo_w_sum(y.lo), x.hi = max(x.hi, y.hi);
        }
    }
  };

  // Bins refs[begin, end) on all three axes at once and sweeps each axis for the cheapest
  // plane below `best.cost`. kSingles: count singles per bin too (nodes that hold any).
  template <bool kSingles, bool kPow2>
  void find_split(uint32_t begin, uint32_t end, const Bounds2& nb, int nbins, F4 scale, F4 top, Split& best) const {
    Bins<kSingles> bins;
    bins.clear(nbins);
    if constexpr (!kSingles) {
      if (end - begin >= kTwoSets) {
        Bins<kSingles> odd;
        odd.clear(nbins);
        bins.add2(refs, begin, end, nb.clo, scale, top, odd, nbins);
      } else {
        bins.add(refs, begin, end, nb.clo, scale, top);
      }
    } else {
      bins.add(refs, begin, end, nb.clo, scale, top);
    }
    const auto& scnt = bins.scnt;
    const uint32_t n = end - begin;
    const uint32_t add = uint32_t(opt.leaf_block) - 1, shift = block_shift;
    auto blocks = [&](uint32_t c, uint32_t sc) {
      if constexpr (kPow2) return float(((c - sc + add) >> shift) + sc);
      else return this->blocks(c, sc);
    };
    const float inv_area = 1.0f / std::max(2 * half_area(nb.lo, nb.hi), 1e-30f);
    alignas(16) float ext[4];
    (nb.chi - nb.clo).store(ext);
    for (int axis = 0; axis < 3; ++axis) {
      if (!(ext[axis] > 0)) continue;
      float right_cost[kMaxBins];
      F4 lo = F4::all(kInf), hi = F4::all(-kInf);
      uint32_t c = 0, sc = 0;
      for (int b = nbins - 1; b > 0; --b) {
        lo = min(lo, bins.box[axis][b].lo), hi = max(hi, bins.box[axis][b].hi);
        c += bins.box[axis][b].count();
        if constexpr (kSingles) sc += scnt[axis][b];
        right_cost[b] = c ? blocks(c, sc) * 2 * half_area(lo, hi) : 0;
      }
      lo = F4::all(kInf), hi = F4::all(-kInf);
      c = 0, sc = 0;
      for (int b = 0; b + 1 < nbins; ++b) {
        lo = min(lo, bins.box[axis][b].lo), hi = max(hi, bins.box[axis][b].hi);
        c += bins.box[axis][b].count();
        if constexpr (kSingles) sc += scnt[axis][b];
        if (c == 0 || c == n) continue;
        const float cost = 1.0f + (blocks(c, sc) * 2 * half_area(lo, hi) + right_cost[b + 1]) * inv_area;
        if (cost < best.cost) best.cost = cost, best.axis = axis, best.pos = b, best.left_count = c;
      }
    }
    if (best.axis < 0) return;
    best.llo = best.rlo = F4::all(kInf), best.lhi = best.rhi = F4::all(-kInf);
    for (int b = 0; b < nbins; ++b) {
      const Bin& x = bins.box[best.axis][b];
      if (b <= best.pos) best.llo = min(best.llo, x.lo), best.lhi = max(best.lhi, x.hi);
      else best.rlo = min(best.rlo, x.lo), best.rhi = max(best.rhi, x.hi);
    }
  }

  // The two-pointer partition's result without its data-dependent branches, `mid` known (the
  // left side's count from the bins): the misplaced references of each side are listed in
  // order (right ones in [begin, mid) from the front, left ones in [mid, end) from the back),
  // the k-th of one swapped with the k-th of the other (what the two pointers do); then each
  // side's centroid bounds in one pass.
  template <class Left>
  void partition_known(PrimRef* r, uint32_t begin, uint32_t mid, uint32_t end, Left left, Bounds2& lb, Bounds2& rb) const {
    uint32_t* wrong_l = scratch + begin;  // right references in [begin, mid)
    uint32_t* wrong_r = scratch + mid;    // left references in [mid, end), from the back
    uint32_t ml = 0, mr = 0;
    for (uint32_t i = begin; i < mid; ++i) wrong_l[ml] = i, ml += !left(r[i]);
    for (uint32_t j = end; j-- > mid;) wrong_r[mr] = j, mr += left(r[j]);
    CGPIPE_CHECK(ml == mr);  // the bins' count is the predicate's (same float operations)
    for (uint32_t k = 0; k < ml; ++k) {
      PrimRef &a = r[wrong_l[k]], &b = r[wrong_r[k]];
      const F4 alo = a.vlo(), ahi = a.vhi(), blo = b.vlo(), bhi = b.vhi();
      blo.store(a.lo), bhi.store(a.hi), alo.store(b.lo), ahi.store(b.hi);
    }
    const Bounds2 l = centroid_bounds(r + begin, mid - begin), rr = centroid_bounds(r + mid, end - mid);
    lb.clo = l.clo, lb.chi = l.chi, lb.singles = l.singles;
    rb.clo = rr.clo, rb.chi = rr.chi, rb.singles = rr.singles;
  }
  static Bounds2 centroid_bounds(const PrimRef* p, uint32_t n) {
    F4 clo = F4::all(kInf), chi = F4::all(-kInf);
    uint32_t s = 0;
    for (uint32_t i = 0; i < n; ++i) {
      const F4 c = p[i].centroid2();
      clo = min(clo, c), chi = max(chi, c), s += p[i].single();
    }
    Bounds2 g;
    g.clo = clo, g.chi = chi, g.singles = s;
    return g;
  }

  // Builds refs[begin, end) (bounds given) into `part` (node indices local to it).
  void build(uint32_t begin, uint32_t end, const Bounds2& nb, Part& part, int depth) const {
    std::vector<BvhNode>& out = part.nodes;
    const uint32_t me = uint32_t(out.size());
    {
      alignas(16) float lo[4], hi[4];
      nb.lo.store(lo), nb.hi.store(hi);
      out.push_back(BvhNode{{lo[0], lo[1], lo[2]}, begin, {hi[0], hi[1], hi[2]}, 0, 0, 0});
    }
    const uint32_t n = end - begin;
    auto make_leaf = [&] {
      out[me].offset = begin;
      out[me].count = uint16_t(n);
    };
    // A leaf of at most one block costs 1, any split 1 + a positive term: SAH keeps it.
    if (n <= 1 || (nb.singles == 0 && n <= uint32_t(std::min(opt.leaf_block, opt.max_leaf_size)))) return make_leaf();

    // Best binned split over the three axes, binned in one pass; small nodes use fewer bins
    // (as Embree's builder does). A node too big for a leaf takes the best plane even when
    // the SAH prefers a leaf (Embree's rule); only when there is none, the median.
    const int nbins = std::clamp(int(std::min<uint32_t>(4 + n / 20, uint32_t(opt.bins))), 2, kMaxBins);
    Split best{n <= uint32_t(opt.max_leaf_size) ? blocks(n, nb.singles) : kInf};
    alignas(16) float ext[4], clo[4];
    (nb.chi - nb.clo).store(ext);
    nb.clo.store(clo);
    float k[3];
    for (int a = 0; a < 3; ++a) k[a] = kBinScale * float(nbins) / ext[a];  // inf for a zero extent
    if (depth < kSahDepth && (ext[0] > 0 || ext[1] > 0 || ext[2] > 0)) {
      // Below depth kSahDepth only median splits: the depth stays under kMaxBvhDepth (traversal stack).
      const F4 scale = F4::xyz0(k[0], k[1], k[2]), top = F4::all(float(nbins - 1));
      if (nb.singles) {
        if (pow2) find_split<true, true>(begin, end, nb, nbins, scale, top, best);
        else find_split<true, false>(begin, end, nb, nbins, scale, top, best);
      } else {
        if (pow2) find_split<false, true>(begin, end, nb, nbins, scale, top, best);
        else find_split<false, false>(begin, end, nb, nbins, scale, top, best);
      }
    }
    uint32_t mid = begin;
    int axis = 0;
    Bounds2 lb, rb;
    PrimRef* r = refs;
    if (best.axis >= 0) {
      axis = best.axis;
      // bin <= pos  <=>  clamp(f, 0, nbins - 1) < pos + 1  <=>  !(f >= pos + 1) (NaN: bin 0),
      // with f from the binning's float operations.
      const float ka = k[axis], lo = clo[axis], limit = float(best.pos + 1);
      auto left = [=](const PrimRef& p) { return !((p.lo[axis] + p.hi[axis] - lo) * ka >= limit); };
      mid = begin + best.left_count;
      partition_known(r, begin, mid, end, left, lb, rb);
      lb.lo = best.llo, lb.hi = best.lhi, rb.lo = best.rlo, rb.hi = best.rhi;
    }
    if (best.axis < 0 || mid == begin || mid == end) {
      if (n <= uint32_t(opt.max_leaf_size)) return make_leaf();
      // No plane separates the centroids (or all coincide): split at the median of the widest axis.
      axis = ext[0] >= ext[1] ? (ext[0] >= ext[2] ? 0 : 2) : (ext[1] >= ext[2] ? 1 : 2);
      mid = begin + n / 2;
      std::nth_element(r + begin, r + mid, r + end, [&](const PrimRef& a, const PrimRef& b) {
        const float ca = a.lo[axis] + a.hi[axis], cb = b.lo[axis] + b.hi[axis];
        return ca < cb || (ca == cb && a.id() < b.id());
      });
      lb = bounds_of(r + begin, mid - begin), rb = bounds_of(r + mid, end - mid);
    }
    out[me].axis = uint8_t(axis);
    if (n > parallel_threshold) {
      // The halves become parts of their own (no copies while building; flattened once).
      const uint32_t slot = uint32_t(part.parts.size());
      part.parts.push_back(std::make_unique<Part>());
      part.parts.push_back(std::make_unique<Part>());
      out[me].offset = slot, out[me].pad = kHasParts;
      Part &left = *part.parts[slot], &right = *part.parts[slot + 1];
      left.nodes.reserve(part_nodes(mid - begin));
      right.nodes.reserve(part_nodes(end - mid));
      tbb::parallel_invoke([&] { build(begin, mid, lb, left, depth + 1); },
                           [&] { build(mid, end, rb, right, depth + 1); });
    } else {
      build(begin, mid, lb, part, depth + 1);
      out[me].offset = uint32_t(out.size());
      build(mid, end, rb, part, depth + 1);
    }
  }

  // Appends `part` to `out` depth-first, its parts in place of their parents' children, with
  // right-child offsets made global.
  static void flatten(const Part& part, std::vector<BvhNode>& out) {
    std::vector<uint32_t> global(part.nodes.size());
    for (size_t i = 0; i < part.nodes.size(); ++i) {
      global[i] = uint32_t(out.size());
      out.push_back(part.nodes[i]);
      if (part.nodes[i].pad == kHasParts) {
        const uint32_t slot = part.nodes[i].offset;
        flatten(*part.parts[slot], out);
        out[global[i]].offset = uint32_t(out.size());
        out[global[i]].pad = 0;
        flatten(*part.parts[slot + 1], out);
      }
    }
    for (size_t i = 0; i < part.nodes.size(); ++i)
      if (!part.nodes[i].leaf() && part.nodes[i].pad != kHasParts) out[global[i]].offset = global[part.nodes[i].offset];
  }
};

float area(const Bbox3f& b) {
  if (b.empty()) return 0;
  glm::vec3 d = b.max - b.min;
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

}  // namespace

Bvh build_bvh(std::span<const Bbox3f> boxes, const BvhOptions& opt) {
  Bvh bvh;
  CGPIPE_CHECK(opt.max_leaf_size >= 1 && opt.max_leaf_size <= 65535);
  CGPIPE_CHECK(opt.leaf_block >= 1 && opt.leaf_block <= 64);
  if (boxes.size() >= kMaxPrimitives)
    throw Error(fmt::format("too many primitives for the BVH: {} (at most {})", boxes.size(), kMaxPrimitives - 1));
  // The references and the root's bounds in fixed chunks (in parallel), the chunks' bounds
  // merged in order: the same bits as one loop (a min keeps the later of equal values either way).
  const uint32_t total = uint32_t(boxes.size());
  const int64_t chunks = (int64_t(total) + kPrepChunk - 1) / kPrepChunk;
  // (not zero-filled: every element is written; large arrays on huge pages)
  struct FreeArray {
    void operator()(void* p) const { free_array(p); }
  };
  std::unique_ptr<PrimRef[], FreeArray> refs(
      static_cast<PrimRef*>(allocate_array(sizeof(PrimRef) * total, alignof(PrimRef))));
  std::vector<Bounds2> chunk_bounds(static_cast<size_t>(chunks));
  std::vector<uint32_t> chunk_empty(static_cast<size_t>(chunks), 0);
  parallel_for(chunks, 1, [&](int64_t k0, int64_t k1) {
    for (int64_t k = k0; k < k1; ++k) {
      Bounds2 g;
      uint32_t empty = 0;
      const uint32_t end = uint32_t(std::min<int64_t>(total, (k + 1) * kPrepChunk));
      for (uint32_t i = uint32_t(k * kPrepChunk); i < end; ++i) {
        const Bbox3f& b = boxes[i];
        PrimRef& r = refs[i];
        const F4 lo = F4::xyzw(b.min.x, b.min.y, b.min.z, kInf), hi = F4::xyz0(b.max.x, b.max.y, b.max.z);
        const uint32_t single = i >= opt.first_single ? 1u : 0u;
        lo.store(r.lo), hi.store(r.hi), r.tag = i | single << 31;
        if (b.empty()) ++empty;
        else g.add(lo, hi, single);
      }
      chunk_bounds[size_t(k)] = g, chunk_empty[size_t(k)] = empty;
    }
  });
  Bounds2 all;
  uint32_t n = total;
  for (int64_t k = 0; k < chunks; ++k) {
    const Bounds2& g = chunk_bounds[size_t(k)];
    all.lo = min(all.lo, g.lo), all.hi = max(all.hi, g.hi), all.clo = min(all.clo, g.clo), all.chi = max(all.chi, g.chi);
    all.singles += g.singles, n -= chunk_empty[size_t(k)];
  }
  if (n < total) {  // empty boxes are dropped (rare: compacted in one pass)
    uint32_t j = 0;
    for (uint32_t i = 0; i < total; ++i)
      if (!boxes[i].empty()) refs[j++] = refs[i];
  }
  if (n == 0) return bvh;
  std::unique_ptr<uint32_t[], FreeArray> scratch(
      static_cast<uint32_t*>(allocate_array(sizeof(uint32_t) * n, alignof(uint32_t))));
  Builder b{refs.get(), scratch.get(), opt};
  // Automatic: halves of more than 1024 references in parallel, but no more than ~64 parts
  // (each part costs a few microseconds of allocation and flattening).
  b.parallel_threshold =
      opt.parallel_threshold > 0 ? uint32_t(opt.parallel_threshold) : std::max<uint32_t>(1024, n / 64);
  Part root;
  root.nodes.reserve(b.part_nodes(n));
  b.build(0, n, all, root, 0);
  if (root.parts.empty()) {
    bvh.nodes = std::move(root.nodes);
  } else {
    const size_t most = 2 * size_t(n) / size_t(opt.leaf_block) + 1;
    reserve_huge(bvh.nodes, most);  // (on huge pages from 4 MiB)
    bvh.nodes.reserve(most);
    Builder::flatten(root, bvh.nodes);
  }
  reserve_huge(bvh.order, n);
  bvh.order.resize(n);
  parallel_for((int64_t(n) + kPrepChunk - 1) / kPrepChunk, 1, [&](int64_t k0, int64_t k1) {
    const size_t end = size_t(std::min<int64_t>(n, k1 * kPrepChunk));
    for (size_t i = size_t(k0 * kPrepChunk); i < end; ++i) bvh.order[i] = refs[i].id();
  });
  return bvh;
}

double Bvh::sah_cost() const {
  if (nodes.empty()) return 0;
  auto a = [&](const BvhNode& n) { return double(area(Bbox3f(n.min, n.max))); };
  double root = std::max(a(nodes[0]), 1e-300), cost = 0;
  for (const BvhNode& n : nodes) cost += a(n) / root * (n.leaf() ? double(n.count) : 1.0);
  return cost;
}

}  // namespace cgpipe::raytrace
