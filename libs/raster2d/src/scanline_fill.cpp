// Scanline fill: the edge table holds every non-horizontal edge sorted by its first scanline;
// the active edge list gains edges as the scanline passes their lower end and loses them past
// their upper end. Crossings are recomputed from the edge endpoints on every row.
#include "cgpipe/raster2d/scanline_fill.hpp"

#include <algorithm>
#include <cmath>

#include "cgpipe/core/check.hpp"

namespace cgpipe::raster2d {
namespace {

struct Edge {
  double xl, yl, xu, yu;  // lower and upper endpoint (yl < yu)
  int64_t row_first, row_last;  // scanlines y with yl < y <= yu
  int dir;  // +1 upward in ring order, −1 downward
  uint32_t v0, v1;  // ring order: from v0 to v1
};

struct Crossing {
  double x;
  int dir;
  const Edge* e;
};

// Sign of (x − xl)(yu − yl) − (y − yl)(xu − xl): >= 0 when pixel center x is at or right
// of the crossing.
inline bool right_of(const Edge& e, double x, double y) {
  long double s = (static_cast<long double>(x) - e.xl) * (static_cast<long double>(e.yu) - e.yl) -
                  (static_cast<long double>(y) - e.yl) * (static_cast<long double>(e.xu) - e.xl);
  return s >= 0;
}

// The first pixel center x with x >= crossing (exact test), clamped into [lo, hi].
int64_t first_center_right(const Edge& e, double xc, double y, int64_t lo, int64_t hi) {
  double c = std::ceil(xc);
  if (c <= double(lo)) return lo;  // also handles huge negative values
  if (c > double(hi)) return hi;
  int64_t ci = int64_t(c);
  while (ci > lo && right_of(e, double(ci - 1), y)) --ci;
  while (ci < hi && !right_of(e, double(ci), y)) ++ci;
  return ci;
}

EdgeCrossing crossing_info(const Crossing& c, double y) {
  const Edge& e = *c.e;
  // t runs from v0 to v1; the edge's lower end is v0 when it points upward.
  double tl = (y - e.yl) / (e.yu - e.yl);
  return {c.x, e.v0, e.v1, e.dir > 0 ? tl : 1 - tl};
}

}  // namespace

void scanline_fill(std::span<const std::vector<Vec2d>> rings, FillRule rule, const Bounds& bounds,
                   FillSpanFn emit) {
  if (bounds.empty()) return;
  // Edge table.
  std::vector<Edge> edges;
  uint32_t base = 0;
  for (const auto& ring : rings) {
    const size_t n = ring.size();
    for (size_t i = 0; i < n; ++i) {
      Vec2d a = ring[i], b = ring[(i + 1) % n];
      CGPIPE_CHECK(std::isfinite(a.x) && std::isfinite(a.y));
      if (a.y == b.y) continue;  // horizontal edges add nothing
      Edge e;
      e.v0 = base + uint32_t(i);
      e.v1 = base + uint32_t((i + 1) % n);
      e.dir = b.y > a.y ? 1 : -1;
      if (e.dir < 0) std::swap(a, b);
      e.xl = a.x, e.yl = a.y, e.xu = b.x, e.yu = b.y;
      // Rows strictly above yl and at or below yu, clamped to the bounds (huge values safe).
      double f = std::floor(e.yl) + 1, l = std::floor(e.yu);
      f = std::max(f, double(bounds.ymin));
      l = std::min(l, double(bounds.ymax));
      if (f > l) continue;
      e.row_first = int64_t(f);
      e.row_last = int64_t(l);
      edges.push_back(e);
    }
    base += uint32_t(n);
  }
  if (edges.empty()) return;
  std::sort(edges.begin(), edges.end(),
            [](const Edge& a, const Edge& b) { return a.row_first < b.row_first; });
  int64_t y_end = 0;
  for (const Edge& e : edges) y_end = std::max(y_end, e.row_last);
  std::vector<const Edge*> active;
  std::vector<Crossing> xs;
  active.reserve(edges.size());
  xs.reserve(edges.size());
  size_t next = 0;
  const int64_t xlo = bounds.xmin, xhi = bounds.xmax + 1;
  for (int64_t y = edges.front().row_first; y <= y_end; ++y) {
    // Active edge list: add the edges starting here, drop the finished ones.
    while (next < edges.size() && edges[next].row_first <= y) active.push_back(&edges[next++]);
    std::erase_if(active, [y](const Edge* e) { return e->row_last < y; });
    if (active.empty()) {
      if (next == edges.size()) break;
      y = edges[next].row_first - 1;
      continue;
    }
    const double yd = double(y);
    xs.clear();
    for (const Edge* e : active) {
      double x = e->xl + (yd - e->yl) * (e->xu - e->xl) / (e->yu - e->yl);
      xs.push_back({x, e->dir, e});
    }
    // Insertion sort: the order changes little from row to row.
    for (size_t i = 1; i < xs.size(); ++i)
      for (size_t j = i; j > 0 && xs[j].x < xs[j - 1].x; --j) std::swap(xs[j], xs[j - 1]);
    int winding = 0;
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
      winding += rule == FillRule::EvenOdd ? 1 : xs[i].dir;
      bool inside = rule == FillRule::EvenOdd ? (winding & 1) != 0 : winding != 0;
      if (!inside) continue;
      int64_t xb = first_center_right(*xs[i].e, xs[i].x, yd, xlo, xhi);
      int64_t xe = first_center_right(*xs[i + 1].e, xs[i + 1].x, yd, xlo, xhi);
      if (xb >= xe) continue;
      FillSpan s;
      s.y = int(y);
      s.x_begin = int(xb);
      s.x_end = int(xe);
      s.left = crossing_info(xs[i], yd);
      s.right = crossing_info(xs[i + 1], yd);
      emit(s);
    }
  }
}

}  // namespace cgpipe::raster2d
