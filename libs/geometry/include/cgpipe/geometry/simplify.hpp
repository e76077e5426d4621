// Mesh decimation (SPEC section 6): edge collapse under the quadric error metric (Garland &
// Heckbert, "Surface Simplification Using Quadric Error Metrics", SIGGRAPH 1997) and vertex
// removal with hole re-triangulation (Schroeder, Zarge & Lorensen, "Decimation of Triangle
// Meshes", SIGGRAPH 1992), both on the half-edge structure with the link condition.
//
// Guarantees of both methods: the output is a manifold triangle mesh with the input's
// topology (link condition: genus, boundary loops and components kept), no face turns by
// more than `max_normal_change_deg` in one step, and none faces against the input surface it
// stands for (the area-weighted mean input normal of the region merged into its corners: no
// flips accumulate over steps), no zero-area faces, no duplicate faces or edges. Boundaries are preserved: QEM lets boundary vertices slide only along
// boundary edges, held to the boundary's shape by constraint planes (perpendicular to the
// face through each boundary edge, weighted `boundary_weight` times the edge length squared);
// `keep_boundary` locks every boundary vertex exactly. Attribute seams (per-corner UVs,
// normals, colors that differ across an edge) are kept the same way: a vertex on a seam only
// moves along its seam, seam corners (three or more different values) and seam/boundary
// crossings never move. Attributes are carried onto the kept vertices (interpolated along the
// collapsed edge at the projection of the new position).
#pragma once

#include <cstdint>
#include <limits>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

enum class SimplifyMethod : uint8_t { Qem, VertexRemoval };

struct SimplifyOptions {
  // Stop at this many triangles (0: not used). Reached exactly when the topology and the
  // guarantees allow it; never undershot (a closed mesh loses faces two at a time, so an odd
  // target on a closed mesh stops one above).
  uint32_t target_faces = 0;
  // Used when target_faces == 0 and ratio > 0: target = round(ratio · input triangles).
  double ratio = 0;
  // No single step with an error above this (model units) is performed. With neither a
  // target nor a ratio, simplification runs until every remaining step exceeds it.
  double max_error = std::numeric_limits<double>::infinity();
  SimplifyMethod method = SimplifyMethod::Qem;
  bool keep_boundary = false;   // lock boundary vertices exactly (positions and set)
  bool keep_seams = true;       // false: attributes are interpolated, seams ignored
  double boundary_weight = 100; // constraint-plane weight (QEM), relative to face areas
  double max_normal_change_deg = 75;  // a step may not turn a remaining face further
  // QEM: one collapse at a time, always the cheapest (an addressable heap), instead of the
  // default passes of independent collapses (simplify_qem.cpp); the reference order, slower.
  bool sequential = false;
  bool repair = false;  // non-manifold input: repaired (HalfEdgeFromIndexedOptions) or refused
};

struct SimplifyResult {
  mesh::IndexedMesh mesh;  // triangles; attributes as in the input (PerCorner stays PerCorner)
  uint32_t faces_in = 0;   // triangles after triangulating the input
  uint32_t faces_out = 0;
  uint32_t steps = 0;      // collapses or vertex removals performed
  // The largest error of a performed step (model units). QEM: sqrt(Q(v̄) / W), the RMS
  // distance of the new vertex to the planes of the original faces merged into it (W: their
  // total area; constraint planes add their weighted squared distances). Vertex removal:
  // Schroeder's distance of the removed vertex to its average plane (to the line through its
  // boundary neighbours on a boundary), plus the error already accumulated by that vertex.
  double error = 0;
};

// Decimates `mesh` (polygons are triangulated first). Throws cgpipe::Error for non-manifold
// input unless opt.repair, and for invalid options (ratio outside [0, 1], negative
// max_error, no stopping rule at all).
SimplifyResult simplify(const mesh::IndexedMesh& mesh, const SimplifyOptions& opt);

// The target face count that `opt` asks of a mesh with `faces` triangles (0 = none).
uint32_t simplify_target_faces(uint32_t faces, const SimplifyOptions& opt);

}  // namespace cgpipe::geometry
