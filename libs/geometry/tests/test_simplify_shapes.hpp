// Test meshes for the geometry tests: icosphere, torus, height-field grid (optionally with a
// UV seam), noisy sphere; and small helpers (transform, face normals).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <functional>
#include <map>
#include <utility>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::geometry::test {

using mesh::IndexedMesh;

inline IndexedMesh icosphere(int levels, float radius = 1.0f) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                              {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                              {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<uint32_t> f = {0, 11, 5, 0, 5,  1,  0,  1,  7,  0,  7,  10, 0,  10, 11,
                             1, 5,  9, 5, 11, 4,  11, 10, 2,  10, 7,  6,  7,  1,  8,
                             3, 9,  4, 3, 4,  2,  3,  2,  6,  3,  6,  8,  3,  8,  9,
                             4, 9,  5, 2, 4,  11, 6,  2,  10, 8,  6,  7,  9,  8,  1};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(0.5f * (p[a] + p[b]));
      uint32_t i = uint32_t(p.size() - 1);
      mid[key] = i;
      return i;
    };
    std::vector<uint32_t> g;
    for (size_t i = 0; i < f.size(); i += 3) {
      uint32_t a = f[i], b = f[i + 1], c = f[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f = std::move(g);
  }
  IndexedMesh m;
  for (auto& q : p) m.positions.push_back(radius * glm::normalize(q));
  for (size_t i = 0; i < f.size(); i += 3) m.add_face({f[i], f[i + 1], f[i + 2]});
  return m;
}

inline IndexedMesh torus(int n, int m, float R = 2.0f, float r = 0.6f) {
  IndexedMesh t;
  const float kTau = 6.2831853f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      float u = kTau * float(i) / float(n), v = kTau * float(j) / float(m);
      t.positions.push_back({(R + r * std::cos(v)) * std::cos(u),
                             (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      t.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

// An n x n grid of squares over [0, 1]² (z = height(x, y)), triangulated, counter-clockwise
// seen from +z. With `seam`, per-corner UVs u = x (+ 10 right of x = 0.5), v = y: the column
// x = 0.5 is a UV seam (n even).
inline IndexedMesh grid(int n, const std::function<float(float, float)>& height = nullptr,
                        bool seam = false) {
  IndexedMesh g;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      float x = float(i) / float(n), y = float(j) / float(n);
      g.positions.push_back({x, y, height ? height(x, y) : 0.0f});
    }
  auto id = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
  if (seam) {
    g.uvs.binding = mesh::Binding::PerCorner;
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      // Alternate diagonals so the grid is not biased.
      uint32_t tris[2][3] = {{a, b, c}, {a, c, d}};
      if ((i + j) % 2) {
        tris[0][0] = a; tris[0][1] = b; tris[0][2] = d;
        tris[1][0] = b; tris[1][1] = c; tris[1][2] = d;
      }
      for (auto& t : tris) {
        g.add_face({t[0], t[1], t[2]});
        if (seam) {
          bool right = i >= n / 2;
          for (uint32_t v : t) {
            glm::vec3 p = g.positions[v];
            g.uvs.values.push_back({p.x + (right ? 10.0f : 0.0f), p.y});
            g.uvs.indices.push_back(uint32_t(g.uvs.values.size() - 1));
          }
        }
      }
    }
  return g;
}

// A sphere with radial noise (closed, irregular).
inline IndexedMesh noisy_sphere(int levels, float noise, uint64_t seed) {
  IndexedMesh m = icosphere(levels);
  Pcg32 rng(seed);
  for (auto& p : m.positions) p *= 1.0f + noise * (2 * rng.uniform_float() - 1);
  return m;
}

// The decimation benchmark's irregular noisy sphere at a smaller size: an icosphere whose
// vertices are jittered tangentially (irregular triangles) by `jitter` and radially by
// `radial` (relative, uniform in [-radial, radial]). The benchmark's 1.3M-triangle mesh is
// levels 8, jitter 0.002, radial 0.01; levels 5 with 8x the noise has the same shape relative
// to its triangles (faces tilted by up to ~80 degrees, many vertices spikes or pits).
inline IndexedMesh irregular_noisy_sphere(int levels, float jitter, float radial, uint64_t seed) {
  IndexedMesh m = icosphere(levels);
  Pcg32 rng(seed);
  for (auto& p : m.positions) {
    glm::vec3 j(rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f, rng.uniform_float() - 0.5f);
    p = glm::normalize(p + 2 * jitter * j);
    p *= 1.0f + radial * (2 * rng.uniform_float() - 1);
  }
  return m;
}

inline glm::dvec3 face_normal(const IndexedMesh& m, uint32_t f) {
  auto vs = m.face(mesh::FaceHandle(f));
  glm::dvec3 a(m.positions[vs[0]]), b(m.positions[vs[1]]), c(m.positions[vs[2]]);
  return glm::cross(b - a, c - a);
}

}  // namespace cgpipe::geometry::test
