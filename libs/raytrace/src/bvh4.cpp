// Collapsing the binary SAH tree into a BVH4: a node starts with the two children of a
// binary node and repeatedly replaces its interior child of largest surface area by that
// child's two children, in place, so the children stay in the binary tree's depth-first
// (left-first) order. Leaves become runs of 4-triangle packs.
#include "cgpipe/raytrace/bvh4.hpp"

#include <cmath>
#include <limits>

#include "cgpipe/core/default_init.hpp"

namespace cgpipe::raytrace {
namespace {

float half_area(const BvhNode& n) {
  const glm::vec3 d = n.max - n.min;
  return d.x * d.y + d.y * d.z + d.z * d.x;
}

struct Collapser {
  const Bvh& bvh;
  const TriangleVertices& vertices;
  Bvh4& out;

  uint32_t leaf(const BvhNode& n) {
    const uint32_t first = uint32_t(out.packs.size());
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (uint32_t k = 0; k < n.count; k += 4) {
      PrimPack4 p{};
      for (int lane = 0; lane < 4; ++lane) {
        glm::vec3 v[3] = {glm::vec3(nan), glm::vec3(nan), glm::vec3(nan)};
        p.prim[lane] = kNoPrim;
        if (k + uint32_t(lane) < n.count) {
          const uint32_t prim = bvh.order[n.offset + k + uint32_t(lane)];
          p.prim[lane] = prim;
          if (!vertices(prim, v)) {
            for (glm::vec3& x : v) x = glm::vec3(nan);
            p.flags |= 1u << lane;
          }
        }
        for (int i = 0; i < 3; ++i)
          for (int a = 0; a < 3; ++a) p.v[i][a][lane] = v[i][a];
      }
      bool triangles = false;
      for (int lane = 0; lane < 4; ++lane) triangles |= p.prim[lane] != kNoPrim && !(p.flags & (1u << lane));
      if (!triangles) p.flags |= kPackNoTriangles;
      out.packs.push_back(p);
    }
    out.packs.back().flags |= kPackLast;
    return kBvh4Leaf | first;
  }

  uint32_t node(uint32_t b) {
    const BvhNode& n = bvh.nodes[b];
    if (n.leaf()) return leaf(n);
    uint32_t kids[4] = {b + 1, n.offset, 0, 0};
    int count = 2;
    while (count < 4) {
      int best = -1;
      float best_area = -1;
      for (int i = 0; i < count; ++i) {
        const BvhNode& c = bvh.nodes[kids[i]];
        if (!c.leaf() && half_area(c) > best_area) best = i, best_area = half_area(c);
      }
      if (best < 0) break;
      const uint32_t split = kids[best];
      for (int i = count; i > best + 1; --i) kids[i] = kids[i - 1];
      kids[best] = split + 1;
      kids[best + 1] = bvh.nodes[split].offset;
      ++count;
    }
    const uint32_t me = uint32_t(out.nodes.size());
    out.nodes.emplace_back();
    Bvh4Node nd;
    for (int i = 0; i < 4; ++i) {
      for (int a = 0; a < 3; ++a) {
        nd.lo[a][i] = i < count ? bvh.nodes[kids[i]].min[a] : std::numeric_limits<float>::infinity();
        nd.hi[a][i] = i < count ? bvh.nodes[kids[i]].max[a] : -std::numeric_limits<float>::infinity();
      }
      nd.child[i] = kBvh4Empty;
    }
    for (int i = 0; i < count; ++i) nd.child[i] = node(kids[i]);
    out.nodes[me] = nd;
    return me;
  }
};

}  // namespace

Bvh4 collapse_bvh4(const Bvh& bvh, const TriangleVertices& vertices) {
  Bvh4 out;
  if (bvh.nodes.empty()) return out;
  // Reserved for all they will hold, so neither grows, and advised for transparent huge pages
  // (as Embree's: fewer TLB misses when tracing): a leaf makes one pack per 4 primitives, and
  // each BVH4 node takes its own interior node of the binary tree (at most that many; the
  // untouched rest of the reservation costs no memory).
  size_t packs = 0, interior = 0;
  for (const BvhNode& n : bvh.nodes)
    if (n.leaf()) packs += (size_t(n.count) + 3) / 4;
    else ++interior;
  out.nodes.reserve(interior);
  out.packs.reserve(packs);
  advise_huge_pages(out.nodes.data(), out.nodes.capacity() * sizeof(Bvh4Node));
  advise_huge_pages(out.packs.data(), out.packs.capacity() * sizeof(PrimPack4));
  Collapser c{bvh, vertices, out};
  out.root = c.node(0);
  return out;
}

}  // namespace cgpipe::raytrace
