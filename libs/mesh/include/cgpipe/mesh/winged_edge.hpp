// The winged-edge data structure (Baumgart, "A polyhedron representation for computer
// vision", AFIPS 1975; Foley et al., "Computer Graphics: Principles and Practice", 2nd ed.,
// sec. 12.5.2): an edge table with the two vertices, the two faces and the four "wing"
// edges, a vertex table and a face table with one edge each.
//
// Conventions: edge e runs from `vertex_start` to `vertex_end`; `face_left` is the face that
// traverses it start -> end (faces are counter-clockwise, so it lies on the left),
// `face_right` the face that traverses it end -> start. In the left face, `left_pred` is the
// edge before e and `left_succ` the edge after it; likewise `right_pred` / `right_succ` in
// the right face. On the boundary the missing face is kInvalidIndex and its wings follow the
// boundary loop (as if the hole were a face), so every traversal works unchanged.
#pragma once

#include <vector>

#include "cgpipe/mesh/half_edge.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

struct WingedEdgeMesh {
  struct Edge {
    uint32_t vertex_start, vertex_end;
    uint32_t face_left, face_right;
    uint32_t left_pred, left_succ;
    uint32_t right_pred, right_succ;
  };
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> vertex_edge;  // one incident edge per vertex (kInvalidIndex: isolated)
  std::vector<uint32_t> face_edge;    // one edge per face; the face begins at its first corner
  std::vector<Edge> edges;

  // Built through the half-edge builder: non-manifold input is refused or repaired exactly
  // as HalfEdgeMesh::from_indexed documents. Polygons of any size. Positions only.
  static WingedEdgeMesh from_indexed(const IndexedMesh& mesh,
                                     const HalfEdgeFromIndexedOptions& opt = {});
  static WingedEdgeMesh from_half_edge(const HalfEdgeMesh& he);  // no garbage allowed
  IndexedMesh to_indexed() const;

  uint32_t num_vertices() const { return uint32_t(positions.size()); }
  uint32_t num_faces() const { return uint32_t(face_edge.size()); }
  uint32_t num_edges() const { return uint32_t(edges.size()); }

  // Traversals using only the wings:
  // the edges of face f in order, starting with face_edge[f];
  std::vector<uint32_t> face_edges(uint32_t f) const;
  // the vertices of face f in order (the first corner first);
  std::vector<uint32_t> face_vertices(uint32_t f) const;
  // the edges around vertex v, counter-clockwise, starting with vertex_edge[v];
  std::vector<uint32_t> vertex_edges(uint32_t v) const;
  // the faces around vertex v, counter-clockwise (boundary gaps skipped).
  std::vector<uint32_t> vertex_faces(uint32_t v) const;

  // Throws cgpipe::Error naming the first broken invariant: indices in range, no self-loop
  // edge, no edge with no face, left != right face, the wings agree with each other (the
  // successor of e in face f has e as its predecessor in f, and they share the right vertex),
  // face loops close and hold their face, every edge side lies in exactly one loop, each
  // vertex edge touches the vertex and the walk around every vertex reaches all its edges.
  void check() const;
};

}  // namespace cgpipe::mesh
