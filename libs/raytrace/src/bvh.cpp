// Binned SAH build: per node, the centroid bounds are cut into `bins` equal bins on each
// axis, primitives counted into them, and the cheapest of the bins-1 planes chosen by
// sweeping prefix/suffix boxes; the partition pass grows both children's boxes and centroid
// boxes as it goes (2 passes per node: bin, partition). Primitive references
// (box + index, 32 bytes) are read contiguously. Big subtrees build their halves in parallel, each into its
// own node array, concatenated afterwards (left subtree first), so the result is the same
// for any thread count.
#include "cgpipe/raytrace/bvh.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <limits>

#include <glm/common.hpp>

#include "cgpipe/core/check.hpp"

namespace cgpipe::raytrace {
namespace {

float area(const Bbox3f& b) {
  if (b.empty()) return 0;
  glm::vec3 d = b.max - b.min;
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

constexpr int kSahDepth = 64;  // + at most 32 median levels: depth < kMaxBvhDepth

// The bin of a centroid coordinate; robust to tiny extents (k = inf: 0 * inf is NaN -> bin 0).
inline int bin_of(float c, float lo, float k, int nb) {
  const float f = (c - lo) * k;
  return f >= float(nb - 1) ? nb - 1 : f > 0 ? int(f) : 0;
}

// A primitive's box with its index in the fourth lanes: the build reads and partitions
// these contiguously instead of going through `order`.
struct PrimRef {
  glm::vec3 lo;
  uint32_t id;
  glm::vec3 hi;
  uint32_t single;  // 1: intersected alone (BvhOptions::first_single), 0: in blocks
  glm::vec3 centroid() const { return (lo + hi) * 0.5f; }  // = Bbox3f::center()
};

// min/max as given (Bbox3f(a, b) would sort the corners of an empty bin into an infinite box).
Bbox3f box_of(glm::vec3 lo, glm::vec3 hi) {
  Bbox3f b;
  b.min = lo, b.max = hi;
  return b;
}

struct Bounds2 {  // a node's box and its centroids' box, and how many singles it holds
  Bbox3f box, cbox;
  uint32_t singles = 0;
};

struct Grow {  // running box and centroid box
  glm::vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
  glm::vec3 clo = lo, chi = hi;
  uint32_t singles = 0;
  void add(const PrimRef& p) {
    singles += p.single;
    lo = glm::min(lo, p.lo);
    hi = glm::max(hi, p.hi);
    const glm::vec3 c = p.centroid();
    clo = glm::min(clo, c);
    chi = glm::max(chi, c);
  }
  Bounds2 bounds() const {
    Bounds2 b;
    b.box.min = lo, b.box.max = hi, b.cbox.min = clo, b.cbox.max = chi;
    b.singles = singles;
    return b;
  }
};

Bounds2 bounds_of(const PrimRef* r, uint32_t n) {
  Grow g;
  for (uint32_t i = 0; i < n; ++i) g.add(r[i]);
  return g.bounds();
}

struct Builder {
  std::vector<PrimRef>& refs;
  BvhOptions opt;

  // The intersection cost of n primitives of which s are singles.
  float blocks(uint32_t n, uint32_t s = 0) const {
    return float((n - s + uint32_t(opt.leaf_block) - 1) / uint32_t(opt.leaf_block) + s);
  }

  // Builds refs[begin, end) (bounds given) into `out` (indices local to out; right-child
  // offsets local too, shifted by the caller when appending).
  void build(uint32_t begin, uint32_t end, const Bounds2& nb, std::vector<BvhNode>& out, int depth) {
    const Bbox3f& bounds = nb.box;
    const Bbox3f& cbounds = nb.cbox;
    const uint32_t me = uint32_t(out.size());
    out.push_back(BvhNode{bounds.min, begin, bounds.max, 0, 0, 0});
    const uint32_t n = end - begin;
    auto make_leaf = [&] {
      out[me].offset = begin;
      out[me].count = uint16_t(n);
    };
    // A leaf of at most one block costs 1, any split 1 + a positive term: SAH keeps it.
    if (n <= 1 || (nb.singles == 0 && n <= uint32_t(std::min(opt.leaf_block, opt.max_leaf_size)))) return make_leaf();

    // Best binned split over the three axes, binned in one pass; small nodes use fewer bins
    // (as Embree's builder does: 4 + n / 8).
    const int nb_ = std::clamp(int(std::min<uint32_t>(4 + n / 8, uint32_t(opt.bins))), 2, 64);
    float best_cost = blocks(n, nb.singles);  // leaf cost
    int best_axis = -1, best_split = 0;
    const glm::vec3 ext = cbounds.max - cbounds.min;
    PrimRef* r = refs.data();
    if (depth < kSahDepth && (ext.x > 0 || ext.y > 0 || ext.z > 0)) {
      // Below depth kSahDepth only median splits: the depth stays under kMaxBvhDepth (traversal stack).
      std::array<glm::vec3, 64> blo[3], bhi[3];
      std::array<uint32_t, 64> cnt[3], scnt[3];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < nb_; ++b) {
          blo[a][size_t(b)] = glm::vec3(std::numeric_limits<float>::infinity());
          bhi[a][size_t(b)] = glm::vec3(-std::numeric_limits<float>::infinity());
          cnt[a][size_t(b)] = 0;
          scnt[a][size_t(b)] = 0;
        }
      glm::vec3 k;
      for (int a = 0; a < 3; ++a) k[a] = float(nb_) / ext[a];
      for (uint32_t i = begin; i < end; ++i) {
        const PrimRef& p = r[i];
        const glm::vec3 c = p.centroid();
        for (int a = 0; a < 3; ++a) {
          const size_t bi = size_t(bin_of(c[a], cbounds.min[a], k[a], nb_));
          ++cnt[a][bi];
          scnt[a][bi] += p.single;
          blo[a][bi] = glm::min(blo[a][bi], p.lo);
          bhi[a][bi] = glm::max(bhi[a][bi], p.hi);
        }
      }
      const float inv_area = 1.0f / std::max(area(bounds), 1e-30f);
      for (int axis = 0; axis < 3; ++axis) {
        if (!(ext[axis] > 0)) continue;
        std::array<float, 64> right_cost;
        Bbox3f acc;
        uint32_t c = 0, sc = 0;
        for (int b = nb_ - 1; b > 0; --b) {
          acc.expand(box_of(blo[axis][size_t(b)], bhi[axis][size_t(b)]));
          c += cnt[axis][size_t(b)];
          sc += scnt[axis][size_t(b)];
          right_cost[size_t(b)] = blocks(c, sc) * area(acc);
        }
        acc = Bbox3f();
        c = 0, sc = 0;
        for (int b = 0; b + 1 < nb_; ++b) {
          acc.expand(box_of(blo[axis][size_t(b)], bhi[axis][size_t(b)]));
          c += cnt[axis][size_t(b)];
          sc += scnt[axis][size_t(b)];
          if (c == 0 || c == n) continue;
          const float cost = 1.0f + (blocks(c, sc) * area(acc) + right_cost[size_t(b + 1)]) * inv_area;
          if (cost < best_cost) best_cost = cost, best_axis = axis, best_split = b;
        }
      }
    }
    uint32_t mid = begin;
    int axis = 0;
    Bounds2 lb, rb;
    if (best_axis >= 0) {
      axis = best_axis;
      const float k = float(nb_) / ext[axis];
      const float lo = cbounds.min[axis];
      auto left = [&](const PrimRef& p) { return bin_of(p.centroid()[axis], lo, k, nb_) <= best_split; };
      // Two-pointer partition that grows each side's bounds as its elements settle (one pass).
      PrimRef *a = r + begin, *b = r + end;
      Grow gl, gr;
      for (;;) {
        while (a < b && left(*a)) gl.add(*a++);
        while (a < b && !left(b[-1])) gr.add(*--b);
        if (a >= b) break;
        std::swap(*a, b[-1]);
        gl.add(*a++);
        gr.add(*--b);
      }
      mid = uint32_t(a - r);
      lb = gl.bounds(), rb = gr.bounds();
    }
    if (best_axis < 0 || mid == begin || mid == end) {
      if (n <= uint32_t(opt.max_leaf_size)) return make_leaf();
      // SAH prefers a leaf (or all centroids coincide): split at the median of the widest axis.
      axis = ext.x >= ext.y ? (ext.x >= ext.z ? 0 : 2) : (ext.y >= ext.z ? 1 : 2);
      mid = begin + n / 2;
      std::nth_element(r + begin, r + mid, r + end, [&](const PrimRef& a, const PrimRef& b) {
        const float ca = a.centroid()[axis], cb = b.centroid()[axis];
        return ca < cb || (ca == cb && a.id < b.id);
      });
      lb = bounds_of(r + begin, mid - begin), rb = bounds_of(r + mid, end - mid);
    }
    out[me].axis = uint8_t(axis);
    if (n > uint32_t(opt.parallel_threshold)) {
      std::vector<BvhNode> left, right;
      left.reserve(2 * (mid - begin) / std::max(1, opt.leaf_block));
      right.reserve(2 * (end - mid) / std::max(1, opt.leaf_block));
      tbb::parallel_invoke([&] { build(begin, mid, lb, left, depth + 1); },
                           [&] { build(mid, end, rb, right, depth + 1); });
      append(out, left);
      out[me].offset = uint32_t(out.size());
      append(out, right);
    } else {
      build(begin, mid, lb, out, depth + 1);
      out[me].offset = uint32_t(out.size());
      build(mid, end, rb, out, depth + 1);
    }
  }

  static void append(std::vector<BvhNode>& out, const std::vector<BvhNode>& sub) {
    const uint32_t base = uint32_t(out.size());
    out.reserve(out.size() + sub.size());
    for (BvhNode nd : sub) {
      if (!nd.leaf()) nd.offset += base;
      out.push_back(nd);
    }
  }
};

}  // namespace

Bvh build_bvh(std::span<const Bbox3f> boxes, const BvhOptions& opt) {
  Bvh bvh;
  CGPIPE_CHECK(opt.max_leaf_size >= 1 && opt.max_leaf_size <= 65535);
  CGPIPE_CHECK(opt.leaf_block >= 1 && opt.leaf_block <= 64);
  std::vector<PrimRef> refs;
  refs.reserve(boxes.size());
  for (uint32_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].empty()) refs.push_back(PrimRef{boxes[i].min, i, boxes[i].max, i >= opt.first_single ? 1u : 0u});
  if (refs.empty()) return bvh;
  Builder b{refs, opt};
  bvh.nodes.reserve(2 * refs.size() / size_t(opt.leaf_block) + 1);
  b.build(0, uint32_t(refs.size()), bounds_of(refs.data(), uint32_t(refs.size())), bvh.nodes, 0);
  bvh.order.resize(refs.size());
  for (size_t i = 0; i < refs.size(); ++i) bvh.order[i] = refs[i].id;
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
