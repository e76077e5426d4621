// Cohen-Sutherland and Liang-Barsky line clipping.
//
// Both algorithms share one way of computing a boundary crossing: always from the ORIGINAL
// endpoints p0, p1 (never from an endpoint that was already moved), with the boundary
// coordinate snapped exactly onto the edge. The two algorithms therefore produce
// bit-identical endpoints whenever they pick the same boundary for an endpoint, which they
// do except in floating-point near-ties at a window corner. On small integer grids the
// crossings are exact whenever the true crossing is representable (the numerator
// (e - a0)·(b1 - b0) is exact, and one correctly rounded division and one addition follow).
//
// Cohen-Sutherland clips each endpoint against each window edge at most once (the outcode
// bits already used are remembered), so the loop runs at most eight times on any input;
// the classic unbounded loop can cycle when rounding puts a clipped point back outside an
// edge it was already clipped against.
#include "cgpipe/clip/line_clip.hpp"

#include <algorithm>
#include <cmath>

namespace cgpipe::clip {
namespace {

enum : unsigned { kLeft = 1, kRight = 2, kBottom = 4, kTop = 8 };

bool finite(Vec2d p) { return std::isfinite(p.x) && std::isfinite(p.y); }

bool valid_window(const Rect& r) {
  return std::isfinite(r.xmin) && std::isfinite(r.ymin) && std::isfinite(r.xmax) &&
         std::isfinite(r.ymax) && r.xmin <= r.xmax && r.ymin <= r.ymax;
}

unsigned outcode(Vec2d p, const Rect& r) {
  unsigned c = 0;
  if (p.x < r.xmin) c |= kLeft;
  else if (p.x > r.xmax) c |= kRight;
  if (p.y < r.ymin) c |= kBottom;
  else if (p.y > r.ymax) c |= kTop;
  return c;
}

// The parameter t at which the coordinate a(t) = a0 + t (a1 - a0) equals e (a0 != a1).
// Differences of huge finite coordinates may overflow; the halved form cannot.
double param(double a0, double a1, double e) {
  double num = e - a0, den = a1 - a0;
  if (std::isfinite(num) && std::isfinite(den)) return num / den;
  return (0.5 * e - 0.5 * a0) / (0.5 * a1 - 0.5 * a0);
}

// The other coordinate b where the line through (a0, b0), (a1, b1) has a = e (a0 != a1),
// clamped to [min(b0, b1), max(b0, b1)] so that rounding never leaves the segment.
double cross_at(double a0, double b0, double a1, double b1, double e) {
  double num = (e - a0) * (b1 - b0);
  double den = a1 - a0;
  double b;
  if (std::isfinite(num) && std::isfinite(den)) {
    b = b0 + num / den;
  } else {  // beyond 1e154 or so: through the parameter, halving what could overflow
    double t = param(a0, a1, e), db = b1 - b0;
    b = std::isfinite(db) ? b0 + t * db : 2 * (0.5 * b0 + t * (0.5 * b1 - 0.5 * b0));
  }
  return std::clamp(b, std::min(b0, b1), std::max(b0, b1));
}

// The point where segment p0 -> p1 meets the window edge named by `bit`.
Vec2d crossing(Vec2d p0, Vec2d p1, const Rect& r, unsigned bit) {
  switch (bit) {
    case kLeft: return {r.xmin, cross_at(p0.x, p0.y, p1.x, p1.y, r.xmin)};
    case kRight: return {r.xmax, cross_at(p0.x, p0.y, p1.x, p1.y, r.xmax)};
    case kBottom: return {cross_at(p0.y, p0.x, p1.y, p1.x, r.ymin), r.ymin};
    default: return {cross_at(p0.y, p0.x, p1.y, p1.x, r.ymax), r.ymax};
  }
}

unsigned lowest_bit(unsigned c) { return c & (~c + 1); }

// A clipped segment whose endpoints came out in reverse order can only be a touching
// point seen through rounding: it is returned as [p, p].
Segment finish(Vec2d q0, Vec2d q1, const Segment& s) {
  Vec2d d = s.p1 - s.p0;
  if ((q1.x - q0.x) * d.x + (q1.y - q0.y) * d.y < 0) q1 = q0;
  return {q0, q1};
}

}  // namespace

std::optional<Segment> cohen_sutherland(const Segment& s, const Rect& r) {
  if (!finite(s.p0) || !finite(s.p1) || !valid_window(r)) return std::nullopt;
  Vec2d q[2] = {s.p0, s.p1};
  unsigned code[2] = {outcode(s.p0, r), outcode(s.p1, r)};
  unsigned used[2] = {0, 0};
  for (int iter = 0; iter < 9; ++iter) {
    if ((code[0] | code[1]) == 0) return finish(q[0], q[1], s);
    if (code[0] & code[1]) return std::nullopt;
    int e = code[0] ? 0 : 1;
    // Textbook order: left, right, bottom, top (lowest bit first).
    unsigned bit = lowest_bit(code[e]);
    q[e] = crossing(s.p0, s.p1, r, bit);
    used[e] |= bit;
    code[e] = outcode(q[e], r);
    // Outside an edge this endpoint was already clipped against: only rounding can put
    // it there, and only when the segment passes the window within rounding of a corner.
    if (code[e] & used[e]) return std::nullopt;
  }
  return std::nullopt;  // not reached: each endpoint is clipped at most four times
}

std::optional<Segment> liang_barsky(const Segment& s, const Rect& r) {
  if (!finite(s.p0) || !finite(s.p1) || !valid_window(r)) return std::nullopt;
  const Vec2d p0 = s.p0, p1 = s.p1;
  double t_in = 0, t_out = 1;
  unsigned edge_in = 0, edge_out = 0;  // 0 = the original endpoint
  // One boundary: the segment enters its inside half-plane at t when `entering`.
  auto edge = [&](double a0, double a1, double e, bool lower, unsigned bit) {
    if (a0 == a1) return lower ? a0 >= e : a0 <= e;  // parallel: inside or not at all
    double t = param(a0, a1, e);
    bool entering = lower ? a1 > a0 : a1 < a0;
    if (entering) {
      if (t > t_in) t_in = t, edge_in = bit;
    } else if (t < t_out) {
      t_out = t, edge_out = bit;
    }
    return true;
  };
  // Same order as Cohen-Sutherland, strict comparisons: ties keep the earlier edge.
  if (!edge(p0.x, p1.x, r.xmin, true, kLeft) || !edge(p0.x, p1.x, r.xmax, false, kRight) ||
      !edge(p0.y, p1.y, r.ymin, true, kBottom) || !edge(p0.y, p1.y, r.ymax, false, kTop))
    return std::nullopt;
  if (t_in > t_out) return std::nullopt;
  // t_in <= t_out puts the exact crossings in the window; clamping removes the rounding
  // of the free coordinate near a corner. (Cohen-Sutherland needs no clamp: it accepts
  // only points whose outcodes are zero.)
  auto in_window = [&](Vec2d q) {
    return Vec2d(std::clamp(q.x, r.xmin, r.xmax), std::clamp(q.y, r.ymin, r.ymax));
  };
  Vec2d q0 = edge_in ? in_window(crossing(p0, p1, r, edge_in)) : p0;
  if (t_in == t_out) return Segment{q0, q0};
  Vec2d q1 = edge_out ? in_window(crossing(p0, p1, r, edge_out)) : p1;
  return finish(q0, q1, s);
}

}  // namespace cgpipe::clip
