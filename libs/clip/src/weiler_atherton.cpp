// Weiler-Atherton polygon clipping in its graph form (Weiler, "Polygon comparison using a
// graph representation", SIGGRAPH 1980), built to be exact on degenerate input.
//
// 1. Snap (Grid): both inputs go onto one fixed-point grid, spacing a power of two at
//    most 2^-35 of the larger bounding-box side (weiler_atherton_exact.hpp). Outer rings
//    are oriented CCW and holes CW, so each directed edge separates winding w on its left
//    from w - 1 on its right, separately for subject (A) and clip (B).
// 2. Intersect (snap_round): a uniform grid (weiler_atherton_sweep.cpp) finds every pair of
//    edges that cross, touch or overlap; both boundaries are split at those points, with
//    crossing points rounded to the grid. Rounding can move a fragment onto or across a
//    neighbour, so the changed fragments are checked again until nothing meets except at
//    shared endpoints. Coinciding fragments (shared or collinear overlapping edges) merge
//    into one that carries both winding steps; fragments whose steps cancel disappear.
// 3. Label (Arrangement + assign_windings): the fragments form a planar graph; half-edges
//    are sorted by exact angle around each vertex and its faces traced. Each face gets
//    its winding numbers (wA, wB) by walking across edges from the unbounded face of its
//    connected component; a component nested in another one starts from the face found
//    by shooting a ray down from its lowest vertex. This labels every fragment on both
//    sides as inside/outside A and B, which decides all degenerate cases (shared same or
//    opposite direction, vertex on edge, touching point) without special rules.
// 4. Walk (trace_rings): the result boundary is the set of fragments whose two sides
//    differ in "inside A op B", directed with the result on the left. Rings are traced by
//    walking those fragments, switching between subject and clip boundaries at the
//    intersection vertices - the Weiler-Atherton walk - taking at each vertex the first
//    result edge clockwise from the way we came, which keeps one face per ring. A walk
//    that visits a vertex twice is cut there into simple rings (pinches become separate
//    polygons, or an outer ring and a hole); CCW rings are outer rings, CW rings holes,
//    and a hole not touching its outer ring finds it by a ray shot down from it.
#include "cgpipe/clip/weiler_atherton.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "weiler_atherton_exact.hpp"
#include "weiler_atherton_sweep.hpp"

namespace cgpipe::clip {

namespace {

using namespace wa;

// ---------------------------------------------------------------------------------------
// 1. The snapping grid.

class Grid {
 public:
  Grid(const MultiPolygon& s, const MultiPolygon& c) {
    double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;
    for (const MultiPolygon* m : {&s, &c})
      for (const Polygon& p : *m)
        for (const Ring& r : p.rings)
          for (const Vec2d& v : r) {
            if (!std::isfinite(v.x) || !std::isfinite(v.y))
              fail("weiler-atherton: non-finite coordinate in input polygon");
            xmin = std::min(xmin, v.x), xmax = std::max(xmax, v.x);
            ymin = std::min(ymin, v.y), ymax = std::max(ymax, v.y);
          }
    if (!(xmin <= xmax)) return;  // no points at all
    // Half the larger side (halves first: the full side may overflow a double).
    double half = std::max(xmax * 0.5 - xmin * 0.5, ymax * 0.5 - ymin * 0.5);
    if (half > 0) {
      int k;
      std::frexp(half, &k);  // side <= 2^(k+1): the grid spacing is 2^(k+1-kGridBits)
      exp_ = k + 1 - kGridBits;
    }
    cx_ = xmin * 0.5 + xmax * 0.5;
    cy_ = ymin * 0.5 + ymax * 0.5;
    double ux = std::round(std::ldexp(cx_, -exp_)), uy = std::round(std::ldexp(cy_, -exp_));
    if (std::fabs(ux) < 0x1p52 && std::fabs(uy) < 0x1p52) {
      // Centre on a grid point so that grid points map back to doubles exactly.
      exact_ = true;
      ox_ = int64_t(ux), oy_ = int64_t(uy);
      cx_ = std::ldexp(ux, exp_), cy_ = std::ldexp(uy, exp_);
    }
  }

  IPoint snap(Vec2d v) const {
    return {std::llround(std::ldexp(v.x - cx_, -exp_)), std::llround(std::ldexp(v.y - cy_, -exp_))};
  }
  Vec2d unsnap(IPoint p) const {
    if (exact_) return {std::ldexp(double(p.x + ox_), exp_), std::ldexp(double(p.y + oy_), exp_)};
    return {cx_ + std::ldexp(double(p.x), exp_), cy_ + std::ldexp(double(p.y), exp_)};
  }

 private:
  int exp_ = 0;
  double cx_ = 0, cy_ = 0;
  int64_t ox_ = 0, oy_ = 0;
  bool exact_ = false;
};

// A boundary fragment a -> b with the winding steps (left minus right) it carries for
// the subject and the clip.
struct Edge {
  IPoint a, b;
  int32_t wa = 0, wb = 0;
};

Int128 twice_area(const std::vector<IPoint>& r) {
  Int128 s = 0;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
    s += Int128(r[j].x) * r[i].y - Int128(r[i].x) * r[j].y;
  return s;
}

// Appends the edges of one operand, oriented so that outer rings are CCW and holes CW.
void add_operand(const MultiPolygon& m, bool is_clip, const Grid& grid, std::vector<Edge>& out) {
  std::vector<IPoint> r;
  for (const Polygon& poly : m) {
    for (size_t k = 0; k < poly.rings.size(); ++k) {
      r.clear();
      for (const Vec2d& v : poly.rings[k]) {
        IPoint p = grid.snap(v);
        if (r.empty() || !(r.back() == p)) r.push_back(p);
      }
      while (r.size() > 1 && r.back() == r.front()) r.pop_back();
      if (r.size() < 3) continue;
      Int128 a2 = twice_area(r);
      if ((k == 0 && a2 < 0) || (k > 0 && a2 > 0)) std::reverse(r.begin(), r.end());
      for (size_t i = 0; i < r.size(); ++i) {
        Edge e{r[i], r[(i + 1) % r.size()]};
        (is_clip ? e.wb : e.wa) = 1;
        out.push_back(e);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// 2. Snap rounding: split all edges at their meeting points until fragments meet only at
// shared endpoints; merge coinciding fragments.

bool edge_less(const Edge& p, const Edge& q) {
  if (!(p.a == q.a)) return yx_less(p.a, q.a);
  if (!(p.b == q.b)) return yx_less(p.b, q.b);
  return false;
}

// Orients every fragment lowest endpoint first.
void orient_fragments(std::vector<Edge>& edges) {
  for (Edge& e : edges)
    if (yx_less(e.b, e.a)) std::swap(e.a, e.b), e.wa = -e.wa, e.wb = -e.wb;
}

// Merges coinciding fragments (adding their winding steps, or-ing their dirty flags)
// and drops fragments that carry no winding step. Fragments must be oriented.
void merge_fragments(std::vector<Edge>& edges, std::vector<uint8_t>& dirty) {
  std::vector<uint32_t> idx(edges.size());
  std::iota(idx.begin(), idx.end(), 0u);
  std::sort(idx.begin(), idx.end(), [&](uint32_t p, uint32_t q) {
    if (edge_less(edges[p], edges[q])) return true;
    if (edge_less(edges[q], edges[p])) return false;
    return p < q;
  });
  std::vector<Edge> out;
  std::vector<uint8_t> out_dirty;
  out.reserve(edges.size());
  out_dirty.reserve(edges.size());
  for (size_t i = 0; i < idx.size();) {
    Edge e = edges[idx[i]];
    uint8_t d = dirty[idx[i]];
    size_t j = i + 1;
    for (; j < idx.size() && edges[idx[j]].a == e.a && edges[idx[j]].b == e.b; ++j) {
      e.wa += edges[idx[j]].wa, e.wb += edges[idx[j]].wb;
      d |= dirty[idx[j]];
    }
    if (e.wa != 0 || e.wb != 0) out.push_back(e), out_dirty.push_back(d);
    i = j;
  }
  edges.swap(out);
  dirty.swap(out_dirty);
}

void snap_round(std::vector<Edge>& edges) {
  std::vector<uint8_t> dirty(edges.size(), 1);
  orient_fragments(edges);
  // Only collinear pairs can produce coinciding fragments; without any the merge (a sort
  // of all fragments) is skipped. Until then duplicates are harmless: they never split
  // each other.
  bool collinear = false;
  std::vector<ISegment> segs;
  std::vector<Split> splits;
  struct Cut {
    uint32_t seg;
    Int128 t;  // position along the segment (projection)
    IPoint p;
  };
  std::vector<Cut> cuts;
  // Each round moves split fragments by at most half a grid unit per axis and only
  // fragments that changed are tested again; real inputs settle in two or three rounds.
  constexpr int kMaxRounds = 64;
  for (int round = 0;; ++round) {
    CGPIPE_CHECK_MSG(round < kMaxRounds, "weiler-atherton: snap rounding did not settle");
    segs.resize(edges.size());
    for (size_t i = 0; i < edges.size(); ++i) segs[i] = {edges[i].a, edges[i].b};
    splits.clear();
    collinear |= find_splits(segs, dirty, splits);
    if (splits.empty()) {
      if (collinear) merge_fragments(edges, dirty);
      return;
    }

    cuts.resize(splits.size());
    for (size_t i = 0; i < splits.size(); ++i) {
      const ISegment& s = segs[splits[i].seg];
      IPoint p = splits[i].p;
      cuts[i] = {splits[i].seg,
                 Int128(p.x - s.a.x) * (s.b.x - s.a.x) + Int128(p.y - s.a.y) * (s.b.y - s.a.y), p};
    }
    std::sort(cuts.begin(), cuts.end(), [](const Cut& p, const Cut& q) {
      return p.seg != q.seg ? p.seg < q.seg : p.t < q.t;
    });
    std::vector<Edge> next;
    std::vector<uint8_t> next_dirty;
    next.reserve(edges.size() + 2 * cuts.size());
    next_dirty.reserve(next.capacity());
    size_t c = 0;
    for (uint32_t i = 0; i < edges.size(); ++i) {
      const Edge& e = edges[i];
      if (c == cuts.size() || cuts[c].seg != i) {
        next.push_back(e), next_dirty.push_back(0);
        continue;
      }
      IPoint from = e.a;
      for (; c < cuts.size() && cuts[c].seg == i; ++c) {
        if (cuts[c].p == from || cuts[c].p == e.b) continue;
        next.push_back({from, cuts[c].p, e.wa, e.wb}), next_dirty.push_back(1);
        from = cuts[c].p;
      }
      next.push_back({from, e.b, e.wa, e.wb}), next_dirty.push_back(1);
    }
    edges.swap(next);
    dirty.swap(next_dirty);
    orient_fragments(edges);
  }
}

// ---------------------------------------------------------------------------------------
// 3. The planar graph of the fragments, its faces and their winding numbers.

struct Arrangement {
  // Half-edge h runs along fragment h / 2, forward (a -> b) when h is even; twin = h ^ 1.
  const std::vector<Edge>& edges;
  std::vector<uint32_t> ord;      // half-edges by origin (lowest-leftmost first), then CCW angle
  std::vector<uint32_t> rank;     // position of each half-edge in ord
  std::vector<uint32_t> vbegin;   // vertex v's half-edges are ord[vbegin[v] .. vbegin[v+1])
  std::vector<uint32_t> vid;      // origin vertex of each half-edge
  std::vector<uint32_t> cycle;    // face cycle to the left of each half-edge
  std::vector<uint32_t> cycle_first;

  IPoint origin(uint32_t h) const { return h & 1 ? edges[h >> 1].b : edges[h >> 1].a; }
  IPoint dest(uint32_t h) const { return h & 1 ? edges[h >> 1].a : edges[h >> 1].b; }
  uint32_t n_vertices() const { return uint32_t(vbegin.size() - 1); }
  IPoint vertex(uint32_t v) const { return origin(ord[vbegin[v]]); }
  // The next half-edge out of h's origin, clockwise.
  uint32_t cw_prev(uint32_t h) const {
    uint32_t p = rank[h], v = vid[h];
    return ord[p == vbegin[v] ? vbegin[v + 1] - 1 : p - 1];
  }
  // Next half-edge along the face to the left of h.
  uint32_t face_next(uint32_t h) const { return cw_prev(h ^ 1); }

  explicit Arrangement(const std::vector<Edge>& e) : edges(e) {
    const uint32_t nh = uint32_t(2 * edges.size());
    struct Item {
      IPoint o;
      int64_t dx, dy;
      uint32_t h;
    };
    std::vector<Item> items(nh);
    for (uint32_t h = 0; h < nh; ++h) {
      IPoint o = origin(h), d = dest(h);
      items[h] = {o, d.x - o.x, d.y - o.y, h};
    }
    std::sort(items.begin(), items.end(), [](const Item& p, const Item& q) {
      if (!(p.o == q.o)) return yx_less(p.o, q.o);
      return angle_less(p.dx, p.dy, q.dx, q.dy);
    });
    ord.resize(nh), rank.resize(nh), vid.resize(nh);
    for (uint32_t i = 0; i < nh; ++i) {
      if (i == 0 || !(items[i].o == items[i - 1].o)) vbegin.push_back(i);
      ord[i] = items[i].h;
      rank[items[i].h] = i;
      vid[items[i].h] = uint32_t(vbegin.size() - 1);
    }
    vbegin.push_back(nh);

    cycle.assign(nh, kNoSegment);
    for (uint32_t s : ord) {
      if (cycle[s] != kNoSegment) continue;
      uint32_t c = uint32_t(cycle_first.size());
      cycle_first.push_back(s);
      uint32_t h = s;
      do {
        cycle[h] = c;
        h = face_next(h);
      } while (h != s);
    }
  }
};

struct Winding {
  int32_t a = 0, b = 0;
};

// Winding numbers of subject and clip for every face cycle.
std::vector<Winding> assign_windings(const Arrangement& g) {
  const uint32_t nv = g.n_vertices();
  // Connected components by union-find over the fragments.
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (uint32_t f = 0; f < g.edges.size(); ++f) {
    uint32_t r1 = find(g.vid[2 * f]), r2 = find(g.vid[2 * f + 1]);
    if (r1 != r2) parent[std::max(r1, r2)] = std::min(r1, r2);
  }
  // Vertices are numbered lowest-leftmost first, so the first vertex met of a component
  // is its lowest-leftmost one; a ray shot down from it finds the enclosing face.
  std::vector<uint32_t> seeds;
  std::vector<IPoint> seed_points;
  for (uint32_t v = 0; v < nv; ++v)
    if (find(v) == v) seeds.push_back(v), seed_points.push_back(g.vertex(v));
  std::vector<ISegment> segs(g.edges.size());
  for (size_t i = 0; i < segs.size(); ++i) segs[i] = {g.edges[i].a, g.edges[i].b};
  std::vector<uint32_t> hit = segments_below(segs, seed_points);

  std::vector<Winding> w(g.cycle_first.size());
  std::vector<uint8_t> known(w.size(), 0);
  std::vector<uint32_t> queue;
  for (size_t i = 0; i < seeds.size(); ++i) {
    Winding w0;
    if (hit[i] != kNoSegment) {
      // The face above the hit fragment: left of it when it runs left to right.
      const Edge& e = g.edges[hit[i]];
      uint32_t up = e.a.x < e.b.x ? 2 * hit[i] : 2 * hit[i] + 1;
      CGPIPE_CHECK(known[g.cycle[up]]);
      w0 = w[g.cycle[up]];
    }
    // At the lowest-leftmost vertex all edges leave upwards or to the right; the face to
    // the left of the last one counter-clockwise is the component's unbounded face.
    uint32_t c0 = g.cycle[g.ord[g.vbegin[seeds[i] + 1] - 1]];
    CGPIPE_CHECK(!known[c0]);
    w[c0] = w0, known[c0] = 1;
    queue.assign(1, c0);
    while (!queue.empty()) {
      uint32_t c = queue.back();
      queue.pop_back();
      uint32_t s = g.cycle_first[c], h = s;
      do {
        const Edge& e = g.edges[h >> 1];
        int sign = h & 1 ? -1 : 1;
        uint32_t ct = g.cycle[h ^ 1];
        if (!known[ct]) {
          w[ct] = {w[c].a - sign * e.wa, w[c].b - sign * e.wb};
          known[ct] = 1;
          queue.push_back(ct);
        }
        h = g.face_next(h);
      } while (h != s);
    }
  }
  return w;
}

// ---------------------------------------------------------------------------------------
// 4. The boundary walk.

bool inside(BoolOp op, const Winding& w) {
  bool a = w.a > 0, b = w.b > 0;
  switch (op) {
    case BoolOp::Intersection: return a && b;
    case BoolOp::Union: return a || b;
    case BoolOp::Difference: return a && !b;
  }
  return false;
}

struct Piece {
  std::vector<uint32_t> hs;  // half-edges in order
  bool ccw = false;
  uint32_t walk = 0;
  uint32_t parent = kNoSegment;  // for holes: the outer piece
};

MultiPolygon trace_rings(const Arrangement& g, const std::vector<Winding>& w, BoolOp op,
                         const Grid& grid) {
  const uint32_t nh = uint32_t(g.ord.size());
  std::vector<uint8_t> sel(nh, 0);
  std::vector<uint32_t> out_degree(g.n_vertices(), 0);
  for (uint32_t f = 0; f < g.edges.size(); ++f) {
    bool in_left = inside(op, w[g.cycle[2 * f]]), in_right = inside(op, w[g.cycle[2 * f + 1]]);
    if (in_left == in_right) continue;
    uint32_t h = in_left ? 2 * f : 2 * f + 1;
    sel[h] = 1;
    ++out_degree[g.vid[h]];
  }

  // Walk the result edges; cut each walk into simple pieces at repeated vertices.
  std::vector<Piece> pieces;
  std::vector<uint8_t> visited(nh, 0);
  std::vector<int32_t> stack_pos(g.n_vertices(), -1);
  std::vector<uint32_t> stack;
  uint32_t n_walks = 0;
  auto emit = [&](size_t from, uint32_t walk) {
    Piece p;
    p.hs.assign(stack.begin() + long(from), stack.end());
    for (uint32_t h : p.hs) stack_pos[g.vid[h]] = -1;
    stack.resize(from);
    p.walk = walk;
    pieces.push_back(std::move(p));
  };
  for (uint32_t s : g.ord) {
    if (!sel[s] || visited[s]) continue;
    uint32_t walk = n_walks++;
    uint32_t h = s;
    do {
      visited[h] = 1;
      uint32_t v = g.vid[h];
      if (stack_pos[v] >= 0) emit(size_t(stack_pos[v]), walk);
      stack_pos[v] = int32_t(stack.size());
      stack.push_back(h);
      // The Weiler-Atherton step: at h's end take the first result edge clockwise from
      // the way back, staying in the face on our left.
      uint32_t next = h ^ 1;
      uint32_t guard = g.vbegin[g.vid[next] + 1] - g.vbegin[g.vid[next]];
      do {
        next = g.cw_prev(next);
        CGPIPE_CHECK(guard-- > 0);
      } while (!sel[next]);
      h = next;
    } while (h != s);
    emit(0, walk);
  }

  // Orientation by exact area; holes find their outer ring.
  std::vector<uint32_t> walk_outer(n_walks, kNoSegment);
  for (uint32_t i = 0; i < pieces.size(); ++i) {
    Piece& p = pieces[i];
    Int128 a2 = 0;
    for (uint32_t h : p.hs) {
      IPoint o = g.origin(h), d = g.dest(h);
      a2 += Int128(o.x) * d.y - Int128(d.x) * o.y;
    }
    CGPIPE_CHECK(a2 != 0);
    p.ccw = a2 > 0;
    if (p.ccw) {
      CGPIPE_CHECK_MSG(walk_outer[p.walk] == kNoSegment, "two outer rings in one walk");
      walk_outer[p.walk] = i;
    }
  }
  // Holes whose walk has an outer ring are holes of that ring; the others shoot a ray
  // down from the walk's lowest vertex and inherit the ring (or hole) they hit.
  std::vector<uint32_t> walk_low(n_walks, kNoSegment);
  for (const Piece& p : pieces)
    for (uint32_t h : p.hs) walk_low[p.walk] = std::min(walk_low[p.walk], g.vid[h]);
  std::vector<uint32_t> detached;
  std::vector<IPoint> queries;
  for (uint32_t k = 0; k < n_walks; ++k)
    if (walk_outer[k] == kNoSegment) detached.push_back(k);
  std::sort(detached.begin(), detached.end(),
            [&](uint32_t p, uint32_t q) { return walk_low[p] < walk_low[q]; });
  for (uint32_t k : detached) queries.push_back(g.vertex(walk_low[k]));
  std::vector<ISegment> segs;
  std::vector<uint32_t> seg_piece;
  if (!detached.empty()) {
    for (uint32_t i = 0; i < pieces.size(); ++i)
      for (uint32_t h : pieces[i].hs) segs.push_back({g.origin(h), g.dest(h)}), seg_piece.push_back(i);
  }
  std::vector<uint32_t> hit = segments_below(segs, queries);
  for (size_t i = 0; i < detached.size(); ++i) {
    CGPIPE_CHECK_MSG(hit[i] != kNoSegment, "hole outside every outer ring");
    const Piece& q = pieces[seg_piece[hit[i]]];
    uint32_t outer = q.ccw ? seg_piece[hit[i]] : walk_outer[q.walk];
    CGPIPE_CHECK(outer != kNoSegment);
    walk_outer[detached[i]] = outer;
  }

  // Rings as points, without vertices that are collinear with their neighbours and used
  // by no other ring.
  std::vector<uint32_t> vs, kept;
  auto ring_of = [&](const Piece& p) {
    vs.clear(), kept.clear();
    for (uint32_t h : p.hs) vs.push_back(g.vid[h]);
    auto removable = [&](uint32_t prev, uint32_t v, uint32_t next) {
      return out_degree[v] == 1 && orient(g.vertex(prev), g.vertex(v), g.vertex(next)) == 0;
    };
    for (size_t i = 0; i < vs.size(); ++i)
      if (kept.empty() || !removable(kept.back(), vs[i], vs[(i + 1) % vs.size()]))
        kept.push_back(vs[i]);
    for (bool changed = true; changed && kept.size() > 3;) {
      size_t n = kept.size();
      changed = true;
      if (removable(kept[n - 2], kept[n - 1], kept[0]))
        kept.pop_back();
      else if (removable(kept[n - 1], kept[0], kept[1]))
        kept.erase(kept.begin());
      else
        changed = false;
    }
    Ring r;
    r.reserve(kept.size());
    for (uint32_t v : kept) r.push_back(grid.unsnap(g.vertex(v)));
    return r;
  };

  MultiPolygon result;
  std::vector<uint32_t> poly_of(pieces.size(), kNoSegment);
  for (uint32_t i = 0; i < pieces.size(); ++i) {
    if (!pieces[i].ccw) continue;
    poly_of[i] = uint32_t(result.size());
    result.push_back({{ring_of(pieces[i])}});
  }
  for (const Piece& p : pieces)
    if (!p.ccw) result[poly_of[walk_outer[p.walk]]].rings.push_back(ring_of(p));
  return result;
}

}  // namespace

MultiPolygon weiler_atherton(const MultiPolygon& subject, const MultiPolygon& clip, BoolOp op) {
  Grid grid(subject, clip);
  std::vector<Edge> edges;
  add_operand(subject, false, grid, edges);
  add_operand(clip, true, grid, edges);
  snap_round(edges);
  if (edges.empty()) return {};
  Arrangement g(edges);
  std::vector<Winding> w = assign_windings(g);
  return trace_rings(g, w, op, grid);
}

}  // namespace cgpipe::clip
