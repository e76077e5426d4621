// Stencil shadow volumes (shadows.hpp, "volume"): Crow 1977 (shadow volumes), Heidmann 1991
// (counting with the stencil buffer), Everitt & Kilgard, "Practical and Robust Stenciled
// Shadow Volumes for Hardware-Accelerated Rendering" (NVIDIA, 2002: z-fail / Carmack's
// reverse, caps, extrusion to infinity, depth clamping instead of far-plane clipping).
//
// Volume geometry. A mesh (in shadow_volume_masks: all the raster meshes of one scene
// object, which RasterScene splits by material) is welded by world position value
// (RasterMesh splits vertices at normal and uv seams) and checked to be closed and
// consistently oriented: every undirected edge has exactly two triangles traversing it in
// opposite directions (pinched vertices are fine). Each triangle faces the light or not
// (its plane against the light position, or its normal against a directional light's
// direction; edge-on counts as not facing).
// The volume is then the mesh with its back-facing part moved to infinity: the light-facing
// triangles as they are (near cap), each silhouette edge a→b of a light-facing triangle
// extruded to the quad (b, a, a∞, b∞) (sides), and the back-facing triangles at infinity
// (far cap), p∞ = (p - L, 0). A directional light's points at infinity are all the one
// point (d, 0): its sides are triangles (b, a, d) and it needs no far cap. Combinatorially
// every volume edge keeps exactly its two opposite triangles, so the volume is closed and
// oriented outward like the mesh.
//
// Counting (z-fail). The volumes are drawn through the camera's clip_from_world, clipped
// only against the near plane, w >= a tiny positive bound (points at infinity straight
// sideways have w = 0, as every point at infinity of an orthographic camera) and the guard
// band (homogeneous_clip.hpp always clips the far plane, hence a clipper of our own, built
// the same way: Sutherland-Hodgman, edges cut from a canonical end). The far plane is
// replaced by clamping the interpolated fragment depth to [0, 1] (GL_DEPTH_CLAMP), so the
// caps at infinity rasterize at depth 1. A fragment whose depth is >= the scene's (the
// depth test fails) counts +1 on back-facing and -1 on front-facing volume triangles; a
// pixel is in shadow where the sum is non-zero. Everything clipping
// removes lies in front of the nearest visible surface or off screen, where z-fail never
// counts: the camera may stand inside a volume. Pixels with nothing drawn (depth 1) are lit.
//
// Ties. Where the camera sees a light-facing triangle, the near cap lies exactly on the
// visible surface and must count (else every lit surface would be shadowed by its own cap).
// The near cap's vertices are transformed, snapped and interpolated with the very same float
// operations as render_depth's (world = (M·p).xyz / w, clip = C·(world, 1), window_from_clip,
// to_fixed, λ_i = E_i / 2A in float), so the depths are bit-identical and ">=" counts them;
// a bias of 2^-21 + slope/64 (window depth) on the scene depth absorbs what arithmetic
// differences remain (the far plane, clipped near caps).
//
// Work: per light, a parallel front end over chunks of volume triangles (transform, clip,
// divide, snap, setup, binning to 64x64 tiles, tiles the triangle misses rejected by its
// edge functions at the tile's corners) and a parallel back end over tiles, each counting in
// its own 64x64 int buffer over each row's exact span (scanline_span: the same coverage as
// the edge functions, the top-left rule included); integer sums, so the result does not
// depend on order or threads.
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <bit>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <span>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/rasterizer.hpp"
#include "cgpipe/raster/shadows.hpp"

namespace cgpipe::raster {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

// A mesh welded by position value, with each half-edge's twin: the part of a volume that
// does not depend on the light, built once per mesh per shadow_volume_masks call.
struct Topology {
  bool closed = false;
  std::vector<glm::vec3> world;  // welded vertices in world space
  std::vector<uint32_t> tris;    // welded ids, three per triangle, counter-clockwise from outside in world space
  std::vector<uint32_t> twin;    // per half-edge 3t + k (v[k] -> v[k+1]): the opposite half-edge
};

// `meshes`: the raster meshes of one scene object (it is split by material), together.
Topology build_topology(std::span<const RasterMesh* const> meshes) {
  Topology t;
  // World positions of all the meshes' vertices, exactly as render_depth transforms them
  // (so the near cap's depths match its bit for bit).
  size_t nv = 0, ni = 0;
  for (const RasterMesh* m : meshes) {
    nv += m->positions.size();
    ni += m->indices.size();
    if (m->indices.size() % 3 != 0) return t;
    for (uint32_t i : m->indices)
      if (i >= m->positions.size()) return t;
  }
  if (ni == 0 || nv >= size_t(kNone)) return t;
  std::vector<glm::vec3> P;
  P.reserve(nv);
  for (const RasterMesh* m : meshes)
    for (const glm::vec3& p : m->positions) {
      const glm::vec4 w = m->world_from_object * glm::vec4(p, 1.0f);
      const glm::vec3 world = glm::vec3(w) / w.w;
      if (!std::isfinite(world.x) || !std::isfinite(world.y) || !std::isfinite(world.z)) return t;
      P.push_back(world);
    }

  // Weld: equal positions (compared as floats, so -0 == +0) become one vertex, numbered in
  // order of first use, through an open-addressing hash table of the (finite) positions.
  std::vector<uint32_t> weld(nv);
  {
    size_t cap = 16;
    while (cap < 2 * nv) cap *= 2;
    std::vector<uint32_t> table(cap, kNone);
    auto bits = [](float x) { return std::bit_cast<uint32_t>(x + 0.0f); };  // -0 + 0 = +0
    for (size_t v = 0; v < nv; ++v) {
      const glm::vec3 p = P[v];
      uint64_t h = (uint64_t(bits(p.x)) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(bits(p.y)) * 0xC2B2AE3D27D4EB4Full) ^
                   (uint64_t(bits(p.z)) * 0x165667B19E3779F9ull);
      h ^= h >> 29;
      size_t slot = size_t(h) & (cap - 1);
      while (table[slot] != kNone && t.world[table[slot]] != p) slot = (slot + 1) & (cap - 1);
      if (table[slot] == kNone) {
        table[slot] = uint32_t(t.world.size());
        t.world.push_back(p);
      }
      weld[v] = table[slot];
    }
  }

  t.tris.reserve(ni);
  size_t base = 0;
  for (const RasterMesh* m : meshes) {
    // A mirroring transform turns the winding: swap two corners so "counter-clockwise from
    // outside" holds in world space.
    const bool mirror = glm::determinant(glm::mat3(m->world_from_object)) < 0.0f;
    for (size_t f = 0; f + 2 < m->indices.size(); f += 3) {
      uint32_t a = weld[base + m->indices[f]], b = weld[base + m->indices[f + 1]], c = weld[base + m->indices[f + 2]];
      if (mirror) std::swap(b, c);
      // A triangle with a repeated vertex has no area and its two proper edges cancel: drop it.
      if (a == b || b == c || c == a) continue;
      t.tris.insert(t.tris.end(), {a, b, c});
    }
    base += m->positions.size();
  }
  const size_t nh = t.tris.size();
  if (nh == 0) return t;

  // Twins: bucket the half-edges by their lower vertex (counting sort), then within each
  // (small) bucket pair the equal upper vertices. Closed <=> every pair is exactly two
  // half-edges of opposite direction.
  const uint32_t nw = uint32_t(t.world.size());
  auto from = [&](size_t h) { return t.tris[h]; };
  // Each half-edge's lower and upper vertex, once (no index arithmetic in the sorts below).
  std::vector<uint32_t> lower(nh), higher(nh);
  for (size_t f = 0; f < nh; f += 3)
    for (size_t k = 0; k < 3; ++k) {
      const uint32_t a = t.tris[f + k], b = t.tris[f + (k == 2 ? 0 : k + 1)];
      lower[f + k] = std::min(a, b);
      higher[f + k] = std::max(a, b);
    }
  std::vector<uint32_t> start(size_t(nw) + 1, 0);
  for (size_t h = 0; h < nh; ++h) ++start[lower[h] + 1];
  for (uint32_t v = 0; v < nw; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> bucket(nh);
  {
    std::vector<uint32_t> fillp(start.begin(), start.end() - 1);
    for (size_t h = 0; h < nh; ++h) bucket[fillp[lower[h]]++] = uint32_t(h);
  }
  t.twin.assign(nh, kNone);
  for (uint32_t v = 0; v < nw; ++v) {
    uint32_t* b = bucket.data() + start[v];
    const uint32_t n = start[v + 1] - start[v];
    auto upper = [&](uint32_t h) { return higher[h]; };
    std::sort(b, b + n, [&](uint32_t x, uint32_t y) { return upper(x) != upper(y) ? upper(x) < upper(y) : x < y; });
    for (uint32_t i = 0; i < n; i += 2) {
      if (i + 1 >= n || upper(b[i]) != upper(b[i + 1]) || (i + 2 < n && upper(b[i + 2]) == upper(b[i])) ||
          from(b[i]) == from(b[i + 1]))
        return t;  // an edge with one face, three or more, or two of the same direction: open
      t.twin[b[i]] = b[i + 1];
      t.twin[b[i + 1]] = b[i];
    }
  }
  t.closed = true;
  return t;
}

ShadowVolume volume_of(const Topology& t, const LightSource& light) {
  ShadowVolume v;
  if (!t.closed || light.type == LightType::Ambient) return v;
  const bool directional = light.type == LightType::Directional;
  const glm::dvec3 L(light.position), D(light.direction);
  const size_t nt = t.tris.size() / 3;
  std::vector<uint8_t> front(nt);
  for (size_t f = 0; f < nt; ++f) {
    const glm::dvec3 a(t.world[t.tris[3 * f]]), b(t.world[t.tris[3 * f + 1]]), c(t.world[t.tris[3 * f + 2]]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    front[f] = (directional ? glm::dot(n, -D) : glm::dot(n, L - a)) > 0.0 ? 1 : 0;
  }
  // Vertices on first use: finite ones (p, 1), points at infinity (p - L, 0) or (d, 0).
  std::vector<uint32_t> fin(t.world.size(), kNone), inf(directional ? 0 : t.world.size(), kNone);
  uint32_t dir_vertex = kNone;
  auto finite = [&](uint32_t w) {
    if (fin[w] == kNone) {
      fin[w] = uint32_t(v.positions.size());
      v.positions.emplace_back(t.world[w], 1.0f);
    }
    return fin[w];
  };
  auto infinite = [&](uint32_t w) {
    if (directional) {
      if (dir_vertex == kNone) {
        dir_vertex = uint32_t(v.positions.size());
        v.positions.emplace_back(light.direction, 0.0f);
      }
      return dir_vertex;
    }
    if (inf[w] == kNone) {
      inf[w] = uint32_t(v.positions.size());
      v.positions.emplace_back(t.world[w] - light.position, 0.0f);
    }
    return inf[w];
  };
  v.indices.reserve(t.tris.size() + 64);
  for (size_t f = 0; f < nt; ++f) {
    const uint32_t* tri = &t.tris[3 * f];
    if (front[f]) {
      v.indices.insert(v.indices.end(), {finite(tri[0]), finite(tri[1]), finite(tri[2])});
      for (int k = 0; k < 3; ++k) {
        if (front[t.twin[3 * f + size_t(k)] / 3]) continue;
        // Silhouette edge a -> b (as the light-facing triangle runs it): the side quad runs
        // it b -> a, so it pairs with the near cap, and a∞ -> b∞ pairs with the far cap.
        const uint32_t a = tri[k], b = tri[(k + 1) % 3];
        ++v.silhouette_edges;
        if (directional) {
          v.indices.insert(v.indices.end(), {finite(b), finite(a), infinite(a)});
        } else {
          v.indices.insert(v.indices.end(), {finite(b), finite(a), infinite(a)});
          v.indices.insert(v.indices.end(), {finite(b), infinite(a), infinite(b)});
        }
      }
    } else if (!directional) {
      v.indices.insert(v.indices.end(), {infinite(tri[0]), infinite(tri[1]), infinite(tri[2])});
    }
  }
  return v;
}

// ---- clipping: near plane, w >= kMinW, guard band (no far plane: depth clamping) ------------

// Points at infinity seen straight sideways (w = 0) or by an orthographic camera are cut
// where w reaches this bound: far beyond the far plane (depth clamps to 1) and, unless the
// direction is within ~1e-18 of the viewing axis, beyond the guard band.
constexpr float kMinW = 0x1p-60f;
constexpr int kPlanes = 6;
constexpr int kMaxPoly = 3 + kPlanes;

inline float plane_distance(int k, const glm::vec4& p, float gx, float gy) {
  switch (k) {
    case 0: return p.w + p.z;  // near
    case 1: return p.w - kMinW;
    case 2: return gx * p.w + p.x;
    case 3: return gx * p.w - p.x;
    case 4: return gy * p.w + p.y;
    default: return gy * p.w - p.y;
  }
}

// Lexicographic order of clip points: an edge is always cut from the same end, so the two
// triangles sharing it get the same new vertex (no cracks, no double counts).
inline bool before(const glm::vec4& a, const glm::vec4& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  if (a.z != b.z) return a.z < b.z;
  return a.w < b.w;
}

// Sutherland-Hodgman in homogeneous space; returns the vertex count (0 or 3..9).
int clip_volume_triangle(const glm::vec4 tri[3], float gx, float gy, glm::vec4 out[kMaxPoly]) {
  unsigned codes[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(tri[i].x) || !std::isfinite(tri[i].y) || !std::isfinite(tri[i].z) || !std::isfinite(tri[i].w))
      return 0;
    for (int k = 0; k < kPlanes; ++k)
      if (!(plane_distance(k, tri[i], gx, gy) >= 0.0f)) codes[i] |= 1u << k;
  }
  if (codes[0] & codes[1] & codes[2]) return 0;
  const unsigned any = codes[0] | codes[1] | codes[2];
  if (any == 0) {
    for (int i = 0; i < 3; ++i) out[i] = tri[i];
    return 3;
  }
  glm::vec4 buf[2][kMaxPoly + 1];
  for (int i = 0; i < 3; ++i) buf[0][i] = tri[i];
  int n = 3, cur = 0;
  for (int k = 0; k < kPlanes; ++k) {
    if (!((any >> k) & 1u)) continue;
    const glm::vec4* in = buf[cur];
    glm::vec4* res = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const glm::vec4& p = in[i];
      const glm::vec4& q = in[(i + 1) % n];
      const float dp = plane_distance(k, p, gx, gy), dq = plane_distance(k, q, gx, gy);
      const bool pin = dp >= 0.0f, qin = dq >= 0.0f;
      if (pin) res[m++] = p;
      if (pin != qin) {
        const bool pf = before(p, q);
        const glm::vec4& a = pf ? p : q;
        const glm::vec4& b = pf ? q : p;
        const float da = pf ? dp : dq, db = pf ? dq : dp;
        res[m++] = a + (da / (da - db)) * (b - a);
      }
    }
    n = m;
    cur ^= 1;
    if (n < 3) return 0;
  }
  for (int i = 0; i < n; ++i) out[i] = buf[cur][i];
  return n;
}

// ---- counting ------------------------------------------------------------------------------

constexpr int kTile = 64;
constexpr int64_t kChunk = 4096;  // volume triangles per front-end chunk
constexpr float kGuardBandPixels = float(1 << 20);
constexpr double kConstBias = 0x1p-21;
constexpr double kSlopeBias = 1.0 / 64.0;

// A volume triangle set up in window space (counter-clockwise, fixed point).
struct VolumeTri {
  int32_t x[3], y[3];
  float z[3];   // window depth, not clamped (clamped per fragment)
  float bias;   // subtracted from the scene depth before the comparison
  int32_t step; // +1 back-facing, -1 front-facing
};

struct Chunk {
  std::vector<VolumeTri> tris;
  std::vector<uint64_t> bins;  // (tile << 32) | triangle, sorted
};

// Whether the triangle's coverage can meet the pixel centers of [x0, x1] x [y0, y1]: each
// edge function is linear, so if it is negative at the four extreme centers, no center of
// the rectangle is covered.
bool meets(const EdgeSetup& e, int x0, int y0, int x1, int y1) {
  const int64_t px[2] = {int64_t(x0) * kSubpixelOne + kSubpixelOne / 2, int64_t(x1) * kSubpixelOne + kSubpixelOne / 2};
  const int64_t py[2] = {int64_t(y0) * kSubpixelOne + kSubpixelOne / 2, int64_t(y1) * kSubpixelOne + kSubpixelOne / 2};
  for (int i = 0; i < 3; ++i) {
    const int64_t ex = e.a[i] >= 0 ? px[1] : px[0], ey = e.b[i] >= 0 ? py[1] : py[0];
    if (e.a[i] * ex + e.b[i] * ey + e.c[i] - e.bias[i] < 0) return false;
  }
  return true;
}

struct VolumeFrame {
  int width, height, tiles_x, tiles_y;
  Viewport viewport;
  float gx, gy;
  glm::mat4 clip_from_world;
};

void front_end(const VolumeFrame& f, const std::vector<ShadowVolume>& vols, const std::vector<uint64_t>& tri_begin,
               int64_t begin, int64_t end, Chunk& ch) {
  ch.tris.clear();
  ch.bins.clear();
  ch.tris.reserve(size_t(end - begin));
  ch.bins.reserve(size_t(end - begin) * 2);
  size_t m = size_t(std::upper_bound(tri_begin.begin(), tri_begin.end(), uint64_t(begin)) - tri_begin.begin()) - 1;
  glm::vec4 poly[kMaxPoly];
  int32_t wx[kMaxPoly], wy[kMaxPoly];
  float wz[kMaxPoly];
  for (int64_t g = begin; g < end; ++g) {
    while (uint64_t(g) >= tri_begin[m + 1]) ++m;
    const ShadowVolume& v = vols[m];
    const uint32_t* idx = &v.indices[3 * size_t(uint64_t(g) - tri_begin[m])];
    const glm::vec4 c[3] = {f.clip_from_world * v.positions[idx[0]], f.clip_from_world * v.positions[idx[1]],
                            f.clip_from_world * v.positions[idx[2]]};
    const int n = clip_volume_triangle(c, f.gx, f.gy, poly);
    for (int i = 0; i < n; ++i) {
      const glm::vec3 win = window_from_clip(f.viewport, poly[i]);
      wx[i] = to_fixed(win.x);
      wy[i] = to_fixed(win.y);
      wz[i] = win.z;
    }
    for (int k = 1; k + 1 < n; ++k) {
      FanTriangle t;
      if (!fan_triangle(wx, wy, k, t)) continue;
      const int32_t* const tx = t.x;
      const int32_t* const ty = t.y;
      const int* const sv = t.sv;
      const bool back = t.back;
      EdgeSetup e;
      if (!setup_edges(tx, ty, f.width, f.height, e)) continue;
      VolumeTri r;
      for (int j = 0; j < 3; ++j) {
        r.x[j] = tx[j];
        r.y[j] = ty[j];
        r.z[j] = wz[sv[j]];
      }
      // Depth slope of the window plane (as glPolygonOffset's m), for the bias.
      const double inv_one = 1.0 / double(kSubpixelOne);
      const double x1 = (tx[1] - tx[0]) * inv_one, y1 = (ty[1] - ty[0]) * inv_one;
      const double x2 = (tx[2] - tx[0]) * inv_one, y2 = (ty[2] - ty[0]) * inv_one;
      const double z1 = double(r.z[1]) - r.z[0], z2 = double(r.z[2]) - r.z[0];
      const double det = x1 * y2 - x2 * y1;
      const double slope = std::max(std::fabs((z1 * y2 - z2 * y1) / det), std::fabs((x1 * z2 - x2 * z1) / det));
      r.bias = float(std::min(kConstBias + kSlopeBias * slope, 1.0));
      r.step = back ? 1 : -1;
      const uint32_t ti = uint32_t(ch.tris.size());
      ch.tris.push_back(r);
      const int bx0 = e.xmin / kTile, bx1 = e.xmax / kTile, by0 = e.ymin / kTile, by1 = e.ymax / kTile;
      const bool single = bx0 == bx1 && by0 == by1;
      for (int by = by0; by <= by1; ++by)
        for (int bx = bx0; bx <= bx1; ++bx) {
          if (!single && !meets(e, std::max(e.xmin, bx * kTile), std::max(e.ymin, by * kTile),
                                std::min(e.xmax, (bx + 1) * kTile - 1), std::min(e.ymax, (by + 1) * kTile - 1)))
            continue;
          ch.bins.push_back((uint64_t(by * f.tiles_x + bx) << 32) | ti);
        }
    }
  }
  std::sort(ch.bins.begin(), ch.bins.end());
}

// Counts one tile for one light and sets `bit` in the masks of its shadowed pixels.
uint64_t back_end(const VolumeFrame& f, const std::vector<Chunk>& chunks, const DepthImage& depth, int tile,
                  uint32_t bit, uint32_t* mask) {
  const int tx0 = (tile % f.tiles_x) * kTile, ty0 = (tile / f.tiles_x) * kTile;
  const int tx1 = std::min(f.width, tx0 + kTile) - 1, ty1 = std::min(f.height, ty0 + kTile) - 1;
  std::array<int32_t, kTile * kTile> count;
  count.fill(0);
  uint64_t fragments = 0;
  const uint64_t key_lo = uint64_t(tile) << 32, key_hi = uint64_t(tile + 1) << 32;
  const float* const scene_depth = depth.depth.data();
  for (const Chunk& ch : chunks) {
    auto it = std::lower_bound(ch.bins.begin(), ch.bins.end(), key_lo);
    for (; it != ch.bins.end() && *it < key_hi; ++it) {
      const VolumeTri& r = ch.tris[uint32_t(*it & 0xffffffffu)];
      EdgeSetup e;
      if (!setup_edges(r.x, r.y, f.width, f.height, e)) continue;
      const float inv_area = float(1.0 / double(e.area2));
      const int x0 = std::max(e.xmin, tx0), x1 = std::min(e.xmax, tx1);
      const int y0 = std::max(e.ymin, ty0), y1 = std::min(e.ymax, ty1);
      if (x0 > x1 || y0 > y1) continue;
      // Volume triangles are often long slivers across many tiles: each row's exact span
      // (the same coverage as the edge functions) rather than every sample of the clamped
      // box; over a few rows scanline_span's three divisions per row, over more SpanWalk's
      // six once and additions after.
      const bool walk = y1 - y0 >= 3;
      std::optional<SpanWalk> span;
      if (walk) span.emplace(e, y0);
      for (int y = y0; y <= y1; ++y) {
        int xb, xe;
        if (walk) {
          span->span(&xb, &xe);
          span->next();
        } else {
          scanline_span(e, y, &xb, &xe);
        }
        xb = std::max(xb, x0);
        xe = std::min(xe, x1 + 1);
        if (xb >= xe) continue;
        fragments += uint64_t(xe - xb);
        const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
        const float* drow = scene_depth + size_t(y) * size_t(f.width);
        int32_t* crow = count.data() + size_t(y - ty0) * kTile;
        const int64_t row0 = e.b[0] * py + e.c[0], row1 = e.b[1] * py + e.c[1], row2 = e.b[2] * py + e.c[2];
        for (int x = xb; x < xe; ++x) {
          const int64_t px = int64_t(x) * kSubpixelOne + kSubpixelOne / 2;
          // λ_i = E_i / 2A in float, exactly as render_depth's fragment loop.
          const float l0 = float(e.a[0] * px + row0) * inv_area, l1 = float(e.a[1] * px + row1) * inv_area,
                      l2 = float(e.a[2] * px + row2) * inv_area;
          const float zf = std::clamp(l0 * r.z[0] + l1 * r.z[1] + l2 * r.z[2], 0.0f, 1.0f);
          if (zf >= drow[x] - r.bias) crow[x - tx0] += r.step;  // the depth test (less) fails: z-fail counts
        }
      }
    }
  }
  for (int y = ty0; y <= ty1; ++y)
    for (int x = tx0; x <= tx1; ++x) {
      const size_t p = size_t(y) * size_t(f.width) + size_t(x);
      if (count[size_t(y - ty0) * kTile + size_t(x - tx0)] != 0 && scene_depth[p] < 1.0f) mask[p] |= bit;
    }
  return fragments;
}

}  // namespace

ShadowVolume shadow_volume(const RasterMesh& mesh, const LightSource& light) {
  const RasterMesh* one[1] = {&mesh};
  return volume_of(build_topology(one), light);
}


// One volume per scene object: its raster meshes (one per material) are closed together.
struct VolumeTopologies {
  std::vector<Topology> objects;
};

const VolumeTopologies& RasterScene::volume_topologies() const {
  // Built once even when frames of one scene render concurrently (the frame pool allows it).
  static std::mutex build;
  std::lock_guard lock(build);
  if (volumes_) return *volumes_;
  std::vector<std::vector<const RasterMesh*>> groups;
  {
    std::vector<uint32_t> by_object(meshes.size());
    std::iota(by_object.begin(), by_object.end(), 0u);
    std::stable_sort(by_object.begin(), by_object.end(),
                     [&](uint32_t a, uint32_t b) { return meshes[a].object < meshes[b].object; });
    for (size_t i = 0; i < by_object.size(); ++i) {
      const RasterMesh& m = meshes[by_object[i]];
      if (i == 0 || m.object != meshes[by_object[i - 1]].object) groups.emplace_back();
      groups.back().push_back(&m);
    }
  }
  auto v = std::make_shared<VolumeTopologies>();
  v->objects.resize(groups.size());
  parallel_for(int64_t(groups.size()), 1, [&](int64_t b, int64_t e) {
    for (int64_t m = b; m < e; ++m) v->objects[size_t(m)] = build_topology(groups[size_t(m)]);
  });
  volumes_ = std::move(v);
  return *volumes_;
}


std::vector<uint32_t> shadow_volume_masks(const RasterScene& scene, const glm::mat4& clip_from_world,
                                          const DepthImage& camera_depth, uint64_t* fill) {
  const int W = camera_depth.width, H = camera_depth.height;
  if (W <= 0 || H <= 0 || camera_depth.depth.size() != size_t(W) * size_t(H))
    fail("shadow volumes: the camera depth image is {}x{} with {} values", W, H, camera_depth.depth.size());
  if (fill) *fill = 0;
  std::vector<uint32_t> mask(size_t(W) * size_t(H), 0u);
  const std::vector<int> lights = shadow_lights(scene);
  if (lights.empty() || scene.meshes.empty()) return mask;

  const std::vector<Topology>& topo = scene.volume_topologies().objects;
  const size_t nm = topo.size();
  if (std::none_of(topo.begin(), topo.end(), [](const Topology& t) { return t.closed; })) return mask;

  VolumeFrame f;
  f.width = W;
  f.height = H;
  f.tiles_x = (W + kTile - 1) / kTile;
  f.tiles_y = (H + kTile - 1) / kTile;
  f.viewport = {0, 0, float(W), float(H), 0, 1};
  f.gx = 1.0f + 2.0f * kGuardBandPixels / float(W);
  f.gy = 1.0f + 2.0f * kGuardBandPixels / float(H);
  f.clip_from_world = clip_from_world;
  const int ntiles = f.tiles_x * f.tiles_y;

  std::vector<ShadowVolume> vols(nm);
  std::vector<Chunk> chunks;
  std::vector<uint64_t> tile_fill(static_cast<size_t>(ntiles));
  uint64_t total_fill = 0;
  for (size_t li = 0; li < lights.size(); ++li) {
    const LightSource& light = scene.lights[size_t(lights[li])];
    parallel_for(int64_t(nm), 1, [&](int64_t b, int64_t e) {
      for (int64_t m = b; m < e; ++m) vols[size_t(m)] = volume_of(topo[size_t(m)], light);
    });
    std::vector<uint64_t> tri_begin(nm + 1, 0);
    for (size_t m = 0; m < nm; ++m) tri_begin[m + 1] = tri_begin[m] + vols[m].indices.size() / 3;
    const int64_t ntri = int64_t(tri_begin[nm]);
    if (ntri == 0) continue;
    const int64_t nchunks = (ntri + kChunk - 1) / kChunk;
    chunks.resize(size_t(nchunks));
    parallel_for(nchunks, 1, [&](int64_t b, int64_t e) {
      for (int64_t c = b; c < e; ++c)
        front_end(f, vols, tri_begin, c * kChunk, std::min(ntri, (c + 1) * kChunk), chunks[size_t(c)]);
    });
    const uint32_t bit = 1u << li;
    parallel_for(ntiles, 1, [&](int64_t b, int64_t e) {
      for (int64_t t = b; t < e; ++t)
        tile_fill[size_t(t)] = back_end(f, chunks, camera_depth, int(t), bit, mask.data());
    });
    for (uint64_t v : tile_fill) total_fill += v;
  }
  if (fill) *fill = total_fill;
  return mask;
}

}  // namespace cgpipe::raster
