// Loop, Catmull-Clark and modified-butterfly refinement on flat tables (see subdivision.hpp).
// Per level: an edge table from a counting sort of corners by their smaller vertex, the
// ordered one-ring of every vertex from walking its fan, then the new points and faces, each
// step a parallel loop whose output per index does not depend on the thread count.
#include "cgpipe/geometry/subdivision.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>
#include <string>
#include <vector>

#include "cgpipe/core/default_init.hpp"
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

// Topology tables: resize() leaves new elements uninitialized (each is written before it is
// read), so they are not zeroed first; large ones are on transparent huge pages (core's
// allocate_array: first-touch page faults were most of the kernel time of a level).
using Table = DefaultInitVector<uint32_t>;

// std::vector::resize of a large output array with the same huge-page advice.
template <class V>
void resize_huge(V& v, size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

// The adjacency of one level: corners, edges, and the ordered one-ring of every vertex.
struct Topology {
  const IndexedMesh* m = nullptr;
  Table corner_face;
  Table corner_next;  // the next corner of the same face
  Table corner_twin;  // the corner across corner c's edge (kInvalidIndex on the boundary)
  Table corner_edge;  // edge from corner c's vertex to the next corner's
  Table edge_corners;  // 2 per edge: the corners whose edge it is (2nd may be invalid)
  // Edges whose smaller vertex is v: edge_offsets[v] .. edge_offsets[v+1], by larger vertex.
  Table edge_offsets;
  // One-ring of vertex v: ring[ring_offsets[v] .. ring_offsets[v+1]) in fan order; for a
  // boundary vertex the last two entries are its boundary neighbours. ring_corner[k] is the
  // corner at v whose outgoing edge leads to ring[k] (invalid for a boundary vertex's last).
  Table ring_offsets, ring, ring_corner;
  std::vector<uint8_t> boundary;  // per vertex

  uint32_t num_edges() const { return uint32_t(edge_corners.size() / 2); }
  uint32_t vtx(uint32_t c) const { return m->face_vertices[c]; }
  uint32_t next(uint32_t c) const { return corner_next[c]; }
  uint32_t prev(uint32_t c) const {
    uint32_t f = corner_face[c];
    return c == m->face_offsets[f] ? m->face_offsets[f + 1] - 1 : c - 1;
  }
  uint32_t twin(uint32_t c) const { return corner_twin[c]; }
  uint32_t valence(uint32_t v) const { return ring_offsets[v + 1] - ring_offsets[v]; }
  // Faces around v.
  uint32_t fan_size(uint32_t v) const { return valence(v) - boundary[v]; }
};

// Whether face `f` is acceptable to `scheme`: 3+ vertices (exactly 3 but for Catmull-Clark),
// none repeated.
bool face_ok(const IndexedMesh& m, SubdivisionScheme scheme, uint32_t f, std::vector<uint32_t>& scratch) {
  const uint32_t* v = m.face_vertices.data() + m.face_offsets[f];
  const uint32_t n = m.face_offsets[f + 1] - m.face_offsets[f];
  if (n < 3 || (scheme != SubdivisionScheme::CatmullClark && n != 3)) return false;
  if (n <= 16) {
    for (uint32_t i = 1; i < n; ++i)
      for (uint32_t j = 0; j < i; ++j)
        if (v[i] == v[j]) return false;
    return true;
  }
  scratch.assign(v, v + n);
  std::sort(scratch.begin(), scratch.end());
  return std::adjacent_find(scratch.begin(), scratch.end()) == scratch.end();
}

void check_faces(const IndexedMesh& m, SubdivisionScheme scheme) {
  std::atomic<uint32_t> bad{kInvalidIndex};
  parallel_for(m.num_faces(), kGrain, [&](int64_t b, int64_t e) {
    std::vector<uint32_t> scratch;
    for (int64_t f = b; f < e; ++f)
      if (!face_ok(m, scheme, uint32_t(f), scratch)) {
        atomic_min(bad, uint32_t(f));
        return;
      }
  });
  const uint32_t f = bad.load();
  if (f == kInvalidIndex) return;
  auto face = m.face(mesh::FaceHandle(f));
  if (face.size() < 3) fail("face {} has {} vertices; subdivision needs at least 3", f, face.size());
  if (scheme != SubdivisionScheme::CatmullClark && face.size() != 3)
    fail("face {} has {} vertices; {} subdivision needs triangles (triangulate first)", f, face.size(),
         scheme_name(scheme));
  std::vector<uint32_t> sorted(face.begin(), face.end());
  std::sort(sorted.begin(), sorted.end());
  fail("face {} uses vertex {} twice", f, *std::adjacent_find(sorted.begin(), sorted.end()));
}

// Describes what is wrong with the sorted bucket of keys (larger vertex << 32 | corner) of
// the corners whose edge has smaller vertex `lo`, or returns an empty string.
std::string bucket_problem(const Topology& t, uint32_t lo, const uint64_t* b, uint32_t n) {
  for (uint32_t i = 0; i < n;) {
    uint32_t hi = uint32_t(b[i] >> 32), j = i + 1;
    while (j < n && uint32_t(b[j] >> 32) == hi) ++j;
    if (j - i > 2)
      return fmt::format("non-manifold edge ({}, {}): shared by {} faces", lo, hi, j - i);
    if (j - i == 2 && t.vtx(uint32_t(b[i])) == t.vtx(uint32_t(b[i + 1])))
      return fmt::format(
          "edge ({}, {}) is used twice in the same direction (faces {} and {}): the faces are "
          "not consistently oriented, or the edge is non-manifold",
          lo, hi, t.corner_face[uint32_t(b[i])], t.corner_face[uint32_t(b[i + 1])]);
    i = j;
  }
  return {};
}

void build_fans(const IndexedMesh& m, Topology& t, const Table& some_corner, const Table& corner_count);

// corner_face and corner_next of m.
void build_corners(const IndexedMesh& m, Topology& t) {
  t.m = &m;
  const uint32_t nf = m.num_faces(), nc = m.num_corners();
  t.corner_face.resize(nc);
  t.corner_next.resize(nc);
  parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t f = b; f < e; ++f) {
      const uint32_t c0 = m.face_offsets[f], c1 = m.face_offsets[f + 1];
      for (uint32_t c = c0; c < c1; ++c) {
        t.corner_face[c] = uint32_t(f);
        t.corner_next[c] = c + 1;
      }
      t.corner_next[c1 - 1] = c0;
    }
  });
}

// The whole adjacency of any valid mesh: corners, edges sorted by (smaller, larger) vertex
// from a counting sort, fans and rings; cgpipe::Error for non-manifold input.
void build_topology(const IndexedMesh& m, Topology& t) {
  build_corners(m, t);
  const uint32_t nv = m.num_vertices(), nc = m.num_corners();

  // Counting sort of the corners by the smaller vertex of their edge; the keys (larger
  // vertex, corner) order each bucket, so edges come out sorted by (smaller, larger).
  // The same serial pass gathers each vertex's corner count and first corner (for the fans).
  Table bucket_offsets(size_t(nv) + 1, 0);
  const uint32_t* fv = m.face_vertices.data();
  const uint32_t* nx = t.corner_next.data();
  Table some_corner(nv, kInvalidIndex), corner_count(nv, 0);
  for (uint32_t c = 0; c < nc; ++c) {
    const uint32_t a = fv[c];
    ++bucket_offsets[std::min(a, fv[nx[c]]) + 1];
    if (corner_count[a]++ == 0) some_corner[a] = c;
  }
  for (uint32_t v = 0; v < nv; ++v) bucket_offsets[v + 1] += bucket_offsets[v];
  DefaultInitVector<uint64_t> bucket(nc);
  {
    Table fill(bucket_offsets.begin(), bucket_offsets.end() - 1);
    for (uint32_t c = 0; c < nc; ++c) {
      uint32_t a = fv[c], b = fv[nx[c]];
      bucket[fill[std::min(a, b)]++] = (uint64_t(std::max(a, b)) << 32) | c;
    }
  }
  // Within a bucket (a handful of corners): insertion sort, validate, count the edges.
  Table& edge_offsets = t.edge_offsets;
  edge_offsets.resize(size_t(nv) + 1);
  edge_offsets[0] = 0;
  std::atomic<uint32_t> bad{kInvalidIndex};
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      uint64_t* first = bucket.data() + bucket_offsets[v];
      const uint32_t n = bucket_offsets[v + 1] - bucket_offsets[v];
      for (uint32_t i = 1; i < n; ++i) {
        uint64_t k = first[i];
        uint32_t j = i;
        for (; j > 0 && first[j - 1] > k; --j) first[j] = first[j - 1];
        first[j] = k;
      }
      uint32_t edges = 0;
      for (uint32_t i = 0; i < n; ++edges) {
        uint32_t hi = uint32_t(first[i] >> 32), j = i + 1;
        while (j < n && uint32_t(first[j] >> 32) == hi) ++j;
        if (j - i > 2 || (j - i == 2 && fv[uint32_t(first[i])] == fv[uint32_t(first[i + 1])]))
          atomic_min(bad, uint32_t(v));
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
  t.edge_corners.resize(size_t(ne) * 2);
  t.corner_edge.resize(nc);
  t.corner_twin.resize(nc);
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      const uint64_t* first = bucket.data() + bucket_offsets[v];
      const uint32_t n = bucket_offsets[v + 1] - bucket_offsets[v];
      uint32_t edge = edge_offsets[v];
      for (uint32_t i = 0; i < n; ++edge) {
        const uint32_t c0 = uint32_t(first[i]);
        const bool pair = i + 1 < n && (first[i] >> 32) == (first[i + 1] >> 32);
        const uint32_t c1 = pair ? uint32_t(first[i + 1]) : kInvalidIndex;
        t.edge_corners[2 * size_t(edge)] = c0;
        t.edge_corners[2 * size_t(edge) + 1] = c1;
        t.corner_edge[c0] = edge;
        t.corner_twin[c0] = c1;
        if (pair) {
          t.corner_edge[c1] = edge;
          t.corner_twin[c1] = c0;
        }
        i += pair ? 2 : 1;
      }
    }
  });

  build_fans(m, t, some_corner, corner_count);
}

// Fans and rings from the edges: walk each from its vertex's first corner (forward first: an
// interior fan closes without walking back).
void build_fans(const IndexedMesh& m, Topology& t, const Table& some_corner, const Table& corner_count) {
  const uint32_t nv = m.num_vertices();
  std::atomic<uint32_t> bad{kInvalidIndex};
  Table fan_start(nv);
  t.boundary.resize(nv);
  t.ring_offsets.resize(size_t(nv) + 1);
  t.ring_offsets[0] = 0;
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      const uint32_t c0 = some_corner[v], want = corner_count[v];
      fan_start[v] = kInvalidIndex;
      t.boundary[v] = 0;
      t.ring_offsets[v + 1] = 0;
      if (c0 == kInvalidIndex) continue;  // isolated vertex
      uint32_t count = 0, c = c0, start = c0;
      bool on_boundary = false;
      while (true) {  // forward: across the outgoing edge to the next face's corner at v
        ++count;
        uint32_t tw = t.twin(c);
        if (tw == kInvalidIndex) {
          on_boundary = true;
          break;
        }
        c = t.next(tw);
        if (c == c0 || count > want) break;
      }
      if (on_boundary) {  // back from c0 to the fan's first corner
        c = c0;
        while (count <= want) {
          uint32_t p = t.twin(t.prev(c));
          if (p == kInvalidIndex) break;
          c = p;
          ++count;
        }
        start = c;
      }
      if (count != want) {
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

// The topology of `child`, the Catmull-Clark refinement of `m` (topology `t`) made by
// refine(), derived from the parent's instead of sorted: the same tables, in the same order,
// as build_topology(child) gives (child faces are parent corners, vertices old | edge | face
// points; child edges by (smaller, larger) vertex are, for an old vertex v, its half edges to
// the points of its parent edges in edge order, and for edge point E(e), its edges to the
// points of e's faces in face order).
void build_cc_child_topology(const IndexedMesh& child, const IndexedMesh& m, const Topology& t, Topology& ct) {
  build_corners(child, ct);
  const uint32_t nv = m.num_vertices(), ne = t.num_edges(), cnv = child.num_vertices(), cnc = child.num_corners();
  ct.edge_offsets.resize(size_t(cnv) + 1);
  ct.edge_offsets[0] = 0;
  for (uint32_t v = 0; v < nv; ++v) ct.edge_offsets[v + 1] = ct.edge_offsets[v] + t.valence(v);
  for (uint32_t e = 0; e < ne; ++e)
    ct.edge_offsets[nv + e + 1] = ct.edge_offsets[nv + e] + (t.edge_corners[2 * size_t(e) + 1] == kInvalidIndex ? 1 : 2);
  for (uint32_t v = nv + ne; v < cnv; ++v) ct.edge_offsets[v + 1] = ct.edge_offsets[v];
  const uint32_t cne = ct.edge_offsets[cnv];
  ct.edge_corners.resize(size_t(cne) * 2);
  ct.corner_edge.resize(cnc);
  ct.corner_twin.resize(cnc);
  auto set_edge = [&](uint32_t edge, uint32_t x, uint32_t y) {  // x valid; y may be invalid
    if (y != kInvalidIndex && y < x) std::swap(x, y);
    ct.edge_corners[2 * size_t(edge)] = x;
    ct.edge_corners[2 * size_t(edge) + 1] = y;
    ct.corner_edge[x] = edge;
    ct.corner_twin[x] = y;
    if (y != kInvalidIndex) {
      ct.corner_edge[y] = edge;
      ct.corner_twin[y] = x;
    }
  };
  // Old vertex v: child edge (v, E(e)) carries child corner 4c (c: v's corner leaving along
  // e) and 4c' + 3 (c': v's corner entering along e), either missing on the boundary.
  parallel_for(nv, kGrain, [&](int64_t b, int64_t end) {
    std::vector<uint32_t> edges;
    for (int64_t v = b; v < end; ++v) {
      const uint32_t o = t.ring_offsets[v], n = t.valence(uint32_t(v));
      edges.clear();
      for (uint32_t k = 0; k < n; ++k) {
        uint32_t c = t.ring_corner[o + k];
        edges.push_back(c == kInvalidIndex ? t.corner_edge[t.prev(t.ring_corner[o])] : t.corner_edge[c]);
      }
      std::sort(edges.begin(), edges.end());
      uint32_t edge = ct.edge_offsets[v];
      for (uint32_t e : edges) {
        const uint32_t c0 = t.edge_corners[2 * size_t(e)], c1 = t.edge_corners[2 * size_t(e) + 1];
        uint32_t leave, enter;
        if (t.vtx(c0) == uint32_t(v)) {
          leave = c0;
          enter = c1 == kInvalidIndex ? kInvalidIndex : t.next(c1);
        } else {
          leave = c1;
          enter = t.next(c0);
        }
        const uint32_t x = leave == kInvalidIndex ? kInvalidIndex : 4 * leave;
        const uint32_t y = enter == kInvalidIndex ? kInvalidIndex : 4 * enter + 3;
        set_edge(edge++, x == kInvalidIndex ? y : x, x == kInvalidIndex ? kInvalidIndex : y);
      }
    }
  });
  // Edge point E(e): child edge (E(e), F(f)) for each face f of e carries child corners
  // 4c + 1 and 4·next(c) + 2 (c: f's corner leaving along e).
  parallel_for(ne, kGrain, [&](int64_t b, int64_t end) {
    for (int64_t e = b; e < end; ++e) {
      uint32_t c0 = t.edge_corners[2 * e], c1 = t.edge_corners[2 * e + 1];
      uint32_t edge = ct.edge_offsets[nv + e];
      if (c1 != kInvalidIndex && t.corner_face[c1] < t.corner_face[c0]) std::swap(c0, c1);
      set_edge(edge, 4 * c0 + 1, 4 * t.next(c0) + 2);
      if (c1 != kInvalidIndex) set_edge(edge + 1, 4 * c1 + 1, 4 * t.next(c1) + 2);
    }
  });
  // Corner counts and first corners of the child vertices: 4c at old vertex v for each of its
  // corners c; 4c + 1 and 4·next(c) + 3 at E(e) for each corner c leaving along e; 4c + 2 at
  // F(f) for each corner c of f.
  Table some_corner(cnv), corner_count(cnv);
  parallel_for(nv, kGrain, [&](int64_t b, int64_t end) {
    for (int64_t v = b; v < end; ++v) {
      const uint32_t o = t.ring_offsets[v], n = t.fan_size(uint32_t(v));
      uint32_t first = kInvalidIndex;
      for (uint32_t k = 0; k < n; ++k) first = std::min(first, t.ring_corner[o + k]);
      some_corner[v] = first == kInvalidIndex ? kInvalidIndex : 4 * first;
      corner_count[v] = n;
    }
  });
  parallel_for(ne, kGrain, [&](int64_t b, int64_t end) {
    for (int64_t e = b; e < end; ++e) {
      const uint32_t c0 = t.edge_corners[2 * e], c1 = t.edge_corners[2 * e + 1];
      uint32_t first = std::min(4 * c0 + 1, 4 * t.next(c0) + 3);
      if (c1 != kInvalidIndex) first = std::min({first, 4 * c1 + 1, 4 * t.next(c1) + 3});
      some_corner[nv + e] = first;
      corner_count[nv + e] = c1 == kInvalidIndex ? 2 : 4;
    }
  });
  const uint32_t nf = m.num_faces();
  parallel_for(nf, kGrain, [&](int64_t b, int64_t end) {
    for (int64_t f = b; f < end; ++f) {
      some_corner[nv + ne + f] = 4 * m.face_offsets[f] + 2;
      corner_count[nv + ne + f] = m.face_offsets[f + 1] - m.face_offsets[f];
    }
  });
  build_fans(child, ct, some_corner, corner_count);
}

// Crease sharpness of one level: per edge (boundary edges are infinitely sharp by rule, not
// stored) and per vertex (boundary corners likewise). `any` is false when all are 0, and
// then the level takes the crease-free loops.
struct Sharpness {
  std::vector<float> edge, vertex;
  bool any = false;
};

// OpenSubdiv's uniform creasing: infinite stays infinite, otherwise s − 1 down to 0.
float decay(float s) { return s >= kInfiniteSharpness ? kInfiniteSharpness : (s > 1.0f ? s - 1.0f : 0.0f); }

uint32_t edge_hi(const Topology& t, uint32_t e) {
  uint32_t c = t.edge_corners[2 * size_t(e)];
  return std::max(t.vtx(c), t.vtx(t.next(c)));
}

// The edge between a and b, or kInvalidIndex.
uint32_t find_edge(const Topology& t, uint32_t a, uint32_t b) {
  uint32_t lo = std::min(a, b), hi = std::max(a, b);
  uint32_t first = t.edge_offsets[lo], last = t.edge_offsets[lo + 1];
  while (first < last) {
    uint32_t mid = first + (last - first) / 2;
    uint32_t h = edge_hi(t, mid);
    if (h == hi) return mid;
    if (h < hi) first = mid + 1;
    else last = mid;
  }
  return kInvalidIndex;
}

// Unit normal of face f by Newell's method (zero for a degenerate face).
glm::dvec3 face_normal(const IndexedMesh& m, uint32_t f) {
  glm::dvec3 n(0);
  for (uint32_t c = m.face_offsets[f], e = m.face_offsets[f + 1]; c < e; ++c) {
    glm::dvec3 a(m.positions[m.face_vertices[c]]);
    glm::dvec3 b(m.positions[m.face_vertices[c + 1 == e ? m.face_offsets[f] : c + 1]]);
    n += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  double len = glm::length(n);
  return len > 0 ? n / len : glm::dvec3(0);
}

void check_sharpness(float s, const char* what, uint32_t a, uint32_t b) {
  if (!(s >= 0.0f))
    fail("{} ({}{}{}) has sharpness {}; it must be a number >= 0", what, a,
         b == kInvalidIndex ? "" : ", ", b == kInvalidIndex ? std::string() : std::to_string(b), s);
}

// The level-0 sharpness from the options (validated against the mesh).
Sharpness input_sharpness(const IndexedMesh& m, const Topology& t, const SubdivideOptions& opt) {
  Sharpness sh;
  const uint32_t nv = m.num_vertices(), ne = t.num_edges();
  if (opt.creases.empty() && opt.corners.empty() && !(opt.crease_angle_deg > 0)) return sh;
  sh.edge.assign(ne, 0.0f);
  sh.vertex.assign(nv, 0.0f);
  for (const SubdivisionCrease& c : opt.creases) {
    check_sharpness(c.sharpness, "crease", c.v0, c.v1);
    if (c.v0 >= nv || c.v1 >= nv)
      fail("crease ({}, {}) names a vertex beyond the mesh's {} vertices", c.v0, c.v1, nv);
    uint32_t e = c.v0 == c.v1 ? kInvalidIndex : find_edge(t, c.v0, c.v1);
    if (e == kInvalidIndex) fail("crease ({}, {}) is not an edge of the mesh", c.v0, c.v1);
    sh.edge[e] = std::max(sh.edge[e], std::min(c.sharpness, kInfiniteSharpness));
  }
  for (const SubdivisionCorner& c : opt.corners) {
    check_sharpness(c.sharpness, "corner", c.vertex, kInvalidIndex);
    if (c.vertex >= nv) fail("corner {} is beyond the mesh's {} vertices", c.vertex, nv);
    sh.vertex[c.vertex] = std::max(sh.vertex[c.vertex], std::min(c.sharpness, kInfiniteSharpness));
  }
  if (opt.crease_angle_deg > 0) {
    const double cos_limit = std::cos(opt.crease_angle_deg * std::numbers::pi / 180);
    parallel_for(ne, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        uint32_t c0 = t.edge_corners[2 * i], c1 = t.edge_corners[2 * i + 1];
        if (c1 == kInvalidIndex) continue;
        glm::dvec3 n0 = face_normal(m, t.corner_face[c0]), n1 = face_normal(m, t.corner_face[c1]);
        if (glm::dot(n0, n0) == 0 || glm::dot(n1, n1) == 0) continue;
        if (glm::dot(n0, n1) < cos_limit) sh.edge[i] = kInfiniteSharpness;
      }
    });
  }
  for (uint32_t e = 0; e < ne && !sh.any; ++e) sh.any = sh.edge[e] > 0 && t.edge_corners[2 * e + 1] != kInvalidIndex;
  for (uint32_t v = 0; v < nv && !sh.any; ++v) sh.any = sh.vertex[v] > 0;
  if (!sh.any) sh = Sharpness{};
  return sh;
}

// The sharpness of the level refined from one with `parent` (nvp vertices, nep edges), on
// that level's topology `t`: the two halves of an edge inherit decay(s), new edges are smooth.
Sharpness child_sharpness(const Sharpness& parent, uint32_t nvp, uint32_t nep, const Topology& t) {
  Sharpness sh;
  const uint32_t nv = t.m->num_vertices(), ne = t.num_edges();
  sh.edge.assign(ne, 0.0f);
  sh.vertex.assign(nv, 0.0f);
  std::atomic<bool> any{false};
  parallel_for(nvp, kGrain, [&](int64_t b, int64_t e) {
    bool local = false;
    for (int64_t v = b; v < e; ++v) {
      float s = decay(parent.vertex[v]);
      sh.vertex[v] = s;
      local |= s > 0;
      // Edges from old vertex v (always their smaller end) to edge points nvp + pe.
      for (uint32_t k = t.edge_offsets[v]; k < t.edge_offsets[v + 1]; ++k) {
        uint32_t hi = edge_hi(t, k);
        if (hi < nvp || hi >= nvp + nep) continue;
        float es = decay(parent.edge[hi - nvp]);
        sh.edge[k] = es;
        local |= es > 0 && t.edge_corners[2 * size_t(k) + 1] != kInvalidIndex;
      }
    }
    if (local) any.store(true, std::memory_order_relaxed);
  });
  sh.any = any.load();
  if (!sh.any) sh = Sharpness{};
  return sh;
}

double loop_beta(uint32_t n) {
  if (n == 6) return 1.0 / 16;
  double a = 0.375 + 0.25 * std::cos(2 * std::numbers::pi / n);
  return (0.625 - a * a) / n;
}

// Boundary vertex rule shared by Loop and Catmull-Clark (edge-and-corner interpolation).
glm::vec3 boundary_vertex(const Topology& t, const glm::vec3* p, uint32_t v) {
  uint32_t end = t.ring_offsets[v + 1];
  if (t.fan_size(v) == 1) return p[v];  // corner
  return 0.75f * p[v] + 0.125f * (p[t.ring[end - 2]] + p[t.ring[end - 1]]);
}

// Butterfly stencil of an extraordinary interior vertex v for its edge to w (ZSS96).
glm::vec3 butterfly_stencil(const Topology& t, const glm::vec3* p, uint32_t v, uint32_t w) {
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
glm::vec3 other_boundary_neighbour(const Topology& t, const glm::vec3* p, uint32_t a, uint32_t b) {
  uint32_t end = t.ring_offsets[a + 1];
  uint32_t n0 = t.ring[end - 2], n1 = t.ring[end - 1];
  if (t.fan_size(a) == 1) return 2.0f * p[a] - p[b];
  return p[n0 == b ? n1 : n0];
}

glm::vec3 butterfly_edge(const Topology& t, const glm::vec3* p, uint32_t e) {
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

glm::vec3 smooth_vertex_cc(const Topology& t, const glm::vec3* p, const glm::vec3* fp, uint32_t v) {
  const uint32_t n = t.valence(v), o = t.ring_offsets[v];
  glm::vec3 sr(0), sf(0);
  for (uint32_t k = o; k < o + n; ++k) {
    sr += p[t.ring[k]];
    sf += fp[t.corner_face[t.ring_corner[k]]];
  }
  float inv = 1.0f / float(n);
  return (float(n - 2) * inv) * p[v] + (inv * inv) * (sr + sf);
}

glm::vec3 smooth_vertex_loop(const Topology& t, const glm::vec3* p, uint32_t v) {
  const uint32_t n = t.valence(v), o = t.ring_offsets[v];
  glm::vec3 sr(0);
  for (uint32_t k = o; k < o + n; ++k) sr += p[t.ring[k]];
  float beta = float(loop_beta(n));
  return (1.0f - float(n) * beta) * p[v] + beta * sr;
}

// Edge point of edge i with creases (Sdc's ComputeEdgeVertexMask with uniform creasing).
glm::vec3 sharp_edge_point(const Topology& t, const glm::vec3* p, const glm::vec3* fp, const Sharpness& sh,
                           uint32_t i, bool cc) {
  uint32_t c0 = t.edge_corners[2 * size_t(i)], c1 = t.edge_corners[2 * size_t(i) + 1];
  glm::vec3 ends = p[t.vtx(c0)] + p[t.vtx(t.next(c0))];
  float s = sh.edge[i];
  if (c1 == kInvalidIndex || s >= 1.0f) return 0.5f * ends;
  glm::vec3 wings = cc ? fp[t.corner_face[c0]] + fp[t.corner_face[c1]]
                       : p[t.vtx(t.prev(c0))] + p[t.vtx(t.prev(c1))];
  float vw = cc ? 0.25f : 0.375f, fw = cc ? 0.25f : 0.125f;
  if (s > 0.0f) {  // crease to smooth: the parent's midpoint blended in by s
    vw = s * 0.5f + (1.0f - s) * vw;
    fw *= 1.0f - s;
  }
  return vw * ends + fw * wings;
}

// Vertex point of v with creases: the rule of the parent (by sharp edges and vertex
// sharpness) and of the child (sharpness decayed), blended when they differ (Sdc's
// ComputeVertexVertexMask and Crease::ComputeFractionalWeightAtVertex).
glm::vec3 sharp_vertex_point(const Topology& t, const glm::vec3* p, const glm::vec3* fp, const Sharpness& sh,
                             uint32_t v, bool cc) {
  enum Rule { kSmooth, kDart, kCrease, kCorner };
  const uint32_t n = t.valence(v), o = t.ring_offsets[v], nf = t.fan_size(v);
  if (n == 0) return p[v];
  const float pv = t.boundary[v] && nf == 1 ? kInfiniteSharpness : sh.vertex[v], cv = decay(pv);
  uint32_t pn = 0, cn = 0, pe[2] = {0, 0}, ce[2] = {0, 0};
  float transition_sum = 0.0f;
  uint32_t transitions = 0;
  if (pv > 0.0f && cv <= 0.0f) {
    transition_sum = pv;
    transitions = 1;
  }
  for (uint32_t k = 0; k < n; ++k) {
    float s = kInfiniteSharpness;  // the boundary vertex's last neighbour: a boundary edge
    if (k < nf) {
      uint32_t c = t.ring_corner[o + k];
      if (t.twin(c) != kInvalidIndex) s = sh.edge[t.corner_edge[c]];
    }
    if (s <= 0.0f) continue;
    if (pn++ == 0) pe[0] = k;
    pe[1] = k;
    if (decay(s) > 0.0f) {
      if (cn++ == 0) ce[0] = k;
      ce[1] = k;
    } else {
      transition_sum += s;
      ++transitions;
    }
  }
  auto rule = [](float vs, uint32_t sharp) { return vs > 0.0f || sharp > 2 ? kCorner : Rule(sharp); };
  auto mask = [&](Rule r, const uint32_t* e) {
    if (r == kCorner) return p[v];
    if (r == kCrease) return 0.75f * p[v] + 0.125f * (p[t.ring[o + e[0]]] + p[t.ring[o + e[1]]]);
    return cc ? smooth_vertex_cc(t, p, fp, v) : smooth_vertex_loop(t, p, v);
  };
  const Rule pr = rule(pv, pn), cr = rule(cv, cn);
  glm::vec3 pos = mask(pr, pe);
  if (pr <= kDart || cr == pr) return pos;
  float w = std::min(1.0f, transition_sum / float(transitions));
  return w * pos + (1.0f - w) * mask(cr, ce);
}

// One level; for Catmull-Clark with `child_topology`, also the refined mesh's topology
// (its m pointer must be reset once the returned mesh has its final address).
IndexedMesh refine(const IndexedMesh& m, const Topology& t, const Sharpness& sh, SubdivisionScheme scheme,
                   Topology* child_topology) {
  const uint32_t nv = m.num_vertices(), nf = m.num_faces(), nc = m.num_corners(), ne = t.num_edges();
  const bool cc = scheme == SubdivisionScheme::CatmullClark;
  const glm::vec3* p = m.positions.data();

  IndexedMesh out;
  resize_huge(out.positions, size_t(nv) + ne + (cc ? nf : 0));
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
  if (sh.any)
    parallel_for(ne, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) ep[i] = sharp_edge_point(t, p, fp, sh, uint32_t(i), cc);
    });
  else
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
  if (sh.any)
    parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) vp[i] = sharp_vertex_point(t, p, fp, sh, uint32_t(i), cc);
    });
  else
    parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        uint32_t v = uint32_t(i), n = t.valence(v);
        if (scheme == SubdivisionScheme::Butterfly || n == 0) vp[v] = p[v];
        else if (t.boundary[v]) vp[v] = boundary_vertex(t, p, v);
        else if (cc) vp[v] = smooth_vertex_cc(t, p, fp, v);
        else vp[v] = smooth_vertex_loop(t, p, v);
      }
    });

  // Faces, materials and UVs (linear: old values, then one edge midpoint per corner, then
  // one centroid per face for Catmull-Clark).
  const bool uv = m.uvs.present();
  const uint32_t nuv = uv ? uint32_t(m.uvs.values.size()) : 0;
  std::vector<glm::vec2> corner_uv;
  if (uv) {
    out.uvs.binding = mesh::Binding::PerCorner;
    resize_huge(out.uvs.values, size_t(nuv) + nc + (cc ? nf : 0));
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
    resize_huge(out.face_offsets, size_t(nc) + 1);
    resize_huge(out.face_vertices, size_t(nc) * 4);
    if (uv) resize_huge(out.uvs.indices, size_t(nc) * 4);
    if (mats) resize_huge(out.face_materials, nc);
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
    resize_huge(out.face_offsets, size_t(nf) * 4 + 1);
    resize_huge(out.face_vertices, size_t(nf) * 12);
    if (uv) resize_huge(out.uvs.indices, size_t(nf) * 12);
    if (mats) resize_huge(out.face_materials, size_t(nf) * 4);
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
  if (child_topology && cc) build_cc_child_topology(out, m, t, *child_topology);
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
  const bool tagged = !opt.creases.empty() || !opt.corners.empty() || opt.crease_angle_deg > 0;
  if (tagged && opt.scheme == SubdivisionScheme::Butterfly)
    fail("creases and corners apply to Loop and Catmull-Clark, not to the butterfly scheme");
  if (!(opt.crease_angle_deg >= 0 && opt.crease_angle_deg <= 180))
    fail("crease angle must be in [0, 180] degrees (got {})", opt.crease_angle_deg);
  // Level 0 reads the input itself (refine ignores its normals and colours).
  // Catmull-Clark levels after the first derive their topology from the previous level's.
  IndexedMesh cur;
  Sharpness sh;
  uint32_t parent_nv = 0, parent_ne = 0;
  Topology t;
  bool have_topology = false;
  for (int l = 0; l < std::max(opt.levels, tagged ? 1 : 0); ++l) {
    const IndexedMesh& level = l == 0 ? mesh : cur;
    if (!have_topology) build_topology(level, t);
    if (l == 0) sh = input_sharpness(level, t, opt);
    else if (sh.any) sh = child_sharpness(sh, parent_nv, parent_ne, t);
    if (l == opt.levels) break;  // levels 0: the tags were only validated
    parent_nv = level.num_vertices();
    parent_ne = t.num_edges();
    const bool derive = opt.scheme == SubdivisionScheme::CatmullClark && l + 1 < opt.levels;
    Topology child;
    IndexedMesh next = refine(level, t, sh, opt.scheme, derive ? &child : nullptr);
    cur = std::move(next);
    t = std::move(child);
    t.m = &cur;
    have_topology = derive;
  }
  if (opt.levels == 0) {
    cur = mesh;
    cur.normals.clear();
    cur.colors.clear();
  }
  return cur;
}

SubdivisionScheme parse_subdivision_scheme(const std::string& name) {
  if (name == "loop") return SubdivisionScheme::Loop;
  if (name == "catmull-clark") return SubdivisionScheme::CatmullClark;
  if (name == "butterfly") return SubdivisionScheme::Butterfly;
  fail("unknown subdivision scheme '{}' (loop, catmull-clark, butterfly)", name);
}

}  // namespace cgpipe::geometry
