// Meshes with known topology, generated in code for the tests.
#pragma once

#include <cmath>
#include <numbers>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace cgpipe::mesh::test {

// Axis-aligned cube [-h, h]^3 as six outward quads.
inline IndexedMesh cube(float h = 1.0f, glm::vec3 offset = glm::vec3(0.0f)) {
  IndexedMesh m;
  for (int i = 0; i < 8; ++i)
    m.add_vertex(offset + glm::vec3(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h));
  m.add_face({0, 2, 3, 1});  // -z
  m.add_face({4, 5, 7, 6});  // +z
  m.add_face({0, 1, 5, 4});  // -y
  m.add_face({2, 6, 7, 3});  // +y
  m.add_face({0, 4, 6, 2});  // -x
  m.add_face({1, 3, 7, 5});  // +x
  return m;
}

// Open n x m grid of quads in the xy plane (one boundary loop), optional attributes.
inline IndexedMesh grid(int n, int m, bool attributes = false) {
  IndexedMesh g;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) g.add_vertex({float(i) / n, float(j) / m, 0.1f * float((i * 7 + j * 3) % 5)});
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = uint32_t(j * (n + 1) + i);
      g.add_face({a, a + 1, a + uint32_t(n) + 2, a + uint32_t(n) + 1});
    }
  if (attributes) {
    g.normals.binding = g.uvs.binding = g.colors.binding = Binding::PerVertex;
    for (uint32_t v = 0; v < g.num_vertices(); ++v) {
      glm::vec3 p = g.positions[v];
      g.normals.values.push_back(glm::vec3(0.0f, 0.6f, 0.8f));
      g.uvs.values.push_back({p.x, p.y});
      g.colors.values.push_back({p.x, p.y, 1.0f - p.x});
    }
  }
  return g;
}

// Torus of n x m quads (major radius R, minor r): genus 1.
inline IndexedMesh torus(int n, int m, float R = 2.0f, float r = 0.5f, glm::vec3 offset = glm::vec3(0.0f)) {
  IndexedMesh t;
  const float tau = 2.0f * std::numbers::pi_v<float>;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      float u = tau * float(i) / float(n), v = tau * float(j) / float(m);
      t.add_vertex(offset + glm::vec3((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                                      r * std::sin(v)));
    }
  auto id = [&](int i, int j) { return uint32_t(((i + n) % n) * m + (j + m) % m); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) t.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return t;
}

// Latitude-longitude sphere: triangles at the poles, quads elsewhere.
inline IndexedMesh uv_sphere(int slices, int stacks, float radius = 1.0f) {
  IndexedMesh s;
  const float pi = std::numbers::pi_v<float>;
  s.add_vertex({0, 0, radius});
  for (int k = 1; k < stacks; ++k)
    for (int i = 0; i < slices; ++i) {
      float th = pi * float(k) / float(stacks), ph = 2 * pi * float(i) / float(slices);
      s.add_vertex(radius * glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  uint32_t south = s.add_vertex({0, 0, -radius}).idx;
  auto id = [&](int k, int i) { return uint32_t(1 + (k - 1) * slices + (i % slices)); };
  for (int i = 0; i < slices; ++i) s.add_face({0, id(1, i), id(1, i + 1)});
  for (int k = 1; k + 1 < stacks; ++k)
    for (int i = 0; i < slices; ++i) s.add_face({id(k, i), id(k + 1, i), id(k + 1, i + 1), id(k, i + 1)});
  for (int i = 0; i < slices; ++i) s.add_face({id(stacks - 1, i), south, id(stacks - 1, i + 1)});
  return s;
}

// Icosahedron subdivided `levels` times, vertices projected to the sphere.
IndexedMesh icosphere(int levels, float radius = 1.0f);

// Appends b to a (vertex indices shifted).
inline void append(IndexedMesh& a, const IndexedMesh& b) {
  uint32_t base = a.num_vertices();
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (uint32_t f = 0; f < b.num_faces(); ++f) {
    std::vector<uint32_t> vs(b.face(FaceHandle(f)).begin(), b.face(FaceHandle(f)).end());
    for (uint32_t& v : vs) v += base;
    a.add_face(vs);
  }
}

// Two tori glued along a removed quad each: genus 2.
inline IndexedMesh double_torus() {
  IndexedMesh a = torus(12, 8), b = torus(12, 8, 2.0f, 0.5f, {5.0f, 0.0f, 0.0f});
  // Remove face 0 of each: (a0, a1, a2, a3).
  auto take = [](IndexedMesh& m, std::vector<uint32_t>& removed) {
    auto f0 = m.face(FaceHandle(0));
    removed.assign(f0.begin(), f0.end());
    IndexedMesh r;
    r.positions = m.positions;
    for (uint32_t f = 1; f < m.num_faces(); ++f) r.add_face(m.face(FaceHandle(f)));
    m = r;
  };
  std::vector<uint32_t> ra, rb;
  take(a, ra);
  take(b, rb);
  uint32_t base = a.num_vertices();
  IndexedMesh out = a;
  append(out, b);
  // Glue with reversed orientation: b's (a', b', c', d') -> a's (b, a, d, c).
  uint32_t target[4] = {ra[1], ra[0], ra[3], ra[2]};
  for (uint32_t& v : out.face_vertices)
    for (int k = 0; k < 4; ++k)
      if (v == base + rb[size_t(k)]) v = target[k];
  remove_unreferenced_vertices(out);
  return out;
}

// Möbius strip of n quads (non-orientable, one boundary loop).
inline IndexedMesh moebius(int n) {
  IndexedMesh m;
  const float tau = 2.0f * std::numbers::pi_v<float>;
  for (int i = 0; i < n; ++i) {
    float u = tau * float(i) / float(n);
    for (int s = -1; s <= 1; s += 2) {
      float w = 0.3f * float(s);
      m.add_vertex({(1 + w * std::cos(u / 2)) * std::cos(u), (1 + w * std::cos(u / 2)) * std::sin(u),
                    w * std::sin(u / 2)});
    }
  }
  auto t = [](int i) { return uint32_t(2 * i); };
  auto b = [](int i) { return uint32_t(2 * i + 1); };
  for (int i = 0; i + 1 < n; ++i) m.add_face({t(i), b(i), b(i + 1), t(i + 1)});
  m.add_face({t(n - 1), b(n - 1), t(0), b(0)});  // the half twist
  return m;
}

}  // namespace cgpipe::mesh::test
