// Topology and geometry queries on the indexed face set (Botsch et al., "Polygon Mesh
// Processing", ch. 1-2: manifoldness, Euler-Poincaré χ = V − E + F = 2(c − g) − b, orientation)
// and vertex normals (Gouraud's average; Thürmer & Wüthrich's angle weights; area weights).
// Computed on flat, sorted edge tables: no half-edge structure needed, any input accepted.
#pragma once

#include <glm/vec3.hpp>

#include <optional>
#include <vector>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh {

// One undirected edge (v0 < v1) and how many face sides use it.
struct Edge {
  uint32_t v0, v1;
  uint32_t first_use;  // index into EdgeTable::uses
  uint32_t num_uses;
};

// A face side: face `face`, corner `corner` (from vertex face_vertices[corner] to the next).
struct EdgeUse {
  uint32_t face;
  uint32_t corner;
  bool forward;  // goes v0 -> v1
};

// All edges of a mesh, sorted by (v0, v1); sides with both ends at one vertex are left out.
struct EdgeTable {
  std::vector<Edge> edges;
  std::vector<EdgeUse> uses;  // grouped by edge
};
EdgeTable build_edge_table(const IndexedMesh& mesh);

struct MeshInfo {
  uint32_t vertices = 0;  // all positions, referenced or not
  uint32_t faces = 0;
  uint32_t edges = 0;
  uint32_t boundary_edges = 0;  // used by exactly one face side
  uint32_t boundary_loops = 0;
  uint32_t components = 0;       // faces connected through shared edges
  uint32_t isolated_vertices = 0;  // referenced by no face
  // χ = V − E + F over the surface: V counts the vertices faces reference (isolated points
  // are not part of the surface).
  int64_t euler_characteristic = 0;
  // Total genus Σ g_i from χ = Σ (2 − 2 g_i − b_i) over components; defined for manifold,
  // orientable meshes (with or without boundary), null otherwise.
  std::optional<int64_t> genus;
  bool edge_manifold = true;    // no edge with more than two face sides
  bool vertex_manifold = true;  // the faces around each vertex form one edge-connected fan
  bool manifold = true;         // both
  bool oriented = true;         // every interior edge is used once in each direction
  bool orientable = true;       // faces can be flipped to make it oriented (edge-manifold)
  bool closed = false;          // at least one face, no boundary edge
  uint32_t degenerate_faces = 0;  // < 3 distinct vertices, or zero area
  glm::vec3 bbox_min{0.0f}, bbox_max{0.0f};  // of all positions (zero when none)
  double area = 0;                 // sum of the fan triangles' areas
  std::optional<double> volume;    // signed (divergence theorem), closed & oriented only
};

MeshInfo mesh_info(const IndexedMesh& mesh);

// Polygon normal by Newell's method (unit length; zero for degenerate polygons).
glm::vec3 face_normal(const IndexedMesh& mesh, FaceHandle f);

enum class NormalWeighting : uint8_t {
  Uniform,  // normalized sum of the unit normals of incident faces (SPEC section 3)
  Angle,    // weighted by the interior angle at the vertex (Thürmer & Wüthrich 1998)
  Area,     // weighted by face area (the sum of unnormalized Newell normals)
};
struct VertexNormalOptions {
  NormalWeighting weighting = NormalWeighting::Uniform;
};
// One unit normal per vertex (zero where no non-degenerate face touches the vertex).
std::vector<glm::vec3> vertex_normals(const IndexedMesh& mesh, const VertexNormalOptions& opt = {});

}  // namespace cgpipe::mesh
