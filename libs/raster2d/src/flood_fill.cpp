// Span flood fill: pop a seed, extend it left and right to the whole run of target-colored
// pixels in its row, paint the run, and push one seed per target run found in the rows above
// and below (over the run, widened by one pixel each side for 8-connectivity). Every pixel is
// painted once; the stack lives on the heap.
#include "cgpipe/raster2d/flood_fill.hpp"

#include <algorithm>
#include <vector>

#include "cgpipe/core/check.hpp"

namespace cgpipe::raster2d {

int64_t flood_fill(ImageF& img, int64_t sx, int64_t sy, std::span<const float> color,
                   const FloodFillOptions& opt) {
  CGPIPE_CHECK(opt.connectivity == 4 || opt.connectivity == 8);
  const int nc = img.channels();
  CGPIPE_CHECK(int(color.size()) == nc);
  Bounds b = Bounds::image(img.width(), img.height());
  if (!opt.bounds.empty()) {
    b.xmin = std::max(b.xmin, opt.bounds.xmin);
    b.ymin = std::max(b.ymin, opt.bounds.ymin);
    b.xmax = std::min(b.xmax, opt.bounds.xmax);
    b.ymax = std::min(b.ymax, opt.bounds.ymax);
  }
  if (b.empty() || !b.contains(sx, sy)) return 0;
  float target[4];
  CGPIPE_CHECK(nc <= 4);
  std::copy_n(img.pixel(int(sx), int(sy)), nc, target);
  if (std::equal(target, target + nc, color.begin())) return 0;
  auto matches = [&](int x, int y) {
    const float* p = img.pixel(x, y);
    for (int c = 0; c < nc; ++c)
      if (p[c] != target[c]) return false;
    return true;
  };
  const int xmin = int(b.xmin), xmax = int(b.xmax), ymin = int(b.ymin), ymax = int(b.ymax);
  const int widen = opt.connectivity == 8 ? 1 : 0;
  struct Seed {
    int x, y;
  };
  std::vector<Seed> stack;
  stack.push_back({int(sx), int(sy)});
  int64_t painted = 0;
  while (!stack.empty()) {
    Seed s = stack.back();
    stack.pop_back();
    if (!matches(s.x, s.y)) continue;  // painted since it was pushed
    int l = s.x, r = s.x;
    while (l > xmin && matches(l - 1, s.y)) --l;
    while (r < xmax && matches(r + 1, s.y)) ++r;
    for (int x = l; x <= r; ++x) std::copy(color.begin(), color.end(), img.pixel(x, s.y));
    painted += r - l + 1;
    const int a = std::max(l - widen, xmin), e = std::min(r + widen, xmax);
    for (int ny : {s.y - 1, s.y + 1}) {
      if (ny < ymin || ny > ymax) continue;
      bool in_run = false;
      for (int x = a; x <= e; ++x) {
        bool m = matches(x, ny);
        if (m && !in_run) stack.push_back({x, ny});
        in_run = m;
      }
    }
  }
  return painted;
}

}  // namespace cgpipe::raster2d
