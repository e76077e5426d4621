// The textbook tables of each mesh structure for small meshes, as plain text with aligned
// columns (the layout of Foley et al., "Computer Graphics: Principles and Practice", 2nd ed.,
// sec. 12.5.2, and Botsch et al., "Polygon Mesh Processing", sec. 2.2). Elements are named
// v0, f0, e0, h0, t0; "-" marks a missing element (a boundary).
#pragma once

#include <string>

#include "cgpipe/mesh/half_edge.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"
#include "cgpipe/mesh/triangle_neighbor.hpp"
#include "cgpipe/mesh/winged_edge.hpp"

namespace cgpipe::mesh {

// Vertex table (position) and face table (vertex list).
std::string indexed_tables(const IndexedMesh& mesh);
// Vertex table (position, one triangle) and triangle table (3 vertices, 3 neighbours, each
// neighbour across the edge opposite the vertex in the same column).
std::string triangle_neighbor_tables(const TriangleNeighborMesh& mesh);
// Vertex table (position, one edge), face table (one edge) and the edge table with its eight
// fields: start, end, left face, right face, left pred, left succ, right pred, right succ.
std::string winged_edge_tables(const WingedEdgeMesh& mesh);
// Vertex table (position, outgoing half-edge), face table (one half-edge) and the half-edge
// table: twin, next, prev, vertex (pointed to), face, edge. Deleted elements are skipped.
std::string half_edge_tables(const HalfEdgeMesh& mesh);

}  // namespace cgpipe::mesh
