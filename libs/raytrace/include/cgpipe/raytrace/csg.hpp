// Ray tracing of CSG trees (scene::Csg) by combining ray intervals (Roth, "Ray Casting for
// Modeling Solids", CGIP 18(2), 1982): every leaf solid gives the sorted, disjoint spans
// [t_in, t_out] of the ray's line inside it (a torus up to two, a half-space one unbounded),
// each node merges its children's lists by its boolean operation, and the first span end with
// t > t_min is the hit. Normals are the leaf's outward surface normal, flipped once for each
// difference whose subtracted operand the surface belongs to, so they point out of the result.
// Spans live in one fixed-size buffer on the stack: no allocation per ray.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "cgpipe/core/bbox.hpp"
#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::raytrace {

// One end of a span: where the line crosses a leaf's surface.
struct CsgEnd {
  double t;
  int16_t leaf;   // index into CsgSolid's leaves (-1 for the infinite ends of half-spaces)
  uint8_t face;   // which part of the leaf's surface (box side, cylinder side or cap)
  uint8_t flip;   // 1: the normal is reversed (the surface of a subtracted operand)
};
struct CsgSpan {
  CsgEnd in, out;  // in.t < out.t
};

struct CsgHit {
  double t = 0;
  glm::dvec3 point{0};   // in the tree's (object) space, on the leaf's surface
  glm::dvec3 normal{0};  // unit, object space, pointing out of the CSG solid
  glm::dvec2 uv{0};      // the leaf primitive's parametrization
  glm::dvec3 dpdu{0}, dpdv{0};  // its derivatives (object space; intersect.hpp's surface_derivatives)
  int material = -1;     // the leaf's material (-1: the object's)
  bool entering = false; // the ray enters the solid here
};

// Spans of a line through a tree of at most scene::kMaxCsgLeaves leaves: each leaf gives at
// most 2, a union or difference at most the sum of its operands', an intersection fewer.
inline constexpr int kMaxCsgSpans = 2 * scene::kMaxCsgLeaves;

class CsgSolid {
 public:
  // Checks the tree's shape (indices, depth, leaf count; throws cgpipe::Error) and folds each
  // leaf's chain of transforms into one.
  explicit CsgSolid(const scene::Csg& csg);

  // The first boundary of the solid on origin + t direction with t_min < t < t_max (object
  // space; direction need not be unit).
  bool intersect(glm::dvec3 origin, glm::dvec3 direction, double t_min, double t_max, CsgHit& hit) const;
  // All spans of the line inside the solid, ascending; returns their count (<= kMaxCsgSpans).
  int spans(glm::dvec3 origin, glm::dvec3 direction, CsgSpan* out) const;
  // Point membership, straight from the definition: the leaves' implicit inside tests
  // combined by the tree's operations (the tests' reference).
  bool inside(glm::dvec3 p) const;

  // Object-space bounds (union: both boxes; intersection: their overlap; difference: a's).
  // Unbounded (a half-space not cut down by an intersection) when bounded() is false.
  bool bounded() const { return bounded_; }
  const Bbox3f& bounds() const { return bounds_; }

  struct Leaf {
    scene::CsgLeafShape shape;
    glm::dmat4 leaf_from_object, object_from_leaf;
    glm::dmat3 normal_to_object;  // inverse transpose of object_from_leaf's 3x3
    int material;                 // resolved through the tree; -1: the object's
  };
  struct Node {
    int a = -1, b = -1;  // children (operations)
    int leaf = -1;       // index into leaves_ (leaves)
    scene::CsgOp op = scene::CsgOp::Union;
  };

 private:
  int eval(int node, const glm::dvec3& o, const glm::dvec3& d, CsgSpan* buf, int cap) const;
  bool inside_node(int node, const glm::dvec3& p) const;

  std::vector<Leaf> leaves_;
  std::vector<Node> nodes_;  // nodes_[0] is the root
  Bbox3f bounds_;
  bool bounded_ = true;
};

// Spans of one leaf solid along o + t d in its own space; returns the count (0..2).
int leaf_spans(const scene::CsgLeafShape& shape, glm::dvec3 o, glm::dvec3 d, int16_t leaf, CsgSpan* out);
// Combines two ascending span lists by `op`; returns the count written to out (which must hold
// na + nb spans and not overlap the inputs).
int combine_spans(scene::CsgOp op, const CsgSpan* a, int na, const CsgSpan* b, int nb, CsgSpan* out);

}  // namespace cgpipe::raytrace
