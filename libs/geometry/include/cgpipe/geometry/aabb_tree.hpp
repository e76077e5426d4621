// A bounding-volume hierarchy of axis-aligned boxes over triangles, for closest-point queries
// (Ericson, "Real-Time Collision Detection", 2005: sec. 5.1.5 closest point on a triangle by
// Voronoi regions, sec. 6 BVHs; nodes split at the object median of the widest centroid axis).
#pragma once

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace cgpipe::geometry {

// The point of triangle (a, b, c) closest to p (exact region method; degenerate triangles
// reduce to their closest segment point).
glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a,
                                     const glm::dvec3& b, const glm::dvec3& c);

struct ClosestPoint {
  glm::dvec3 point{0.0};
  double distance2 = std::numeric_limits<double>::infinity();
  uint32_t triangle = 0xffffffffu;  // index into the input triangle list; none when not found
};

class AabbTree {
 public:
  AabbTree() = default;
  // `triangles` holds 3 vertex indices per triangle into `positions` (copied into the tree).
  AabbTree(std::span<const glm::vec3> positions, std::span<const uint32_t> triangles);

  uint32_t num_triangles() const { return uint32_t(tri_index_.size()); }
  // The closest surface point to p among points closer than sqrt(max_distance2) (none found:
  // triangle stays invalid). Thread-safe (const, no allocation).
  ClosestPoint closest_point(const glm::dvec3& p,
                             double max_distance2 = std::numeric_limits<double>::infinity()) const;

 private:
  struct Node {
    glm::vec3 lo, hi;
    uint32_t first;  // leaf: first triangle slot; inner: index of the second child
    uint32_t count;  // leaf: triangle count (> 0); inner: 0 (the first child is next)
  };
  std::vector<Node> nodes_;
  std::vector<glm::vec3> corners_;     // 3 per triangle slot, in tree order
  std::vector<uint32_t> tri_index_;    // input index of each slot
};

}  // namespace cgpipe::geometry
