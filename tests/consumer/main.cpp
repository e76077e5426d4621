// Uses the installed library: clips a segment and draws it, checking the results.
#include <cstdio>

#include "cgpipe/clip/line_clip.hpp"
#include "cgpipe/core/transform2d.hpp"

int main() {
  using namespace cgpipe;
  auto s = clip::liang_barsky({{-5, 5}, {15, 5}}, {0, 0, 10, 10});
  if (!s || s->p0.x != 0 || s->p1.x != 10) return 1;
  Vec2d p = xform2d::apply(xform2d::rotate(90), {1, 0});
  if (p.x != 0 || p.y != 1) return 1;
  std::puts("consumer: ok");
  return 0;
}
