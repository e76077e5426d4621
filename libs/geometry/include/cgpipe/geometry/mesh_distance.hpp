// Surface distance between two meshes (Cignoni, Rocchini & Scopigno, "Metro: measuring error
// on simplified surfaces", 1998): the symmetric Hausdorff distance and the RMS distance,
// estimated by dense area-uniform sampling of each surface (plus all its vertices) with exact
// closest points on the other surface (an AABB tree, Ericson's point-triangle distance).
#pragma once

#include <cstdint>

#include "cgpipe/geometry/aabb_tree.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry {

struct MeshDistanceOptions {
  uint32_t samples = 200000;     // area-uniform samples per surface (besides its vertices)
  uint64_t seed = 1;             // same seed, same samples, for any thread count
  bool include_vertices = true;  // the vertices are samples too
};

// Distances from the samples of one surface to the other surface.
struct OneSidedDistance {
  double max = 0;   // the one-sided Hausdorff distance (of the samples)
  double mean = 0;
  double rms = 0;
  uint64_t samples = 0;
};

struct MeshDistance {
  OneSidedDistance a_to_b, b_to_a;
  double hausdorff = 0;  // max of both sides
  double rms = 0;        // over the samples of both sides together
  double diagonal = 0;   // bounding-box diagonal of A (the reference), for relative values
  double hausdorff_relative() const { return diagonal > 0 ? hausdorff / diagonal : 0; }
  double rms_relative() const { return diagonal > 0 ? rms / diagonal : 0; }
};

// Throws cgpipe::Error when a mesh has no triangle (polygons are triangulated first).
MeshDistance mesh_distance(const mesh::IndexedMesh& a, const mesh::IndexedMesh& b,
                           const MeshDistanceOptions& opt = {});

// One side: samples of `from` against the tree of the other surface.
OneSidedDistance one_sided_distance(const mesh::IndexedMesh& from, const AabbTree& to,
                                    const MeshDistanceOptions& opt = {});

// The tree of a mesh's triangles (polygons fanned).
AabbTree build_aabb_tree(const mesh::IndexedMesh& m);

}  // namespace cgpipe::geometry
