// Subdivision surfaces: Loop (Loop 1987, "Smooth subdivision surfaces based on triangles"),
// Catmull-Clark (Catmull & Clark 1978) and the modified butterfly (Zorin, Schröder & Sweldens
// 1996, "Interpolating subdivision for meshes with arbitrary topology"), on flat index tables.
//
// Boundaries follow OpenSubdiv's VTX_BOUNDARY_EDGE_AND_CORNER for Loop and Catmull-Clark:
// boundary edges are infinitely sharp (edge point = midpoint, boundary vertex =
// 1/8·prev + 6/8·v + 1/8·next, a cubic B-spline curve) and corners (boundary vertices with
// one incident face) stay fixed. Loop's interior vertex weight is Loop's original
// β = (1/n)(5/8 − (3/8 + 1/4·cos(2π/n))²), as in OpenSubdiv, so positions match it.
// The butterfly keeps every vertex; its boundary edges use the 4-point rule
// (−1/16, 9/16, 9/16, −1/16), with a missing neighbour past a corner reflected (2a − b);
// interior edges whose butterfly wings fall off the boundary use reflected wings.
//
// Attributes: UVs are interpolated linearly on the refined faces (OpenSubdiv's face-varying
// FVAR_LINEAR_ALL) and come out per corner; face materials are inherited by child faces;
// normals and colors are dropped (recompute normals from the refined surface).
#pragma once

#include <cstdint>
#include <string>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

enum class SubdivisionScheme : uint8_t { Loop, CatmullClark, Butterfly };

struct SubdivideOptions {
  SubdivisionScheme scheme = SubdivisionScheme::CatmullClark;
  int levels = 1;
  // Refuses (cgpipe::Error) when the result would have more faces than this.
  uint64_t max_faces = 50'000'000;
};

// Number of faces after `levels` levels of `scheme` on `mesh` (no refinement done).
uint64_t subdivided_face_count(const mesh::IndexedMesh& mesh, SubdivisionScheme scheme,
                               int levels);

// Refines `mesh` `opt.levels` times. Throws cgpipe::Error naming the face, edge or vertex
// for: a non-triangle face (Loop, butterfly), a face with fewer than 3 vertices or a
// repeated vertex, an edge shared by more than two faces or by two faces with the same
// orientation, a vertex whose faces form more than one fan (non-manifold), levels < 0, or
// a result beyond opt.max_faces. Vertices 0..V-1 of each level are the old vertices' new
// positions, then one vertex per edge, then (Catmull-Clark) one per face.
mesh::IndexedMesh subdivide(const mesh::IndexedMesh& mesh, const SubdivideOptions& opt);

// "loop" | "catmull-clark" | "butterfly" (cgpipe::Error otherwise).
SubdivisionScheme parse_subdivision_scheme(const std::string& name);

}  // namespace cgpipe::geometry
