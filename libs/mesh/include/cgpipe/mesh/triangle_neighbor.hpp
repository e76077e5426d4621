// The triangle-neighbor structure (Botsch et al., "Polygon Mesh Processing", sec. 2.2.1;
// as in Shewchuk's Triangle and CGAL's 2D triangulations): per triangle its three vertices
// and three neighbouring triangles, per vertex one incident triangle.
//
// Convention: neighbor[i] of a triangle is the triangle across the edge OPPOSITE vertex i,
// i.e. the edge (vertex[i+1], vertex[i+2]) (indices mod 3), or kInvalidIndex on the boundary.
// Triangles are counter-clockwise. A boundary vertex stores the triangle that starts its fan
// counter-clockwise: the one whose edge (v, next vertex) is a boundary edge, so the one-ring
// walk needs no search.
#pragma once

#include <array>
#include <vector>

#include "cgpipe/mesh/half_edge.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

struct TriangleNeighborMesh {
  struct Triangle {
    std::array<uint32_t, 3> vertex;
    std::array<uint32_t, 3> neighbor;  // across the edge opposite vertex i
  };
  std::vector<glm::vec3> positions;
  std::vector<Triangle> triangles;
  std::vector<uint32_t> vertex_triangle;  // one incident triangle (kInvalidIndex: isolated)

  // Triangulates polygons (fan, IndexedMesh's triangulate()) and pairs neighbours through the
  // half-edge builder, so non-manifold input is refused or repaired exactly as
  // HalfEdgeMesh::from_indexed documents.
  static TriangleNeighborMesh from_indexed(const IndexedMesh& mesh,
                                           const HalfEdgeFromIndexedOptions& opt = {});
  IndexedMesh to_indexed() const;

  uint32_t num_vertices() const { return uint32_t(positions.size()); }
  uint32_t num_triangles() const { return uint32_t(triangles.size()); }
  // Local index (0..2) of vertex v in triangle t; 3 when absent.
  uint32_t local_index(uint32_t t, uint32_t v) const;

  // The neighbours of v in counter-clockwise order, walking from triangle to triangle
  // through `neighbor` (for a boundary vertex: from one boundary edge to the other).
  std::vector<uint32_t> vertex_one_ring(uint32_t v) const;
  // The triangles around v, counter-clockwise.
  std::vector<uint32_t> vertex_triangles(uint32_t v) const;

  // Throws cgpipe::Error naming the first broken invariant: indices in range, three distinct
  // vertices, neighbour symmetry (t's neighbour n has t as neighbour across the same edge,
  // traversed the other way), vertex_triangle holds the vertex and starts its fan on the
  // boundary, and the walk around each vertex reaches every triangle that holds it.
  void check() const;
};

}  // namespace cgpipe::mesh
