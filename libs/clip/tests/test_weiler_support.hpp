// Test support for Weiler-Atherton: an exact validity checker for clipping results
// (SPEC.md section 5 plus the stricter "rings meet only at shared vertices" of our
// output), seeded random polygon generators, even-odd point membership and GEOS (geos_c)
// wrappers used as the independent second implementation.
#pragma once

#include <geos_c.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cgpipe/clip/polygon.hpp"

namespace cgpipe::clip::wa_test {

__extension__ typedef __int128 I128;

// ---------------------------------------------------------------------------------------
// Exact integers for doubles: every double is m * 2^e, so all coordinates of a result are
// integer multiples of the smallest such quantum; with that scale the checks below are
// exact (fails the check when the range would need more than 62 bits).
struct P {
  int64_t x, y;
  bool operator==(const P&) const = default;
  bool operator<(const P& o) const { return x != o.x ? x < o.x : y < o.y; }
};

inline bool fixed_scale(const MultiPolygon& m, int& exp_out) {
  int lo = INT32_MAX, hi = INT32_MIN;
  for (const auto& poly : m)
    for (const auto& r : poly.rings)
      for (const auto& v : r)
        for (double c : {v.x, v.y}) {
          if (!std::isfinite(c)) return false;
          if (c == 0) continue;
          int e;
          double mant = std::frexp(c, &e);  // c = mant * 2^e, |mant| in [0.5, 1)
          // lowest set bit of the 53-bit mantissa
          int64_t mi = int64_t(std::ldexp(mant, 53));
          int tz = __builtin_ctzll(uint64_t(mi < 0 ? -mi : mi));
          lo = std::min(lo, e - 53 + tz);
          hi = std::max(hi, e);
        }
  if (lo == INT32_MAX) lo = hi = 0;
  exp_out = lo;
  return hi - lo <= 61;
}

inline I128 orient(P a, P b, P c) {
  return I128(b.x - a.x) * (c.y - a.y) - I128(b.y - a.y) * (c.x - a.x);
}
inline int sgn(I128 v) { return v > 0 ? 1 : (v < 0 ? -1 : 0); }
inline bool on_segment(P a, P b, P p) {  // closed segment
  if (orient(a, b, p) != 0) return false;
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}
// Closed segments share at least one point.
inline bool segments_meet(P a, P b, P c, P d) {
  int o1 = sgn(orient(a, b, c)), o2 = sgn(orient(a, b, d));
  int o3 = sgn(orient(c, d, a)), o4 = sgn(orient(c, d, b));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return on_segment(a, b, c) || on_segment(a, b, d) || on_segment(c, d, a) || on_segment(c, d, b);
}
// Winding-free even-odd test, for a point given in doubled coordinates (2p) against a
// ring in plain ones; returns -1 on the boundary.
inline int in_ring2(const std::vector<P>& r, P q2) {
  bool in = false;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    P a{2 * r[j].x, 2 * r[j].y}, b{2 * r[i].x, 2 * r[i].y};
    if (on_segment(a, b, q2)) return -1;
    if ((a.y > q2.y) != (b.y > q2.y)) {
      I128 o = orient(a, b, q2);
      if ((o > 0) == (b.y > a.y)) in = !in;
    }
  }
  return in ? 1 : 0;
}
inline I128 area2(const std::vector<P>& r) {
  I128 s = 0;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
    s += I128(r[j].x) * r[i].y - I128(r[i].x) * r[j].y;
  return s;
}

inline std::string fmtp(P p) { return "(" + std::to_string(p.x) + "," + std::to_string(p.y) + ")"; }

// Empty when `m` is a valid result: rings of >= 3 distinct consecutive points without a
// closing repeat, outer rings CCW and holes CW, every vertex used once per ring, edges
// of all rings meeting only at shared vertices, two rings of one polygon sharing at most
// one vertex, holes inside their outer ring and outside each other, and polygons with
// disjoint interiors.
inline std::string validity_error(const MultiPolygon& m) {
  int e;
  if (!fixed_scale(m, e)) return "coordinates not representable exactly";
  std::vector<std::vector<std::vector<P>>> polys;
  for (const auto& poly : m) {
    auto& pp = polys.emplace_back();
    if (poly.rings.empty()) return "polygon without rings";
    for (const auto& r : poly.rings) {
      auto& rr = pp.emplace_back();
      for (const auto& v : r)
        rr.push_back({int64_t(std::ldexp(v.x, -e)), int64_t(std::ldexp(v.y, -e))});
    }
  }
  struct E {
    P a, b;
    size_t poly, ring;
  };
  std::vector<E> edges;
  for (size_t pi = 0; pi < polys.size(); ++pi)
    for (size_t ri = 0; ri < polys[pi].size(); ++ri) {
      const auto& r = polys[pi][ri];
      if (r.size() < 3) return "ring with fewer than 3 points";
      std::set<P> seen;
      for (size_t i = 0; i < r.size(); ++i) {
        if (!seen.insert(r[i]).second) return "ring visits a vertex twice at " + fmtp(r[i]);
        edges.push_back({r[i], r[(i + 1) % r.size()], pi, ri});
      }
      I128 a = area2(r);
      if (ri == 0 && a <= 0) return "outer ring not counter-clockwise";
      if (ri > 0 && a >= 0) return "hole not clockwise";
    }
  // Edges meet only at shared endpoints.
  for (size_t i = 0; i < edges.size(); ++i) {
    const E& s = edges[i];
    for (size_t j = i + 1; j < edges.size(); ++j) {
      const E& t = edges[j];
      if (std::max(s.a.x, s.b.x) < std::min(t.a.x, t.b.x) ||
          std::max(t.a.x, t.b.x) < std::min(s.a.x, s.b.x) ||
          std::max(s.a.y, s.b.y) < std::min(t.a.y, t.b.y) ||
          std::max(t.a.y, t.b.y) < std::min(s.a.y, s.b.y))
        continue;
      if (!segments_meet(s.a, s.b, t.a, t.b)) continue;
      bool share = s.a == t.a || s.a == t.b || s.b == t.a || s.b == t.b;
      bool collinear = orient(s.a, s.b, t.a) == 0 && orient(s.a, s.b, t.b) == 0;
      bool interior_touch = (on_segment(s.a, s.b, t.a) && !(t.a == s.a || t.a == s.b)) ||
                            (on_segment(s.a, s.b, t.b) && !(t.b == s.a || t.b == s.b)) ||
                            (on_segment(t.a, t.b, s.a) && !(s.a == t.a || s.a == t.b)) ||
                            (on_segment(t.a, t.b, s.b) && !(s.b == t.a || s.b == t.b));
      if (!share || interior_touch || (collinear && share && (s.a == t.a) + (s.a == t.b) + (s.b == t.a) + (s.b == t.b) > 1))
        return "edges " + fmtp(s.a) + "-" + fmtp(s.b) + " and " + fmtp(t.a) + "-" + fmtp(t.b) +
               " meet other than at a shared vertex";
      if (collinear && !interior_touch) {
        // Collinear edges sharing one endpoint must point away from each other.
        P sh = (s.a == t.a || s.a == t.b) ? s.a : s.b;
        P so = sh == s.a ? s.b : s.a, to = sh == t.a ? t.b : t.a;
        if (I128(so.x - sh.x) * (to.x - sh.x) + I128(so.y - sh.y) * (to.y - sh.y) > 0)
          return "collinear edges overlap at " + fmtp(sh);
      }
    }
  }
  // Rings of one polygon share at most one vertex; holes inside the outer ring and not
  // inside each other (tested at an edge midpoint, never on another ring).
  for (const auto& pp : polys) {
    for (size_t i = 0; i < pp.size(); ++i)
      for (size_t j = i + 1; j < pp.size(); ++j) {
        std::set<P> si(pp[i].begin(), pp[i].end());
        int shared = 0;
        for (P v : pp[j]) shared += si.count(v) ? 1 : 0;
        if (shared > 1) return "two rings of a polygon share more than one vertex";
      }
    for (size_t h = 1; h < pp.size(); ++h) {
      P mid2{pp[h][0].x + pp[h][1].x, pp[h][0].y + pp[h][1].y};
      if (in_ring2(pp[0], mid2) != 1) return "hole not inside its outer ring";
      for (size_t k = 1; k < pp.size(); ++k)
        if (k != h && in_ring2(pp[k], mid2) == 1) return "hole inside another hole";
    }
  }
  // Polygon interiors are disjoint: since no edges cross, it is enough that no polygon's
  // outer edge midpoint lies inside another polygon.
  for (size_t i = 0; i < polys.size(); ++i) {
    P mid2{polys[i][0][0].x + polys[i][0][1].x, polys[i][0][0].y + polys[i][0][1].y};
    for (size_t j = 0; j < polys.size(); ++j) {
      if (i == j) continue;
      bool inside = in_ring2(polys[j][0], mid2) == 1;
      for (size_t h = 1; inside && h < polys[j].size(); ++h)
        if (in_ring2(polys[j][h], mid2) == 1) inside = false;
      if (inside) return "polygons overlap";
    }
  }
  return {};
}

// The polygons as GeoJSON MultiPolygon coordinates (for failure messages; %.17g).
inline std::string to_json(const MultiPolygon& m) {
  std::string s = "[";
  char buf[64];
  for (size_t i = 0; i < m.size(); ++i) {
    s += i ? ",[" : "[";
    for (size_t k = 0; k < m[i].rings.size(); ++k) {
      s += k ? ",[" : "[";
      for (size_t j = 0; j < m[i].rings[k].size(); ++j) {
        std::snprintf(buf, sizeof buf, "%s[%.17g,%.17g]", j ? "," : "", m[i].rings[k][j].x,
                      m[i].rings[k][j].y);
        s += buf;
      }
      s += "]";
    }
    s += "]";
  }
  return s + "]";
}

// ---------------------------------------------------------------------------------------
// Membership by the even-odd rule over all rings (right for valid inputs and results).
inline bool contains(const MultiPolygon& m, Vec2d q) {
  bool in = false;
  for (const auto& poly : m)
    for (const auto& r : poly.rings)
      for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
        Vec2d a = r[j], b = r[i];
        if ((a.y > q.y) != (b.y > q.y) &&
            q.x < a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y))
          in = !in;
      }
  return in;
}
inline double dist_to_boundary(const MultiPolygon& m, Vec2d q) {
  double best = INFINITY;
  for (const auto& poly : m)
    for (const auto& r : poly.rings)
      for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
        Vec2d a = r[j], d = r[i] - a;
        double len2 = d.x * d.x + d.y * d.y;
        double t = len2 > 0 ? std::clamp(((q.x - a.x) * d.x + (q.y - a.y) * d.y) / len2, 0.0, 1.0) : 0;
        Vec2d c = a + t * d;
        best = std::min(best, std::hypot(q.x - c.x, q.y - c.y));
      }
  return best;
}
inline double perimeter(const MultiPolygon& m) {
  double s = 0;
  for (const auto& poly : m)
    for (const auto& r : poly.rings)
      for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++)
        s += std::hypot(r[i].x - r[j].x, r[i].y - r[j].y);
  return s;
}

// ---------------------------------------------------------------------------------------
// Random polygons.

// Star-shaped ring around c: n angles sorted at random (no gap of 0.9 pi or more), radii
// in [r0, r1]; either orientation.
inline Ring star_ring(std::mt19937_64& rng, Vec2d c, int n, double r0, double r1, bool cw) {
  std::uniform_real_distribution<double> ang(0, 2 * std::numbers::pi), rad(r0, r1);
  std::vector<double> a(static_cast<size_t>(n));
  for (;;) {  // no angular gap of 0.9 pi or more, so that c is well inside
    for (auto& x : a) x = ang(rng);
    std::sort(a.begin(), a.end());
    double gap = a.front() + 2 * std::numbers::pi - a.back();
    for (size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
    if (gap < 0.9 * std::numbers::pi) break;
  }
  Ring r;
  for (double t : a) {
    double rr = rad(rng);
    r.push_back({c.x + rr * std::cos(t), c.y + rr * std::sin(t)});
  }
  if (cw) std::reverse(r.begin(), r.end());
  return r;
}

// Star-shaped ring of integer points around integer centre c, chosen among the points of
// the box |p - c|_inf <= R with |p - c|_inf >= rmin, at distinct angles, no angular gap
// larger than pi/2 (so a square of half-size rmin/3 around c stays strictly inside).
// Small grids force shared vertices, collinear edges and vertices on edges.
inline Ring grid_star_ring(std::mt19937_64& rng, P c, int R, int rmin, int n, bool cw) {
  std::uniform_int_distribution<int> d(-R, R);
  for (;;) {
    std::vector<P> pts;
    for (int k = 0; k < n; ++k) {
      P p{c.x + d(rng), c.y + d(rng)};
      if (std::max(std::abs(p.x - c.x), std::abs(p.y - c.y)) < rmin) continue;
      pts.push_back(p);
    }
    auto half = [&](P p) { return p.y - c.y > 0 || (p.y == c.y && p.x > c.x) ? 0 : 1; };
    auto less = [&](P p, P q) {
      if (half(p) != half(q)) return half(p) < half(q);
      return orient(c, p, q) > 0;
    };
    std::sort(pts.begin(), pts.end(), less);
    std::vector<P> u;  // one point per angle (the first drawn one after sort)
    for (P p : pts)
      if (u.empty() || less(u.back(), p)) u.push_back(p);
    if (u.size() < 3) continue;
    bool ok = true;
    for (size_t i = 0; i < u.size() && ok; ++i) {
      P p = u[i], q = u[(i + 1) % u.size()];
      // angle from p to q (CCW) must be < pi/2: cross > 0 and dot > 0
      I128 cr = orient(c, p, q);
      I128 dot = I128(p.x - c.x) * (q.x - c.x) + I128(p.y - c.y) * (q.y - c.y);
      if (!(cr > 0 && dot > 0)) ok = false;
    }
    if (!ok) continue;
    Ring r;
    for (P p : u) r.push_back({double(p.x), double(p.y)});
    if (cw) std::reverse(r.begin(), r.end());
    return r;
  }
}

// ---------------------------------------------------------------------------------------
// GEOS, the second implementation.

class Geos {
 public:
  Geos() : h_(GEOS_init_r()) {}
  ~Geos() { GEOS_finish_r(h_); }
  Geos(const Geos&) = delete;
  Geos& operator=(const Geos&) = delete;

  struct Geom {
    GEOSContextHandle_t h = nullptr;
    GEOSGeometry* g = nullptr;
    Geom() = default;
    Geom(GEOSContextHandle_t hh, GEOSGeometry* gg) : h(hh), g(gg) {}
    Geom(Geom&& o) noexcept : h(o.h), g(o.g) { o.g = nullptr; }
    Geom& operator=(Geom&& o) noexcept {
      std::swap(h, o.h), std::swap(g, o.g);
      return *this;
    }
    ~Geom() {
      if (g) GEOSGeom_destroy_r(h, g);
    }
    explicit operator bool() const { return g != nullptr; }
  };

  Geom make(const MultiPolygon& m) const {
    std::vector<GEOSGeometry*> polys;
    for (const auto& poly : m) {
      std::vector<GEOSGeometry*> rings;
      for (const auto& r : poly.rings) {
        GEOSCoordSequence* cs = GEOSCoordSeq_create_r(h_, unsigned(r.size() + 1), 2);
        for (size_t i = 0; i <= r.size(); ++i) {
          const Vec2d& v = r[i % r.size()];
          GEOSCoordSeq_setXY_r(h_, cs, unsigned(i), v.x, v.y);
        }
        rings.push_back(GEOSGeom_createLinearRing_r(h_, cs));
      }
      polys.push_back(GEOSGeom_createPolygon_r(h_, rings[0], rings.data() + 1, unsigned(rings.size() - 1)));
    }
    return {h_, GEOSGeom_createCollection_r(h_, GEOS_MULTIPOLYGON, polys.data(), unsigned(polys.size()))};
  }
  Geom op(const Geom& a, const Geom& b, BoolOp o) const {
    switch (o) {
      case BoolOp::Intersection: return {h_, GEOSIntersection_r(h_, a.g, b.g)};
      case BoolOp::Union: return {h_, GEOSUnion_r(h_, a.g, b.g)};
      case BoolOp::Difference: return {h_, GEOSDifference_r(h_, a.g, b.g)};
    }
    return {};
  }
  Geom sym_difference(const Geom& a, const Geom& b) const {
    return {h_, GEOSSymDifference_r(h_, a.g, b.g)};
  }
  double area(const Geom& a) const {
    double v = NAN;
    GEOSArea_r(h_, a.g, &v);
    return v;
  }
  bool valid(const Geom& a) const { return GEOSisValid_r(h_, a.g) == 1; }
  std::string invalid_reason(const Geom& a) const {
    char* s = GEOSisValidReason_r(h_, a.g);
    std::string r = s ? s : "";
    GEOSFree_r(h_, s);
    return r;
  }

 private:
  GEOSContextHandle_t h_;
};

}  // namespace cgpipe::clip::wa_test
