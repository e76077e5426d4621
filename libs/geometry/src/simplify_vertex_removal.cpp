// Schroeder-Zarge-Lorensen vertex removal. The criterion of a vertex is its distance to the
// average plane of its star (area-weighted normal through the area-weighted centroid), or for
// a boundary vertex its distance to the line through its two boundary neighbours, plus the
// error its neighbourhood has already accumulated. The hole is re-triangulated by dynamic
// programming over the ring polygon (Klincsek's minimum-weight scheme) maximizing the smallest
// triangle quality 4√3·area / Σ edge² (then their sum), among triangulations whose triangles
// keep a normal within max_normal_change_deg of the average plane and use no diagonal that is
// already an edge of the mesh. The chosen triangulation is realized with Euler operators: one
// edge flip per ear of the triangulation (cutting that ear off the vertex's star), then a
// final collapse of the vertex into a ring vertex.
#include <glm/geometric.hpp>

#include <cmath>

#include "simplify_support.hpp"

namespace cgpipe::geometry::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxRing = 24;  // larger stars are not removed (DP is cubic in the ring)

struct Ring {
  int n = 0;
  bool boundary = false;
  VertexHandle v[kMaxRing];
  HalfedgeHandle corner[kMaxRing];  // a corner of ring vertex i inside the star
  glm::dvec3 original[kMaxRing];     // original normals of the star faces
  int faces = 0;
  glm::dvec3 p[kMaxRing];
};

struct Triangulation {
  int tris[kMaxRing][3];
  int count = 0;
};

class VertexRemover {
 public:
  VertexRemover(DecimationMesh& dm, const SimplifyOptions& opt)
      : dm_(dm), m_(dm.mesh), opt_(opt),
        min_cos_(std::cos(opt.max_normal_change_deg * kPi / 180.0)) {}

  SimplifyResult run(uint32_t target);

 private:
  glm::dvec3 pos(VertexHandle v) const { return glm::dvec3(m_.position(v)); }
  bool gather(VertexHandle v, Ring& r) const;
  bool criterion(VertexHandle v, const Ring& r, double& cost, glm::dvec3& normal) const;
  bool triangulate(const Ring& r, const glm::dvec3& normal, Triangulation& t) const;
  void remove(VertexHandle v, const Ring& r, const Triangulation& t);
  void push(VertexHandle v);

  DecimationMesh& dm_;
  HalfEdgeMesh& m_;
  const SimplifyOptions& opt_;
  double min_cos_;
  std::vector<double> accumulated_;
  std::vector<uint32_t> version_;
  LazyHeap heap_;
};

bool VertexRemover::gather(VertexHandle v, Ring& r) const {
  VertexKind k = dm_.kind[v.idx];
  if (k != VertexKind::Interior && k != VertexKind::Boundary) return false;
  r.boundary = k == VertexKind::Boundary;
  HalfedgeHandle start = m_.halfedge(v);
  // Boundary: halfedge(v) is the outgoing boundary half-edge; the chain starts one step ccw.
  HalfedgeHandle h = r.boundary ? m_.ccw_rotated(start) : start;
  r.n = 0;
  r.faces = 0;
  HalfedgeHandle first = h;
  do {
    if (r.n == kMaxRing) return false;
    if (!m_.is_boundary(h) && m_.next(m_.next(m_.next(h))) != h) return false;
    if (!m_.is_boundary(h)) r.original[r.faces++] = glm::dvec3(dm_.original_normal[m_.face(h).idx]);
    r.v[r.n] = m_.to_vertex(h);
    r.p[r.n] = pos(r.v[r.n]);
    // The corner of the ring vertex inside the star: h points to it in face(h). The last
    // vertex of a boundary chain (to_vertex of the boundary half-edge) is fixed below.
    r.corner[r.n] = h;
    ++r.n;
    h = m_.ccw_rotated(h);
  } while (h != first);
  if (r.boundary) {
    // face(last) = (v, ring[n-2], ring[n-1]) for last = cw_rotated(start): next(last) points
    // to ring[n-1].
    r.corner[r.n - 1] = m_.next(m_.cw_rotated(start));
  }
  return r.n >= (r.boundary ? 2 : 3);
}

bool VertexRemover::criterion(VertexHandle v, const Ring& r, double& cost,
                              glm::dvec3& normal) const {
  glm::dvec3 x = pos(v);
  glm::dvec3 n(0.0), centroid(0.0);
  double area = 0;
  int faces = r.boundary ? r.n - 1 : r.n;
  for (int i = 0; i < faces; ++i) {
    const glm::dvec3& a = r.p[i];
    const glm::dvec3& b = r.p[(i + 1) % r.n];
    glm::dvec3 an = area_vector(x, a, b);
    double ar = 0.5 * glm::length(an);
    n += an;
    centroid += ar * (x + a + b) / 3.0;
    area += ar;
  }
  double len = glm::length(n);
  if (!(len > 0) || !(area > 0)) return false;
  normal = n / len;
  centroid /= area;
  double d;
  if (r.boundary) {
    glm::dvec3 a = r.p[0], b = r.p[r.n - 1];
    glm::dvec3 ab = b - a;
    double l2 = glm::dot(ab, ab);
    if (!(l2 > 0)) return false;
    glm::dvec3 perp = (x - a) - ab * (glm::dot(x - a, ab) / l2);
    d = glm::length(perp);
  } else {
    d = std::abs(glm::dot(normal, x - centroid));
  }
  cost = d + accumulated_[v.idx];
  return true;
}

bool VertexRemover::triangulate(const Ring& r, const glm::dvec3& normal, Triangulation& t) const {
  int n = r.n;
  t.count = 0;
  if (n == 2) return true;
  // Existing mesh edges between ring vertices (other than consecutive ring edges) forbid that
  // diagonal; for the boundary, the closing edge (0, n-1) must not exist either.
  bool exists[kMaxRing][kMaxRing] = {};
  for (int i = 0; i < n; ++i)
    for (VertexHandle w : m_.vertices(r.v[i]))
      for (int j = 0; j < n; ++j)
        if (r.v[j] == w) exists[i][j] = true;
  if (r.boundary && exists[0][n - 1]) return false;
  auto diagonal_ok = [&](int i, int j) {
    if (j == i + 1) return true;                    // ring edge
    if (i == 0 && j == n - 1) return !r.boundary || !exists[i][j];  // closing edge
    return !exists[i][j];
  };
  // best[i][j]: (min quality, sum) of the best triangulation of the sub-polygon i..j.
  double best_min[kMaxRing][kMaxRing], best_sum[kMaxRing][kMaxRing];
  int split[kMaxRing][kMaxRing];
  for (int i = 0; i + 1 < n; ++i) {
    best_min[i][i + 1] = 2;  // no triangle: neutral
    best_sum[i][i + 1] = 0;
  }
  for (int len = 2; len < n; ++len)
    for (int i = 0; i + len < n; ++i) {
      int j = i + len;
      best_min[i][j] = -1;
      best_sum[i][j] = 0;
      split[i][j] = -1;
      if (!diagonal_ok(i, j)) continue;
      for (int m = i + 1; m < j; ++m) {
        if (best_min[i][m] < 0 || best_min[m][j] < 0) continue;
        const glm::dvec3 &a = r.p[i], &b = r.p[m], &c = r.p[j];
        if (!triangle_ok(a, b, c, normal, min_cos_)) continue;
        bool folds = false;
        for (int f = 0; f < r.faces && !folds; ++f)
          folds = !triangle_ok(a, b, c, r.original[f], 1e-3);
        if (folds) continue;
        double e2 = glm::dot(b - a, b - a) + glm::dot(c - b, c - b) + glm::dot(a - c, a - c);
        double q = 4 * std::sqrt(3.0) * 0.5 * glm::length(area_vector(a, b, c)) / e2;
        double mn = std::min({q, best_min[i][m], best_min[m][j]});
        double sm = q + best_sum[i][m] + best_sum[m][j];
        if (mn > best_min[i][j] || (mn == best_min[i][j] && sm > best_sum[i][j])) {
          best_min[i][j] = mn;
          best_sum[i][j] = sm;
          split[i][j] = m;
        }
      }
    }
  if (split[0][n - 1] < 0) return false;
  // Collect the triangles (explicit stack, no recursion).
  int stack[kMaxRing][2];
  int top = 0;
  stack[top][0] = 0;
  stack[top][1] = n - 1;
  ++top;
  while (top > 0) {
    --top;
    int i = stack[top][0], j = stack[top][1];
    if (j - i < 2) continue;
    int m = split[i][j];
    t.tris[t.count][0] = i;
    t.tris[t.count][1] = m;
    t.tris[t.count][2] = j;
    ++t.count;
    stack[top][0] = i;
    stack[top][1] = m;
    ++top;
    stack[top][0] = m;
    stack[top][1] = j;
    ++top;
  }
  return true;
}

void VertexRemover::remove(VertexHandle v, const Ring& r, const Triangulation& t) {
  int n = r.n;
  CornerValue values[kMaxRing];
  bool attrs = dm_.has_corner_attributes();
  if (attrs)
    for (int i = 0; i < n; ++i) values[i] = dm_.corner(r.corner[i]);
  // Edges of the triangulation (ring indices), to recognize ears.
  bool joined[kMaxRing][kMaxRing] = {};
  for (int k = 0; k < t.count; ++k)
    for (int s = 0; s < 3; ++s) {
      int a = t.tris[k][s], b = t.tris[k][(s + 1) % 3];
      joined[a][b] = joined[b][a] = true;
    }
  // The current polygon as a doubly linked list (cyclic when interior).
  int nxt[kMaxRing], prv[kMaxRing];
  for (int i = 0; i < n; ++i) {
    nxt[i] = (i + 1) % n;
    prv[i] = (i + n - 1) % n;
  }
  int remaining = n, stop = r.boundary ? 2 : 3;
  int cursor = r.boundary ? 1 : 0;
  while (remaining > stop) {
    // Find an ear (prv, x, nxt) of the triangulation; on a boundary chain, x is not an end.
    int x = cursor, guard = 0;
    while (true) {
      bool end = r.boundary && (x == 0 || x == n - 1);
      if (!end && joined[prv[x]][nxt[x]]) break;
      x = nxt[x];
      CGPIPE_CHECK(++guard <= n);
    }
    HalfedgeHandle h = m_.find_halfedge(v, r.v[x]);
    CGPIPE_CHECK(h.valid() && m_.is_flip_ok(m_.edge(h)));
    m_.flip_edge(m_.edge(h));
    nxt[prv[x]] = nxt[x];
    prv[nxt[x]] = prv[x];
    cursor = nxt[x];
    if (r.boundary && cursor == n - 1) cursor = prv[cursor];
    --remaining;
  }
  HalfedgeHandle h = m_.find_halfedge(v, r.v[r.boundary ? 0 : cursor]);
  CGPIPE_CHECK(h.valid() && m_.is_collapse_ok(h));
  m_.collapse(h);
  glm::dvec3 avg(0.0);
  for (int f = 0; f < r.faces; ++f) avg += r.original[f];
  double len = glm::length(avg);
  glm::vec3 original = len > 0 ? glm::vec3(avg / len) : glm::vec3(0.0f);
  for (int k = 0; k < t.count; ++k) {
    HalfedgeHandle g = m_.find_halfedge(r.v[t.tris[k][0]], r.v[t.tris[k][1]]);
    CGPIPE_CHECK(g.valid() && m_.to_vertex(m_.next(g)) == r.v[t.tris[k][2]]);
    dm_.original_normal[m_.face(g).idx] = original;
    if (!attrs) continue;
    dm_.set_corner(g, values[t.tris[k][1]]);
    dm_.set_corner(m_.next(g), values[t.tris[k][2]]);
    dm_.set_corner(m_.next(m_.next(g)), values[t.tris[k][0]]);
  }
}

void VertexRemover::push(VertexHandle v) {
  uint32_t ver = ++version_[v.idx];
  Ring r;
  double cost;
  glm::dvec3 normal;
  if (gather(v, r) && criterion(v, r, cost, normal)) heap_.push(float(cost), v.idx, ver);
}

SimplifyResult VertexRemover::run(uint32_t target) {
  SimplifyResult result;
  accumulated_.assign(m_.vertices_size(), 0.0);
  version_.assign(m_.vertices_size(), 0);
  heap_.reserve(size_t(m_.vertices_size()) * 4);
  for (VertexHandle v : m_.vertices()) push(v);
  Ring r;
  Triangulation t;
  while (!heap_.empty() && dm_.faces > target) {
    HeapEntry top = heap_.pop();
    VertexHandle v(top.element);
    if (m_.is_deleted(v) || version_[v.idx] != top.version) continue;
    double cost;
    glm::dvec3 normal;
    if (!gather(v, r) || !criterion(v, r, cost, normal)) continue;
    if (cost > opt_.max_error) continue;
    uint32_t removed = r.boundary ? 1u : 2u;
    if (dm_.faces - removed < target) continue;
    if (r.n == 2) {
      HalfedgeHandle h = m_.find_halfedge(v, r.v[0]);
      if (!m_.is_collapse_ok(h)) continue;
    } else {
      if (!triangulate(r, normal, t)) continue;
      if (!r.boundary && r.n == 3) {
        // A tetrahedron-like star: the outer side of the ring triangle must not be a face.
        HalfedgeHandle g = m_.find_halfedge(r.v[1], r.v[0]);
        if (g.valid() && !m_.is_boundary(g) && m_.to_vertex(m_.next(g)) == r.v[2]) continue;
      }
    }
    if (r.n == 2)
      m_.collapse(m_.find_halfedge(v, r.v[0]));
    else
      remove(v, r, t);
    dm_.faces -= removed;
    ++result.steps;
    result.error = std::max(result.error, cost);
    for (int i = 0; i < r.n; ++i) {
      accumulated_[r.v[i].idx] = std::max(accumulated_[r.v[i].idx], cost);
      dm_.classify(r.v[i]);
    }
    for (int i = 0; i < r.n; ++i) push(r.v[i]);
  }
  return result;
}

}  // namespace

SimplifyResult simplify_vertex_removal(DecimationMesh& dm, uint32_t target,
                                       const SimplifyOptions& opt) {
  VertexRemover d(dm, opt);
  return d.run(target);
}

}  // namespace cgpipe::geometry::detail
