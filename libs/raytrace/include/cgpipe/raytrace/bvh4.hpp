// A 4-wide BVH collapsed from the binary SAH tree of bvh.hpp (each node adopts the children
// of its largest-area interior children until it has four: Wald, Benthin, Boulos, "Getting
// Rid of Packets", 2008; Embree's BVH4), with child boxes and leaf triangles stored 4 at a
// time in structure-of-arrays form for SSE slab and triangle tests.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "cgpipe/raytrace/bvh.hpp"

namespace cgpipe::raytrace {

// Children of an interior node: kBvh4Empty, a node index, or kBvh4Leaf | first pack index
// (the leaf's packs follow one another; the last has kPackLast set).
inline constexpr uint32_t kBvh4Empty = 0xffffffffu;
inline constexpr uint32_t kBvh4Leaf = 0x80000000u;

struct alignas(64) Bvh4Node {  // two whole cache lines (112 bytes unaligned straddle three half the time)
  float lo[3][4];  // lo[axis][child]; empty children have lo = +inf, hi = -inf
  float hi[3][4];
  uint32_t child[4];
};
static_assert(sizeof(Bvh4Node) == 128);

inline constexpr uint32_t kPackLast = 0x100;  // flags: the last pack of its leaf
inline constexpr uint32_t kPackNoTriangles = 0x200;  // flags: no lane holds a triangle
inline constexpr uint32_t kNoPrim = 0xffffffffu;

// Up to four primitives of one leaf, in Bvh::order's order. Triangle lanes hold their
// vertices; other lanes (analytic primitives: bit i of flags set, or empty: prim kNoPrim)
// hold NaN vertices, which no triangle test accepts.
struct alignas(64) PrimPack4 {  // three whole cache lines
  float v[3][3][4];  // v[vertex][axis][lane]
  uint32_t prim[4];
  uint32_t flags;    // bits 0-3: lanes that are not triangles; kPackLast, kPackNoTriangles
  uint32_t pad[3];
};
static_assert(sizeof(PrimPack4) == 192);

struct Bvh4 {
  std::vector<Bvh4Node> nodes;  // nodes[0] is the root when root is not a leaf
  std::vector<PrimPack4> packs;
  uint32_t root = kBvh4Empty;   // a node index or a leaf (kBvh4Leaf | pack), kBvh4Empty when empty
};

// Writes the vertices of primitive `prim` and returns true when it is a triangle; false
// for primitives that must be intersected by the caller.
using TriangleVertices = std::function<bool(uint32_t prim, glm::vec3 v[3])>;

// Collapses `bvh` (the same leaves, in the same depth-first order) into a 4-wide tree.
Bvh4 collapse_bvh4(const Bvh& bvh, const TriangleVertices& vertices);

// Traversal stack depth that no collapsed tree of depth < kMaxBvhDepth can overflow.
inline constexpr int kBvh4Stack = 3 * kMaxBvhDepth + 4;

}  // namespace cgpipe::raytrace
