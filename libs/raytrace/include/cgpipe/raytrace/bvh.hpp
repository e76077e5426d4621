// Bounding volume hierarchy by the binned surface area heuristic (Wald, "On fast
// Construction of SAH-based Bounding Volume Hierarchies", 2007; pbrt-v4 7.3): 32 bins per
// axis at most with Embree's bin mapping and counts (all three axes binned in one SSE pass over
// contiguous 32-byte primitive references), subtrees built in parallel (TBB) into parts of
// their own, flattened depth-first once, so the tree is the same for any thread count.
// 32-byte nodes, left child next to its parent.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "cgpipe/core/bbox.hpp"

namespace cgpipe::raytrace {

struct BvhNode {
  glm::vec3 min;
  uint32_t offset;  // leaf: first index into Bvh::order; interior: the right child
  glm::vec3 max;
  uint16_t count;   // primitives in a leaf; 0 for interior nodes
  uint8_t axis;     // split axis (interior): visit the left child first when dir[axis] >= 0
  uint8_t pad;
  bool leaf() const { return count > 0; }
};
static_assert(sizeof(BvhNode) == 32);

// Trees are never deeper than this (SAH splits to depth 64, then median splits), so a
// traversal stack of kMaxBvhDepth entries cannot overflow.
inline constexpr int kMaxBvhDepth = 128;

struct Bvh {
  std::vector<BvhNode> nodes;   // nodes[0] is the root (empty when there are no primitives)
  std::vector<uint32_t> order;  // primitive indices, leaves point into ranges of it
  // The SAH cost (traversal 1, intersection 1) of the tree, for comparisons.
  double sah_cost() const;
};

struct BvhOptions {
  int bins = 32;           // 2..64 (at most; nodes of n primitives use 4 + n / 20, as Embree)
  int max_leaf_size = 4;   // leaves larger than this are split even when SAH says no (4: one pack)
  // Primitives intersected as one block (the BVH4's 4-triangle packs): a leaf of n costs
  // ceil(n / leaf_block) in the SAH, so leaves of up to leaf_block cost the same as one.
  int leaf_block = 4;
  // Primitives with index >= first_single are intersected one at a time, each at the cost of
  // a block or more (TraceScene's analytic objects and instances, after its triangles): they
  // do not share blocks, so the SAH splits them into leaves of their own where it pays.
  uint32_t first_single = 0xffffffffu;
  // Subtrees with more primitives build their halves in parallel (the tree is the same for any
  // value); 0: automatic, max(1024, n / 64) for n primitives.
  int parallel_threshold = 0;
  // TraceScene: a mesh that several objects share (equal content) and that has at least this
  // many triangles is stored and built once, and the objects become instances of it (one
  // transform each); smaller shared meshes are copied into world space like the others.
  int instance_min_triangles = 64;
};

// Builds the tree over primitive boxes (empty boxes are dropped).
Bvh build_bvh(std::span<const Bbox3f> boxes, const BvhOptions& opt = {});

}  // namespace cgpipe::raytrace
