// Tessellation of the analytic primitives: parametric grids (longitude/latitude, angle/height,
// two angles, lattice faces) turned into indexed triangles. Positions are generated once per
// surface point so closed primitives come out closed; attributes that differ across a seam
// or crease go through per-corner index streams.
#include "cgpipe/scene/primitives.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "cgpipe/core/error.hpp"

namespace cgpipe::scene {

using mesh::Binding;
using mesh::IndexedMesh;

namespace {

constexpr float kTwoPi = 6.283185307179586f;

int clamp_level(int n) { return std::clamp(n, kMinTessellation, kMaxTessellation); }

// Appends a triangle with per-corner normal and UV indices (only the streams that are
// PerCorner receive an entry).
struct Builder {
  IndexedMesh m;
  void tri(uint32_t a, uint32_t b, uint32_t c) {
    m.face_vertices.insert(m.face_vertices.end(), {a, b, c});
    m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
  }
  void corner_attrs(std::initializer_list<uint32_t> normal_idx, std::initializer_list<uint32_t> uv_idx) {
    if (m.normals.binding == Binding::PerCorner)
      m.normals.indices.insert(m.normals.indices.end(), normal_idx);
    if (m.uvs.binding == Binding::PerCorner) m.uvs.indices.insert(m.uvs.indices.end(), uv_idx);
  }
};

glm::vec3 ring_dir(const glm::mat3& f, float phi) { return std::cos(phi) * f[0] + std::sin(phi) * f[1]; }

}  // namespace

glm::mat3 frame_from_axis(glm::vec3 axis) {
  glm::vec3 a = glm::normalize(axis);
  // Reference -z makes t = +x for axis +y; near the z axis, fall back to +x as reference.
  glm::vec3 ref = std::fabs(a.z) < 0.999f ? glm::vec3(0, 0, -1) : glm::vec3(1, 0, 0);
  glm::vec3 t = glm::normalize(glm::cross(ref, a));
  glm::vec3 b = glm::cross(a, t);
  return glm::mat3(t, b, a);
}

IndexedMesh tessellate(const Sphere& s, int level) {
  const int n = clamp_level(level), rings = std::max(2, n / 2);
  const glm::mat3 f = frame_from_axis({0, 1, 0});
  Builder b;
  IndexedMesh& m = b.m;
  m.normals.binding = Binding::PerVertex;
  m.uvs.binding = Binding::PerCorner;
  auto add = [&](glm::vec3 dir) {
    m.positions.push_back(s.center + s.radius * dir);
    m.normals.values.push_back(dir);
  };
  add(-f[2]);  // south pole: vertex 0
  for (int k = 1; k < rings; ++k) {
    float theta = -0.5f * glm::pi<float>() + glm::pi<float>() * float(k) / float(rings);
    for (int j = 0; j < n; ++j)
      add(std::cos(theta) * ring_dir(f, kTwoPi * float(j) / float(n)) + std::sin(theta) * f[2]);
  }
  add(f[2]);  // north pole
  const uint32_t north = uint32_t(m.positions.size() - 1);
  auto vid = [&](int k, int j) { return uint32_t(1 + (k - 1) * n + (j % n)); };
  // UV pool: grid (k = 1..rings-1, j = 0..n), then pole corners.
  auto uv_grid = [&](int k, int j) { return uint32_t((k - 1) * (n + 1) + j); };
  for (int k = 1; k < rings; ++k)
    for (int j = 0; j <= n; ++j) m.uvs.values.push_back({float(j) / float(n), float(k) / float(rings)});
  const uint32_t uv_south = uint32_t(m.uvs.values.size());
  for (int j = 0; j < n; ++j) m.uvs.values.push_back({(float(j) + 0.5f) / float(n), 0.0f});
  const uint32_t uv_north = uint32_t(m.uvs.values.size());
  for (int j = 0; j < n; ++j) m.uvs.values.push_back({(float(j) + 0.5f) / float(n), 1.0f});

  for (int j = 0; j < n; ++j) {
    b.tri(0, vid(1, j + 1), vid(1, j));
    b.corner_attrs({}, {uv_south + uint32_t(j), uv_grid(1, j + 1), uv_grid(1, j)});
  }
  for (int k = 1; k + 1 < rings; ++k)
    for (int j = 0; j < n; ++j) {
      b.tri(vid(k, j), vid(k, j + 1), vid(k + 1, j + 1));
      b.corner_attrs({}, {uv_grid(k, j), uv_grid(k, j + 1), uv_grid(k + 1, j + 1)});
      b.tri(vid(k, j), vid(k + 1, j + 1), vid(k + 1, j));
      b.corner_attrs({}, {uv_grid(k, j), uv_grid(k + 1, j + 1), uv_grid(k + 1, j)});
    }
  for (int j = 0; j < n; ++j) {
    b.tri(vid(rings - 1, j), vid(rings - 1, j + 1), north);
    b.corner_attrs({}, {uv_grid(rings - 1, j), uv_grid(rings - 1, j + 1), uv_north + uint32_t(j)});
  }
  return m;
}

IndexedMesh tessellate(const Box& box, int level) {
  const int n = std::max(1, clamp_level(level) / 8);
  Builder b;
  IndexedMesh& m = b.m;
  m.normals.binding = Binding::PerCorner;
  m.uvs.binding = Binding::PerCorner;
  std::unordered_map<uint64_t, uint32_t> lattice;
  const glm::vec3 ext = box.max - box.min;
  auto vertex = [&](int i, int j, int k) {
    uint64_t key = (uint64_t(i) * uint64_t(n + 1) + uint64_t(j)) * uint64_t(n + 1) + uint64_t(k);
    auto [it, inserted] = lattice.try_emplace(key, uint32_t(m.positions.size()));
    if (inserted) {
      // Exact at the extremes (i == n gives max, not min + ext * 1 rounded).
      auto coord = [&](int c, int axis) {
        return c == n ? box.max[axis] : box.min[axis] + ext[axis] * (float(c) / float(n));
      };
      m.positions.push_back({coord(i, 0), coord(j, 1), coord(k, 2)});
    }
    return it->second;
  };
  // Per face: outward normal and the lattice point of face coordinates (a, b) in 0..n.
  struct Face {
    glm::vec3 normal;
    int (*map)(int a, int b, int n, int axis);
  };
  static const Face kFaces[6] = {
      {{1, 0, 0}, [](int a, int c, int nn, int ax) { return ax == 0 ? nn : ax == 1 ? c : nn - a; }},
      {{-1, 0, 0}, [](int a, int c, int, int ax) { return ax == 0 ? 0 : ax == 1 ? c : a; }},
      {{0, 1, 0}, [](int a, int c, int nn, int ax) { return ax == 0 ? a : ax == 1 ? nn : nn - c; }},
      {{0, -1, 0}, [](int a, int c, int, int ax) { return ax == 0 ? a : ax == 1 ? 0 : c; }},
      {{0, 0, 1}, [](int a, int c, int nn, int ax) { return ax == 0 ? a : ax == 1 ? c : nn; }},
      {{0, 0, -1}, [](int a, int c, int nn, int ax) { return ax == 0 ? nn - a : ax == 1 ? c : 0; }},
  };
  for (int fi = 0; fi < 6; ++fi) {
    const Face& face = kFaces[fi];
    const uint32_t normal = uint32_t(m.normals.values.size());
    m.normals.values.push_back(face.normal);
    const uint32_t uv0 = uint32_t(m.uvs.values.size());
    for (int c = 0; c <= n; ++c)
      for (int a = 0; a <= n; ++a) m.uvs.values.push_back({float(a) / float(n), float(c) / float(n)});
    auto v = [&](int a, int c) { return vertex(face.map(a, c, n, 0), face.map(a, c, n, 1), face.map(a, c, n, 2)); };
    auto uv = [&](int a, int c) { return uv0 + uint32_t(c * (n + 1) + a); };
    for (int c = 0; c < n; ++c)
      for (int a = 0; a < n; ++a) {
        b.tri(v(a, c), v(a + 1, c), v(a + 1, c + 1));
        b.corner_attrs({normal, normal, normal}, {uv(a, c), uv(a + 1, c), uv(a + 1, c + 1)});
        b.tri(v(a, c), v(a + 1, c + 1), v(a, c + 1));
        b.corner_attrs({normal, normal, normal}, {uv(a, c), uv(a + 1, c + 1), uv(a, c + 1)});
      }
  }
  return m;
}

IndexedMesh tessellate(const Cylinder& cyl, int level) {
  const int n = clamp_level(level), hs = std::max(1, n / 8), rings = std::max(1, n / 16);
  const glm::mat3 f = frame_from_axis(cyl.axis);
  Builder b;
  IndexedMesh& m = b.m;
  m.normals.binding = Binding::PerCorner;
  m.uvs.binding = Binding::PerCorner;
  std::vector<glm::vec3> dirs(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) dirs[size_t(j)] = ring_dir(f, kTwoPi * float(j) / float(n));
  // Side vertices (h, j), h = 0..hs.
  for (int h = 0; h <= hs; ++h)
    for (int j = 0; j < n; ++j)
      m.positions.push_back(cyl.base + cyl.radius * dirs[size_t(j)] + (cyl.height * float(h) / float(hs)) * f[2]);
  auto side = [&](int h, int j) { return uint32_t(h * n + (j % n)); };
  // Side normals: one per column; side UVs: (n + 1) x (hs + 1).
  for (int j = 0; j < n; ++j) m.normals.values.push_back(dirs[size_t(j)]);
  const uint32_t uv_side = 0;
  for (int h = 0; h <= hs; ++h)
    for (int j = 0; j <= n; ++j) m.uvs.values.push_back({float(j) / float(n), float(h) / float(hs)});
  auto suv = [&](int h, int j) { return uv_side + uint32_t(h * (n + 1) + j); };
  for (int h = 0; h < hs; ++h)
    for (int j = 0; j < n; ++j) {
      uint32_t n0 = uint32_t(j), n1 = uint32_t((j + 1) % n);
      b.tri(side(h, j), side(h, j + 1), side(h + 1, j + 1));
      b.corner_attrs({n0, n1, n1}, {suv(h, j), suv(h, j + 1), suv(h + 1, j + 1)});
      b.tri(side(h, j), side(h + 1, j + 1), side(h + 1, j));
      b.corner_attrs({n0, n1, n0}, {suv(h, j), suv(h + 1, j + 1), suv(h + 1, j)});
    }
  // Caps: center, interior rings r = 1..rings-1, outer ring = the side's rim.
  for (int cap = 0; cap < 2; ++cap) {
    const bool top = cap == 1;
    const glm::vec3 center = top ? cyl.base + cyl.height * f[2] : cyl.base;
    const uint32_t normal = uint32_t(m.normals.values.size());
    m.normals.values.push_back(top ? f[2] : -f[2]);
    const uint32_t c_vertex = uint32_t(m.positions.size());
    m.positions.push_back(center);
    for (int r = 1; r < rings; ++r)
      for (int j = 0; j < n; ++j)
        m.positions.push_back(center + (cyl.radius * float(r) / float(rings)) * dirs[size_t(j)]);
    auto ring = [&](int r, int j) {
      if (r == rings) return side(top ? hs : 0, j);
      return c_vertex + 1 + uint32_t((r - 1) * n + (j % n));
    };
    // UVs per vertex of the cap (center + rings * n), seen from outside.
    const uint32_t uv_c = uint32_t(m.uvs.values.size());
    m.uvs.values.push_back({0.5f, 0.5f});
    for (int r = 1; r <= rings; ++r)
      for (int j = 0; j < n; ++j) {
        float rho = float(r) / float(rings);
        float x = rho * std::cos(kTwoPi * float(j) / float(n)), y = rho * std::sin(kTwoPi * float(j) / float(n));
        m.uvs.values.push_back({0.5f + 0.5f * x, 0.5f + 0.5f * (top ? y : -y)});
      }
    auto cuv = [&](int r, int j) { return r == 0 ? uv_c : uv_c + 1 + uint32_t((r - 1) * n + (j % n)); };
    for (int j = 0; j < n; ++j) {
      if (top) {
        b.tri(c_vertex, ring(1, j), ring(1, j + 1));
        b.corner_attrs({normal, normal, normal}, {cuv(0, 0), cuv(1, j), cuv(1, j + 1)});
      } else {
        b.tri(c_vertex, ring(1, j + 1), ring(1, j));
        b.corner_attrs({normal, normal, normal}, {cuv(0, 0), cuv(1, j + 1), cuv(1, j)});
      }
    }
    for (int r = 1; r < rings; ++r)
      for (int j = 0; j < n; ++j) {
        uint32_t a0 = ring(r, j), a1 = ring(r, j + 1), o0 = ring(r + 1, j), o1 = ring(r + 1, j + 1);
        uint32_t ua0 = cuv(r, j), ua1 = cuv(r, j + 1), uo0 = cuv(r + 1, j), uo1 = cuv(r + 1, j + 1);
        if (top) {
          b.tri(o0, o1, a1);
          b.corner_attrs({normal, normal, normal}, {uo0, uo1, ua1});
          b.tri(o0, a1, a0);
          b.corner_attrs({normal, normal, normal}, {uo0, ua1, ua0});
        } else {
          b.tri(o0, a1, o1);
          b.corner_attrs({normal, normal, normal}, {uo0, ua1, uo1});
          b.tri(o0, a0, a1);
          b.corner_attrs({normal, normal, normal}, {uo0, ua0, ua1});
        }
      }
  }
  return m;
}

IndexedMesh tessellate(const Torus& t, int level) {
  const int n = clamp_level(level), tube = std::max(3, n / 2);
  const glm::mat3 f = frame_from_axis(t.axis);
  Builder b;
  IndexedMesh& m = b.m;
  m.normals.binding = Binding::PerVertex;
  m.uvs.binding = Binding::PerCorner;
  for (int i = 0; i < n; ++i) {
    glm::vec3 d = ring_dir(f, kTwoPi * float(i) / float(n));
    for (int k = 0; k < tube; ++k) {
      float theta = kTwoPi * float(k) / float(tube);
      glm::vec3 normal = std::cos(theta) * d + std::sin(theta) * f[2];
      m.positions.push_back(t.center + t.major * d + t.minor * normal);
      m.normals.values.push_back(normal);
    }
  }
  for (int i = 0; i <= n; ++i)
    for (int k = 0; k <= tube; ++k) m.uvs.values.push_back({float(i) / float(n), float(k) / float(tube)});
  auto v = [&](int i, int k) { return uint32_t((i % n) * tube + (k % tube)); };
  auto uv = [&](int i, int k) { return uint32_t(i * (tube + 1) + k); };
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < tube; ++k) {
      b.tri(v(i, k), v(i + 1, k), v(i + 1, k + 1));
      b.corner_attrs({}, {uv(i, k), uv(i + 1, k), uv(i + 1, k + 1)});
      b.tri(v(i, k), v(i + 1, k + 1), v(i, k + 1));
      b.corner_attrs({}, {uv(i, k), uv(i + 1, k + 1), uv(i, k + 1)});
    }
  return m;
}

IndexedMesh tessellate(const Plane& p, const PlaneExtent& extent, int level) {
  // The plane's grid has (2N)^2 cells: capped lower than the other primitives.
  const int n = std::min(clamp_level(level), 512);
  const glm::mat3 f = frame_from_axis(p.normal);
  IndexedMesh m;
  m.normals.binding = Binding::PerVertex;
  m.uvs.binding = Binding::PerVertex;
  std::vector<float> x(size_t(2 * n + 1));
  for (int k = -n; k <= n; ++k) {
    float r = float(k) / float(n);
    x[size_t(k + n)] = extent.half_size * r * std::fabs(r);
  }
  for (int j = 0; j <= 2 * n; ++j)
    for (int i = 0; i <= 2 * n; ++i) {
      glm::vec3 q = extent.center + x[size_t(i)] * f[0] + x[size_t(j)] * f[1];
      m.positions.push_back(q);
      m.normals.values.push_back(f[2]);
      m.uvs.values.push_back({glm::dot(q - p.point, f[0]), glm::dot(q - p.point, f[1])});
    }
  const uint32_t row = uint32_t(2 * n + 1);
  m.face_vertices.reserve(size_t(2 * n) * size_t(2 * n) * 6);
  for (uint32_t j = 0; j < uint32_t(2 * n); ++j)
    for (uint32_t i = 0; i < uint32_t(2 * n); ++i) {
      uint32_t a = j * row + i, b = a + 1, c = a + 1 + row, d = a + row;
      m.face_vertices.insert(m.face_vertices.end(), {a, b, c, a, c, d});
      m.face_offsets.push_back(uint32_t(m.face_vertices.size() - 3));
      m.face_offsets.push_back(uint32_t(m.face_vertices.size()));
    }
  return m;
}

PlaneExtent plane_extent_for_camera(const Plane& p, const glm::mat4& object_from_world,
                                    glm::vec3 eye_world, float far_world) {
  glm::vec4 e = object_from_world * glm::vec4(eye_world, 1.0f);
  glm::vec3 eye = glm::vec3(e) / e.w;
  glm::vec3 nrm = glm::normalize(p.normal);
  PlaneExtent ext;
  ext.center = eye - glm::dot(eye - p.point, nrm) * nrm;
  // The Frobenius norm bounds the largest singular value: the square covers the far disk.
  glm::mat3 l(object_from_world);
  float stretch = std::sqrt(glm::dot(l[0], l[0]) + glm::dot(l[1], l[1]) + glm::dot(l[2], l[2]));
  ext.half_size = far_world * stretch;
  if (!std::isfinite(ext.half_size) || !(ext.half_size > 0.0f) || !std::isfinite(ext.center.x) ||
      !std::isfinite(ext.center.y) || !std::isfinite(ext.center.z))
    fail("plane: the camera gives no finite extent for the plane");
  return ext;
}

}  // namespace cgpipe::scene
