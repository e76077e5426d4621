// Schroeder-Zarge-Lorensen vertex removal. The criterion of a vertex is its distance to the
// average plane of its star (area-weighted normal through the area-weighted centroid), or for
// a boundary vertex its distance to the line through its two boundary neighbours, plus the
// error its neighbourhood has already accumulated. The hole is re-triangulated by dynamic
// programming over the ring polygon (Klincsek's minimum-weight scheme) maximizing the smallest
// triangle quality 4√3·area / Σ edge² (then their sum), among triangulations whose triangles
// keep a normal within max_normal_change_deg of the average plane, face the same side as the
// input they stand for (region_ok against the corners' region normals and against the star
// faces whose ring edges they keep) and use no diagonal that is already an edge of the mesh. The chosen triangulation is realized with Euler operators: one
// edge flip per ear of the triangulation (cutting that ear off the vertex's star), then a
// final collapse of the vertex into a ring vertex.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cgpipe/geometry/aabb_tree.hpp"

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
  glm::dvec3 region[kMaxRing];       // region normals of the ring vertices
  glm::dvec3 center_region{0.0};     // the removed vertex's region normal
  glm::dvec3 face_ref[kMaxRing];     // reference of star face i = (v, ring i, ring i + 1)
  glm::dvec3 total_ref{0.0};         // their sum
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
  // Per face: the area-weighted normal of the input it replaces (the input face's own area
  // vector; a re-triangulated face takes those of the star faces whose ring edge it keeps).
  std::vector<glm::vec3> face_ref_;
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
  r.total_ref = glm::dvec3(0.0);
  HalfedgeHandle first = h;
  do {
    if (r.n == kMaxRing) return false;
    if (!m_.is_boundary(h) && m_.next(m_.next(m_.next(h))) != h) return false;
    if (!m_.is_boundary(h)) {
      r.face_ref[r.n] = glm::dvec3(face_ref_[m_.face(h).idx]);
      r.total_ref += r.face_ref[r.n];
    }
    r.v[r.n] = m_.to_vertex(h);
    r.region[r.n] = glm::dvec3(dm_.region_normal[r.v[r.n].idx]);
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
  r.center_region = glm::dvec3(dm_.region_normal[v.idx]);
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

// The star faces a new triangle (i, m, j) of the ring polygon stands for: those of the ring
// edges it keeps ((i, m) when m = i + 1, (m, j) when j = m + 1, the closing edge (n - 1, 0) of an
// interior ring), all of them when it keeps none.
glm::dvec3 inherited_ref(const Ring& r, int i, int m, int j) {
  glm::dvec3 ref(0.0);
  bool any = false;
  if (m == i + 1) ref += r.face_ref[i], any = true;
  if (j == m + 1) ref += r.face_ref[m], any = true;
  if (!r.boundary && i == 0 && j == r.n - 1) ref += r.face_ref[r.n - 1], any = true;
  return any ? ref : r.total_ref;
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
        // The triangle stands for the input under its corners and the removed vertex, and
        // for the star faces whose ring edges it keeps (all of them when it keeps none).
        glm::dvec3 an = area_vector(a, b, c);
        if (!region_ok(an, r.center_region + r.region[i] + r.region[m] + r.region[j])) continue;
        glm::dvec3 ref = inherited_ref(r, i, m, j);
        if (!region_ok(an, ref)) continue;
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
  for (int k = 0; k < t.count; ++k) {
    HalfedgeHandle g = m_.find_halfedge(r.v[t.tris[k][0]], r.v[t.tris[k][1]]);
    CGPIPE_CHECK(g.valid() && m_.to_vertex(m_.next(g)) == r.v[t.tris[k][2]]);
    face_ref_[m_.face(g).idx] = glm::vec3(inherited_ref(r, t.tris[k][0], t.tris[k][1], t.tris[k][2]));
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
  face_ref_.assign(m_.faces_size(), glm::vec3(0.0f));
  for (FaceHandle f : m_.faces()) face_ref_[f.idx] = glm::vec3(0.5 * dm_.face_area_vector(f));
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
    // The removed vertex's share of the input goes to the corners of the new triangle nearest
    // to it, by the barycentric weights of its closest point there (a boundary vertex of one
    // face: to both neighbours).
    float share[kMaxRing] = {};
    if (r.n == 2) {
      share[0] = share[1] = 0.5f;
    } else {
      glm::dvec3 x = pos(v);
      double best = std::numeric_limits<double>::infinity();
      for (int k = 0; k < t.count; ++k) {
        const glm::dvec3 &a = r.p[t.tris[k][0]], &b = r.p[t.tris[k][1]], &c = r.p[t.tris[k][2]];
        glm::dvec3 q = closest_point_on_triangle(x, a, b, c);
        double d2 = glm::dot(q - x, q - x);
        if (!(d2 < best)) continue;
        best = d2;
        glm::dvec3 n = area_vector(a, b, c);
        double n2 = glm::dot(n, n);
        double wa = glm::dot(area_vector(q, b, c), n) / n2, wb = glm::dot(area_vector(a, q, c), n) / n2;
        for (int i = 0; i < r.n; ++i) share[i] = 0;
        share[t.tris[k][0]] = float(std::clamp(wa, 0.0, 1.0));
        share[t.tris[k][1]] = float(std::clamp(wb, 0.0, 1.0));
        share[t.tris[k][2]] = float(std::clamp(1 - wa - wb, 0.0, 1.0));
      }
    }
    if (r.n == 2)
      m_.collapse(m_.find_halfedge(v, r.v[0]));
    else
      remove(v, r, t);
    dm_.faces -= removed;
    ++result.steps;
    result.error = std::max(result.error, cost);
    glm::vec3 center = glm::vec3(r.center_region);
    for (int i = 0; i < r.n; ++i) {
      dm_.region_normal[r.v[i].idx] += share[i] * center;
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
