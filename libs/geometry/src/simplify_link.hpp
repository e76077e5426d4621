// The link condition of an edge collapse (Dey, Edelsbrunner, Guha & Nekhayev, "Topology
// preserving edge contraction", 1999) on a triangle mesh, as HalfEdgeMesh::is_collapse_ok
// decides it, but with vertex tags instead of nested one-ring walks (simplify_qem.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "cgpipe/mesh/half_edge.hpp"

namespace cgpipe::geometry::detail {

// Tags one ring with a generation number and checks the other against it: O(valence) per
// test instead of O(valence²). Only for triangle meshes (every face a triangle): there a face
// holding both ends of an edge is one of the edge's two faces, a check the general test makes
// and this one needs not.
class LinkTest {
 public:
  explicit LinkTest(uint32_t vertices) : tag_(vertices, 0) {}

  // Whether collapsing from_vertex(h) into to_vertex(h) keeps the mesh a manifold of the same
  // topology (the same answer as m.is_collapse_ok(h) on a triangle mesh).
  bool ok(const mesh::HalfEdgeMesh& m, mesh::HalfedgeHandle h) {
    using mesh::HalfedgeHandle;
    using mesh::VertexHandle;
    if (m.is_deleted(h)) return false;
    HalfedgeHandle o = mesh::HalfEdgeMesh::twin(h);
    VertexHandle v0 = m.from_vertex(h), v1 = m.to_vertex(h);
    bool inner_h = !m.is_boundary(h), inner_o = !m.is_boundary(o);
    // The opposite vertices of the edge's triangles.
    VertexHandle a = inner_h ? m.to_vertex(m.next(h)) : VertexHandle();
    VertexHandle b = inner_o ? m.to_vertex(m.next(o)) : VertexHandle();
    if (a.valid() && a == b) return false;
    if (inner_h && inner_o && m.is_boundary(v0) && m.is_boundary(v1)) return false;
    // The only common neighbours may be a and b.
    if (++generation_ == 0) {  // wrapped: no stale tag may equal a new generation
      std::fill(tag_.begin(), tag_.end(), 0);
      generation_ = 1;
    }
    for (VertexHandle y : m.vertices(v0)) tag_[y.idx] = generation_;
    for (VertexHandle x : m.vertices(v1))
      if (tag_[x.idx] == generation_ && x != v0 && x != a && x != b) return false;
    // A triangle on the edge whose other two edges are boundary (it would fold onto one edge).
    auto isolated = [&](HalfedgeHandle g) {
      return m.is_boundary(mesh::HalfEdgeMesh::twin(m.next(g))) &&
             m.is_boundary(mesh::HalfEdgeMesh::twin(m.prev(g)));
    };
    if (a.valid() && isolated(h)) return false;
    if (b.valid() && isolated(o)) return false;
    // Triangles (v0, a, b) and (v1, a, b) on both sides of an edge (a, b): a tetrahedron's
    // last two faces would coincide.
    if (a.valid() && b.valid()) {
      HalfedgeHandle ab = m.find_halfedge(a, b);
      if (ab.valid()) {
        auto third = [&](HalfedgeHandle g) {
          return m.is_boundary(g) ? VertexHandle() : m.to_vertex(m.next(g));
        };
        VertexHandle t0 = third(ab), t1 = third(mesh::HalfEdgeMesh::twin(ab));
        if ((t0 == v0 && t1 == v1) || (t0 == v1 && t1 == v0)) return false;
      }
    }
    return true;
  }

 private:
  std::vector<uint32_t> tag_;
  uint32_t generation_ = 0;
};

}  // namespace cgpipe::geometry::detail
