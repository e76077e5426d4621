// AABB tree build (iterative object-median splits, leaves of up to 4 triangles) and the
// nearest-first, pruned closest-point traversal with a fixed-size stack.
#include "cgpipe/geometry/aabb_tree.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <numeric>

#include "cgpipe/core/check.hpp"

namespace cgpipe::geometry {

namespace {
// Degenerate (collinear or repeated-vertex) triangles: the closest point of the three edges.
glm::dvec3 closest_point_on_segments(const glm::dvec3& p, const glm::dvec3& a,
                                     const glm::dvec3& b, const glm::dvec3& c) {
  auto seg = [&](const glm::dvec3& s, const glm::dvec3& t) {
    glm::dvec3 d = t - s;
    double l2 = glm::dot(d, d);
    double u = l2 > 0 ? std::clamp(glm::dot(p - s, d) / l2, 0.0, 1.0) : 0.0;
    return s + u * d;
  };
  glm::dvec3 q[3] = {seg(a, b), seg(b, c), seg(c, a)};
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (glm::dot(q[i] - p, q[i] - p) < glm::dot(q[best] - p, q[best] - p)) best = i;
  return q[best];
}
}  // namespace

glm::dvec3 closest_point_on_triangle(const glm::dvec3& p, const glm::dvec3& a,
                                     const glm::dvec3& b, const glm::dvec3& c) {
  // Ericson 5.1.5: find the Voronoi region of p among vertices, edges and the face.
  glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  glm::dvec3 n = glm::cross(ab, ac);
  bool degenerate = !(glm::dot(n, n) > 1e-24 * glm::dot(ab, ab) * glm::dot(ac, ac));
  if (degenerate) return closest_point_on_segments(p, a, b, c);
  double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  glm::dvec3 bp = p - b;
  double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double den = d1 - d3;
    return den > 0 ? a + (d1 / den) * ab : a;
  }
  glm::dvec3 cp = p - c;
  double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double den = d2 - d6;
    return den > 0 ? a + (d2 / den) * ac : a;
  }
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? b + ((d4 - d3) / den) * (c - b) : b;
  }
  double sum = va + vb + vc;
  if (!(sum > 0)) return closest_point_on_segments(p, a, b, c);
  double denom = 1 / sum;
  double v = vb * denom, w = vc * denom;
  return a + ab * v + ac * w;
}

namespace {
constexpr uint32_t kLeafSize = 4;
constexpr int kMaxDepth = 64;

double box_distance2(const glm::vec3& lo, const glm::vec3& hi, const glm::dvec3& p) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    double v = p[k];
    double e = v < lo[k] ? lo[k] - v : v > hi[k] ? v - hi[k] : 0.0;
    d2 += e * e;
  }
  return d2;
}
}  // namespace

AabbTree::AabbTree(std::span<const glm::vec3> positions, std::span<const uint32_t> triangles) {
  CGPIPE_CHECK(triangles.size() % 3 == 0);
  uint32_t n = uint32_t(triangles.size() / 3);
  for (uint32_t i : triangles) CGPIPE_CHECK(i < positions.size());
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<glm::vec3> centroid(n);
  for (uint32_t t = 0; t < n; ++t)
    centroid[t] = (positions[triangles[3 * t]] + positions[triangles[3 * t + 1]] +
                   positions[triangles[3 * t + 2]]) / 3.0f;
  nodes_.reserve(n > 0 ? 2 * (n / kLeafSize + 1) : 1);
  struct Task {
    uint32_t node, begin, end;
  };
  std::vector<Task> tasks;
  if (n > 0) {
    nodes_.push_back({});
    tasks.push_back({0, 0, n});
  }
  while (!tasks.empty()) {
    Task tk = tasks.back();
    tasks.pop_back();
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    glm::vec3 clo = lo, chi = hi;
    for (uint32_t i = tk.begin; i < tk.end; ++i) {
      uint32_t t = order[i];
      for (int k = 0; k < 3; ++k) {
        const glm::vec3& p = positions[triangles[3 * t + k]];
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      clo = glm::min(clo, centroid[t]);
      chi = glm::max(chi, centroid[t]);
    }
    Node& node = nodes_[tk.node];
    node.lo = lo;
    node.hi = hi;
    glm::vec3 ext = chi - clo;
    if (tk.end - tk.begin <= kLeafSize || (ext.x <= 0 && ext.y <= 0 && ext.z <= 0)) {
      node.first = tk.begin;
      node.count = tk.end - tk.begin;
      continue;
    }
    int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
    uint32_t mid = tk.begin + (tk.end - tk.begin) / 2;
    std::nth_element(order.begin() + tk.begin, order.begin() + mid, order.begin() + tk.end,
                     [&](uint32_t x, uint32_t y) {
                       return centroid[x][axis] < centroid[y][axis] ||
                              (centroid[x][axis] == centroid[y][axis] && x < y);
                     });
    uint32_t left = uint32_t(nodes_.size());
    nodes_.push_back({});
    uint32_t right = uint32_t(nodes_.size());
    nodes_.push_back({});
    // The two children are adjacent (left, right = left + 1); the parent records the right.
    nodes_[tk.node].first = right;
    nodes_[tk.node].count = 0;
    tasks.push_back({right, mid, tk.end});
    tasks.push_back({left, tk.begin, mid});
  }
  tri_index_ = std::move(order);
  corners_.resize(size_t(n) * 3);
  for (uint32_t s = 0; s < n; ++s)
    for (int k = 0; k < 3; ++k) corners_[3 * s + k] = positions[triangles[3 * tri_index_[s] + k]];
}

ClosestPoint AabbTree::closest_point(const glm::dvec3& p, double max_distance2) const {
  ClosestPoint best;
  best.distance2 = max_distance2;
  if (nodes_.empty()) return best;
  struct Item {
    uint32_t node;
    double d2;
  };
  Item stack[2 * kMaxDepth + 8];
  int top = 0;
  stack[top++] = {0, box_distance2(nodes_[0].lo, nodes_[0].hi, p)};
  while (top > 0) {
    Item it = stack[--top];
    if (it.d2 >= best.distance2) continue;
    const Node& node = nodes_[it.node];
    if (node.count > 0) {
      for (uint32_t s = node.first; s < node.first + node.count; ++s) {
        glm::dvec3 q = closest_point_on_triangle(p, glm::dvec3(corners_[3 * s]),
                                                 glm::dvec3(corners_[3 * s + 1]),
                                                 glm::dvec3(corners_[3 * s + 2]));
        double d2 = glm::dot(q - p, q - p);
        if (d2 < best.distance2) {
          best.distance2 = d2;
          best.point = q;
          best.triangle = tri_index_[s];
        }
      }
      continue;
    }
    uint32_t c1 = node.first, c0 = node.first - 1;
    double d0 = box_distance2(nodes_[c0].lo, nodes_[c0].hi, p);
    double d1 = box_distance2(nodes_[c1].lo, nodes_[c1].hi, p);
    CGPIPE_CHECK(top + 2 <= int(std::size(stack)));
    // Push the farther first so the nearer is visited first.
    if (d0 <= d1) {
      stack[top++] = {c1, d1};
      stack[top++] = {c0, d0};
    } else {
      stack[top++] = {c0, d0};
      stack[top++] = {c1, d1};
    }
  }
  return best;
}

}  // namespace cgpipe::geometry
