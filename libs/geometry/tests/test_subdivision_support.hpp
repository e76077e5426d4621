// Test meshes and independent topology checks for the subdivision tests.
#pragma once

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "cgpipe/mesh/indexed_mesh.hpp"

namespace subdiv_test {

using cgpipe::mesh::IndexedMesh;

// (nx+1) x (ny+1) grid of points (i, j, height(i, j)); quads, or triangles split along the
// (i,j)-(i+1,j+1) diagonal (every interior vertex then has valence 6).
template <class H>
inline IndexedMesh grid(int nx, int ny, bool triangles, H height) {
  IndexedMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) m.add_vertex({float(i), float(j), float(height(i, j))});
  auto id = [&](int i, int j) { return uint32_t(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (triangles) {
        m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return m;
}

inline IndexedMesh cube(bool triangles) {
  IndexedMesh m;
  for (int i = 0; i < 8; ++i) m.add_vertex({i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f});
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    if (triangles) {
      m.add_face({f[0], f[1], f[2]});
      m.add_face({f[0], f[2], f[3]});
    } else {
      m.add_face({f[0], f[1], f[2], f[3]});
    }
  }
  return m;
}

// Torus of n x m quads (or triangles), genus 1.
inline IndexedMesh torus(int n, int mm, bool triangles) {
  IndexedMesh m;
  for (int j = 0; j < mm; ++j)
    for (int i = 0; i < n; ++i) {
      double u = 2 * std::numbers::pi * i / n, v = 2 * std::numbers::pi * j / mm;
      m.add_vertex({float((2 + std::cos(v)) * std::cos(u)), float((2 + std::cos(v)) * std::sin(u)),
                    float(std::sin(v))});
    }
  auto id = [&](int i, int j) { return uint32_t(((j + mm) % mm) * n + (i + n) % n); };
  for (int j = 0; j < mm; ++j)
    for (int i = 0; i < n; ++i) {
      if (triangles) {
        m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.add_face({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    }
  return m;
}

struct EdgeCounts {
  size_t edges = 0, boundary = 0;
  bool manifold = true;  // every edge used once or twice, twice in opposite directions
};

inline EdgeCounts count_edges(const IndexedMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto face = m.face(cgpipe::mesh::FaceHandle(f));
    for (size_t i = 0; i < face.size(); ++i) ++directed[{face[i], face[(i + 1) % face.size()]}];
  }
  EdgeCounts r;
  for (auto& [e, n] : directed) {
    if (n != 1) r.manifold = false;
    auto rev = directed.find({e.second, e.first});
    if (rev == directed.end()) {
      ++r.edges;
      ++r.boundary;
    } else if (e.first < e.second) {
      ++r.edges;
    }
  }
  return r;
}

// Boundary edges as directed pairs (a, b) of the faces' orientation.
inline std::vector<std::pair<uint32_t, uint32_t>> boundary_edges(const IndexedMesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto face = m.face(cgpipe::mesh::FaceHandle(f));
    for (size_t i = 0; i < face.size(); ++i) ++directed[{face[i], face[(i + 1) % face.size()]}];
  }
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (auto& [e, n] : directed)
    if (!directed.count({e.second, e.first})) out.push_back(e);
  return out;
}

// Nearest point distance (brute force).
inline double nearest(const std::vector<glm::vec3>& pts, const glm::vec3& q) {
  double best = 1e300;
  for (auto& p : pts) best = std::min(best, double(glm::length(p - q)));
  return best;
}

}  // namespace subdiv_test
