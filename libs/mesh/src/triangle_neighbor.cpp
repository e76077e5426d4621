// TriangleNeighborMesh: built from the half-edge structure (which pairs the edges and
// validates manifoldness), walked with the neighbour indices alone.
#include "cgpipe/mesh/triangle_neighbor.hpp"

#include "cgpipe/core/error.hpp"

namespace cgpipe::mesh {

TriangleNeighborMesh TriangleNeighborMesh::from_indexed(const IndexedMesh& mesh,
                                                        const HalfEdgeFromIndexedOptions& opt) {
  IndexedMesh plain;
  plain.positions = mesh.positions;
  plain.face_offsets = mesh.face_offsets;
  plain.face_vertices = mesh.face_vertices;
  IndexedMesh tri = triangulate(plain);
  HalfEdgeMesh he = HalfEdgeMesh::from_indexed(tri, opt);
  TriangleNeighborMesh out;
  out.positions = he.points().vector();
  out.triangles.resize(he.n_faces());
  for (FaceHandle f : he.faces()) {
    HalfedgeHandle hs[3];
    hs[0] = he.halfedge(f);
    hs[1] = he.next(hs[0]);
    hs[2] = he.next(hs[1]);
    Triangle& t = out.triangles[f.idx];
    for (int i = 0; i < 3; ++i) {
      t.vertex[i] = he.to_vertex(hs[i]).idx;
      // the edge opposite vertex i is (v[i+1], v[i+2]): the half-edge arriving at v[i+2]
      t.neighbor[i] = he.face(he.twin(hs[(i + 2) % 3])).idx;
    }
  }
  out.vertex_triangle.assign(he.vertices_size(), kInvalidIndex);
  for (VertexHandle v : he.vertices()) {
    HalfedgeHandle h = he.halfedge(v);
    if (!h.valid()) continue;
    if (he.is_boundary(h)) h = he.ccw_rotated(h);
    out.vertex_triangle[v.idx] = he.face(h).idx;
  }
  return out;
}

IndexedMesh TriangleNeighborMesh::to_indexed() const {
  IndexedMesh m;
  m.positions = positions;
  m.face_vertices.reserve(3 * triangles.size());
  m.face_offsets.reserve(triangles.size() + 1);
  for (const Triangle& t : triangles) m.add_face({t.vertex[0], t.vertex[1], t.vertex[2]});
  return m;
}

uint32_t TriangleNeighborMesh::local_index(uint32_t t, uint32_t v) const {
  for (uint32_t i = 0; i < 3; ++i)
    if (triangles[t].vertex[i] == v) return i;
  return 3;
}

std::vector<uint32_t> TriangleNeighborMesh::vertex_triangles(uint32_t v) const {
  std::vector<uint32_t> out;
  uint32_t start = vertex_triangle[v], t = start;
  if (start == kInvalidIndex) return out;
  do {
    out.push_back(t);
    if (out.size() > triangles.size()) fail("triangle-neighbor: walk around vertex {} loops", v);
    uint32_t i = local_index(t, v);
    if (i == 3) fail("triangle-neighbor: walk around vertex {} left its fan", v);
    t = triangles[t].neighbor[(i + 1) % 3];  // across the edge (v, vertex[i+2])
  } while (t != kInvalidIndex && t != start);
  return out;
}

std::vector<uint32_t> TriangleNeighborMesh::vertex_one_ring(uint32_t v) const {
  std::vector<uint32_t> ring;
  std::vector<uint32_t> tris = vertex_triangles(v);
  for (uint32_t t : tris) ring.push_back(triangles[t].vertex[(local_index(t, v) + 1) % 3]);
  if (!tris.empty()) {
    uint32_t last = tris.back(), i = local_index(last, v);
    if (triangles[last].neighbor[(i + 1) % 3] == kInvalidIndex)
      ring.push_back(triangles[last].vertex[(i + 2) % 3]);
  }
  return ring;
}

void TriangleNeighborMesh::check() const {
  const uint32_t nv = num_vertices(), nt = num_triangles();
  if (vertex_triangle.size() != nv) fail("triangle-neighbor: vertex table size");
  std::vector<uint32_t> holding(nv, 0);
  for (uint32_t t = 0; t < nt; ++t) {
    const Triangle& tr = triangles[t];
    for (int i = 0; i < 3; ++i) {
      if (tr.vertex[i] >= nv) fail("triangle {}: vertex out of range", t);
      if (tr.neighbor[i] != kInvalidIndex && tr.neighbor[i] >= nt)
        fail("triangle {}: neighbour out of range", t);
    }
    if (tr.vertex[0] == tr.vertex[1] || tr.vertex[1] == tr.vertex[2] ||
        tr.vertex[0] == tr.vertex[2])
      fail("triangle {}: repeated vertex", t);
    for (int i = 0; i < 3; ++i) {
      ++holding[tr.vertex[i]];
      uint32_t n = tr.neighbor[i];
      if (n == kInvalidIndex) continue;
      uint32_t a = tr.vertex[(i + 1) % 3], b = tr.vertex[(i + 2) % 3];
      // in n the shared edge runs b -> a and is opposite the vertex after a
      uint32_t j = local_index(n, b);
      if (j == 3 || triangles[n].vertex[(j + 1) % 3] != a)
        fail("triangle {}: neighbour {} does not share edge ({}, {}) reversed", t, n, a, b);
      if (triangles[n].neighbor[(j + 2) % 3] != t)
        fail("triangles {} and {}: neighbour relation not symmetric", t, n);
    }
  }
  for (uint32_t v = 0; v < nv; ++v) {
    uint32_t t = vertex_triangle[v];
    if (t == kInvalidIndex) {
      if (holding[v]) fail("vertex {}: no triangle but {} hold it", v, holding[v]);
      continue;
    }
    if (t >= nt || local_index(t, v) == 3) fail("vertex {}: its triangle does not hold it", v);
    std::vector<uint32_t> around = vertex_triangles(v);
    if (around.size() != holding[v])
      fail("vertex {}: the walk reaches {} of its {} triangles", v, around.size(), holding[v]);
    // a boundary fan must start at the boundary: the clockwise neighbour is missing
    uint32_t last = around.back(), i = local_index(last, v);
    bool open = triangles[last].neighbor[(i + 1) % 3] == kInvalidIndex;
    uint32_t first_cw = triangles[t].neighbor[(local_index(t, v) + 2) % 3];
    if (open && first_cw != kInvalidIndex)
      fail("vertex {}: boundary fan does not start at the boundary", v);
  }
}

}  // namespace cgpipe::mesh
