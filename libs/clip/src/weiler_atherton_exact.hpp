// Exact integer geometry for Weiler-Atherton clipping (private to libs/clip): the
// fixed-point snapping grid, exact orientation / angle / segment-intersection predicates
// on it, and intersection points rounded to the grid ("snap rounding", Hobby 1999).
//
// Robustness choice: every input coordinate is snapped to an integer grid whose spacing
// is a power of two at most 2^-35 of the larger side of the inputs' bounding box
// (coordinates are centred, so |x|, |y| <= 2^34 + 1 grid units). On that grid the
// predicates below are exact: products of differences need at most 2^75, evaluated in
// 128-bit integers behind a double-precision filter. Intersection points are computed
// exactly as rationals and rounded to the nearest grid point; since rounding moves a
// point by at most half a unit per axis, the caller re-checks the split fragments until
// no two of them cross or touch except at shared endpoints (weiler_atherton.cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace cgpipe::clip::wa {

__extension__ typedef __int128 Int128;

// Bound on the absolute value of a snapped coordinate (grid units).
inline constexpr int kGridBits = 35;

struct IPoint {
  int64_t x = 0, y = 0;
  friend bool operator==(const IPoint&, const IPoint&) = default;
};
// Points ordered bottom to top, then left to right ("lowest-leftmost" first).
inline bool yx_less(const IPoint& a, const IPoint& b) {
  return a.y != b.y ? a.y < b.y : a.x < b.x;
}

struct ISegment {
  IPoint a, b;
};

// (b - a) x (c - a) exactly.
inline Int128 cross_value(const IPoint& a, const IPoint& b, const IPoint& c) {
  return Int128(b.x - a.x) * Int128(c.y - a.y) - Int128(b.y - a.y) * Int128(c.x - a.x);
}

// Sign of (b - a) x (c - a): +1 when c is left of a->b, -1 right, 0 collinear. A double
// evaluation decides when its error bound allows (differences are exact in double for
// |coordinates| < 2^52; each product has relative error <= 2^-53), else 128-bit.
inline int orient(const IPoint& a, const IPoint& b, const IPoint& c) {
  double p1 = double(b.x - a.x) * double(c.y - a.y);
  double p2 = double(b.y - a.y) * double(c.x - a.x);
  double det = p1 - p2;
  double bound = (std::fabs(p1) + std::fabs(p2)) * 3.3306690738754716e-16;  // 3 * 2^-53
  if (det > bound) return 1;
  if (det < -bound) return -1;
  Int128 v = cross_value(a, b, c);
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

// Sign of u x v for direction vectors.
inline int cross_sign(int64_t ux, int64_t uy, int64_t vx, int64_t vy) {
  Int128 v = Int128(ux) * Int128(vy) - Int128(uy) * Int128(vx);
  return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

// Counter-clockwise angular order of directions starting at angle 0 (the +x axis):
// true when direction (ux, uy) comes strictly before (vx, vy). Neither may be zero.
inline bool angle_less(int64_t ux, int64_t uy, int64_t vx, int64_t vy) {
  bool upper_u = uy > 0 || (uy == 0 && ux > 0);
  bool upper_v = vy > 0 || (vy == 0 && vx > 0);
  if (upper_u != upper_v) return upper_u;
  return cross_sign(ux, uy, vx, vy) > 0;
}

// n / d rounded to the nearest integer, halves away from zero (d != 0).
inline Int128 div_round(Int128 n, Int128 d) {
  if (d < 0) n = -n, d = -d;
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

// True when p, known to be collinear with a and b, lies strictly between them.
inline bool strictly_between(const IPoint& a, const IPoint& b, const IPoint& p) {
  if (p == a || p == b) return false;
  if (a.x != b.x) return (a.x < p.x && p.x < b.x) || (b.x < p.x && p.x < a.x);
  return (a.y < p.y && p.y < b.y) || (b.y < p.y && p.y < a.y);
}

// How two segments meet, with the grid points at which each has to be split so that
// afterwards they only share endpoints (or coincide).
struct Meeting {
  int n_s = 0, n_t = 0;  // number of split points for s and t
  bool collinear = false;  // on one line (they may coincide after splitting)
  IPoint on_s[2], on_t[2];
};

// Exact classification of segments s = (a, b) and t = (c, d), both of positive length:
// a proper crossing splits both at the intersection rounded to the grid; an endpoint of
// one lying inside the other splits the other there; collinear overlaps split each at the
// other's endpoints that lie inside it.
inline Meeting meet(const ISegment& s, const ISegment& t) {
  Meeting m;
  const IPoint &a = s.a, &b = s.b, &c = t.a, &d = t.b;
  int o1 = orient(a, b, c), o2 = orient(a, b, d);
  if (o1 != 0 && o1 == o2) return m;
  int o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o3 != 0 && o3 == o4) return m;
  if (o1 == 0 && o2 == 0) {  // collinear: the caller's boxes overlap, test the line order
    m.collinear = true;
    if (strictly_between(a, b, c)) m.on_s[m.n_s++] = c;
    if (strictly_between(a, b, d)) m.on_s[m.n_s++] = d;
    if (strictly_between(c, d, a)) m.on_t[m.n_t++] = a;
    if (strictly_between(c, d, b)) m.on_t[m.n_t++] = b;
    return m;
  }
  if (o1 == 0 || o2 == 0 || o3 == 0 || o4 == 0) {  // an endpoint touches the other segment
    if (o1 == 0 && strictly_between(a, b, c)) m.on_s[m.n_s++] = c;
    if (o2 == 0 && strictly_between(a, b, d)) m.on_s[m.n_s++] = d;
    if (o3 == 0 && strictly_between(c, d, a)) m.on_t[m.n_t++] = a;
    if (o4 == 0 && strictly_between(c, d, b)) m.on_t[m.n_t++] = b;
    return m;
  }
  // Proper crossing: p = a + (b - a) * A / (A - B) with A, B the signed areas of a, b
  // against c->d; exact numerators stay below 2^113.
  Int128 A = cross_value(c, d, a), B = cross_value(c, d, b);
  Int128 den = A - B;
  IPoint p{a.x + int64_t(div_round(Int128(b.x - a.x) * A, den)),
           a.y + int64_t(div_round(Int128(b.y - a.y) * A, den))};
  m.on_s[m.n_s++] = p;
  m.on_t[m.n_t++] = p;
  return m;
}

}  // namespace cgpipe::clip::wa
