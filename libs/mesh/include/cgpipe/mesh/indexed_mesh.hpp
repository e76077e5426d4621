// The indexed face set (Foley et al., "Computer Graphics: Principles and Practice", 2nd ed.,
// sec. 12.5.2 "polygon meshes"; Botsch et al., "Polygon Mesh Processing", ch. 2) and the
// triangle soup ("separate triangles"), with vertex welding, conversions and triangulation.
//
// Design (every later mesh module builds on IndexedMesh):
// - Positions define the topology. Vertex v is positions[v]; face f is the polygon
//   face_vertices[face_offsets[f] .. face_offsets[f+1]) (CSR, uint32), counter-clockwise
//   seen from outside. Faces of any size stay polygons; triangulate where triangles are needed.
// - A "corner" is one entry of face_vertices (a face-vertex pair, OBJ's "v/vt/vn" triple,
//   pmp's halfedge-with-texcoord). Corner c of face f is face_offsets[f] + i.
// - Each optional attribute (normals, UVs, colors) is either
//     PerVertex: values[v] for vertex v, or
//     PerCorner: values[indices[c]] for corner c (its own index stream, like OBJ's vt/vn).
//   Per-corner attributes carry UV seams and creases without splitting vertices, so the
//   half-edge structure built from positions sees one connected surface. Writers of formats
//   that only know per-vertex attributes (PLY, OFF, glTF) call split_attribute_seams().
// - Materials: an optional per-face index into `materials` (-1 = none).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace cgpipe::mesh {

inline constexpr uint32_t kInvalidIndex = 0xffffffffu;

// Typed element handles: a vertex is not a face is not a corner. `idx` is the plain index.
template <class Tag>
struct Handle {
  uint32_t idx = kInvalidIndex;
  constexpr Handle() = default;
  constexpr explicit Handle(uint32_t i) : idx(i) {}
  constexpr bool valid() const { return idx != kInvalidIndex; }
  constexpr auto operator<=>(const Handle&) const = default;
};
struct VertexTag {};
struct FaceTag {};
struct CornerTag {};
using VertexHandle = Handle<VertexTag>;
using FaceHandle = Handle<FaceTag>;
using CornerHandle = Handle<CornerTag>;

enum class Binding : uint8_t { None, PerVertex, PerCorner };

template <class T>
struct Attribute {
  Binding binding = Binding::None;
  std::vector<T> values;
  std::vector<uint32_t> indices;  // PerCorner only: one entry per corner, into values

  bool present() const { return binding != Binding::None; }
  // The value seen at corner `corner` of vertex `vertex`.
  const T& at(uint32_t corner, uint32_t vertex) const {
    return binding == Binding::PerVertex ? values[vertex] : values[indices[corner]];
  }
  void clear() {
    binding = Binding::None;
    values.clear();
    indices.clear();
  }
};

struct Material {
  std::string name;
  glm::vec3 ka{0.2f}, kd{0.8f}, ks{0.0f};  // OpenGL defaults (SPEC section 3)
  float shininess = 0;
  std::string kd_map;  // texture file, as written in the MTL (relative to it)
};

struct IndexedMesh {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> face_offsets{0};  // num_faces() + 1 entries, starts with 0
  std::vector<uint32_t> face_vertices;    // one vertex index per corner
  Attribute<glm::vec3> normals;           // not necessarily unit length as read
  Attribute<glm::vec2> uvs;               // v = 0 is the bottom of the image
  Attribute<glm::vec3> colors;            // linear RGB in [0, 1]
  std::vector<int32_t> face_materials;    // empty, or one per face (-1 = none)
  std::vector<Material> materials;

  uint32_t num_vertices() const { return uint32_t(positions.size()); }
  uint32_t num_faces() const { return uint32_t(face_offsets.size() - 1); }
  uint32_t num_corners() const { return uint32_t(face_vertices.size()); }
  uint32_t face_size(FaceHandle f) const {
    return face_offsets[f.idx + 1] - face_offsets[f.idx];
  }
  uint32_t first_corner(FaceHandle f) const { return face_offsets[f.idx]; }
  std::span<const uint32_t> face(FaceHandle f) const {
    return {face_vertices.data() + face_offsets[f.idx], face_size(f)};
  }
  const glm::vec3& position(VertexHandle v) const { return positions[v.idx]; }

  VertexHandle add_vertex(const glm::vec3& p);
  // Appends a face (attributes, when present per corner, must be extended by the caller).
  FaceHandle add_face(std::span<const uint32_t> vertices);
  FaceHandle add_face(std::initializer_list<uint32_t> vertices) {
    return add_face(std::span<const uint32_t>(vertices.begin(), vertices.size()));
  }
  bool is_triangle_mesh() const;
  bool empty() const { return face_vertices.empty() && positions.empty(); }
  void clear();

  // Throws cgpipe::Error naming the first broken invariant: offsets monotone and ending at
  // num_corners(), face sizes >= 1, vertex indices in range, attribute sizes and indices
  // consistent with their binding, material indices in range, positions finite.
  void check() const;
};

// Separate triangles: triangle t has corners 3t, 3t+1, 3t+2. Attributes are per corner
// (each vector empty or of positions.size()).
struct TriangleSoup {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<glm::vec2> uvs;
  std::vector<glm::vec3> colors;
  std::vector<int32_t> materials;  // empty or one per triangle

  uint32_t num_triangles() const { return uint32_t(positions.size() / 3); }
};

enum class Triangulation : uint8_t {
  Fan,          // (v0, vi, vi+1): SPEC's rule for rendering; exact for convex polygons
  EarClipping,  // ear clipping in the plane of the Newell normal; correct for simple
                // non-convex polygons, falls back to the fan when no ear is found
};

struct TriangulateOptions {
  Triangulation method = Triangulation::Fan;
};

// Triangle corners (indices into the polygon, 0..n-1; 3 per triangle, n-2 triangles) of one
// polygon given by its points. Appends to `out`.
void triangulate_polygon(std::span<const glm::vec3> points, const TriangulateOptions& opt,
                         std::vector<uint32_t>& out);

// The mesh with every face of more than three vertices split into triangles (faces with
// fewer than three are dropped); per-corner attributes and materials follow their corners.
IndexedMesh triangulate(const IndexedMesh& mesh, const TriangulateOptions& opt = {});

struct WeldOptions {
  // 0: positions equal bit for bit (+0 == -0) are merged. > 0: a point joins the first
  // earlier representative within this distance (spatial hash, cell = tolerance); the
  // result depends only on input order.
  float tolerance = 0;
};

// Vertex welding: one representative index per input point (first occurrence order).
// Returns the number of distinct vertices; remap[i] is the vertex of point i.
uint32_t weld_points(std::span<const glm::vec3> points, const WeldOptions& opt,
                     std::vector<uint32_t>& remap);

// Soup -> indexed set: welds positions; soup attributes become PerCorner attributes whose
// value pools are deduplicated exactly.
IndexedMesh from_soup(const TriangleSoup& soup, const WeldOptions& opt = {});
// Indexed set -> soup (faces triangulated with `opt`).
TriangleSoup to_soup(const IndexedMesh& mesh, const TriangulateOptions& opt = {});

// Makes every attribute PerVertex, duplicating vertices whose corners see different
// attribute values (the "split at seams" that GPU-style formats need). Returns the new mesh;
// `original_vertex`, when given, receives for each new vertex its source vertex.
IndexedMesh split_attribute_seams(const IndexedMesh& mesh,
                                  std::vector<uint32_t>* original_vertex = nullptr);

// Turns PerCorner attributes into PerVertex where every vertex's corners share one value
// (no information lost); leaves the others alone.
void simplify_attribute_bindings(IndexedMesh& mesh);

// Removes vertices no face references (attributes and indices follow).
void remove_unreferenced_vertices(IndexedMesh& mesh);

}  // namespace cgpipe::mesh
