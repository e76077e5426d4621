// Sutherland-Hodgman: a pipeline of independent half-plane clippers, one per edge of the
// convex clip ring, followed by an assembly step that turns the ring soup into valid
// polygons.
//
// How:
// - The clip ring is cleaned (repeated and collinear vertices dropped), oriented CCW and
//   checked for convexity. Stage k keeps the closed half-plane left of clip edge k (or,
//   for difference pieces, the closed half-plane right of it).
// - Every point a stage creates, and every subject vertex found exactly on the stage's
//   line, is tagged with the clip line it lies on. Two consecutive tagged points of the same
//   line span an edge lying on that line. A stage crossing such an edge produces the exact
//   intersection of the two clip lines (the clip vertex itself for adjacent edges), always
//   by the same formula, so equal points are equal doubles.
// - Intersection: subject through stages 0..n-1. Difference: piece i = subject ∩
//   outside(i) ∩ inside(0..i-1) (pieces share their inside prefix). Union: the difference
//   pieces plus the clip ring itself.
// - Assembly (the "bridges" of S-H on concave subjects, cut holes, seams between difference
//   pieces): all edges on clip line k are split at every point tagged k and replaced by
//   their net multiplicity along the line (opposite edges cancel); other coincident
//   opposite edges cancel too. The remaining directed edges are traced into loops taking,
//   at every vertex, the first outgoing edge clockwise from the incoming one (the tightest
//   left turn); loops that revisit a vertex are split there. Each loop loses repeated,
//   collinear and spike vertices; loops of zero area go; CCW loops are outer rings, CW
//   loops holes, and each hole goes to the smallest outer ring containing it.
#include "cgpipe/clip/sutherland_hodgman.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "cgpipe/core/error.hpp"

namespace cgpipe::clip {
namespace {

constexpr double kPi = 3.14159265358979323846;

double cross(Vec2d a, Vec2d b) { return a.x * b.y - a.y * b.x; }
double orient(Vec2d a, Vec2d b, Vec2d c) { return cross(b - a, c - a); }

// --- cleaning rings --------------------------------------------------------------------

// Removes repeated points (including a repeated closing point) and, while `removable`
// says so for three consecutive points, the middle one. Linear time (a stack).
template <typename P, typename Same, typename Removable>
void clean_ring(std::vector<P>& r, Same same, Removable removable) {
  std::vector<P> out;
  out.reserve(r.size());
  for (const P& p : r) {
    if (!out.empty() && same(out.back(), p)) continue;
    out.push_back(p);
    while (out.size() >= 3 && removable(out[out.size() - 3], out[out.size() - 2], out.back())) {
      out[out.size() - 2] = out.back();
      out.pop_back();
      if (out.size() >= 2 && same(out[out.size() - 2], out.back())) out.pop_back();
    }
  }
  size_t b = 0;  // first live element
  for (bool changed = true; changed && out.size() - b >= 2;) {
    changed = false;
    size_t m = out.size() - b;
    if (same(out.back(), out[b])) {
      out.pop_back();
      changed = true;
    } else if (m >= 3 && removable(out[out.size() - 2], out.back(), out[b])) {
      out.pop_back();
      changed = true;
    } else if (m >= 3 && removable(out.back(), out[b], out[b + 1])) {
      ++b;
      changed = true;
    }
  }
  r.assign(out.begin() + long(b), out.end());
}

bool same_point(Vec2d a, Vec2d b) { return a.x == b.x && a.y == b.y; }

// --- the clip polygon -------------------------------------------------------------------

struct ClipLines {
  std::vector<Vec2d> c;  // CCW, strictly convex
  size_t n = 0;
  double scale = 0;  // largest absolute coordinate of the clip and the subject
  // |orient| at most this is "on line k": within a few ulps of the largest coordinate.
  double on_line_tol(size_t k) const {
    return 64 * std::numeric_limits<double>::epsilon() * scale * glm::length(dir(k));
  }
  Vec2d dir(size_t k) const { return c[(k + 1) % n] - c[k]; }
  // cross(dir_k, p - c_k): > 0 left of (inside) edge k.
  double orient(size_t k, Vec2d p) const { return cross(dir(k), p - c[k]); }
  // The intersection of clip lines a and b, the same doubles whichever way it is asked.
  Vec2d corner(size_t a, size_t b) const {
    if (b == (a + 1) % n) return c[b];
    if (a == (b + 1) % n) return c[a];
    if (a > b) std::swap(a, b);
    Vec2d da = dir(a), db = dir(b);
    double t = cross(c[b] - c[a], db) / cross(da, db);
    return c[a] + t * da;
  }
};

ClipLines make_clip_lines(const Ring& ring) {
  for (Vec2d p : ring)
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      fail("the clip polygon has a non-finite coordinate");
  ClipLines L;
  L.c = ring;
  // Collinear to within rounding (relative 1e-12) counts as collinear: a clip ring with
  // collinear vertices given in decimal coordinates stays convex.
  clean_ring(L.c, same_point, [](Vec2d a, Vec2d b, Vec2d c) {
    return std::abs(orient(a, b, c)) <= 1e-12 * glm::length(b - a) * glm::length(c - b);
  });
  L.n = L.c.size();
  if (L.n < 3 || signed_area(L.c) == 0)
    fail("the clip polygon has zero area (sutherland-hodgman needs a convex clip polygon)");
  if (signed_area(L.c) < 0) std::reverse(L.c.begin(), L.c.end());
  double turning = 0;
  for (size_t i = 0; i < L.n; ++i) {
    Vec2d d0 = L.dir(i), d1 = L.dir((i + 1) % L.n);
    double cr = cross(d0, d1);
    if (cr < 0)
      fail("the clip polygon is not convex (reflex vertex at [{}, {}]); sutherland-hodgman "
           "needs a convex clip polygon, weiler-atherton takes any",
           L.c[(i + 1) % L.n].x, L.c[(i + 1) % L.n].y);
    turning += std::atan2(cr, d0.x * d1.x + d0.y * d1.y);
  }
  if (turning > 3 * kPi)
    fail("the clip polygon is not convex (it winds {} times); sutherland-hodgman needs a "
         "convex clip polygon",
         std::lround(turning / (2 * kPi)));
  return L;
}

// --- the half-plane stage ---------------------------------------------------------------

struct TPoint {
  Vec2d p;
  int32_t tag[2] = {-1, -1};  // clip lines this point lies on
};
using TRing = std::vector<TPoint>;

void add_tag(TPoint& q, int32_t k) {
  if (q.tag[0] == k || q.tag[1] == k) return;
  if (q.tag[0] < 0) q.tag[0] = k;
  else if (q.tag[1] < 0) q.tag[1] = k;
  // A third line through one point cannot occur inside a strictly convex clip polygon.
}

int32_t common_tag(const TPoint& a, const TPoint& b, int32_t except) {
  for (int32_t t : a.tag)
    if (t >= 0 && t != except && (b.tag[0] == t || b.tag[1] == t)) return t;
  return -1;
}

// One Sutherland-Hodgman clipper: keeps the closed half-plane left of clip edge k (right
// of it when `outside`). `side` is scratch space.
void clip_stage(const TRing& in, const ClipLines& L, size_t k, bool outside, TRing& out,
                std::vector<double>& side) {
  out.clear();
  size_t n = in.size();
  if (n == 0) return;
  side.resize(n);
  // A vertex within rounding of the line is on it (and then tagged): otherwise a vertex
  // given on a clip edge in decimal would leave a sliver beside its own crossing.
  const double tol = L.on_line_tol(k);
  for (size_t i = 0; i < n; ++i) {
    side[i] = L.orient(k, in[i].p);
    if (std::abs(side[i]) <= tol) side[i] = 0;
  }
  const int32_t kk = int32_t(k);
  auto sgn = [&](size_t i) {
    double o = outside ? -side[i] : side[i];
    return o > 0 ? 1 : o < 0 ? -1 : 0;
  };
  auto crossing = [&](size_t i, size_t j) {
    TPoint x;
    int32_t m = common_tag(in[i], in[j], kk);
    if (m >= 0) {
      x.p = L.corner(size_t(m), k);
      x.tag[0] = m;
      x.tag[1] = kk;
      return x;
    }
    // Canonical order so the same edge gives the same point in either direction.
    if (in[j].p.x < in[i].p.x || (in[j].p.x == in[i].p.x && in[j].p.y < in[i].p.y))
      std::swap(i, j);
    double t = side[i] / (side[i] - side[j]);
    x.p = in[i].p + t * (in[j].p - in[i].p);
    x.tag[0] = kk;
    return x;
  };
  for (size_t j = 0, i = n - 1; j < n; i = j++) {
    int si = sgn(i), sj = sgn(j);
    if (sj >= 0) {
      if (si < 0 && sj > 0) out.push_back(crossing(i, j));
      out.push_back(in[j]);
      if (sj == 0) add_tag(out.back(), kk);
    } else if (si > 0) {
      out.push_back(crossing(i, j));
    }
  }
}

// --- assembly into valid polygons -------------------------------------------------------

struct Assembler {
  const ClipLines& L;
  explicit Assembler(const ClipLines& lines) : L(lines) {}

  struct Vertex {
    Vec2d p;
    int32_t tag[4] = {-1, -1, -1, -1};
  };
  std::vector<Vertex> verts;
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  std::unordered_map<uint64_t, std::vector<uint32_t>> index;  // hash of a point -> ids

  static uint64_t hash(Vec2d p) {
    uint64_t a, b;
    double x = p.x + 0.0, y = p.y + 0.0;  // -0 == +0
    std::memcpy(&a, &x, 8);
    std::memcpy(&b, &y, 8);
    return a * 0x9E3779B97F4A7C15ull ^ (b + 0x7F4A7C159E3779B9ull + (a << 6) + (a >> 2));
  }
  static void merge_tag(int32_t* tags, int32_t t) {
    if (t < 0) return;
    for (int i = 0; i < 4; ++i) {
      if (tags[i] == t) return;
      if (tags[i] < 0) {
        tags[i] = t;
        return;
      }
    }
  }
  uint32_t vertex(const TPoint& q) {
    auto& ids = index[hash(q.p)];
    for (uint32_t id : ids)
      if (same_point(verts[id].p, q.p)) {
        merge_tag(verts[id].tag, q.tag[0]);
        merge_tag(verts[id].tag, q.tag[1]);
        return id;
      }
    Vertex v;
    v.p = q.p + Vec2d(0.0);
    merge_tag(v.tag, q.tag[0]);
    merge_tag(v.tag, q.tag[1]);
    verts.push_back(v);
    ids.push_back(uint32_t(verts.size() - 1));
    return ids.back();
  }
  void add_ring(const TRing& r) {
    if (r.size() < 2) return;
    uint32_t first = vertex(r[0]), prev = first;
    for (size_t i = 1; i <= r.size(); ++i) {
      uint32_t cur = i == r.size() ? first : vertex(r[i]);
      if (cur != prev) edges.emplace_back(prev, cur);
      prev = cur;
    }
  }

  // union-find over vertices merged along clip lines
  std::vector<uint32_t> parent;
  uint32_t find(uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return;
    // The root keeps its position: prefer the point on more clip lines (an exact corner).
    auto tags = [&](uint32_t v) { return std::count_if(verts[v].tag, verts[v].tag + 4, [](int32_t t) { return t >= 0; }); };
    if (tags(b) > tags(a) || (tags(b) == tags(a) && b < a)) std::swap(a, b);
    parent[b] = a;
    for (int32_t t : verts[b].tag) merge_tag(verts[a].tag, t);
  }

  int32_t edge_line(uint32_t a, uint32_t b) const {
    for (int32_t t : verts[a].tag)
      if (t >= 0)
        for (int32_t u : verts[b].tag)
          if (u == t) return t;
    return -1;
  }
  // Position along clip line k: its dominant coordinate (exact, monotone on the line).
  double along(size_t k, uint32_t v) const {
    Vec2d d = L.dir(k);
    return std::abs(d.x) >= std::abs(d.y) ? verts[v].p.x : verts[v].p.y;
  }

  MultiPolygon build();
  void resolve_lines(std::vector<std::pair<uint32_t, uint32_t>>& out);
  void trace(const std::vector<std::pair<uint32_t, uint32_t>>& es,
             std::vector<std::vector<uint32_t>>& loops);
};

void Assembler::resolve_lines(std::vector<std::pair<uint32_t, uint32_t>>& out) {
  parent.resize(verts.size());
  std::iota(parent.begin(), parent.end(), 0u);
  // Points tagged with each line, and the edges lying on each line.
  std::vector<std::pair<int32_t, uint32_t>> on_line;  // (line, vertex)
  for (uint32_t v = 0; v < verts.size(); ++v)
    for (int32_t t : verts[v].tag)
      if (t >= 0) on_line.emplace_back(t, v);
  std::vector<std::pair<int32_t, size_t>> line_edges;  // (line, edge index)
  std::vector<std::pair<uint32_t, uint32_t>> other;
  for (size_t e = 0; e < edges.size(); ++e) {
    int32_t k = edge_line(edges[e].first, edges[e].second);
    if (k >= 0) line_edges.emplace_back(k, e);
    else other.push_back(edges[e]);
  }
  std::sort(on_line.begin(), on_line.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return along(size_t(a.first), a.second) < along(size_t(a.first), b.second);
  });
  std::sort(line_edges.begin(), line_edges.end());

  // Per line: positions along it; points closer than the rounding of a crossing (a few
  // ulps of the largest coordinate) are one point, merged.
  double scale = 0;
  for (const Vertex& v : verts) scale = std::max({scale, std::abs(v.p.x), std::abs(v.p.y)});
  const double tol = 64 * std::numeric_limits<double>::epsilon() * scale;
  std::vector<double> s;
  std::vector<uint32_t> rep;
  std::unordered_map<uint32_t, uint32_t> index_of;
  std::vector<long> diff;
  size_t le = 0;
  for (size_t i = 0; i < on_line.size();) {
    const int32_t k = on_line[i].first;
    s.clear();
    rep.clear();
    index_of.clear();
    for (; i < on_line.size() && on_line[i].first == k; ++i) {
      uint32_t v = on_line[i].second;
      double sv = along(size_t(k), v);
      if (!s.empty() && sv - s.back() <= tol) {
        unite(rep.back(), v);
      } else {
        s.push_back(sv);
        rep.push_back(v);
      }
      index_of[v] = uint32_t(s.size() - 1);
    }
    // Net multiplicity of each elementary interval, by a difference array.
    diff.assign(s.size() + 1, 0);
    for (; le < line_edges.size() && line_edges[le].first < k; ++le) {
    }
    bool any = false;
    for (; le < line_edges.size() && line_edges[le].first == k; ++le) {
      auto [a, b] = edges[line_edges[le].second];
      size_t ia = index_of.at(a), ib = index_of.at(b);
      if (ia == ib) continue;
      long w = ia < ib ? 1 : -1;
      diff[std::min(ia, ib)] += w;
      diff[std::max(ia, ib)] -= w;
      any = true;
    }
    if (!any) continue;
    long net = 0;
    for (size_t j = 0; j + 1 < s.size(); ++j) {
      net += diff[j];
      for (long c = 0; c < std::labs(net); ++c)
        out.emplace_back(net > 0 ? rep[j] : rep[j + 1], net > 0 ? rep[j + 1] : rep[j]);
    }
  }
  for (auto& e : other) out.push_back(e);
  for (auto& e : out) e = {find(e.first), find(e.second)};
  // Coincident opposite edges cancel (shared subject edges, merged vertices).
  std::vector<std::pair<uint32_t, uint32_t>> es;
  es.reserve(out.size());
  for (auto& e : out)
    if (e.first != e.second) es.push_back(e);
  std::vector<std::pair<std::pair<uint32_t, uint32_t>, int>> keyed;
  keyed.reserve(es.size());
  for (auto& e : es)
    keyed.push_back(e.first < e.second ? std::make_pair(e, 1)
                                       : std::make_pair(std::make_pair(e.second, e.first), -1));
  std::sort(keyed.begin(), keyed.end());
  out.clear();
  for (size_t i = 0; i < keyed.size();) {
    size_t j = i;
    int net = 0;
    for (; j < keyed.size() && keyed[j].first == keyed[i].first; ++j) net += keyed[j].second;
    auto [a, b] = keyed[i].first;
    for (int c = 0; c < std::abs(net); ++c) out.emplace_back(net > 0 ? a : b, net > 0 ? b : a);
    i = j;
  }
}

void Assembler::trace(const std::vector<std::pair<uint32_t, uint32_t>>& es,
                      std::vector<std::vector<uint32_t>>& loops) {
  // Outgoing edges per vertex (CSR).
  std::vector<uint32_t> start(verts.size() + 1, 0);
  for (auto& e : es) ++start[e.first + 1];
  for (size_t v = 0; v < verts.size(); ++v) start[v + 1] += start[v];
  std::vector<uint32_t> target(es.size()), fill(start.begin(), start.end() - 1);
  for (auto& e : es) target[fill[e.first]++] = e.second;
  std::vector<char> used(es.size(), 0);
  std::vector<double> angle(es.size());
  for (uint32_t v = 0; v < verts.size(); ++v)
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
      Vec2d d = verts[target[i]].p - verts[v].p;
      angle[i] = std::atan2(d.y, d.x);
    }
  std::vector<uint32_t> walk;
  std::vector<int64_t> pos(verts.size(), -1);
  for (uint32_t s = 0; s < verts.size(); ++s) {
    for (uint32_t first = start[s]; first < start[s + 1]; ++first) {
      if (used[first]) continue;
      walk.assign(1, s);
      used[first] = 1;
      uint32_t prev = s, cur = target[first];
      while (cur != s) {
        walk.push_back(cur);
        Vec2d back = verts[prev].p - verts[cur].p;
        double a_back = std::atan2(back.y, back.x);
        uint32_t best = UINT32_MAX;
        double best_cw = 0;
        for (uint32_t i = start[cur]; i < start[cur + 1]; ++i) {
          if (used[i]) continue;
          double cw = a_back - angle[i];
          while (cw <= 0) cw += 2 * kPi;
          while (cw > 2 * kPi) cw -= 2 * kPi;
          if (best == UINT32_MAX || cw < best_cw) best = i, best_cw = cw;
        }
        // Every vertex is balanced (in = out), so an unused outgoing edge exists.
        if (best == UINT32_MAX) break;
        used[best] = 1;
        prev = cur;
        cur = target[best];
      }
      // Split the closed walk where it revisits a vertex.
      std::vector<uint32_t> stack;
      for (uint32_t v : walk) {
        if (pos[v] >= 0) {
          size_t from = size_t(pos[v]);
          std::vector<uint32_t> loop(stack.begin() + long(from), stack.end());
          for (size_t i = from + 1; i < stack.size(); ++i) pos[stack[i]] = -1;
          stack.resize(from + 1);
          loops.push_back(std::move(loop));
        } else {
          pos[v] = int64_t(stack.size());
          stack.push_back(v);
        }
      }
      for (uint32_t v : stack) pos[v] = -1;
      loops.push_back(std::move(stack));
    }
  }
}

// Crossing-number point in ring: 1 inside, 0 outside, -1 on the boundary.
int point_in_ring(Vec2d p, const Ring& r) {
  bool in = false;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    Vec2d a = r[j], b = r[i];
    double o = orient(a, b, p);
    if (o == 0 && std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) &&
        std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y))
      return -1;
    if ((a.y > p.y) != (b.y > p.y)) {
      // p is left of the upward edge (or right of the downward one): the ray crosses it.
      bool left = b.y > a.y ? o > 0 : o < 0;
      if (left) in = !in;
    }
  }
  return in ? 1 : 0;
}

MultiPolygon Assembler::build() {
  std::vector<std::pair<uint32_t, uint32_t>> es;
  resolve_lines(es);
  std::vector<std::vector<uint32_t>> loops;
  trace(es, loops);

  struct Out {
    Ring ring;
    double area;
    Vec2d lo, hi;
  };
  std::vector<Out> outers, holes;
  // Vertices on several loops are touch points; a touch point stays a vertex of every loop
  // through it, even where collinear (dropping it would leave the other loop's vertex a
  // rounding error off this loop's edge).
  std::vector<uint32_t> uses(verts.size(), 0);
  for (const auto& loop : loops)
    for (uint32_t v : loop) ++uses[v];
  for (auto& loop : loops) {
    clean_ring(
        loop, [](uint32_t a, uint32_t b) { return a == b; },
        [&](uint32_t a, uint32_t b, uint32_t c) {
          if (uses[b] > 1) return false;
          if (orient(verts[a].p, verts[b].p, verts[c].p) == 0) return true;
          for (int32_t t : verts[b].tag)
            if (t >= 0 && edge_line(a, b) == t && edge_line(b, c) == t) return true;
          return false;
        });
    if (loop.size() < 3) continue;
    Out o;
    o.ring.reserve(loop.size());
    // Start at the lowest (then leftmost) vertex, for a deterministic output.
    size_t s0 = 0;
    for (size_t i = 1; i < loop.size(); ++i) {
      Vec2d p = verts[loop[i]].p, q = verts[loop[s0]].p;
      if (p.y < q.y || (p.y == q.y && p.x < q.x)) s0 = i;
    }
    for (size_t i = 0; i < loop.size(); ++i) o.ring.push_back(verts[loop[(s0 + i) % loop.size()]].p);
    // Shoelace about the first vertex (less cancellation than about the origin). A loop
    // narrower than the rounding of its coordinates is a sliver: dropped.
    double a2 = 0, perimeter = 0;
    for (size_t i = 0, j = o.ring.size() - 1; i < o.ring.size(); j = i++) {
      a2 += cross(o.ring[j] - o.ring[0], o.ring[i] - o.ring[0]);
      perimeter += glm::length(o.ring[i] - o.ring[j]);
    }
    o.area = 0.5 * a2;
    if (std::abs(o.area) <= 64 * std::numeric_limits<double>::epsilon() * L.scale * perimeter)
      continue;
    o.lo = o.hi = o.ring[0];
    for (Vec2d p : o.ring) o.lo = glm::min(o.lo, p), o.hi = glm::max(o.hi, p);
    (o.area > 0 ? outers : holes).push_back(std::move(o));
  }
  MultiPolygon result(outers.size());
  for (size_t i = 0; i < outers.size(); ++i) result[i].rings.push_back(outers[i].ring);
  for (Out& h : holes) {
    size_t best = SIZE_MAX;
    for (size_t i = 0; i < outers.size(); ++i) {
      const Out& o = outers[i];
      if (h.lo.x < o.lo.x || h.lo.y < o.lo.y || h.hi.x > o.hi.x || h.hi.y > o.hi.y) continue;
      if (best != SIZE_MAX && o.area >= outers[best].area) continue;
      int in = -1;
      for (size_t v = 0; v < h.ring.size() && in < 0; ++v) in = point_in_ring(h.ring[v], o.ring);
      for (size_t v = 0; v < h.ring.size() && in < 0; ++v)
        in = point_in_ring(0.5 * (h.ring[v] + h.ring[(v + 1) % h.ring.size()]), o.ring);
      if (in == 1) best = i;
    }
    // A hole outside every outer ring only arises from an invalid subject; it is dropped.
    if (best != SIZE_MAX) result[best].rings.push_back(std::move(h.ring));
  }
  return result;
}

// Splits every ring edge at the subject vertices lying exactly inside it (a hole touching
// its outer ring at a vertex of the hole, polygons touching), so that such touches become
// shared vertices the assembly can see. Candidates come from a sort by x.
void split_at_touching_vertices(std::vector<Ring>& rings) {
  std::vector<Vec2d> pts;
  for (const Ring& r : rings) pts.insert(pts.end(), r.begin(), r.end());
  std::sort(pts.begin(), pts.end(),
            [](Vec2d a, Vec2d b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  pts.erase(std::unique(pts.begin(), pts.end(), same_point), pts.end());
  std::vector<std::pair<double, Vec2d>> on;
  for (Ring& r : rings) {
    Ring out;
    out.reserve(r.size());
    for (size_t i = 0; i < r.size(); ++i) {
      Vec2d a = r[i], b = r[(i + 1) % r.size()];
      out.push_back(a);
      double x0 = std::min(a.x, b.x), x1 = std::max(a.x, b.x);
      double y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y);
      auto it = std::lower_bound(pts.begin(), pts.end(), x0,
                                 [](Vec2d p, double x) { return p.x < x; });
      on.clear();
      for (; it != pts.end() && it->x <= x1; ++it) {
        Vec2d p = *it;
        if (p.y < y0 || p.y > y1 || same_point(p, a) || same_point(p, b)) continue;
        if (orient(a, b, p) == 0) on.emplace_back(glm::dot(p - a, b - a), p);
      }
      std::sort(on.begin(), on.end(), [](const auto& u, const auto& v) { return u.first < v.first; });
      for (const auto& q : on) out.push_back(q.second);
    }
    r.swap(out);
  }
}

// Subject rings as the pipeline takes them: cleaned of repeated points, outer rings CCW,
// holes CW, rings of fewer than three points dropped, edges split at touching vertices.
std::vector<TRing> subject_rings(const MultiPolygon& subject) {
  std::vector<Ring> rings;
  for (const Polygon& poly : subject)
    for (size_t i = 0; i < poly.rings.size(); ++i) {
      Ring r = poly.rings[i];
      for (Vec2d p : r)
        if (!std::isfinite(p.x) || !std::isfinite(p.y))
          fail("the subject polygon has a non-finite coordinate");
      clean_ring(r, same_point, [](Vec2d, Vec2d, Vec2d) { return false; });
      if (r.size() < 3) continue;
      double a = signed_area(r);
      if ((i == 0 && a < 0) || (i > 0 && a > 0)) std::reverse(r.begin(), r.end());
      rings.push_back(std::move(r));
    }
  split_at_touching_vertices(rings);
  std::vector<TRing> out;
  out.reserve(rings.size());
  for (const Ring& r : rings) {
    TRing t;
    t.reserve(r.size());
    for (Vec2d p : r) t.push_back(TPoint{p});
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace

bool is_convex(const Ring& r) {
  try {
    make_clip_lines(r);
    return true;
  } catch (const Error&) {
    return false;
  }
}

MultiPolygon sutherland_hodgman(const MultiPolygon& subject, const Ring& convex_clip, BoolOp op) {
  ClipLines L = make_clip_lines(convex_clip);
  std::vector<TRing> rings = subject_rings(subject);
  for (Vec2d p : L.c) L.scale = std::max({L.scale, std::abs(p.x), std::abs(p.y)});
  for (const TRing& r : rings)
    for (const TPoint& q : r) L.scale = std::max({L.scale, std::abs(q.p.x), std::abs(q.p.y)});
  Assembler asm_(L);
  TRing tmp;
  std::vector<double> side;
  if (op == BoolOp::Intersection) {
    for (size_t k = 0; k < L.n; ++k)
      for (TRing& r : rings) {
        clip_stage(r, L, k, false, tmp, side);
        r.swap(tmp);
      }
    for (const TRing& r : rings) asm_.add_ring(r);
  } else {
    // subject \ C = ∪_i subject ∩ outside(i) ∩ inside(0..i-1).
    for (size_t k = 0; k < L.n; ++k) {
      bool any = false;
      for (TRing& r : rings) {
        clip_stage(r, L, k, true, tmp, side);
        asm_.add_ring(tmp);
        clip_stage(r, L, k, false, tmp, side);
        r.swap(tmp);
        any = any || !r.empty();
      }
      if (!any) break;
    }
    if (op == BoolOp::Union) {
      // subject ∪ C = (subject \ C) ∪ C: the clip ring joins, its corners tagged.
      TRing c(L.n);
      for (size_t k = 0; k < L.n; ++k) {
        c[k].p = L.c[k];
        c[k].tag[0] = int32_t((k + L.n - 1) % L.n);
        c[k].tag[1] = int32_t(k);
      }
      asm_.add_ring(c);
    }
  }
  return asm_.build();
}

}  // namespace cgpipe::clip
