// Sutherland-Hodgman over the six homogeneous planes; see homogeneous_clip.hpp.
#include "cgpipe/raster/homogeneous_clip.hpp"

#include <cmath>

namespace cgpipe::raster {
namespace {

constexpr int kPlanes = 6;

// Signed distance of p to plane k (inside >= 0): near z >= -w, far z <= w, then the sides.
inline float plane_distance(int k, const glm::vec4& p, const ClipVolume& vol) {
  switch (k) {
    case 0: return p.w + p.z;              // near
    case 1: return p.w - p.z;              // far
    case 2: return vol.guard_x * p.w + p.x;  // left
    case 3: return vol.guard_x * p.w - p.x;  // right
    case 4: return vol.guard_y * p.w + p.y;  // bottom
    default: return vol.guard_y * p.w - p.y; // top
  }
}

// A canonical order of two points (lexicographic on the clip coordinates), so that an edge
// is always interpolated from the same end.
inline bool before(const glm::vec4& a, const glm::vec4& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  if (a.z != b.z) return a.z < b.z;
  return a.w < b.w;
}

inline ClippedVertex intersect(int k, const ClippedVertex& p, const ClippedVertex& q, const ClipVolume& vol) {
  const ClippedVertex& a = before(p.clip, q.clip) ? p : q;
  const ClippedVertex& b = (&a == &p) ? q : p;
  float da = plane_distance(k, a.clip, vol), db = plane_distance(k, b.clip, vol);
  float t = da / (da - db);
  ClippedVertex r;
  r.clip = a.clip + t * (b.clip - a.clip);
  r.bary = a.bary + t * (b.bary - a.bary);
  return r;
}

}  // namespace

unsigned clip_outcode(const glm::vec4& p, const ClipVolume& vol) {
  unsigned code = 0;
  for (int k = 0; k < kPlanes; ++k)
    if (!(plane_distance(k, p, vol) >= 0.0f)) code |= 1u << k;
  return code;
}

int clip_triangle(const glm::vec4 tri[3], const ClipVolume& vol, ClippedVertex out[kMaxClippedVertices]) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(tri[i].x) || !std::isfinite(tri[i].y) || !std::isfinite(tri[i].z) ||
        !std::isfinite(tri[i].w))
      return 0;
  unsigned c0 = clip_outcode(tri[0], vol), c1 = clip_outcode(tri[1], vol), c2 = clip_outcode(tri[2], vol);
  ClippedVertex buf[2][kMaxClippedVertices + 1];
  const glm::vec3 corners[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i) buf[0][i] = {tri[i], corners[i]};
  int n = 3;
  if ((c0 | c1 | c2) == 0) {
    for (int i = 0; i < 3; ++i) out[i] = buf[0][i];
    return 3;
  }
  if (c0 & c1 & c2) return 0;  // all outside one plane
  int cur = 0;
  for (int k = 0; k < kPlanes; ++k) {
    if (!(((c0 | c1 | c2) >> k) & 1u)) continue;
    const ClippedVertex* in = buf[cur];
    ClippedVertex* res = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const ClippedVertex& p = in[i];
      const ClippedVertex& q = in[(i + 1) % n];
      float dp = plane_distance(k, p.clip, vol), dq = plane_distance(k, q.clip, vol);
      bool pin = dp >= 0.0f, qin = dq >= 0.0f;
      if (pin) res[m++] = p;
      if (pin != qin) res[m++] = intersect(k, p, q, vol);
    }
    n = m;
    cur ^= 1;
    if (n < 3) return 0;
  }
  for (int i = 0; i < n; ++i) out[i] = buf[cur][i];
  return n;
}

}  // namespace cgpipe::raster
