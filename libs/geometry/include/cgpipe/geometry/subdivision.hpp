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
// Creases (Loop and Catmull-Clark) follow OpenSubdiv 3.5's Sdc rules (DeRose, Kass & Truong
// 1998, "Subdivision surfaces in character animation"; Hoppe et al. 1994): an edge of sharpness
// s > 0 makes its edge point the midpoint (s >= 1) or a blend s·midpoint + (1−s)·smooth
// (0 < s < 1); its two child edges get s − 1 (uniform creasing, not Chaikin). A vertex is
// smooth/dart/crease/corner by its number of sharp edges (0/1/2/>2) or a corner with vertex
// sharpness > 0; when the child's rule differs, the two masks are blended by the mean
// sharpness of what decays to 0 (clamped to 1). Sharpness >= kInfiniteSharpness is infinite.
//
// Attributes: UVs are interpolated linearly on the refined faces (OpenSubdiv's face-varying
// FVAR_LINEAR_ALL) and come out per corner; face materials are inherited by child faces;
// normals and colors are dropped (recompute normals from the refined surface).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

enum class SubdivisionScheme : uint8_t { Loop, CatmullClark, Butterfly };

// OpenSubdiv's Sdc::Crease::SHARPNESS_INFINITE: sharpness at or above it never decays.
inline constexpr float kInfiniteSharpness = 10.0f;

// A sharp edge of the input, named by its two vertices (either order).
struct SubdivisionCrease {
  uint32_t v0 = 0, v1 = 0;
  float sharpness = kInfiniteSharpness;
};

// A sharp (corner) vertex of the input.
struct SubdivisionCorner {
  uint32_t vertex = 0;
  float sharpness = kInfiniteSharpness;
};

struct SubdivideOptions {
  SubdivisionScheme scheme = SubdivisionScheme::CatmullClark;
  int levels = 1;
  // Loop and Catmull-Clark only. An edge tagged twice takes the larger sharpness; sharpness
  // 0 is the same as no tag. Each must name an edge (creases) or vertex (corners) of the input.
  std::vector<SubdivisionCrease> creases;
  std::vector<SubdivisionCorner> corners;
  // When > 0: interior edges whose faces' normals differ by more than this many degrees are
  // infinitely sharp (besides `creases`).
  double crease_angle_deg = 0;
  // Refuses (cgpipe::Error) when the result would have more faces than this.
  uint64_t max_faces = 50'000'000;
};

// Number of faces after `levels` levels of `scheme` on `mesh` (no refinement done).
uint64_t subdivided_face_count(const mesh::IndexedMesh& mesh, SubdivisionScheme scheme,
                               int levels);

// Refines `mesh` `opt.levels` times. Throws cgpipe::Error naming the face, edge or vertex
// for: a non-triangle face (Loop, butterfly), a face with fewer than 3 vertices or a
// repeated vertex, an edge shared by more than two faces or by two faces with the same
// orientation, a vertex whose faces form more than one fan (non-manifold), levels < 0, a
// crease that is not an edge, a corner that is not a vertex, a negative or NaN sharpness,
// creases or corners with the butterfly scheme, or a result beyond opt.max_faces. Vertices 0..V-1 of each level are the old vertices' new
// positions, then one vertex per edge, then (Catmull-Clark) one per face.
mesh::IndexedMesh subdivide(const mesh::IndexedMesh& mesh, const SubdivideOptions& opt);

// "loop" | "catmull-clark" | "butterfly" (cgpipe::Error otherwise).
SubdivisionScheme parse_subdivision_scheme(const std::string& name);

}  // namespace cgpipe::geometry
