// Loop, Catmull-Clark and modified-butterfly refinement on flat tables (see subdivision.hpp).
// Per level: an edge table from a counting sort of corners by their smaller vertex, the
// ordered one-ring of every vertex from walking its fan, then the new points and faces, each
// step a parallel loop whose output per index does not depend on the thread count.
#include "cgpipe/geometry/subdivision.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"

namespace cgpipe::geometry {

namespace {

using mesh::IndexedMesh;
using mesh::kInvalidIndex;
constexpr int64_t kGrain = 4096;

const char* scheme_name(SubdivisionScheme s) {
  switch (s) {
    case SubdivisionScheme::Loop: return "Loop";
    case SubdivisionScheme::CatmullClark: return "Catmull-Clark";
    case SubdivisionScheme::Butterfly: return "butterfly";
  }
  return "?";
}

void atomic_min(std::atomic<uint32_t>& a, uint32_t v) {
  uint32_t cur = a.load(std::memory_order_relaxed);
  while (v < cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

// The adjacency of one level: corners, edges, and the ordered one-ring of every vertex.
struct Topology {
  const IndexedMesh* m = nullptr;
  std::vector<uint32_t> corner_face;
  std::vector<uint32_t> corner_edge;  // edge from corner c's vertex to the next corner's
  std::vector<uint32_t> edge_corners;  // 2 per edge: the corners whose edge it is (2nd may be invalid)
  // One-ring of vertex v: ring[ring_offsets[v] .. ring_offsets[v+1]) in fan order; for a
  // boundary vertex the last two entries are its boundary neighbours. ring_corner[k] is the
  // corner at v whose outgoing edge leads to ring[k] (invalid for a boundary vertex's last).
  std::vector<uint32_t> ring_offsets, ring, ring_corner;
  std::vector<uint8_t> boundary;  // per vertex

  uint32_t num_edges() const { return uint32_t(edge_corners.size() / 2); }
  uint32_t vtx(uint32_t c) const { return m->face_vertices[c]; }
  uint32_t next(uint32_t c) const {
    uint32_t f = corner_face[c];
    return c + 1 == m->face_offsets[f + 1] ? m->face_offsets[f] : c + 1;
  }
  uint32_t prev(uint32_t c) const {
    uint32_t f = corner_face[c];
    return c == m->face_offsets[f] ? m->face_offsets[f + 1] - 1 : c - 1;
  }
  uint32_t twin(uint32_t c) const {
    uint32_t e = corner_edge[c];
    return edge_corners[2 * e] == c ? edge_corners[2 * e + 1] : edge_corners[2 * e];
  }
  uint32_t valence(uint32_t v) const { return ring_offsets[v + 1] - ring_offsets[v]; }
  // Faces around v.
  uint32_t fan_size(uint32_t v) const { return valence(v) - boundary[v]; }
};

void check_faces(const IndexedMesh& m, SubdivisionScheme scheme) {
  std::vector<uint32_t> sorted;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    auto face = m.face(mesh::FaceHandle(f));
    if (face.size() < 3) fail("face {} has {} vertices; subdivision needs at least 3", f, face.size());
    if (scheme != SubdivisionScheme::CatmullClark && face.size() != 3)
      fail("face {} has {} vertices; {} subdivision needs triangles (triangulate first)", f,
           face.size(), scheme_name(scheme));
    sorted.assign(face.begin(), face.end());
    std::sort(sorted.begin(), sorted.end());
    auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup != sorted.end()) fail("face {} uses vertex {} twice", f, *dup);
  }
}

// Describes what is wrong with the corners sharing the smaller vertex `lo` (sorted by the
// larger one), or returns an empty string.
std::string bucket_problem(const Topology& t, uint32_t lo, const uint32_t* b, uint32_t n) {
  for (uint32_t i = 0; i < n;) {
    uint32_t c = b[i], hi = std::max(t.vtx(c), t.vtx(t.next(c)));
    uint32_t j = i + 1;
    while (j < n && std::max(t.vtx(b[j]), t.vtx(t.next(b[j]))) == hi) ++j;
    if (j - i > 2)
      return fmt::format("non-manifold edge ({}, {}): shared by {} faces", lo, hi, j - i);
    if (j - i == 2 && t.vtx(b[i]) == t.vtx(b[i + 1]))
      return fmt::format(
          "edge ({}, {}) is used twice in the same direction (faces {} and {}): the faces are "
          "not consistently oriented, or the edge is non-manifold",
          lo, hi, t.corner_face[b[i]], t.corner_face[b[i + 1]]);
    i = j;
  }
  return {};
}

void build_topology(const IndexedMesh& m, Topology& t) {
  t.m = &m;
  const uint32_t nv = m.num_vertices(), nf = m.num_faces(), nc = m.num_corners();
  t.corner_face.resize(nc);
  parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t f = b; f < e; ++f)
      for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) t.corner_face[c] = uint32_t(f);
  });

  // Counting sort of the corners by the smaller vertex of their edge.
  std::vector<uint32_t> bucket_offsets(size_t(nv) + 1, 0), bucket(nc);
  for (uint32_t c = 0; c < nc; ++c)
    ++bucket_offsets[std::min(t.vtx(c), t.vtx(t.next(c))) + 1];
  for (uint32_t v = 0; v < nv; ++v) bucket_offsets[v + 1] += bucket_offsets[v];
  {
    std::vector<uint32_t> fill(bucket_offsets.begin(), bucket_offsets.end() - 1);
    for (uint32_t c = 0; c < nc; ++c) bucket[fill[std::min(t.vtx(c), t.vtx(t.next(c)))]++] = c;
  }
  // Within a bucket: sort by the larger vertex, validate, count the edges.
  std::vector<uint32_t> edge_offsets(size_t(nv) + 1, 0);
  std::atomic<uint32_t> bad{kInvalidIndex};
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      uint32_t* first = bucket.data() + bucket_offsets[v];
      uint32_t n = bucket_offsets[v + 1] - bucket_offsets[v];
      auto key = [&](uint32_t c) { return (uint64_t(std::max(t.vtx(c), t.vtx(t.next(c)))) << 32) | c; };
      std::sort(first, first + n, [&](uint32_t x, uint32_t y) { return key(x) < key(y); });
      uint32_t edges = 0;
      for (uint32_t i = 0; i < n;) {
        uint32_t hi = std::max(t.vtx(first[i]), t.vtx(t.next(first[i])));
        uint32_t j = i + 1;
        while (j < n && std::max(t.vtx(first[j]), t.vtx(t.next(first[j]))) == hi) ++j;
        if (j - i > 2 || (j - i == 2 && t.vtx(first[i]) == t.vtx(first[i + 1])))
          atomic_min(bad, uint32_t(v));
        ++edges;
        i = j;
      }
      edge_offsets[v + 1] = edges;
    }
  });
  if (bad.load() != kInvalidIndex) {
    uint32_t v = bad.load();
    fail("{}", bucket_problem(t, v, bucket.data() + bucket_offsets[v], bucket_offsets[v + 1] - bucket_offsets[v]));
  }
  for (uint32_t v = 0; v < nv; ++v) edge_offsets[v + 1] += edge_offsets[v];
  const uint32_t ne = edge_offsets[nv];
  t.edge_corners.assign(size_t(ne) * 2, kInvalidIndex);
  t.corner_edge.resize(nc);
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      const uint32_t* first = bucket.data() + bucket_offsets[v];
      uint32_t n = bucket_offsets[v + 1] - bucket_offsets[v];
      uint32_t edge = edge_offsets[v];
      for (uint32_t i = 0; i < n; ++edge) {
        uint32_t hi = std::max(t.vtx(first[i]), t.vtx(t.next(first[i])));
        for (uint32_t k = 0; i < n && std::max(t.vtx(first[i]), t.vtx(t.next(first[i]))) == hi; ++i, ++k) {
          t.edge_corners[2 * size_t(edge) + k] = first[i];
          t.corner_edge[first[i]] = edge;
        }
      }
    }
  });

  // Fans: one corner and the corner count per vertex, then walk each fan.
  std::vector<uint32_t> some_corner(nv, kInvalidIndex), corner_count(nv, 0);
  for (uint32_t c = 0; c < nc; ++c) {
    uint32_t v = t.vtx(c);
    if (some_corner[v] == kInvalidIndex) some_corner[v] = c;
    ++corner_count[v];
  }
  std::vector<uint32_t> fan_start(nv, kInvalidIndex);
  t.boundary.assign(nv, 0);
  t.ring_offsets.assign(size_t(nv) + 1, 0);
  bad = kInvalidIndex;
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      uint32_t c0 = some_corner[v];
      if (c0 == kInvalidIndex) continue;  // isolated vertex
      // Backwards to the fan's first corner (or all the way round).
      uint32_t c = c0, start = c0, steps = 0;
      bool on_boundary = false;
      while (true) {
        uint32_t p = t.twin(t.prev(c));
        if (p == kInvalidIndex) {
          on_boundary = true;
          start = c;
          break;
        }
        if (p == c0 || ++steps > corner_count[v]) break;
        c = p;
      }
      uint32_t count = 0;
      c = start;
      while (true) {
        ++count;
        uint32_t tw = t.twin(c);
        if (tw == kInvalidIndex) break;
        c = t.next(tw);
        if (c == start || count > corner_count[v]) break;
      }
      if (count != corner_count[v] || (!on_boundary && t.twin(c) == kInvalidIndex)) {
        atomic_min(bad, uint32_t(v));
        continue;
      }
      fan_start[v] = start;
      t.boundary[v] = on_boundary;
      t.ring_offsets[v + 1] = count + on_boundary;
    }
  });
  if (bad.load() != kInvalidIndex)
    fail("non-manifold vertex {}: its {} faces do not form one fan", bad.load(), corner_count[bad.load()]);
  for (uint32_t v = 0; v < nv; ++v) t.ring_offsets[v + 1] += t.ring_offsets[v];
  t.ring.resize(t.ring_offsets[nv]);
  t.ring_corner.resize(t.ring_offsets[nv]);
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      if (fan_start[v] == kInvalidIndex) continue;
      uint32_t k = t.ring_offsets[v], c = fan_start[v];
      for (uint32_t i = 0, n = t.fan_size(uint32_t(v)); i < n; ++i, ++k) {
        t.ring[k] = t.vtx(t.next(c));
        t.ring_corner[k] = c;
        if (i + 1 < n) c = t.next(t.twin(c));
      }
      if (t.boundary[v]) {
        t.ring[k] = t.vtx(t.prev(fan_start[v]));
        t.ring_corner[k] = kInvalidIndex;
      }
    }
  });
}

double loop_beta(uint32_t n) {
  if (n == 6) return 1.0 / 16;
  double a = 0.375 + 0.25 * std::cos(2 * std::numbers::pi / n);
  return (0.625 - a * a) / n;
}

// Boundary vertex rule shared by Loop and Catmull-Clark (edge-and-corner interpolation).
glm::vec3 boundary_vertex(const Topology& t, const std::vector<glm::vec3>& p, uint32_t v) {
  uint32_t end = t.ring_offsets[v + 1];
  if (t.fan_size(v) == 1) return p[v];  // corner
  return 0.75f * p[v] + 0.125f * (p[t.ring[end - 2]] + p[t.ring[end - 1]]);
}

// Butterfly stencil of an extraordinary interior vertex v for its edge to w (ZSS96).
glm::vec3 butterfly_stencil(const Topology& t, const std::vector<glm::vec3>& p, uint32_t v, uint32_t w) {
  const uint32_t k = t.valence(v), o = t.ring_offsets[v];
  uint32_t j0 = 0;
  while (t.ring[o + j0] != w) ++j0;
  glm::dvec3 sum = 0.75 * glm::dvec3(p[v]);
  for (uint32_t j = 0; j < k; ++j) {
    double s;
    if (k == 3) s = j == 0 ? 5.0 / 12 : -1.0 / 12;
    else if (k == 4) s = j == 0 ? 3.0 / 8 : (j == 2 ? -1.0 / 8 : 0.0);
    else {
      double a = 2 * std::numbers::pi * j / k;
      s = (0.25 + std::cos(a) + 0.5 * std::cos(2 * a)) / k;
    }
    sum += s * glm::dvec3(p[t.ring[o + (j0 + j) % k]]);
  }
  return glm::vec3(sum);
}

// The boundary neighbour of boundary vertex a other than b (reflected past a corner).
glm::vec3 other_boundary_neighbour(const Topology& t, const std::vector<glm::vec3>& p, uint32_t a, uint32_t b) {
  uint32_t end = t.ring_offsets[a + 1];
  uint32_t n0 = t.ring[end - 2], n1 = t.ring[end - 1];
  if (t.fan_size(a) == 1) return 2.0f * p[a] - p[b];
  return p[n0 == b ? n1 : n0];
}

glm::vec3 butterfly_edge(const Topology& t, const std::vector<glm::vec3>& p, uint32_t e) {
  uint32_t c0 = t.edge_corners[2 * e], c1 = t.edge_corners[2 * e + 1];
  uint32_t a = t.vtx(c0), b = t.vtx(t.next(c0));
  if (c1 == kInvalidIndex) {  // 4-point rule along the boundary
    glm::vec3 pa = other_boundary_neighbour(t, p, a, b), pb = other_boundary_neighbour(t, p, b, a);
    return (9.0f / 16) * (p[a] + p[b]) - (1.0f / 16) * (pa + pb);
  }
  bool xa = !t.boundary[a] && t.valence(a) != 6, xb = !t.boundary[b] && t.valence(b) != 6;
  if (xa && xb) return 0.5f * (butterfly_stencil(t, p, a, b) + butterfly_stencil(t, p, b, a));
  if (xa) return butterfly_stencil(t, p, a, b);
  if (xb) return butterfly_stencil(t, p, b, a);
  // The ten-point butterfly; a wing across a boundary edge is the reflection of the
  // triangle's third vertex through that edge.
  auto wing = [&](uint32_t c) {  // vertex across corner c's edge, or its reflection
    uint32_t tw = t.twin(c);
    if (tw != kInvalidIndex) return p[t.vtx(t.prev(tw))];
    return p[t.vtx(c)] + p[t.vtx(t.next(c))] - p[t.vtx(t.prev(c))];
  };
  glm::vec3 o0 = p[t.vtx(t.prev(c0))], o1 = p[t.vtx(t.prev(c1))];
  glm::vec3 wings = wing(t.next(c0)) + wing(t.prev(c0)) + wing(t.next(c1)) + wing(t.prev(c1));
  return 0.5f * (p[a] + p[b]) + 0.125f * (o0 + o1) - 0.0625f * wings;
}

IndexedMesh refine(const IndexedMesh& m, SubdivisionScheme scheme) {
  Topology t;
  build_topology(m, t);
  const uint32_t nv = m.num_vertices(), nf = m.num_faces(), nc = m.num_corners(), ne = t.num_edges();
  const bool cc = scheme == SubdivisionScheme::CatmullClark;
  const std::vector<glm::vec3>& p = m.positions;

  IndexedMesh out;
  out.positions.resize(size_t(nv) + ne + (cc ? nf : 0));
  glm::vec3* vp = out.positions.data();
  glm::vec3* ep = vp + nv;
  glm::vec3* fp = ep + ne;

  if (cc)
    parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t f = b; f < e; ++f) {
        glm::vec3 s(0);
        for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) s += p[m.face_vertices[c]];
        fp[f] = s / float(m.face_offsets[f + 1] - m.face_offsets[f]);
      }
    });
  parallel_for(ne, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      uint32_t c0 = t.edge_corners[2 * i], c1 = t.edge_corners[2 * i + 1];
      glm::vec3 a = p[t.vtx(c0)], bb = p[t.vtx(t.next(c0))];
      if (scheme == SubdivisionScheme::Butterfly) ep[i] = butterfly_edge(t, p, uint32_t(i));
      else if (c1 == kInvalidIndex) ep[i] = 0.5f * (a + bb);
      else if (cc) ep[i] = 0.25f * (a + bb + fp[t.corner_face[c0]] + fp[t.corner_face[c1]]);
      else ep[i] = 0.375f * (a + bb) + 0.125f * (p[t.vtx(t.prev(c0))] + p[t.vtx(t.prev(c1))]);
    }
  });
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      uint32_t v = uint32_t(i), n = t.valence(v), o = t.ring_offsets[v];
      if (scheme == SubdivisionScheme::Butterfly || n == 0) vp[v] = p[v];
      else if (t.boundary[v]) vp[v] = boundary_vertex(t, p, v);
      else if (cc) {
        glm::vec3 sr(0), sf(0);
        for (uint32_t k = o; k < o + n; ++k) {
          sr += p[t.ring[k]];
          sf += fp[t.corner_face[t.ring_corner[k]]];
        }
        float inv = 1.0f / float(n);
        vp[v] = (float(n - 2) * inv) * p[v] + (inv * inv) * (sr + sf);
      } else {
        glm::vec3 sr(0);
        for (uint32_t k = o; k < o + n; ++k) sr += p[t.ring[k]];
        float beta = float(loop_beta(n));
        vp[v] = (1.0f - float(n) * beta) * p[v] + beta * sr;
      }
    }
  });

  // Faces, materials and UVs (linear: old values, then one edge midpoint per corner, then
  // one centroid per face for Catmull-Clark).
  const bool uv = m.uvs.present();
  const uint32_t nuv = uv ? uint32_t(m.uvs.values.size()) : 0;
  std::vector<glm::vec2> corner_uv;
  if (uv) {
    out.uvs.binding = mesh::Binding::PerCorner;
    out.uvs.values.resize(size_t(nuv) + nc + (cc ? nf : 0));
    std::copy(m.uvs.values.begin(), m.uvs.values.end(), out.uvs.values.begin());
    parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t f = b; f < e; ++f) {
        uint32_t c0 = m.face_offsets[f], c1 = m.face_offsets[f + 1];
        glm::vec2 s(0);
        for (uint32_t c = c0; c < c1; ++c) {
          glm::vec2 u = m.uvs.at(c, t.vtx(c)), w = m.uvs.at(t.next(c), t.vtx(t.next(c)));
          out.uvs.values[nuv + c] = 0.5f * (u + w);
          s += u;
        }
        if (cc) out.uvs.values[nuv + nc + f] = s / float(c1 - c0);
      }
    });
  }
  auto uv_index = [&](uint32_t c) {
    return m.uvs.binding == mesh::Binding::PerVertex ? t.vtx(c) : m.uvs.indices[c];
  };
  const bool mats = !m.face_materials.empty();
  if (cc) {
    out.face_offsets.resize(size_t(nc) + 1);
    out.face_vertices.resize(size_t(nc) * 4);
    if (uv) out.uvs.indices.resize(size_t(nc) * 4);
    if (mats) out.face_materials.resize(nc);
    parallel_for(nc, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        uint32_t c = uint32_t(i), pc = t.prev(c), f = t.corner_face[c];
        uint32_t* q = out.face_vertices.data() + 4 * size_t(c);
        q[0] = t.vtx(c);
        q[1] = nv + t.corner_edge[c];
        q[2] = nv + ne + f;
        q[3] = nv + t.corner_edge[pc];
        out.face_offsets[c] = 4 * c;
        if (uv) {
          uint32_t* u = out.uvs.indices.data() + 4 * size_t(c);
          u[0] = uv_index(c);
          u[1] = nuv + c;
          u[2] = nuv + nc + f;
          u[3] = nuv + pc;
        }
        if (mats) out.face_materials[c] = m.face_materials[f];
      }
    });
    out.face_offsets[nc] = 4 * nc;
  } else {
    out.face_offsets.resize(size_t(nf) * 4 + 1);
    out.face_vertices.resize(size_t(nf) * 12);
    if (uv) out.uvs.indices.resize(size_t(nf) * 12);
    if (mats) out.face_materials.resize(size_t(nf) * 4);
    parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t f = b; f < e; ++f) {
        uint32_t c = 3 * uint32_t(f);
        uint32_t a = t.vtx(c), bb = t.vtx(c + 1), cv = t.vtx(c + 2);
        uint32_t e0 = nv + t.corner_edge[c], e1 = nv + t.corner_edge[c + 1], e2 = nv + t.corner_edge[c + 2];
        const uint32_t tri[12] = {a, e0, e2, e0, bb, e1, e2, e1, cv, e0, e1, e2};
        std::copy(tri, tri + 12, out.face_vertices.data() + 12 * size_t(f));
        for (uint32_t k = 0; k < 4; ++k) out.face_offsets[4 * f + k] = uint32_t(12 * f + 3 * k);
        if (uv) {
          uint32_t ua = uv_index(c), ub = uv_index(c + 1), uc = uv_index(c + 2);
          uint32_t m0 = nuv + c, m1 = nuv + c + 1, m2 = nuv + c + 2;
          const uint32_t tu[12] = {ua, m0, m2, m0, ub, m1, m2, m1, uc, m0, m1, m2};
          std::copy(tu, tu + 12, out.uvs.indices.data() + 12 * size_t(f));
        }
        if (mats)
          for (uint32_t k = 0; k < 4; ++k) out.face_materials[4 * f + k] = m.face_materials[f];
      }
    });
    out.face_offsets[size_t(nf) * 4] = 12 * nf;
  }
  out.materials = m.materials;
  return out;
}

}  // namespace

uint64_t subdivided_face_count(const IndexedMesh& mesh, SubdivisionScheme scheme, int levels) {
  uint64_t faces = mesh.num_faces();
  for (int l = 0; l < levels && faces < (uint64_t(1) << 60); ++l)
    faces = (l == 0 && scheme == SubdivisionScheme::CatmullClark) ? mesh.num_corners() : faces * 4;
  return faces;
}

IndexedMesh subdivide(const IndexedMesh& mesh, const SubdivideOptions& opt) {
  if (opt.levels < 0) fail("subdivision levels must be >= 0 (got {})", opt.levels);
  uint64_t faces = subdivided_face_count(mesh, opt.scheme, opt.levels);
  if (faces > opt.max_faces)
    fail("{} levels of {} subdivision would make {} faces from {}; the limit is {}", opt.levels,
         scheme_name(opt.scheme), faces, mesh.num_faces(), opt.max_faces);
  mesh.check();
  check_faces(mesh, opt.scheme);
  IndexedMesh cur = mesh;
  cur.normals.clear();
  cur.colors.clear();
  for (int l = 0; l < opt.levels; ++l) cur = refine(cur, opt.scheme);
  return cur;
}

SubdivisionScheme parse_subdivision_scheme(const std::string& name) {
  if (name == "loop") return SubdivisionScheme::Loop;
  if (name == "catmull-clark") return SubdivisionScheme::CatmullClark;
  if (name == "butterfly") return SubdivisionScheme::Butterfly;
  fail("unknown subdivision scheme '{}' (loop, catmull-clark, butterfly)", name);
}

}  // namespace cgpipe::geometry
