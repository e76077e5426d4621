// Tangent frames, bump and normal mapping, displacement mapping (mapping.hpp).
//
// Tangents follow the idea of Mikkelsen's "Simulation of Wrinkled Surfaces Revisited" (2008,
// the Mikktspace thesis): per-triangle dP/du, dP/dv from the uv deltas (Lengyel, "Computing
// Tangent Space Basis Vectors for an Arbitrary Mesh", 2001), projected into each corner's
// tangent plane, weighted by the corner angle, and pooled over every vertex with the same
// (position, normal, uv) value so split-but-equal vertices agree. Bump mapping is Blinn's
// "Simulation of Wrinkled Surfaces" (SIGGRAPH 1978) in its tangent-frame form; displacement is
// Cook's "Shade Trees" (SIGGRAPH 1984) with uniform 1:4 midpoint subdivision (the "dicing" of
// Cook, Carpenter, Catmull, "The Reyes Image Rendering Architecture", 1987, without the
// screen-space adaptivity).
#include "cgpipe/raster/mapping.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <utility>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"

namespace cgpipe::raster {
namespace {

// Hard ceiling on the triangles displacement produces, whatever the caller's budget: 2^26
// triangles are ~0.8 GB of indices plus the vertex arrays, the most a CPU frame can use.
constexpr uint64_t kMaxDisplacedTriangles = uint64_t(1) << 26;

// A float's bits for exact-value comparison, with -0 folded onto +0 (they compare equal and
// must weld together).
inline uint32_t value_bits(float f) { return f == 0.0f ? 0u : std::bit_cast<uint32_t>(f); }

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// v / |v|, or zero when v is zero or not finite.
glm::vec3 safe_normalize(glm::vec3 v) {
  float len = glm::length(v);
  return len > 0 && std::isfinite(len) ? v / len : glm::vec3(0);
}

// A deterministic unit vector perpendicular to n (n unit or zero): Gram-Schmidt of the axis
// n is least aligned with, so the result is far from degenerate.
glm::vec3 any_perpendicular(glm::vec3 n) {
  glm::vec3 a = n;
  a = glm::abs(a);
  glm::vec3 axis = a.x <= a.y && a.x <= a.z ? glm::vec3(1, 0, 0) : a.y <= a.z ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  glm::vec3 t = safe_normalize(axis - n * glm::dot(n, axis));
  return t == glm::vec3(0) ? glm::vec3(1, 0, 0) : t;
}

// Groups the indices 0..n-1 by an exact key of K words: group[i] == group[j] iff key(i) ==
// key(j). Open addressing over the key bits; groups are numbered in order of first
// occurrence, so the result does not depend on the hash.
template <size_t K, class KeyFn>
std::vector<uint32_t> group_by_value(size_t n, KeyFn key, uint32_t& num_groups) {
  std::vector<std::array<uint32_t, K>> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = key(i);
  const size_t cap = std::bit_ceil(std::max<size_t>(16, 2 * n));
  constexpr uint32_t kEmpty = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> table(cap, kEmpty);  // a representative index per slot
  std::vector<uint32_t> group(n);
  num_groups = 0;
  for (size_t i = 0; i < n; ++i) {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint32_t w : keys[i]) h = (h ^ w) * 0xBF58476D1CE4E5B9ull;
    h = (h ^ (h >> 30)) * 0x94D049BB133111EBull;  // splitmix64's finalizer: low bits from all bits
    h ^= h >> 31;
    for (size_t slot = size_t(h) & (cap - 1);; slot = (slot + 1) & (cap - 1)) {
      if (table[slot] == kEmpty) {
        table[slot] = uint32_t(i);
        group[i] = num_groups++;
        break;
      }
      if (keys[table[slot]] == keys[i]) {
        group[i] = group[table[slot]];
        break;
      }
    }
  }
  return group;
}

std::array<uint32_t, 3> position_key(glm::vec3 p) { return {value_bits(p.x), value_bits(p.y), value_bits(p.z)}; }

void check_indices(std::span<const uint32_t> indices, size_t num_vertices, const char* what) {
  if (indices.size() % 3 != 0) fail("{}: {} indices is not a whole number of triangles", what, indices.size());
  for (uint32_t i : indices)
    if (i >= num_vertices) fail("{}: vertex index {} out of range ({} vertices)", what, i, num_vertices);
}

// The longest edge of the mesh, squared (in double: huge coordinates must not overflow to a
// false "short"). NaN coordinates give NaN, which stops subdivision.
double max_edge_squared(const RasterMesh& m) {
  double best = 0;
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 a(m.positions[m.indices[i + size_t(k)]]), b(m.positions[m.indices[i + size_t((k + 1) % 3)]]);
      const glm::dvec3 d = b - a;
      double l2 = glm::dot(d, d);
      if (!(l2 <= best)) best = l2;  // NaN sticks
    }
  return best;
}

// One 1:4 midpoint subdivision. Each undirected edge (vertex pair) gets one midpoint vertex
// shared by both triangles on it. The two sides of a uv seam have different vertices at the
// same positions: their midpoints are computed from the endpoints in position order, so they
// come out bit-identical and the seam stays welded by position.
void subdivide_once(RasterMesh& m) {
  const size_t num_tris = m.indices.size() / 3;
  const size_t nv = m.positions.size();
  // The triangle edge slots 3t + k bucketed by their lower vertex (a counting sort), so each
  // undirected edge is found in one bucket in time linear in the mesh.
  std::vector<uint32_t> start(nv + 1, 0), slots(num_tris * 3);
  auto ends = [&](size_t e) {
    uint32_t a = m.indices[e], b = m.indices[e - e % 3 + (e % 3 + 1) % 3];
    return a < b ? std::pair(a, b) : std::pair(b, a);
  };
  for (size_t e = 0; e < slots.size(); ++e) ++start[ends(e).first + 1];
  for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t e = 0; e < slots.size(); ++e) slots[fill[ends(e).first]++] = uint32_t(e);
  }
  // Midpoints numbered by (lower vertex, first slot): deterministic. seen[b] == a + 1 marks
  // that edge (a, b) already has its midpoint, mid_of[b].
  std::vector<uint32_t> seen(nv, 0), mid_of(nv), mid(slots.size()), edge_of_new;
  edge_of_new.reserve(slots.size() / 2 + 3);
  for (size_t a = 0; a < nv; ++a)
    for (uint32_t k = start[a]; k < start[a + 1]; ++k) {
      const uint32_t b = ends(slots[k]).second;
      if (seen[b] != a + 1) {
        seen[b] = uint32_t(a + 1);
        mid_of[b] = uint32_t(nv + edge_of_new.size());
        edge_of_new.push_back(slots[k]);
      }
      mid[slots[k]] = mid_of[b];
    }
  if (nv + edge_of_new.size() > std::numeric_limits<uint32_t>::max()) fail("displacement: too many vertices");
  m.positions.resize(nv + edge_of_new.size());
  m.normals.resize(nv + edge_of_new.size());
  m.uvs.resize(nv + edge_of_new.size());
  parallel_for(int64_t(edge_of_new.size()), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      auto [a, b] = ends(edge_of_new[size_t(i)]);
      // Endpoints in position order, not index order: across a seam the two sides' vertex
      // indices need not be in the same order, their positions are.
      if (position_key(m.positions[b]) < position_key(m.positions[a])) std::swap(a, b);
      const size_t v = nv + size_t(i);
      m.positions[v] = (m.positions[a] + m.positions[b]) * 0.5f;
      m.normals[v] = safe_normalize(m.normals[a] + m.normals[b]);
      m.uvs[v] = (m.uvs[a] + m.uvs[b]) * 0.5f;
    }
  });
  std::vector<uint32_t> out(num_tris * 12);
  for (size_t t = 0; t < num_tris; ++t) {
    const uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
    const uint32_t ab = mid[3 * t], bc = mid[3 * t + 1], ca = mid[3 * t + 2];
    const uint32_t tri[12] = {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca};
    std::copy(tri, tri + 12, out.begin() + ptrdiff_t(12 * t));
  }
  m.indices = std::move(out);
}

}  // namespace

std::vector<glm::vec4> compute_tangents(std::span<const glm::vec3> positions, std::span<const glm::vec3> normals,
                                        std::span<const glm::vec2> uvs, std::span<const uint32_t> indices) {
  const size_t nv = positions.size();
  if (normals.size() != nv || uvs.size() != nv)
    fail("tangents: {} positions but {} normals and {} uvs (one each per vertex)", nv, normals.size(), uvs.size());
  check_indices(indices, nv, "tangents");

  // Weld by value: every vertex with the same position, normal and uv pools into one group.
  uint32_t num_groups = 0;
  std::vector<uint32_t> group = group_by_value<8>(
      nv,
      [&](size_t i) {
        const glm::vec3 &p = positions[i], &n = normals[i];
        const glm::vec2& uv = uvs[i];
        return std::array<uint32_t, 8>{value_bits(p.x), value_bits(p.y), value_bits(p.z), value_bits(n.x),
                                       value_bits(n.y), value_bits(n.z), value_bits(uv.x), value_bits(uv.y)};
      },
      num_groups);
  std::vector<glm::vec3> gnormal(num_groups, glm::vec3(0)), tacc(num_groups, glm::vec3(0)),
      bacc(num_groups, glm::vec3(0));
  for (size_t i = 0; i < nv; ++i) gnormal[group[i]] = safe_normalize(normals[i]);  // equal within a group

  // Per triangle, in parallel (the transcendental part): dP/du, dP/dv and the corner angles.
  struct Triangle {
    glm::vec3 dpdu, dpdv;
    float angle[3];
  };
  const size_t num_tris = indices.size() / 3;
  std::vector<Triangle> tris(num_tris);
  parallel_for(int64_t(num_tris), 4096, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f) {
      Triangle& tri = tris[size_t(f)];
      tri = Triangle{glm::vec3(0), glm::vec3(0), {0, 0, 0}};
      const uint32_t* v = &indices[3 * size_t(f)];
      const glm::vec3 e1 = positions[v[1]] - positions[v[0]], e2 = positions[v[2]] - positions[v[0]];
      const glm::vec2 d1 = uvs[v[1]] - uvs[v[0]], d2 = uvs[v[2]] - uvs[v[0]];
      const float det = d1.x * d2.y - d2.x * d1.y;
      if (!(det != 0) || !std::isfinite(det)) continue;  // degenerate uv: no direction to offer
      const float r = 1.0f / det;
      const glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) * r, dpdv = (e2 * d1.x - e1 * d2.x) * r;
      if (!finite(dpdu) || !finite(dpdv)) continue;
      tri.dpdu = dpdu;
      tri.dpdv = dpdv;
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 a = positions[v[(k + 1) % 3]] - positions[v[k]];
        const glm::vec3 c = positions[v[(k + 2) % 3]] - positions[v[k]];
        const float angle = std::atan2(glm::length(glm::cross(a, c)), glm::dot(a, c));  // 0 for a collapsed corner
        tri.angle[k] = angle > 0 && std::isfinite(angle) ? angle : 0.0f;
      }
    }
  });
  // Pooled per group in triangle order (serial: the sums must not depend on the threads).
  for (size_t f = 0; f < num_tris; ++f) {
    const Triangle& tri = tris[f];
    for (int k = 0; k < 3; ++k) {
      if (tri.angle[k] == 0) continue;
      const uint32_t g = group[indices[3 * f + size_t(k)]];
      const glm::vec3 n = gnormal[g];
      // Unit directions in the corner's tangent plane, so big and small triangles weigh by
      // angle only (Mikktspace), not by their uv scale.
      tacc[g] += safe_normalize(tri.dpdu - n * glm::dot(n, tri.dpdu)) * tri.angle[k];
      bacc[g] += safe_normalize(tri.dpdv - n * glm::dot(n, tri.dpdv)) * tri.angle[k];
    }
  }

  std::vector<glm::vec4> gt(num_groups);
  for (uint32_t g = 0; g < num_groups; ++g) {
    const glm::vec3 n = gnormal[g];
    glm::vec3 t = safe_normalize(tacc[g] - n * glm::dot(n, tacc[g]));  // Gram-Schmidt
    if (t == glm::vec3(0)) t = any_perpendicular(n);
    const float w = glm::dot(glm::cross(n, t), bacc[g]) < 0 ? -1.0f : 1.0f;
    gt[g] = glm::vec4(t, w);
  }
  std::vector<glm::vec4> out(nv);
  for (size_t i = 0; i < nv; ++i) out[i] = gt[group[i]];
  return out;
}

glm::vec3 bump_normal(const scene::Texture& height, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                      float scale, glm::vec3 n, glm::vec3 t, glm::vec3 b) {
  if (height.empty()) return n;
  // The level sample() reads (the finer one of a trilinear pair): its texel is the step.
  int level = 0;
  if (sampler.filter == scene::Filter::Trilinear && lambda > 0) {
    const int last = height.num_levels() - 1;
    level = lambda >= float(last) ? last : int(lambda);
  }
  const float ds = 1.0f / float(height.width(level)), dt = 1.0f / float(height.height(level));
  auto h = [&](float s, float tt) { return scene::sample(height, sampler, {s, tt}, lambda).x; };
  // A difference within rounding of the heights is no slope: a bilinear blend (1 - a) v + a v
  // of equal texels, or a box-filtered mip level of a constant, need not give back v exactly,
  // and a constant map must return n itself.
  auto difference = [](float hi, float lo) {
    const float d = hi - lo;
    return std::fabs(d) <= 1e-6f * std::max(std::fabs(hi), std::fabs(lo)) ? 0.0f : d;
  };
  // Central differences over two texels: per unit of s (and t), as the frame (t, b) is dP/ds.
  const float dhds = difference(h(st.x + ds, st.y), h(st.x - ds, st.y)) * (0.5f * float(height.width(level)));
  const float dhdt = difference(h(st.x, st.y + dt), h(st.x, st.y - dt)) * (0.5f * float(height.height(level)));
  if (dhds == 0 && dhdt == 0) return n;  // flat: n itself, not a renormalized copy
  const glm::vec3 tilted = n - scale * (dhds * t + dhdt * b);
  const glm::vec3 r = safe_normalize(tilted);
  return r == glm::vec3(0) ? n : r;
}

glm::vec3 normal_map_normal(const scene::Texture& nmap, const scene::Sampler& sampler, glm::vec2 st, float lambda,
                            glm::vec3 n, glm::vec3 t, glm::vec3 b) {
  if (nmap.empty()) return n;
  const glm::vec3 m = 2.0f * scene::sample(nmap, sampler, st, lambda) - 1.0f;
  if (m.x == 0 && m.y == 0 && m.z > 0) return n;  // the flat texel
  const glm::vec3 r = safe_normalize(m.x * t + m.y * b + m.z * n);
  return r == glm::vec3(0) ? n : r;
}

void displace_mesh(RasterMesh& mesh, const scene::Texture& height, const scene::Sampler& sampler, float scale,
                   float max_edge, uint64_t max_triangles) {
  if (!std::isfinite(scale)) fail("displacement_scale {} is not finite", scale);
  if (std::isnan(max_edge)) fail("displacement edge length is NaN");
  if (height.empty()) fail("displacement_map is empty");
  if (mesh.normals.size() != mesh.positions.size() || mesh.uvs.size() != mesh.positions.size())
    fail("displacement: {} positions but {} normals and {} uvs", mesh.positions.size(), mesh.normals.size(),
         mesh.uvs.size());
  check_indices(mesh.indices, mesh.positions.size(), "displacement");
  // Refuse up front (the mesh untouched) what would move a vertex to infinity: samples are
  // convex blends of texels, so |offset| <= |scale| max|texel| max|n| (midpoint normals are
  // unit), and a moved position stays below max|p| plus that.
  double max_h = 0, max_n = 1, max_p = 0;
  const ImageF& level0 = height.level(0);
  for (size_t i = 0; i < level0.size(); i += size_t(level0.channels()))  // the red channel
    max_h = std::max(max_h, double(std::fabs(level0.data()[i])));
  for (const glm::vec3& n : mesh.normals)
    if (finite(n)) max_n = std::max(max_n, double(glm::length(glm::dvec3(n))));
  for (const glm::vec3& p : mesh.positions)
    if (finite(p)) max_p = std::max({max_p, double(std::fabs(p.x)), double(std::fabs(p.y)), double(std::fabs(p.z))});
  if (!(max_p + std::fabs(double(scale)) * max_h * max_n < double(std::numeric_limits<float>::max())))
    fail("displacement_scale {} moves vertices out of float range", scale);

  // Dice: whole 1:4 levels (every edge halves, so the mesh stays conforming) while an edge is
  // too long and the next level fits the budget.
  const uint64_t budget = std::min(max_triangles, kMaxDisplacedTriangles);
  const double target2 = max_edge > 0 ? double(max_edge) * double(max_edge) : 0.0;
  while (mesh.num_triangles() > 0 && 4 * uint64_t(mesh.num_triangles()) <= budget && max_edge_squared(mesh) > target2)
    subdivide_once(mesh);

  const size_t nv = mesh.positions.size();
  // Heights from level 0 (bilinear): the dicing is in object space, there is no footprint.
  std::vector<glm::vec3> offset(nv);
  parallel_for(int64_t(nv), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const glm::vec3 n = mesh.normals[size_t(i)];
      const float h = scene::sample(height, sampler, mesh.uvs[size_t(i)], 0.0f).x;
      offset[size_t(i)] = finite(n) ? scale * (h * n) : glm::vec3(0);
    }
  });

  // One offset per position (the mean over the vertices there) so seams do not crack.
  uint32_t num_groups = 0;
  const std::vector<uint32_t> group =
      group_by_value<3>(nv, [&](size_t i) { return position_key(mesh.positions[i]); }, num_groups);
  std::vector<glm::dvec3> sum(num_groups, glm::dvec3(0));  // double: many copies cannot overflow
  std::vector<glm::vec3> first(num_groups);
  std::vector<uint32_t> count(num_groups, 0);
  std::vector<uint8_t> all_equal(num_groups, 1);
  for (size_t i = 0; i < nv; ++i) {
    const uint32_t g = group[i];
    if (count[g] == 0) first[g] = offset[i];
    else if (offset[i] != first[g]) all_equal[g] = 0;
    sum[g] += glm::dvec3(offset[i]);
    ++count[g];
  }
  // Equal offsets are taken as they are: (v + v + v) / 3 need not round back to v.
  for (uint32_t g = 0; g < num_groups; ++g)
    if (!all_equal[g]) first[g] = glm::vec3(sum[g] / double(count[g]));
  for (size_t i = 0; i < nv; ++i) mesh.positions[i] += first[group[i]];

  // Normals of the displaced surface: area-weighted face normals pooled per (original)
  // position, so both sides of a seam shade alike.
  std::vector<glm::vec3> acc(num_groups, glm::vec3(0));
  for (size_t f = 0; f + 2 < mesh.indices.size(); f += 3) {
    const uint32_t a = mesh.indices[f], b = mesh.indices[f + 1], c = mesh.indices[f + 2];
    const glm::vec3 fn = glm::cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    if (!finite(fn)) continue;
    acc[group[a]] += fn;
    acc[group[b]] += fn;
    acc[group[c]] += fn;
  }
  for (size_t i = 0; i < nv; ++i) {
    const glm::vec3 n = safe_normalize(acc[group[i]]);
    mesh.normals[i] = n == glm::vec3(0) ? safe_normalize(mesh.normals[i]) : n;  // flat spot: keep the old one
  }
  mesh.tangents.clear();
}

float default_displacement_edge(const RasterMesh& mesh) {
  glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
  for (const glm::vec3& p : mesh.positions)
    if (finite(p)) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  if (!(lo.x <= hi.x)) return 0.0f;  // no finite position
  const float d = glm::length(glm::dvec3(hi) - glm::dvec3(lo)) / 128.0;
  return std::isfinite(d) ? d : std::numeric_limits<float>::max();
}

}  // namespace cgpipe::raster
