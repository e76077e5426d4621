// WingedEdgeMesh: the edge table is read off the half-edge structure (edge e = half-edges
// 2e forward and 2e+1 backward); every traversal afterwards uses the wings only.
#include "cgpipe/mesh/winged_edge.hpp"

#include "cgpipe/core/error.hpp"

namespace cgpipe::mesh {

WingedEdgeMesh WingedEdgeMesh::from_half_edge(const HalfEdgeMesh& he) {
  CGPIPE_CHECK_MSG(!he.has_garbage(), "call garbage_collection() first");
  WingedEdgeMesh w;
  w.positions = he.points().vector();
  w.edges.resize(he.n_edges());
  for (EdgeHandle e : he.edges()) {
    HalfedgeHandle h = he.halfedge(e, 0), t = he.halfedge(e, 1);
    Edge& x = w.edges[e.idx];
    x.vertex_start = he.from_vertex(h).idx;
    x.vertex_end = he.to_vertex(h).idx;
    x.face_left = he.face(h).idx;
    x.face_right = he.face(t).idx;
    x.left_pred = he.edge(he.prev(h)).idx;
    x.left_succ = he.edge(he.next(h)).idx;
    x.right_pred = he.edge(he.prev(t)).idx;
    x.right_succ = he.edge(he.next(t)).idx;
  }
  w.vertex_edge.assign(he.vertices_size(), kInvalidIndex);
  for (VertexHandle v : he.vertices())
    if (he.halfedge(v).valid()) w.vertex_edge[v.idx] = he.edge(he.halfedge(v)).idx;
  w.face_edge.resize(he.faces_size());
  for (FaceHandle f : he.faces()) w.face_edge[f.idx] = he.edge(he.halfedge(f)).idx;
  return w;
}

WingedEdgeMesh WingedEdgeMesh::from_indexed(const IndexedMesh& mesh,
                                            const HalfEdgeFromIndexedOptions& opt) {
  IndexedMesh plain;
  plain.positions = mesh.positions;
  plain.face_offsets = mesh.face_offsets;
  plain.face_vertices = mesh.face_vertices;
  return from_half_edge(HalfEdgeMesh::from_indexed(plain, opt));
}

IndexedMesh WingedEdgeMesh::to_indexed() const {
  IndexedMesh m;
  m.positions = positions;
  for (uint32_t f = 0; f < num_faces(); ++f) m.add_face(face_vertices(f));
  return m;
}

std::vector<uint32_t> WingedEdgeMesh::face_edges(uint32_t f) const {
  std::vector<uint32_t> out;
  uint32_t start = face_edge[f], e = start;
  do {
    out.push_back(e);
    if (out.size() > edges.size()) fail("winged-edge: face {} loop does not close", f);
    e = edges[e].face_left == f ? edges[e].left_succ : edges[e].right_succ;
  } while (e != start);
  return out;
}

std::vector<uint32_t> WingedEdgeMesh::face_vertices(uint32_t f) const {
  std::vector<uint32_t> out;
  for (uint32_t e : face_edges(f))
    out.push_back(edges[e].face_left == f ? edges[e].vertex_end : edges[e].vertex_start);
  return out;
}

std::vector<uint32_t> WingedEdgeMesh::vertex_edges(uint32_t v) const {
  std::vector<uint32_t> out;
  uint32_t start = vertex_edge[v], e = start;
  if (start == kInvalidIndex) return out;
  do {
    out.push_back(e);
    if (out.size() > edges.size()) fail("winged-edge: walk around vertex {} does not close", v);
    // counter-clockwise: the edge before e in the face on e's left as seen from v
    e = edges[e].vertex_start == v ? edges[e].left_pred : edges[e].right_pred;
  } while (e != start);
  return out;
}

std::vector<uint32_t> WingedEdgeMesh::vertex_faces(uint32_t v) const {
  std::vector<uint32_t> out;
  for (uint32_t e : vertex_edges(v)) {
    uint32_t f = edges[e].vertex_start == v ? edges[e].face_left : edges[e].face_right;
    if (f != kInvalidIndex) out.push_back(f);
  }
  return out;
}

void WingedEdgeMesh::check() const {
  const uint32_t nv = num_vertices(), nf = num_faces(), ne = num_edges();
  if (vertex_edge.size() != nv) fail("winged-edge: vertex table size");
  std::vector<uint32_t> degree(nv, 0);
  auto face_ok = [&](uint32_t f) { return f == kInvalidIndex || f < nf; };
  for (uint32_t e = 0; e < ne; ++e) {
    const Edge& x = edges[e];
    if (x.vertex_start >= nv || x.vertex_end >= nv) fail("edge {}: vertex out of range", e);
    if (x.vertex_start == x.vertex_end) fail("edge {}: self-loop", e);
    if (!face_ok(x.face_left) || !face_ok(x.face_right)) fail("edge {}: face out of range", e);
    if (x.face_left == kInvalidIndex && x.face_right == kInvalidIndex)
      fail("edge {}: no face (isolated edge)", e);
    if (x.face_left == x.face_right) fail("edge {}: same face on both sides", e);
    for (uint32_t w : {x.left_pred, x.left_succ, x.right_pred, x.right_succ})
      if (w >= ne) fail("edge {}: wing out of range", e);
    ++degree[x.vertex_start];
    ++degree[x.vertex_end];
  }
  // Wings agree. A side is (edge, left?); it runs from `tail` to `head` in face `f`.
  auto check_side = [&](uint32_t e, bool left) {
    const Edge& x = edges[e];
    uint32_t f = left ? x.face_left : x.face_right;
    uint32_t tail = left ? x.vertex_start : x.vertex_end;
    uint32_t head = left ? x.vertex_end : x.vertex_start;
    uint32_t s = left ? x.left_succ : x.right_succ, p = left ? x.left_pred : x.right_pred;
    const Edge& y = edges[s];
    if (y.vertex_start == head) {
      if (y.face_left != f || y.left_pred != e) fail("edge {}: successor {} disagrees", e, s);
    } else if (y.vertex_end == head) {
      if (y.face_right != f || y.right_pred != e) fail("edge {}: successor {} disagrees", e, s);
    } else {
      fail("edge {}: successor {} does not continue at vertex {}", e, s, head);
    }
    const Edge& z = edges[p];
    if (z.vertex_end == tail) {
      if (z.face_left != f || z.left_succ != e) fail("edge {}: predecessor {} disagrees", e, p);
    } else if (z.vertex_start == tail) {
      if (z.face_right != f || z.right_succ != e)
        fail("edge {}: predecessor {} disagrees", e, p);
    } else {
      fail("edge {}: predecessor {} does not end at vertex {}", e, p, tail);
    }
  };
  for (uint32_t e = 0; e < ne; ++e) {
    check_side(e, true);
    check_side(e, false);
  }
  // Every side in exactly one loop; face loops hold their face.
  std::vector<uint8_t> seen(2 * size_t(ne), 0);
  for (uint32_t f = 0; f < nf; ++f) {
    uint32_t e0 = face_edge[f];
    if (e0 >= ne || (edges[e0].face_left != f && edges[e0].face_right != f))
      fail("face {}: its edge does not border it", f);
    std::vector<uint32_t> loop = face_edges(f);
    if (loop.size() < 3) fail("face {}: has {} edges", f, loop.size());
    for (uint32_t e : loop) {
      size_t side = 2 * size_t(e) + (edges[e].face_left == f ? 0 : 1);
      if ((side & 1) && edges[e].face_right != f) fail("face {}: loop leaves the face", f);
      if (seen[side]) fail("face {}: edge {} visited twice", f, e);
      seen[side] = 1;
    }
  }
  for (uint32_t e = 0; e < ne; ++e) {
    if (!seen[2 * size_t(e)] && edges[e].face_left != kInvalidIndex)
      fail("edge {}: left side in no face loop", e);
    if (!seen[2 * size_t(e) + 1] && edges[e].face_right != kInvalidIndex)
      fail("edge {}: right side in no face loop", e);
  }
  for (uint32_t v = 0; v < nv; ++v) {
    uint32_t e = vertex_edge[v];
    if (e == kInvalidIndex) {
      if (degree[v]) fail("vertex {}: no edge but {} touch it", v, degree[v]);
      continue;
    }
    if (e >= ne || (edges[e].vertex_start != v && edges[e].vertex_end != v))
      fail("vertex {}: its edge does not touch it", v);
    size_t n = vertex_edges(v).size();
    if (n != degree[v]) fail("vertex {}: the walk reaches {} of its {} edges", v, n, degree[v]);
  }
}

}  // namespace cgpipe::mesh
