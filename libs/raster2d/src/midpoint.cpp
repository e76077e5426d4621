// Midpoint circle and ellipse. The circle walks each of its eight octant arcs separately,
// entering at the first visible column through the closed form of the decision sequence;
// the ellipse walks the two textbook regions per visible quadrant.
#include "cgpipe/raster2d/midpoint.hpp"

#include <algorithm>

#include "cgpipe/core/check.hpp"
#include "int_math.hpp"

namespace cgpipe::raster2d {
namespace {

using detail::i128;

// y of the second-octant arc at column x: max{y : 4x² + (2y − 1)² < 4r²} (x <= r).
int64_t circle_y(int64_t x, int64_t r) {
  i128 rhs = i128(4) * r * r - i128(4) * x * x;  // need (2y − 1)² < rhs
  if (rhs <= 0) return -1;
  // Largest odd m = 2y − 1 >= -1 with m² < rhs: m < sqrt(rhs).
  int64_t s = detail::isqrt(rhs - 1);  // s² <= rhs − 1 < rhs, s maximal
  int64_t m = (s % 2 != 0) ? s : s - 1;
  return (m + 1) / 2;
}

// One octant image: local (x, y), 0 <= x <= y, maps to pixel
// (cx + sa·x, cy + sb·y) or, swapped, (cx + sa·y, cy + sb·x).
struct Octant {
  bool swap;
  int sa, sb;
};

// The local range of a pixel-axis interval [lo, hi] seen through p = c + s·t.
void local_range(int64_t c, int s, int64_t lo, int64_t hi, int64_t& tlo, int64_t& thi) {
  if (s > 0) {
    tlo = lo - c;
    thi = hi - c;
  } else {
    tlo = c - hi;
    thi = c - lo;
  }
}

}  // namespace

void midpoint_circle(IPoint c, int64_t r, const Bounds& b, PixelFn plot) {
  CGPIPE_CHECK(r >= 0 && r <= kMaxCoord);
  CGPIPE_CHECK(c.x >= -kMaxCoord && c.x <= kMaxCoord && c.y >= -kMaxCoord && c.y <= kMaxCoord);
  if (b.empty()) return;
  if (r == 0) {
    if (b.contains(c.x, c.y)) plot(int(c.x), int(c.y));
    return;
  }
  // Whole circle outside the bounds' box.
  if (c.x + r < b.xmin || c.x - r > b.xmax || c.y + r < b.ymin || c.y - r > b.ymax) return;
  static constexpr Octant kOctants[8] = {{false, 1, 1},  {false, -1, 1}, {false, 1, -1},
                                         {false, -1, -1}, {true, 1, 1},  {true, -1, 1},
                                         {true, 1, -1},  {true, -1, -1}};
  for (const Octant& o : kOctants) {
    // Visible local ranges: x along the pixel axis it maps to, y likewise.
    int64_t xlo, xhi, ylo, yhi;
    if (!o.swap) {
      local_range(c.x, o.sa, b.xmin, b.xmax, xlo, xhi);
      local_range(c.y, o.sb, b.ymin, b.ymax, ylo, yhi);
    } else {
      local_range(c.y, o.sb, b.ymin, b.ymax, xlo, xhi);
      local_range(c.x, o.sa, b.xmin, b.xmax, ylo, yhi);
    }
    xlo = std::max<int64_t>(xlo, 0);
    xhi = std::min<int64_t>(xhi, r);
    if (xlo > xhi || yhi < 0) continue;
    // y(x) is non-increasing: skip the columns whose y is still above the visible range.
    int64_t a = xlo, e = xhi + 1;
    while (a < e) {
      int64_t m = a + (e - a) / 2;
      if (circle_y(m, r) <= yhi) e = m;
      else a = m + 1;
    }
    int64_t x = a;
    if (x > xhi) continue;
    int64_t y = circle_y(x, r);
    if (x > y) continue;  // past the octant's end (x <= y)
    // Decision variable for the midpoint (x + 1, y − 1/2): d = (x+1)² + y² − y − r².
    int64_t d = int64_t(i128(x + 1) * (x + 1) + i128(y) * y - y - i128(r) * r);
    for (; x <= xhi && x <= y; ++x) {
      if (y < ylo) break;  // y only falls from here on
      // Mirror images that coincide with another octant's (on an axis or the diagonal) skip.
      bool dup = (x == 0 && o.sa < 0 && !o.swap) || (x == 0 && o.sb < 0 && o.swap) ||
                 (x == y && o.swap);
      if (!dup && y <= yhi) {
        int64_t px = o.swap ? c.x + o.sa * y : c.x + o.sa * x;
        int64_t py = o.swap ? c.y + o.sb * x : c.y + o.sb * y;
        plot(int(px), int(py));
      }
      if (d < 0) {
        d += 2 * x + 3;
      } else {
        d += 2 * (x - y) + 5;
        --y;
      }
    }
  }
}

void midpoint_ellipse(IPoint c, int64_t a, int64_t b, const Bounds& bd, PixelFn plot) {
  CGPIPE_CHECK(a >= 0 && b >= 0 && a <= kMaxEllipseRadius && b <= kMaxEllipseRadius);
  CGPIPE_CHECK(c.x >= -kMaxCoord && c.x <= kMaxCoord && c.y >= -kMaxCoord && c.y <= kMaxCoord);
  if (bd.empty()) return;
  if (c.x + a < bd.xmin || c.x - a > bd.xmax || c.y + b < bd.ymin || c.y - b > bd.ymax) return;
  for (int sa : {1, -1})
    for (int sb : {1, -1}) {
      // This quadrant's box: x in c.x + sa·[0, a], y in c.y + sb·[0, b].
      int64_t qx0 = std::min(c.x, c.x + sa * a), qx1 = std::max(c.x, c.x + sa * a);
      int64_t qy0 = std::min(c.y, c.y + sb * b), qy1 = std::max(c.y, c.y + sb * b);
      if (qx1 < bd.xmin || qx0 > bd.xmax || qy1 < bd.ymin || qy0 > bd.ymax) continue;
      auto put = [&](int64_t x, int64_t y) {
        // Points on an axis belong to the positive quadrant only (no double plotting).
        if ((x == 0 && sa < 0) || (y == 0 && sb < 0)) return;
        int64_t px = c.x + sa * x, py = c.y + sb * y;
        if (bd.contains(px, py)) plot(int(px), int(py));
      };
      if (b == 0) {  // degenerate: the horizontal segment
        for (int64_t x = 0; x <= a; ++x) put(x, 0);
        continue;
      }
      const i128 a2 = i128(a) * a, b2 = i128(b) * b;
      int64_t x = 0, y = b;
      i128 d1 = 4 * b2 - 4 * a2 * b + a2;  // 4·F(1, b − 1/2)
      put(x, y);
      while (a2 * (2 * y - 1) > 2 * b2 * (x + 1)) {  // region 1: slope magnitude < 1
        if (d1 < 0) {
          d1 += 4 * b2 * (2 * x + 3);
        } else {
          d1 += 4 * b2 * (2 * x + 3) + 4 * a2 * (2 - 2 * y);
          --y;
        }
        ++x;
        put(x, y);
      }
      i128 d2 = b2 * (2 * x + 1) * (2 * x + 1) + 4 * a2 * (y - 1) * (y - 1) - 4 * a2 * b2;
      while (y > 0) {  // region 2: steps in y
        if (d2 < 0) {
          d2 += 4 * b2 * (2 * x + 2) + 4 * a2 * (3 - 2 * y);
          ++x;
        } else {
          d2 += 4 * a2 * (3 - 2 * y);
        }
        --y;
        put(x, y);
      }
    }
}

}  // namespace cgpipe::raster2d
