// Topology on a sorted edge table: every face side becomes (min vertex, max vertex, use);
// sorting groups the sides of each undirected edge. Union-find over corners tells the fans
// around each vertex (vertex manifoldness, boundary loops); over faces, the components and,
// with a parity bit, whether the faces can be oriented consistently.
#include "cgpipe/mesh/topology.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace cgpipe::mesh {

namespace {

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Union-find with the parity of each element relative to its root (union by rank, no path
// compression, so parities stay simple: depth is O(log n)).
struct ParityUnionFind {
  std::vector<uint32_t> parent;
  std::vector<uint8_t> parity, rank;
  explicit ParityUnionFind(size_t n) : parent(n), parity(n, 0), rank(n, 0) {
    std::iota(parent.begin(), parent.end(), 0u);
  }
  uint32_t find(uint32_t x, uint8_t& p) const {
    p = 0;
    while (parent[x] != x) p ^= parity[x], x = parent[x];
    return x;
  }
  // Requires parity(a) ^ parity(b) == rel; false on contradiction.
  bool relate(uint32_t a, uint32_t b, uint8_t rel) {
    uint8_t pa, pb;
    uint32_t ra = find(a, pa), rb = find(b, pb);
    if (ra == rb) return (pa ^ pb) == rel;
    if (rank[ra] < rank[rb]) std::swap(ra, rb);
    parent[rb] = ra;
    parity[rb] = pa ^ pb ^ rel;
    if (rank[ra] == rank[rb]) ++rank[ra];
    return true;
  }
};

inline uint32_t next_corner(const IndexedMesh& m, uint32_t f, uint32_t c) {
  return c + 1 == m.face_offsets[f + 1] ? m.face_offsets[f] : c + 1;
}

glm::dvec3 newell(const IndexedMesh& m, uint32_t f) {
  glm::dvec3 n(0.0);
  const uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
  for (uint32_t c = b; c < e; ++c) {
    glm::dvec3 p(m.positions[m.face_vertices[c]]);
    glm::dvec3 q(m.positions[m.face_vertices[c + 1 == e ? b : c + 1]]);
    n.x += (p.y - q.y) * (p.z + q.z);
    n.y += (p.z - q.z) * (p.x + q.x);
    n.z += (p.x - q.x) * (p.y + q.y);
  }
  return n;
}

}  // namespace

EdgeTable build_edge_table(const IndexedMesh& m) {
  struct Side {
    uint64_t key;
    uint32_t face, corner;
  };
  std::vector<Side> sides;
  sides.reserve(m.num_corners());
  for (uint32_t f = 0; f < m.num_faces(); ++f)
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      uint32_t a = m.face_vertices[c], b = m.face_vertices[next_corner(m, f, c)];
      if (a == b) continue;
      uint64_t key = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
      sides.push_back({key, f, c});
    }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return x.key != y.key ? x.key < y.key : x.corner < y.corner;
  });
  EdgeTable t;
  t.uses.resize(sides.size());
  for (size_t i = 0; i < sides.size(); ++i) {
    const Side& s = sides[i];
    uint32_t v0 = uint32_t(s.key >> 32), v1 = uint32_t(s.key);
    t.uses[i] = {s.face, s.corner, m.face_vertices[s.corner] == v0};
    if (i == 0 || sides[i - 1].key != s.key) t.edges.push_back({v0, v1, uint32_t(i), 0});
    ++t.edges.back().num_uses;
  }
  return t;
}

glm::vec3 face_normal(const IndexedMesh& mesh, FaceHandle f) {
  glm::dvec3 n = newell(mesh, f.idx);
  double l = glm::length(n);
  return l > 0 ? glm::vec3(n / l) : glm::vec3(0.0f);
}

MeshInfo mesh_info(const IndexedMesh& m) {
  MeshInfo info;
  info.vertices = m.num_vertices();
  info.faces = m.num_faces();
  const EdgeTable et = build_edge_table(m);
  info.edges = uint32_t(et.edges.size());

  const uint32_t nc = m.num_corners();
  UnionFind corners(nc), faces(m.num_faces());
  ParityUnionFind orient(m.num_faces());
  // Corner of a use at vertex v (its start corner, or the next one at its end).
  auto corner_at = [&](const EdgeUse& u, uint32_t v) {
    return m.face_vertices[u.corner] == v ? u.corner : next_corner(m, u.face, u.corner);
  };
  for (const Edge& e : et.edges) {
    const EdgeUse* u = et.uses.data() + e.first_use;
    uint32_t fwd = 0, bwd = 0;
    for (uint32_t k = 0; k < e.num_uses; ++k) (u[k].forward ? fwd : bwd)++;
    if (e.num_uses == 1) ++info.boundary_edges;
    if (e.num_uses > 2) info.edge_manifold = false;
    if (fwd > 1 || bwd > 1) info.oriented = false;
    for (uint32_t k = 1; k < e.num_uses; ++k) {
      faces.unite(u[0].face, u[k].face);
      corners.unite(corner_at(u[0], e.v0), corner_at(u[k], e.v0));
      corners.unite(corner_at(u[0], e.v1), corner_at(u[k], e.v1));
    }
    if (e.num_uses == 2 && !orient.relate(u[0].face, u[1].face, u[0].forward == u[1].forward ? 1 : 0))
      info.orientable = false;
  }
  if (!info.edge_manifold) info.orientable = false;
  // Sides from a vertex to itself (repeated vertex in a face) keep their corners together.
  for (uint32_t f = 0; f < m.num_faces(); ++f)
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      uint32_t n = next_corner(m, f, c);
      if (m.face_vertices[c] == m.face_vertices[n]) corners.unite(c, n);
    }
  // Vertex manifoldness: one fan (corner class) per vertex.
  std::vector<uint32_t> fan_of(m.num_vertices(), kInvalidIndex);
  for (uint32_t c = 0; c < nc; ++c) {
    uint32_t v = m.face_vertices[c], r = corners.find(c);
    if (fan_of[v] == kInvalidIndex) fan_of[v] = r;
    else if (fan_of[v] != r) info.vertex_manifold = false;
  }
  uint32_t referenced = 0;
  for (uint32_t v = 0; v < m.num_vertices(); ++v) referenced += fan_of[v] != kInvalidIndex;
  info.isolated_vertices = m.num_vertices() - referenced;
  info.manifold = info.edge_manifold && info.vertex_manifold;
  for (uint32_t f = 0; f < m.num_faces(); ++f) info.components += faces.find(f) == f;

  // Boundary loops: walk boundary edges, leaving each vertex through the boundary edge of
  // the same fan (so loops touching at a pinched vertex stay apart).
  {
    std::vector<uint32_t> bedges;
    for (uint32_t i = 0; i < et.edges.size(); ++i)
      if (et.edges[i].num_uses == 1) bedges.push_back(i);
    std::vector<uint32_t> start(m.num_vertices() + 1, 0);
    for (uint32_t i : bedges) ++start[et.edges[i].v0 + 1], ++start[et.edges[i].v1 + 1];
    for (size_t v = 0; v < m.num_vertices(); ++v) start[v + 1] += start[v];
    std::vector<uint32_t> inc(start.back()), fill(start.begin(), start.end() - 1);
    for (uint32_t k = 0; k < bedges.size(); ++k) {
      const Edge& e = et.edges[bedges[k]];
      inc[fill[e.v0]++] = k;
      inc[fill[e.v1]++] = k;
    }
    std::vector<bool> used(bedges.size(), false);
    for (uint32_t k0 = 0; k0 < bedges.size(); ++k0) {
      if (used[k0]) continue;
      ++info.boundary_loops;
      used[k0] = true;
      uint32_t k = k0;
      uint32_t v = et.edges[bedges[k]].v1;
      for (;;) {
        const EdgeUse& u = et.uses[et.edges[bedges[k]].first_use];
        uint32_t fan = corners.find(corner_at(u, v));
        uint32_t next = kInvalidIndex;
        for (uint32_t j = start[v]; j < start[v + 1]; ++j) {
          uint32_t kk = inc[j];
          if (used[kk]) continue;
          const EdgeUse& uu = et.uses[et.edges[bedges[kk]].first_use];
          if (corners.find(corner_at(uu, v)) == fan) {
            next = kk;
            break;
          }
        }
        if (next == kInvalidIndex) break;
        used[next] = true;
        k = next;
        const Edge& e = et.edges[bedges[k]];
        v = e.v0 == v ? e.v1 : e.v0;
      }
    }
  }

  info.euler_characteristic = int64_t(referenced) - int64_t(info.edges) + int64_t(info.faces);
  if (info.manifold && info.orientable) {
    int64_t g2 = 2 * int64_t(info.components) - int64_t(info.boundary_loops) - info.euler_characteristic;
    if (g2 >= 0 && g2 % 2 == 0) info.genus = g2 / 2;
  }
  info.closed = info.faces > 0 && info.boundary_edges == 0;

  // Geometry.
  if (m.num_vertices() > 0) {
    info.bbox_min = info.bbox_max = m.positions[0];
    for (const glm::vec3& p : m.positions) {
      info.bbox_min = glm::min(info.bbox_min, p);
      info.bbox_max = glm::max(info.bbox_max, p);
    }
  }
  const glm::dvec3 center = (glm::dvec3(info.bbox_min) + glm::dvec3(info.bbox_max)) * 0.5;
  double area = 0, volume = 0;
  std::vector<uint32_t> distinct;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
    distinct.assign(m.face_vertices.begin() + b, m.face_vertices.begin() + e);
    std::sort(distinct.begin(), distinct.end());
    size_t nd = size_t(std::unique(distinct.begin(), distinct.end()) - distinct.begin());
    double longest2 = 0;
    for (uint32_t c = b; c < e; ++c) {
      glm::dvec3 d = glm::dvec3(m.positions[m.face_vertices[c]]) -
                     glm::dvec3(m.positions[m.face_vertices[c + 1 == e ? b : c + 1]]);
      longest2 = std::max(longest2, glm::dot(d, d));
    }
    // Zero area up to float rounding of the input: |2A| <= 1e-6 (longest edge)^2.
    if (nd < 3 || glm::length(newell(m, f)) <= 1e-6 * longest2) ++info.degenerate_faces;
    glm::dvec3 p0 = glm::dvec3(m.positions[m.face_vertices[b]]) - center;
    for (uint32_t c = b + 1; c + 1 < e; ++c) {
      glm::dvec3 p1 = glm::dvec3(m.positions[m.face_vertices[c]]) - center;
      glm::dvec3 p2 = glm::dvec3(m.positions[m.face_vertices[c + 1]]) - center;
      glm::dvec3 cr = glm::cross(p1 - p0, p2 - p0);
      area += 0.5 * glm::length(cr);
      volume += glm::dot(p0, glm::cross(p1, p2)) / 6.0;
    }
  }
  info.area = area;
  if (info.closed && info.oriented && info.edge_manifold) info.volume = volume;
  return info;
}

std::vector<glm::vec3> vertex_normals(const IndexedMesh& m, const VertexNormalOptions& opt) {
  std::vector<glm::dvec3> acc(m.num_vertices(), glm::dvec3(0.0));
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    glm::dvec3 n = newell(m, f);
    double l = glm::length(n);
    if (!(l > 0)) continue;
    glm::dvec3 unit = n / l;
    const uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
    for (uint32_t c = b; c < e; ++c) {
      uint32_t v = m.face_vertices[c];
      switch (opt.weighting) {
        case NormalWeighting::Uniform: acc[v] += unit; break;
        case NormalWeighting::Area: acc[v] += n; break;  // |n| = 2 * polygon area
        case NormalWeighting::Angle: {
          glm::dvec3 p(m.positions[v]);
          glm::dvec3 a = glm::dvec3(m.positions[m.face_vertices[c == b ? e - 1 : c - 1]]) - p;
          glm::dvec3 d = glm::dvec3(m.positions[m.face_vertices[c + 1 == e ? b : c + 1]]) - p;
          double la = glm::length(a), ld = glm::length(d);
          if (la > 0 && ld > 0) acc[v] += unit * std::acos(std::clamp(glm::dot(a, d) / (la * ld), -1.0, 1.0));
          break;
        }
      }
    }
  }
  std::vector<glm::vec3> out(m.num_vertices());
  for (size_t v = 0; v < acc.size(); ++v) {
    double l = glm::length(acc[v]);
    out[v] = l > 0 ? glm::vec3(acc[v] / l) : glm::vec3(0.0f);
  }
  return out;
}

}  // namespace cgpipe::mesh
