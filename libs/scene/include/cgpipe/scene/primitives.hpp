// The analytic primitives of SPEC.md section 3 (sphere, plane, box, cylinder, torus): their
// exact descriptions, for the ray tracer, and their tessellations into indexed triangle
// meshes with unit outward normals and UVs, for the rasterizer. Parametrizations as in
// Foley et al., "Computer Graphics: Principles and Practice", ch. 11 / pbrt-v4 ch. 6.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <variant>
#include <vector>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::scene {

// Defaults are the SPEC example's values (`{"sphere": {}}` is the unit sphere).
struct Sphere {
  glm::vec3 center{0.0f};
  float radius = 1.0f;  // > 0
};
// The infinite plane through `point` with unit `normal` (its front side).
struct Plane {
  glm::vec3 point{0.0f, -1.0f, 0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};  // unit
};
struct Box {
  glm::vec3 min{-1.0f};
  glm::vec3 max{1.0f};  // min < max on every axis
};
// A capped cylinder: base disk centered at `base` perpendicular to unit `axis`, top disk at
// base + height * axis.
struct Cylinder {
  glm::vec3 base{0.0f};
  glm::vec3 axis{0.0f, 1.0f, 0.0f};  // unit
  float radius = 0.5f;               // > 0
  float height = 1.0f;               // > 0
};
// A ring torus around unit `axis` through `center`: the circle of radius `major` in the
// plane perpendicular to the axis, swept by a tube of radius `minor` (0 < minor < major).
struct Torus {
  glm::vec3 center{0.0f};
  glm::vec3 axis{0.0f, 1.0f, 0.0f};  // unit
  float major = 1.0f;
  float minor = 0.3f;
};

// A CSG tree of solids (SPEC.md section 3's `csg` object): boolean combinations of the closed
// primitives above. A leaf is a solid: sphere, box, cylinder (with its caps), torus, or a plane
// as the half-space behind it (the side its normal points away from). Nodes combine their two
// children by union (a or b), intersection (a and b) or difference (a and not b). Every node
// has its own transform (applied inside its parent's) and an optional material; a leaf takes
// its own material, else that of the nearest node above it that has one, else the object's.
enum class CsgOp { Union, Intersection, Difference };
using CsgLeafShape = std::variant<Sphere, Plane, Box, Cylinder, Torus>;
struct CsgNode {
  bool leaf = true;
  CsgOp op = CsgOp::Union;  // operation nodes
  int a = -1, b = -1;       // operation nodes: indices of the children in Csg::nodes
  CsgLeafShape shape;       // leaves
  glm::mat4 parent_from_node{1.0f};
  int material = -1;  // index into Scene::materials; -1: inherited
};
// Nesting and size limits: the ray tracer's per-ray interval buffers are sized by them.
inline constexpr int kMaxCsgDepth = 64;    // operation nodes on the path from the root to a leaf
inline constexpr int kMaxCsgLeaves = 128;  // leaves per tree
struct Csg {
  std::vector<CsgNode> nodes;  // nodes[0] is the root; children come after their parent
};

// The right-handed orthonormal frame (columns t, b, a) with a = normalize(axis), t x b = a:
// for axis +y exactly t = +x, b = -z (angle phi about the axis runs from +x toward -z,
// counter-clockwise seen from the tip of the axis). Used by every primitive with an axis
// (and the plane's normal), for tessellation and UVs; the ray tracer uses the same frame.
glm::mat3 frame_from_axis(glm::vec3 axis);

// Tessellation level N (the object key "tessellation"): the number of segments around the
// primitive's axis. Default fine enough for Phong highlights; larger than kMaxTessellation
// is refused by the loader (N = 2048 gives about 4 million sphere triangles).
inline constexpr int kDefaultTessellation = 64;
inline constexpr int kMinTessellation = 3;
inline constexpr int kMaxTessellation = 2048;

// Every tessellation is a triangle mesh in the primitive's own (object) space, faces
// counter-clockwise seen from outside, with `normals` (unit, outward) and `uvs` present.
// Vertices on UV seams and on normal creases are NOT split: positions are shared and the
// attributes that differ are PerCorner, so the closed primitives are closed, oriented,
// manifold meshes (mesh::mesh_info says so). Call mesh::split_attribute_seams for a
// GPU-style copy. N is clamped to [kMinTessellation, kMaxTessellation].

// Sphere: N segments of longitude phi (frame of +y: phi = 0 at +x, toward -z), N/2 (at
// least 2) rings of latitude, one vertex at each pole. u = phi / 2pi (0..1 around, seam at
// +x), v = latitude from the south pole (-y, v = 0) to the north pole (v = 1); pole corners
// take the u of their triangle's middle. Normals per vertex, UVs per corner.
mesh::IndexedMesh tessellate(const Sphere& s, int n = kDefaultTessellation);

// Box: each of the six faces a grid of max(1, N/8) x max(1, N/8) quads (two triangles each)
// sharing the edge vertices with its neighbours; normals per corner (the face normal). UVs
// per corner, each face mapped to [0, 1]^2 upright as seen from outside: side faces have v
// along +y and u to the right (+x face: u along -z; -x: +z; +z: +x; -z: -x); the top (+y)
// face has u along +x and v along -z, the bottom (-y) face u along +x and v along +z.
mesh::IndexedMesh tessellate(const Box& b, int n = kDefaultTessellation);

// Capped cylinder: the side is N segments around by max(1, N/8) along the axis; each cap
// is max(1, N/16) concentric rings around a center vertex. Positions are shared along the
// rims. Side: normal radial, u = phi / 2pi (frame_from_axis), v = distance along the axis /
// height. Caps: normal -axis (base) and +axis (top), planar UVs u = 0.5 + 0.5 x / r,
// v = 0.5 + 0.5 y / r in (t, b) coordinates seen from outside (the base cap mirrors b).
// Normals and UVs per corner.
mesh::IndexedMesh tessellate(const Cylinder& c, int n = kDefaultTessellation);

// Torus: N segments around the axis (angle phi, u = phi / 2pi) by max(3, N/2) around the
// tube (angle theta from the outer equator toward +axis, v = theta / 2pi). Normals per
// vertex, UVs per corner (seams at phi = 0 and theta = 0).
mesh::IndexedMesh tessellate(const Torus& t, int n = kDefaultTessellation);

// The finite stand-in for an infinite plane: a square of half-size `half_size` centered on
// `center` (a point on the plane), in the plane's frame (frame_from_axis(normal): sides along
// t and b). The grid has 2N x 2N cells whose lines are spaced quadratically, fine near the
// center and coarse at the rim (x_k = half_size (k/N)^2 sign k, k = -N..N), so Gouraud
// highlights near the viewer stay smooth while the far rim needs few triangles. UVs in
// object units from the plane's point: u = dot(p - point, t), v = dot(p - point, b) (a
// checker texture with repeat tiles once per unit). Normals per vertex (= normal).
struct PlaneExtent {
  glm::vec3 center{0.0f};
  float half_size = 100.0f;
};
mesh::IndexedMesh tessellate(const Plane& p, const PlaneExtent& extent,
                             int n = kDefaultTessellation);

// The extent the loader uses: centered at the eye's orthogonal projection onto the plane,
// half-size = the camera's far distance (so the plane covers everything up to the far
// plane), with the eye and far taken into object space by object_from_world (far scaled by
// the Frobenius norm of its 3x3 part, a bound on its largest stretch: sqrt(3) far for the
// identity). Throws cgpipe::Error when that gives no finite extent.
PlaneExtent plane_extent_for_camera(const Plane& p, const glm::mat4& object_from_world,
                                    glm::vec3 eye_world, float far_world);

}  // namespace cgpipe::scene
