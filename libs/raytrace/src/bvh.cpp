// Binned SAH build: per node, the centroid bounds are cut into `bins` equal bins on each
// axis, primitives counted into them, and the cheapest of the bins-1 planes chosen by
// sweeping prefix/suffix boxes. Big subtrees build their halves in parallel, each into its
// own node array, concatenated afterwards (left subtree first), so the result is the same
// for any thread count.
#include "cgpipe/raytrace/bvh.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>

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

struct Builder {
  std::span<const Bbox3f> boxes;
  std::vector<glm::vec3> centroids;
  std::vector<uint32_t>& order;
  BvhOptions opt;

  // Builds [begin, end) of `order` into `out` (indices local to out; right-child offsets
  // local too, shifted by the caller when appending).
  void build(uint32_t begin, uint32_t end, std::vector<BvhNode>& out, int depth) {
    Bbox3f bounds, cbounds;
    for (uint32_t i = begin; i < end; ++i) {
      bounds.expand(boxes[order[i]]);
      cbounds.expand(centroids[order[i]]);
    }
    const uint32_t me = uint32_t(out.size());
    out.push_back(BvhNode{bounds.min, begin, bounds.max, 0, 0, 0});
    const uint32_t n = end - begin;
    auto make_leaf = [&] {
      out[me].offset = begin;
      out[me].count = uint16_t(n);
    };
    if (n <= 1) return make_leaf();

    // Best binned split over the three axes.
    const int nb = std::clamp(opt.bins, 2, 64);
    float best_cost = float(n);  // leaf cost
    int best_axis = -1, best_split = 0;
    glm::vec3 ext = cbounds.max - cbounds.min;
    // Below depth kSahDepth only median splits: the depth stays under kMaxBvhDepth (traversal stack).
    for (int axis = 0; axis < 3 && depth < kSahDepth; ++axis) {
      if (!(ext[axis] > 0)) continue;
      std::array<Bbox3f, 64> bb{};
      std::array<uint32_t, 64> cnt{};
      const float k = float(nb) / ext[axis];
      for (uint32_t i = begin; i < end; ++i) {
        int b = bin_of(centroids[order[i]][axis], cbounds.min[axis], k, nb);
        ++cnt[size_t(b)];
        bb[size_t(b)].expand(boxes[order[i]]);
      }
      std::array<float, 64> right_cost{};
      Bbox3f acc;
      uint32_t c = 0;
      for (int b = nb - 1; b > 0; --b) {
        acc.expand(bb[size_t(b)]);
        c += cnt[size_t(b)];
        right_cost[size_t(b)] = float(c) * area(acc);
      }
      acc = Bbox3f();
      c = 0;
      const float inv_area = 1.0f / std::max(area(bounds), 1e-30f);
      for (int b = 0; b + 1 < nb; ++b) {
        acc.expand(bb[size_t(b)]);
        c += cnt[size_t(b)];
        if (c == 0 || c == n) continue;
        float cost = 1.0f + (float(c) * area(acc) + right_cost[size_t(b + 1)]) * inv_area;
        if (cost < best_cost) best_cost = cost, best_axis = axis, best_split = b;
      }
    }
    uint32_t mid;
    int axis;
    if (best_axis >= 0) {
      axis = best_axis;
      const float k = float(nb) / ext[axis];
      const float lo = cbounds.min[axis];
      auto it = std::partition(order.begin() + begin, order.begin() + end,
                               [&](uint32_t p) { return bin_of(centroids[p][axis], lo, k, nb) <= best_split; });
      mid = uint32_t(it - order.begin());
    }
    if (best_axis < 0 || mid == begin || mid == end) {
      if (n <= uint32_t(opt.max_leaf_size)) return make_leaf();
      // SAH prefers a leaf (or all centroids coincide): split at the median of the widest axis.
      axis = ext.x >= ext.y ? (ext.x >= ext.z ? 0 : 2) : (ext.y >= ext.z ? 1 : 2);
      mid = begin + n / 2;
      std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                       [&](uint32_t a, uint32_t b) {
                         return centroids[a][axis] < centroids[b][axis] ||
                                (centroids[a][axis] == centroids[b][axis] && a < b);
                       });
    }
    out[me].axis = uint8_t(axis);
    if (n > uint32_t(opt.parallel_threshold)) {
      std::vector<BvhNode> left, right;
      tbb::parallel_invoke([&] { build(begin, mid, left, depth + 1); }, [&] { build(mid, end, right, depth + 1); });
      append(out, left);
      out[me].offset = uint32_t(out.size());
      append(out, right);
    } else {
      build(begin, mid, out, depth + 1);
      out[me].offset = uint32_t(out.size());
      build(mid, end, out, depth + 1);
    }
  }

  static void append(std::vector<BvhNode>& out, const std::vector<BvhNode>& sub) {
    const uint32_t base = uint32_t(out.size());
    for (BvhNode nd : sub) {
      if (!nd.leaf()) nd.offset += base;
      out.push_back(nd);
    }
  }
};

}  // namespace

Bvh build_bvh(std::span<const Bbox3f> boxes, const BvhOptions& opt) {
  Bvh bvh;
  for (uint32_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].empty()) bvh.order.push_back(i);
  if (bvh.order.empty()) return bvh;
  CGPIPE_CHECK(opt.max_leaf_size >= 1 && opt.max_leaf_size <= 65535);
  Builder b{boxes, std::vector<glm::vec3>(boxes.size()), bvh.order, opt};
  for (uint32_t i : bvh.order) b.centroids[i] = boxes[i].center();
  bvh.nodes.reserve(2 * bvh.order.size());
  b.build(0, uint32_t(bvh.order.size()), bvh.nodes, 0);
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
