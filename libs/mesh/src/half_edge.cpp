// HalfEdgeMesh: construction from indexed faces, Euler operators, garbage collection, check.
//
// Construction (from_indexed) runs in linear time without hashing:
//  1. The corners are bucketed by the vertex their half-edge leaves (a counting sort, in
//     corner order, so everything below is deterministic).
//  2. The twin of corner a->b is searched in b's short bucket (parallel over corners); the
//     same pass counts same-direction duplicates, which flags non-manifold edges and
//     inconsistent orientation.
//  3. Edge numbers by a prefix over fixed chunks: a paired edge belongs to its lower corner,
//     an unpaired one gets a boundary half-edge as twin (while the mesh's arrays are allocated).
//  4. Per vertex (parallel): rotate around the vertex to find its boundary half-edge (if any),
//     link the boundary loop through it, and count the fan: a vertex whose rotation misses
//     some of its corners has several fans (non-manifold).
#include "cgpipe/mesh/half_edge.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "cgpipe/core/counting_sort.hpp"
#include "cgpipe/core/default_init.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"

namespace cgpipe::mesh {

// ---- property container -------------------------------------------------------------------
namespace detail {
PropertyContainer::PropertyContainer(const PropertyContainer& o) : size_(o.size_) {
  for (const auto& a : o.arrays_) arrays_.push_back(a->clone());
}
PropertyContainer& PropertyContainer::operator=(const PropertyContainer& o) {
  if (this != &o) {
    PropertyContainer tmp(o);
    *this = std::move(tmp);
  }
  return *this;
}
BasePropertyArray* PropertyContainer::find(std::string_view name) const {
  for (const auto& a : arrays_)
    if (a->name() == name) return a.get();
  return nullptr;
}
void PropertyContainer::remove(const BasePropertyArray* a) {
  auto it = std::find_if(arrays_.begin(), arrays_.end(),
                         [&](const auto& p) { return p.get() == a; });
  CGPIPE_CHECK_MSG(it != arrays_.end(), "property does not belong to this mesh");
  arrays_.erase(it);
}
std::vector<std::string> PropertyContainer::names() const {
  std::vector<std::string> n;
  for (const auto& a : arrays_) n.push_back(a->name());
  return n;
}
void PropertyContainer::resize(size_t n) {
  for (auto& a : arrays_) a->resize(n);
  size_ = n;
}
void PropertyContainer::copy_element(size_t from, size_t to) {
  for (auto& a : arrays_) a->copy_element(from, to);
}
void PropertyContainer::compact(const std::vector<uint32_t>& kept) {
  for (auto& a : arrays_) a->compact(kept);
  size_ = kept.size();
}
}  // namespace detail

// ---- basics -----------------------------------------------------------------------------------
HalfEdgeMesh::HalfEdgeMesh() { points_ = add_vertex_property<glm::vec3>(kPointProperty); }

HalfEdgeMesh::HalfEdgeMesh(const HalfEdgeMesh& o)
    : materials(o.materials),
      halfedge_vertex_(o.halfedge_vertex_),
      halfedge_next_(o.halfedge_next_),
      halfedge_prev_(o.halfedge_prev_),
      halfedge_face_(o.halfedge_face_),
      vertex_outgoing_(o.vertex_outgoing_),
      face_halfedge_(o.face_halfedge_),
      vertex_deleted_(o.vertex_deleted_),
      edge_deleted_(o.edge_deleted_),
      face_deleted_(o.face_deleted_),
      deleted_vertices_(o.deleted_vertices_),
      deleted_edges_(o.deleted_edges_),
      deleted_faces_(o.deleted_faces_),
      vprops_(o.vprops_),
      hprops_(o.hprops_),
      eprops_(o.eprops_),
      fprops_(o.fprops_) {
  rebind();
}

HalfEdgeMesh& HalfEdgeMesh::operator=(const HalfEdgeMesh& o) {
  if (this != &o) {
    HalfEdgeMesh tmp(o);
    *this = std::move(tmp);
  }
  return *this;
}

void HalfEdgeMesh::rebind() { points_ = get_vertex_property<glm::vec3>(kPointProperty); }

void HalfEdgeMesh::resize(uint32_t nv, uint32_t ne, uint32_t nf) {
  deleted_vertices_ = deleted_edges_ = deleted_faces_ = 0;
  // The arrays filled side by side (their first-touch page faults are most of the cost).
  parallel_for(7, 1, [&](int64_t b, int64_t e) {
    for (int64_t task = b; task < e; ++task) switch (task) {
        case 0: halfedge_vertex_.assign(2 * size_t(ne), kInvalidIndex); break;
        case 1: halfedge_next_.assign(2 * size_t(ne), kInvalidIndex); break;
        case 2: halfedge_prev_.assign(2 * size_t(ne), kInvalidIndex); break;
        case 3: halfedge_face_.assign(2 * size_t(ne), kInvalidIndex); break;
        case 4:
          vertex_outgoing_.assign(nv, kInvalidIndex);
          vertex_deleted_.assign(nv, 0);
          vprops_.resize(nv);
          break;
        case 5:
          face_halfedge_.assign(nf, kInvalidIndex);
          face_deleted_.assign(nf, 0);
          fprops_.resize(nf);
          break;
        default:
          edge_deleted_.assign(ne, 0);
          eprops_.resize(ne);
          hprops_.resize(2 * size_t(ne));
      }
  });
}

VertexHandle HalfEdgeMesh::add_vertex(const glm::vec3& p) {
  vertex_outgoing_.push_back(kInvalidIndex);
  vertex_deleted_.push_back(0);
  vprops_.push_back();
  VertexHandle v(uint32_t(vertex_outgoing_.size() - 1));
  points_[v] = p;
  return v;
}

HalfedgeHandle HalfEdgeMesh::new_edge(VertexHandle from, VertexHandle to) {
  edge_deleted_.push_back(0);
  halfedge_vertex_.push_back(to.idx);
  halfedge_vertex_.push_back(from.idx);
  for (auto* a : {&halfedge_next_, &halfedge_prev_, &halfedge_face_}) {
    a->push_back(kInvalidIndex);
    a->push_back(kInvalidIndex);
  }
  eprops_.push_back();
  hprops_.resize(halfedge_vertex_.size());
  return HalfedgeHandle(uint32_t(halfedge_vertex_.size() - 2));
}

FaceHandle HalfEdgeMesh::new_face() {
  face_halfedge_.push_back(kInvalidIndex);
  face_deleted_.push_back(0);
  fprops_.push_back();
  return FaceHandle(uint32_t(face_halfedge_.size() - 1));
}

uint32_t HalfEdgeMesh::valence(VertexHandle v) const {
  uint32_t n = 0;
  for (HalfedgeHandle h : outgoing_halfedges(v)) {
    (void)h;
    ++n;
  }
  return n;
}

uint32_t HalfEdgeMesh::valence(FaceHandle f) const {
  uint32_t n = 0;
  for (HalfedgeHandle h : halfedges(f)) {
    (void)h;
    ++n;
  }
  return n;
}

bool HalfEdgeMesh::is_triangle_mesh() const {
  for (FaceHandle f : faces())
    if (valence(f) != 3) return false;
  return true;
}

HalfedgeHandle HalfEdgeMesh::find_halfedge(VertexHandle a, VertexHandle b) const {
  for (HalfedgeHandle h : outgoing_halfedges(a))
    if (to_vertex(h) == b) return h;
  return {};
}

std::vector<HalfedgeHandle> HalfEdgeMesh::boundary_loops() const {
  std::vector<HalfedgeHandle> loops;
  std::vector<uint8_t> seen(halfedges_size(), 0);
  for (HalfedgeHandle h : halfedges()) {
    if (!is_boundary(h) || seen[h.idx]) continue;
    loops.push_back(h);
    HalfedgeHandle g = h;
    do {
      seen[g.idx] = 1;
      g = next(g);
    } while (g != h);
  }
  return loops;
}

void HalfEdgeMesh::adjust_outgoing(VertexHandle v) {
  HalfedgeHandle start = halfedge(v);
  if (!start.valid()) return;
  HalfedgeHandle h = start;
  do {
    if (is_boundary(h)) {
      set_halfedge(v, h);
      return;
    }
    h = ccw_rotated(h);
  } while (h != start);
}

// ---- construction -------------------------------------------------------------------------
namespace {

struct OutEntry {
  uint32_t to;      // the vertex the corner's half-edge points to
  uint32_t corner;  // the corner (its half-edge points to face_vertices[corner])
};

enum class EdgeProblem : uint8_t { None, NonManifold, Orientation };

// The corner arrays that build_core's parallel loops fill whole are DefaultInitVectors:
// resize leaves them uninitialized (no serial zero-fill of ~50 MB for 1M triangles; their
// pages are first touched in parallel).
struct CoreResult {
  // Smallest corner on a non-manifold or misoriented edge (kInvalidIndex when none).
  uint32_t bad_corner = kInvalidIndex;
  std::vector<uint8_t> bad_edge_corner;  // filled only when `collect_bad`: per corner
  std::vector<uint32_t> nonmanifold_vertices;
  DefaultInitVector<uint32_t> corner_halfedge;  // half-edge of each corner
  DefaultInitVector<OutEntry> out;              // corners bucketed by origin vertex
  std::vector<uint32_t> out_offset;
};

struct Faces {
  uint32_t nv;
  std::span<const uint32_t> offsets;
  std::span<const uint32_t> fv;
  uint32_t nf() const { return uint32_t(offsets.size() - 1); }
};

uint32_t face_of_corner(std::span<const uint32_t> offsets, uint32_t c) {
  return uint32_t(std::upper_bound(offsets.begin(), offsets.end(), c) - offsets.begin() - 1);
}

}  // namespace

struct HalfEdgeBuilder {
  // Steps 1-4 of the header comment. On an edge problem, returns early (mesh unusable) with
  // bad_corner set. Non-manifold vertices are listed, their extra fans left unlinked.
  static CoreResult build_core(HalfEdgeMesh& m, const Faces& in, bool collect_bad) {
    CoreResult r;
    const uint32_t nv = in.nv, nf = in.nf();
    const uint32_t nc = uint32_t(in.fv.size());
    const uint32_t* fv = in.fv.data();
    const uint32_t* off = in.offsets.data();

    // from-vertex of every corner's half-edge (the previous corner's vertex)
    DefaultInitVector<uint32_t> from(nc);
    parallel_for(nf, 4096, [&](int64_t b, int64_t e) {
      for (int64_t f = b; f < e; ++f) {
        uint32_t s = off[f], t = off[f + 1];
        uint32_t p = fv[t - 1];
        for (uint32_t c = s; c < t; ++c) {
          from[c] = p;
          p = fv[c];
        }
      }
    });
    // 1. bucket corners by origin vertex (counting sort, stable)
    r.out.resize(nc);
    OutEntry* sorted = r.out.data();
    stable_counting_sort(nc, nv, r.out_offset, [&](uint32_t c) { return from[c]; },
                         [&](uint32_t c, uint32_t at) { sorted[at] = {fv[c], c}; });
    const OutEntry* out = r.out.data();
    const uint32_t* oo = r.out_offset.data();

    // 2. twins (each corner's written below unless it is bad, which ends the build)
    DefaultInitVector<uint32_t> twin(nc);
    if (collect_bad) r.bad_edge_corner.assign(nc, 0);
    std::atomic<uint32_t> bad{kInvalidIndex};
    parallel_for(nc, 16384, [&](int64_t b, int64_t e) {
      uint32_t local_bad = kInvalidIndex;
      for (int64_t ci = b; ci < e; ++ci) {
        uint32_t c = uint32_t(ci), a = from[c], t = fv[c];
        uint32_t n_same = 0, n_opp = 0, partner = kInvalidIndex;
        for (uint32_t k = oo[a]; k < oo[a + 1]; ++k) n_same += out[k].to == t;
        for (uint32_t k = oo[t]; k < oo[t + 1]; ++k)
          if (out[k].to == a) {
            ++n_opp;
            partner = out[k].corner;
          }
        if (n_same == 1 && n_opp <= 1) {
          twin[c] = partner;
        } else {
          if (local_bad == kInvalidIndex) local_bad = c;
          if (collect_bad) r.bad_edge_corner[c] = 1;
        }
      }
      uint32_t cur = bad.load();
      while (local_bad < cur && !bad.compare_exchange_weak(cur, local_bad)) {
      }
    });
    r.bad_corner = bad.load();
    if (r.bad_corner != kInvalidIndex) return r;

    // 3. edge numbering: a paired edge belongs to its lower corner, an unpaired one to its
    // corner. Owners are counted in fixed chunks and numbered from their chunk's prefix (the
    // same numbers as one pass in corner order), each giving its twin the other half-edge, while the
    // mesh's arrays are allocated.
    constexpr uint32_t kNumberChunk = 1u << 16;
    const uint32_t chunks = (nc + kNumberChunk - 1) / kNumberChunk;
    std::vector<uint32_t> chunk_base(size_t(chunks) + 1, 0);
    auto owner = [&](uint32_t c) { return twin[c] == kInvalidIndex || c < twin[c]; };
    parallel_for(chunks, 1, [&](int64_t b, int64_t e) {
      for (int64_t k = b; k < e; ++k) {
        uint32_t n = 0;
        for (uint32_t c = uint32_t(k) * kNumberChunk, end = std::min(nc, c + kNumberChunk); c < end; ++c) n += owner(c);
        chunk_base[size_t(k) + 1] = n;
      }
    });
    for (uint32_t k = 0; k < chunks; ++k) chunk_base[k + 1] += chunk_base[k];
    const uint32_t ne = chunk_base[chunks];
    r.corner_halfedge.resize(nc);
    uint32_t* ch = r.corner_halfedge.data();
    parallel_for(2, 1, [&](int64_t b, int64_t e) {
      for (int64_t task = b; task < e; ++task) {
        if (task == 0) {
          m.resize(nv, ne, nf);
          continue;
        }
        parallel_for(chunks, 1, [&](int64_t b2, int64_t e2) {
          for (int64_t k = b2; k < e2; ++k) {
            uint32_t next_edge = chunk_base[size_t(k)];
            for (uint32_t c = uint32_t(k) * kNumberChunk, end = std::min(nc, c + kNumberChunk); c < end; ++c) {
              if (!owner(c)) continue;  // numbered by its twin
              ch[c] = 2 * next_edge;
              if (twin[c] != kInvalidIndex) ch[twin[c]] = 2 * next_edge + 1;  // only this corner writes it
              ++next_edge;
            }
          }
        });
      }
    });
    const uint32_t* he = r.corner_halfedge.data();
    uint32_t* hv = m.halfedge_vertex_.data();
    uint32_t* hn = m.halfedge_next_.data();
    uint32_t* hp = m.halfedge_prev_.data();
    uint32_t* hf = m.halfedge_face_.data();
    parallel_for(nf, 4096, [&](int64_t b, int64_t e) {
      for (int64_t f = b; f < e; ++f) {
        uint32_t s = off[f], t = off[f + 1];
        m.face_halfedge_[f] = he[s];
        for (uint32_t c = s; c < t; ++c) {
          uint32_t h = he[c];
          hv[h] = fv[c];
          hf[h] = uint32_t(f);
          hn[h] = he[c + 1 == t ? s : c + 1];
          hp[h] = he[c == s ? t - 1 : c - 1];
          if (twin[c] == kInvalidIndex) hv[h ^ 1] = from[c];  // boundary twin; face invalid
        }
      }
    });

    // 4. vertex fans and boundary links
    std::vector<uint8_t> nonmanifold(nv, 0);
    parallel_for(nv, 8192, [&](int64_t b, int64_t e) {
      for (int64_t vi = b; vi < e; ++vi) {
        uint32_t v = uint32_t(vi);
        uint32_t deg = oo[v + 1] - oo[v];
        if (deg == 0) continue;
        uint32_t h0 = he[out[oo[v]].corner];
        uint32_t h = h0, boundary = kInvalidIndex, count = 0;
        // counter-clockwise until the boundary or back to h0
        do {
          ++count;
          uint32_t g = hp[h] ^ 1u;
          if (hf[g] == kInvalidIndex) {
            boundary = g;
            break;
          }
          h = g;
        } while (h != h0 && count <= deg);
        if (boundary != kInvalidIndex) {
          // clockwise from the boundary half-edge over the whole open fan
          count = 0;
          h = boundary;
          while (true) {
            uint32_t t = h ^ 1u;  // arrives at v, inside a face
            h = hn[t];
            ++count;
            if (hf[h ^ 1u] == kInvalidIndex || count > deg) break;
          }
          uint32_t in_b = h ^ 1u;  // the boundary half-edge arriving at v
          hn[in_b] = boundary;
          hp[boundary] = in_b;
          m.vertex_outgoing_[v] = boundary;
        } else {
          m.vertex_outgoing_[v] = h0;
        }
        if (count != deg) nonmanifold[v] = 1;
      }
    });
    for (uint32_t v = 0; v < nv; ++v)
      if (nonmanifold[v]) r.nonmanifold_vertices.push_back(v);
    return r;
  }

  // Splits each listed vertex into one vertex per fan (the fan of its first corner keeps it).
  static void split_vertices(HalfEdgeMesh& m, const CoreResult& r,
                             std::vector<uint32_t>& original) {
    std::vector<uint8_t> seen(m.halfedges_size(), 0);
    for (uint32_t v : r.nonmanifold_vertices) {
      // outgoing inner half-edges of v, first-corner first
      bool first_fan = true;
      for (uint32_t k = r.out_offset[v]; k < r.out_offset[v + 1]; ++k) {
        HalfedgeHandle g(r.corner_halfedge[r.out[k].corner]);
        if (seen[g.idx]) continue;
        // find the fan's boundary half-edge, if open
        HalfedgeHandle h = g, boundary;
        do {
          HalfedgeHandle n = m.ccw_rotated(h);
          if (m.is_boundary(n)) {
            boundary = n;
            break;
          }
          h = n;
        } while (h != g);
        VertexHandle w(v);
        if (!first_fan) {
          w = VertexHandle(uint32_t(m.vertex_outgoing_.size()));
          m.vertex_outgoing_.push_back(kInvalidIndex);
          m.vertex_deleted_.push_back(0);
          original.push_back(original[v]);
        }
        first_fan = false;
        if (boundary.valid()) {
          h = boundary;
          while (true) {
            seen[h.idx] = 1;
            m.set_vertex(m.twin(h), w);
            h = m.next(m.twin(h));
            if (m.is_boundary(m.twin(h))) break;
          }
          seen[h.idx] = 1;
          m.set_vertex(m.twin(h), w);
          m.set_next(m.twin(h), boundary);
          m.set_halfedge(w, boundary);
        } else {
          h = g;
          do {
            seen[h.idx] = 1;
            m.set_vertex(m.twin(h), w);
            h = m.ccw_rotated(h);
          } while (h != g);
          m.set_halfedge(w, g);
        }
      }
    }
    m.vprops_.resize(m.vertex_outgoing_.size());
  }
};

namespace {

[[noreturn]] void throw_edge_problem(const Faces& in, uint32_t corner) {
  uint32_t nc = uint32_t(in.fv.size());
  uint32_t f0 = face_of_corner(in.offsets, corner);
  uint32_t s = in.offsets[f0];
  uint32_t a = corner == s ? in.fv[in.offsets[f0 + 1] - 1] : in.fv[corner - 1];
  uint32_t b = in.fv[corner];
  uint32_t lo = std::min(a, b), hi = std::max(a, b);
  std::vector<uint32_t> same_faces, uses_faces;
  for (uint32_t f = 0; f + 1 < in.offsets.size(); ++f) {
    uint32_t fs = in.offsets[f], ft = in.offsets[f + 1];
    for (uint32_t c = fs; c < ft && c < nc; ++c) {
      uint32_t p = c == fs ? in.fv[ft - 1] : in.fv[c - 1];
      if (p == a && in.fv[c] == b) same_faces.push_back(f);
      if ((p == a && in.fv[c] == b) || (p == b && in.fv[c] == a)) uses_faces.push_back(f);
    }
  }
  if (uses_faces.size() > 2) {
    std::string list;
    for (size_t i = 0; i < uses_faces.size() && i < 8; ++i)
      list += fmt::format("{}{}", i ? ", " : "", uses_faces[i]);
    if (uses_faces.size() > 8) list += ", ...";
    fail("non-manifold edge ({}, {}): used by {} faces ({})", lo, hi, uses_faces.size(), list);
  }
  fail("inconsistent orientation at edge ({}, {}): faces {} and {} both run {} -> {} "
       "(a non-orientable surface such as a Moebius strip, or a flipped face)",
       lo, hi, same_faces.at(0), same_faces.at(1), a, b);
}

// Exact deduplication of attribute values for to_indexed().
template <class T>
void dedup_corner_values(const std::vector<T>& per_corner, Attribute<T>& out) {
  constexpr size_t kWords = sizeof(T) / 4;
  using Key = std::array<uint32_t, kWords>;
  struct KeyHash {
    size_t operator()(const Key& k) const {
      uint64_t h = 1469598103934665603ull;
      for (uint32_t w : k) h = (h ^ w) * 1099511628211ull;
      return size_t(h);
    }
  };
  std::unordered_map<Key, uint32_t, KeyHash> index;
  out.binding = Binding::PerCorner;
  out.indices.resize(per_corner.size());
  for (size_t c = 0; c < per_corner.size(); ++c) {
    T value = per_corner[c];
    Key k;
    for (size_t i = 0; i < kWords; ++i) {
      float x = value[int(i)];
      if (x == 0.0f) x = 0.0f;  // +0 == -0
      std::memcpy(&k[i], &x, 4);
    }
    auto [it, inserted] = index.emplace(k, uint32_t(out.values.size()));
    if (inserted) out.values.push_back(value);
    out.indices[c] = it->second;
  }
}

template <class T>
void carry_attribute(HalfEdgeMesh& m, const Attribute<T>& a, const char* vname,
                     const char* hname, const std::vector<uint32_t>& original,
                     const std::vector<uint32_t>& corner_src,
                     std::span<const uint32_t> corner_halfedge) {
  if (a.binding == Binding::PerVertex) {
    auto p = m.add_vertex_property<T>(vname);
    auto& d = p.vector();
    for (size_t v = 0; v < d.size(); ++v) d[v] = a.values[original[v]];
  } else if (a.binding == Binding::PerCorner) {
    auto p = m.add_halfedge_property<T>(hname);
    auto& d = p.vector();
    for (size_t c = 0; c < corner_halfedge.size(); ++c)
      d[corner_halfedge[c]] = a.values[a.indices[corner_src.empty() ? c : corner_src[c]]];
  }
}

bool has_repeated_vertex(std::span<const uint32_t> f, std::vector<uint32_t>& scratch,
                         uint32_t* which) {
  if (f.size() <= 16) {
    for (size_t i = 0; i < f.size(); ++i)
      for (size_t j = i + 1; j < f.size(); ++j)
        if (f[i] == f[j]) {
          *which = f[i];
          return true;
        }
    return false;
  }
  scratch.assign(f.begin(), f.end());
  std::sort(scratch.begin(), scratch.end());
  auto it = std::adjacent_find(scratch.begin(), scratch.end());
  if (it == scratch.end()) return false;
  *which = *it;
  return true;
}

}  // namespace

HalfEdgeMesh HalfEdgeMesh::from_indexed(const IndexedMesh& mesh,
                                        const HalfEdgeFromIndexedOptions& opt) {
  mesh.check();
  const uint32_t nf = mesh.num_faces();
  // Degenerate faces.
  std::atomic<uint32_t> first_bad{kInvalidIndex};
  parallel_for(nf, 4096, [&](int64_t b, int64_t e) {
    std::vector<uint32_t> scratch;
    for (int64_t f = b; f < e; ++f) {
      auto fs = mesh.face(FaceHandle(uint32_t(f)));
      uint32_t w;
      if (fs.size() < 3 || has_repeated_vertex(fs, scratch, &w)) {
        uint32_t cur = first_bad.load();
        while (uint32_t(f) < cur && !first_bad.compare_exchange_weak(cur, uint32_t(f))) {
        }
        break;
      }
    }
  });
  std::vector<uint32_t> kept_faces;  // empty: all
  std::vector<uint32_t> offsets2, fv2, corner_src;
  Faces in{mesh.num_vertices(), mesh.face_offsets, mesh.face_vertices};
  if (first_bad.load() != kInvalidIndex) {
    uint32_t f = first_bad.load();
    auto fs = mesh.face(FaceHandle(f));
    std::vector<uint32_t> scratch;
    uint32_t w = 0;
    if (!opt.repair) {
      if (fs.size() < 3) fail("face {} has fewer than 3 vertices ({})", f, fs.size());
      has_repeated_vertex(fs, scratch, &w);
      fail("face {} uses vertex {} twice", f, w);
    }
    offsets2.push_back(0);
    for (uint32_t g = 0; g < nf; ++g) {
      auto gs = mesh.face(FaceHandle(g));
      if (gs.size() < 3 || has_repeated_vertex(gs, scratch, &w)) continue;
      kept_faces.push_back(g);
      for (uint32_t i = 0; i < gs.size(); ++i) corner_src.push_back(mesh.first_corner(FaceHandle(g)) + i);
      fv2.insert(fv2.end(), gs.begin(), gs.end());
      offsets2.push_back(uint32_t(fv2.size()));
    }
    in = Faces{mesh.num_vertices(), offsets2, fv2};
  }

  std::vector<uint32_t> original(mesh.num_vertices());
  std::iota(original.begin(), original.end(), 0u);
  HalfEdgeMesh m;
  CoreResult r = HalfEdgeBuilder::build_core(m, in, opt.repair);
  if (r.bad_corner != kInvalidIndex) {
    if (!opt.repair) throw_edge_problem(in, r.bad_corner);
    // Detach the extra faces of each problem edge (header, repair step 2).
    std::vector<uint32_t> fv3(in.fv.begin(), in.fv.end());
    struct Use {
      uint64_t key;
      uint32_t corner;
      bool forward;
    };
    std::vector<Use> uses;
    auto prev_corner = [&](uint32_t c) {
      uint32_t f = face_of_corner(in.offsets, c);
      return c == in.offsets[f] ? in.offsets[f + 1] - 1 : c - 1;
    };
    for (uint32_t c = 0; c < in.fv.size(); ++c) {
      if (!r.bad_edge_corner[c]) continue;
      uint32_t a = in.fv[prev_corner(c)], b = in.fv[c];
      uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      uses.push_back({key, c, a < b});
    }
    std::sort(uses.begin(), uses.end(), [](const Use& x, const Use& y) {
      return x.key != y.key ? x.key < y.key : x.corner < y.corner;
    });
    std::unordered_map<uint32_t, uint32_t> corner_copy;  // corner -> its new vertex
    auto detach_corner = [&](uint32_t c) {
      auto [it, inserted] = corner_copy.emplace(c, uint32_t(original.size()));
      if (inserted) original.push_back(in.fv[c]);
      fv3[c] = it->second;
    };
    for (size_t i = 0; i < uses.size();) {
      size_t j = i;
      while (j < uses.size() && uses[j].key == uses[i].key) ++j;
      size_t partner = j;
      for (size_t k = i + 1; k < j; ++k)
        if (uses[k].forward != uses[i].forward) {
          partner = k;
          break;
        }
      for (size_t k = i + 1; k < j; ++k) {
        if (k == partner) continue;
        detach_corner(prev_corner(uses[k].corner));
        detach_corner(uses[k].corner);
      }
      i = j;
    }
    fv2 = std::move(fv3);
    if (offsets2.empty()) offsets2.assign(in.offsets.begin(), in.offsets.end());
    in = Faces{uint32_t(original.size()), offsets2, fv2};
    m = HalfEdgeMesh();
    r = HalfEdgeBuilder::build_core(m, in, false);
    CGPIPE_CHECK(r.bad_corner == kInvalidIndex);
  }
  if (!r.nonmanifold_vertices.empty()) {
    if (!opt.repair)
      fail("non-manifold vertex {}: its faces form more than one fan (a bowtie)",
           original[r.nonmanifold_vertices[0]]);
    HalfEdgeBuilder::split_vertices(m, r, original);
  }
  // Geometry and attributes.
  auto& pts = m.points_.vector();
  for (size_t v = 0; v < pts.size(); ++v) pts[v] = mesh.positions[original[v]];
  carry_attribute(m, mesh.normals, kVertexNormalProperty, kHalfedgeNormalProperty, original,
                  corner_src, r.corner_halfedge);
  carry_attribute(m, mesh.uvs, kVertexUvProperty, kHalfedgeUvProperty, original, corner_src,
                  r.corner_halfedge);
  carry_attribute(m, mesh.colors, kVertexColorProperty, kHalfedgeColorProperty, original,
                  corner_src, r.corner_halfedge);
  if (!mesh.face_materials.empty()) {
    auto p = m.add_face_property<int32_t>(kFaceMaterialProperty, -1);
    auto& d = p.vector();
    for (size_t f = 0; f < d.size(); ++f)
      d[f] = mesh.face_materials[kept_faces.empty() ? f : kept_faces[f]];
  }
  m.materials = mesh.materials;
  return m;
}

IndexedMesh HalfEdgeMesh::to_indexed() const {
  IndexedMesh out;
  std::vector<uint32_t> vmap(vertices_size(), kInvalidIndex);
  for (VertexHandle v : vertices()) {
    vmap[v.idx] = out.num_vertices();
    out.positions.push_back(position(v));
  }
  std::vector<uint32_t> corner_halfedge;
  out.face_offsets.reserve(n_faces() + 1);
  out.face_vertices.reserve(n_halfedges());
  for (FaceHandle f : faces()) {
    for (HalfedgeHandle h : halfedges(f)) {
      out.face_vertices.push_back(vmap[to_vertex(h).idx]);
      corner_halfedge.push_back(h.idx);
    }
    out.face_offsets.push_back(uint32_t(out.face_vertices.size()));
  }
  auto carry = [&](auto& attr, const char* vname, const char* hname, auto tag) {
    using T = decltype(tag);
    if (auto p = get_vertex_property<T>(vname)) {
      attr.binding = Binding::PerVertex;
      for (VertexHandle v : vertices()) attr.values.push_back(p[v]);
    } else if (auto q = get_halfedge_property<T>(hname)) {
      std::vector<T> per_corner(corner_halfedge.size());
      for (size_t c = 0; c < corner_halfedge.size(); ++c)
        per_corner[c] = q[HalfedgeHandle(corner_halfedge[c])];
      dedup_corner_values(per_corner, attr);
    }
  };
  carry(out.normals, kVertexNormalProperty, kHalfedgeNormalProperty, glm::vec3());
  carry(out.uvs, kVertexUvProperty, kHalfedgeUvProperty, glm::vec2());
  carry(out.colors, kVertexColorProperty, kHalfedgeColorProperty, glm::vec3());
  if (auto p = get_face_property<int32_t>(kFaceMaterialProperty)) {
    for (FaceHandle f : faces()) out.face_materials.push_back(p[f]);
    out.materials = materials;
  } else if (!materials.empty()) {
    out.materials = materials;
  }
  return out;
}

// ---- Euler operators --------------------------------------------------------------------
VertexHandle HalfEdgeMesh::split_edge(EdgeHandle e, const glm::vec3& p) {
  CGPIPE_CHECK(!is_deleted(e));
  HalfedgeHandle h = halfedge(e, 0), o = halfedge(e, 1);
  VertexHandle b = to_vertex(h);
  FaceHandle fh = face(h), fo = face(o);
  HalfedgeHandle hn = next(h), op = prev(o);
  VertexHandle v = add_vertex(p);
  HalfedgeHandle nh = new_edge(v, b), no = twin(nh);
  set_vertex(h, v);  // h: a -> v; o: v -> a
  set_next(h, nh);
  set_next(nh, hn);
  set_face(nh, fh);
  set_next(op, no);
  set_next(no, o);
  set_face(no, fo);
  hprops_.copy_element(h.idx, nh.idx);
  hprops_.copy_element(o.idx, no.idx);
  set_halfedge(v, is_boundary(o) ? o : nh);
  if (halfedge(b) == o) set_halfedge(b, no);

  if (fh.valid() && next(next(next(next(h)))) == h) {  // was a triangle: (a, v, b, c)
    VertexHandle c = to_vertex(hn);
    HalfedgeHandle x2 = next(hn);
    HalfedgeHandle t = new_edge(c, v), u = twin(t);
    FaceHandle f2 = new_face();
    fprops_.copy_element(fh.idx, f2.idx);
    set_next(hn, t);
    set_next(t, nh);
    set_face(nh, f2);
    set_face(hn, f2);
    set_face(t, f2);
    set_next(h, u);
    set_next(u, x2);
    set_face(u, fh);
    set_halfedge(fh, h);
    set_halfedge(f2, nh);
    hprops_.copy_element(h.idx, t.idx);
    hprops_.copy_element(hn.idx, u.idx);
  }
  if (fo.valid() && next(next(next(next(o)))) == o) {  // (b, v, a, d)
    HalfedgeHandle y1 = next(o), y2 = next(y1);
    VertexHandle d = to_vertex(y1);
    HalfedgeHandle s = new_edge(d, v), w = twin(s);
    FaceHandle f3 = new_face();
    fprops_.copy_element(fo.idx, f3.idx);
    set_next(y1, s);
    set_next(s, o);
    set_face(o, f3);
    set_face(y1, f3);
    set_face(s, f3);
    set_next(no, w);
    set_next(w, y2);
    set_face(w, fo);
    set_halfedge(fo, no);
    set_halfedge(f3, o);
    hprops_.copy_element(no.idx, s.idx);
    hprops_.copy_element(y1.idx, w.idx);
  }
  return v;
}

bool HalfEdgeMesh::is_flip_ok(EdgeHandle e) const {
  if (is_deleted(e) || is_boundary(e)) return false;
  HalfedgeHandle h = halfedge(e, 0), o = halfedge(e, 1);
  if (next(next(next(h))) != h || next(next(next(o))) != o) return false;
  VertexHandle c = to_vertex(next(h)), d = to_vertex(next(o));
  if (c == d) return false;
  return !find_halfedge(c, d).valid();
}

void HalfEdgeMesh::flip_edge(EdgeHandle e) {
  CGPIPE_CHECK(is_flip_ok(e));
  HalfedgeHandle a0 = halfedge(e, 0), b0 = halfedge(e, 1);
  HalfedgeHandle a1 = next(a0), a2 = next(a1);
  HalfedgeHandle b1 = next(b0), b2 = next(b1);
  VertexHandle va0 = to_vertex(a0), va1 = to_vertex(a1);
  VertexHandle vb0 = to_vertex(b0), vb1 = to_vertex(b1);
  FaceHandle fa = face(a0), fb = face(b0);
  set_vertex(a0, va1);
  set_vertex(b0, vb1);
  set_next(a0, a2);
  set_next(a2, b1);
  set_next(b1, a0);
  set_next(b0, b2);
  set_next(b2, a1);
  set_next(a1, b0);
  set_face(a1, fb);
  set_face(b1, fa);
  set_halfedge(fa, a0);
  set_halfedge(fb, b0);
  if (halfedge(va0) == b0) set_halfedge(va0, a1);
  if (halfedge(vb0) == a0) set_halfedge(vb0, b1);
}

bool HalfEdgeMesh::is_collapse_ok(HalfedgeHandle h) const {
  if (is_deleted(h)) return false;
  HalfedgeHandle o = twin(h);
  VertexHandle v0 = from_vertex(h), v1 = to_vertex(h);
  FaceHandle fh = face(h), fo = face(o);
  // Opposite vertices of the triangles on the edge (the link of the edge).
  VertexHandle a, b;
  if (fh.valid() && next(next(next(h))) == h) a = to_vertex(next(h));
  if (fo.valid() && next(next(next(o))) == o) b = to_vertex(next(o));
  if (a.valid() && a == b) return false;  // two triangles on the same three vertices
  // The dummy vertex ω: both ends on the boundary but the edge inside.
  if (is_boundary(v0) && is_boundary(v1) && !is_boundary(edge(h))) return false;
  // Common neighbours must be opposite vertices.
  for (VertexHandle x : vertices(v1)) {
    if (x == v0 || x == a || x == b) continue;
    for (VertexHandle y : vertices(v0))
      if (y == x) return false;
  }
  // No other face may hold both v0 and v1.
  for (FaceHandle f : faces(v0)) {
    if (f == fh || f == fo) continue;
    for (VertexHandle y : vertices(f))
      if (y == v1) return false;
  }
  // Edges of the links: a triangle (x, v0, v1) whose other two edges are boundary gives the
  // edge (x, ω) in both links; triangles (v0, a, b) and (v1, a, b) give the edge (a, b).
  auto isolated_triangle = [&](HalfedgeHandle g) {
    return is_boundary(twin(next(g))) && is_boundary(twin(prev(g)));
  };
  if (a.valid() && isolated_triangle(h)) return false;
  if (b.valid() && isolated_triangle(o)) return false;
  if (a.valid() && b.valid()) {
    HalfedgeHandle ab = find_halfedge(a, b);
    if (ab.valid()) {
      auto third = [&](HalfedgeHandle g) {
        if (is_boundary(g) || next(next(next(g))) != g) return VertexHandle();
        return to_vertex(next(g));
      };
      VertexHandle t0 = third(ab), t1 = third(twin(ab));
      if ((t0 == v0 && t1 == v1) || (t0 == v1 && t1 == v0)) return false;
    }
  }
  return true;
}

void HalfEdgeMesh::remove_loop(HalfedgeHandle h0, VertexHandle kept, bool kept_boundary,
                               DeletedCounts& counts) {
  HalfedgeHandle h1 = next(h0), o1 = twin(h1);
  VertexHandle a = to_vertex(h0), b = to_vertex(h1);  // h0: b -> a, h1: a -> b
  FaceHandle f = face(h0), fo1 = face(o1);
  // Whether a and b are on the boundary (a collapse keeps that): the vertex that is not `kept`
  // still has its own outgoing half-edge and faces here, so is_boundary is exact for it.
  bool a_boundary = a == kept ? kept_boundary : is_boundary(a);
  bool b_boundary = b == kept ? kept_boundary : is_boundary(b);
  // h0 takes the place of o1 (b -> a) in its loop.
  set_next(prev(o1), h0);
  set_next(h0, next(o1));
  set_face(h0, fo1);
  if (fo1.valid() && halfedge(fo1) == o1) set_halfedge(fo1, h0);
  hprops_.copy_element(o1.idx, h0.idx);
  set_halfedge(b, h0);
  set_halfedge(a, twin(h0));
  face_deleted_[f.idx] = 1;
  ++counts.faces;
  edge_deleted_[edge(h1).idx] = 1;
  ++counts.edges;
  // An interior vertex has no boundary half-edge to move its outgoing one to (the walk would
  // find none): only boundary vertices are walked.
  if (a_boundary) adjust_outgoing(a);
  if (b_boundary) adjust_outgoing(b);
}

void HalfEdgeMesh::collapse(HalfedgeHandle h) {
  DeletedCounts counts;
  collapse(h, counts);
  add_deleted(counts);
}

void HalfEdgeMesh::collapse(HalfedgeHandle h, DeletedCounts& counts) {
  CGPIPE_DCHECK(is_collapse_ok(h));
  HalfedgeHandle o = twin(h);
  VertexHandle v0 = from_vertex(h), v1 = to_vertex(h);
  // v1 ends on the boundary when either end was (outgoing half-edges are boundary ones
  // whenever a vertex has any, so both tests are exact before anything changes).
  bool v1_boundary = is_boundary(v0) || is_boundary(v1);
  HalfedgeHandle hn = next(h), hp = prev(h), on = next(o), op = prev(o);
  FaceHandle fh = face(h), fo = face(o);
  for (HalfedgeHandle x : outgoing_halfedges(v0)) set_vertex(twin(x), v1);
  set_next(hp, hn);
  set_next(op, on);
  if (fh.valid()) set_halfedge(fh, hn);
  if (fo.valid()) set_halfedge(fo, on);
  if (halfedge(v1) == o) set_halfedge(v1, hn);
  vertex_deleted_[v0.idx] = 1;
  ++counts.vertices;
  set_halfedge(v0, HalfedgeHandle());
  edge_deleted_[edge(h).idx] = 1;
  ++counts.edges;
  if (fh.valid() && next(next(hn)) == hn) remove_loop(hn, v1, v1_boundary, counts);
  if (fo.valid() && next(next(on)) == on) remove_loop(on, v1, v1_boundary, counts);
  if (v1_boundary) adjust_outgoing(v1);
}

void HalfEdgeMesh::garbage_collection() {
  if (!has_garbage()) return;
  auto kept_of = [](const ArrayVector<uint8_t>& deleted, std::vector<uint32_t>& map) {
    std::vector<uint32_t> kept;
    map.assign(deleted.size(), kInvalidIndex);
    for (uint32_t i = 0; i < deleted.size(); ++i)
      if (!deleted[i]) {
        map[i] = uint32_t(kept.size());
        kept.push_back(i);
      }
    return kept;
  };
  std::vector<uint32_t> vmap, emap, fmap;
  auto vkept = kept_of(vertex_deleted_, vmap);
  auto ekept = kept_of(edge_deleted_, emap);
  auto fkept = kept_of(face_deleted_, fmap);
  std::vector<uint32_t> hkept;
  hkept.reserve(2 * ekept.size());
  for (uint32_t e : ekept) {
    hkept.push_back(2 * e);
    hkept.push_back(2 * e + 1);
  }
  auto hm = [&](uint32_t h) { return h == kInvalidIndex ? h : 2 * emap[h >> 1] + (h & 1); };
  auto fm = [&](uint32_t f) { return f == kInvalidIndex ? f : fmap[f]; };
  for (size_t i = 0; i < hkept.size(); ++i) {
    uint32_t h = hkept[i];
    halfedge_vertex_[i] = vmap[halfedge_vertex_[h]];
    halfedge_next_[i] = hm(halfedge_next_[h]);
    halfedge_prev_[i] = hm(halfedge_prev_[h]);
    halfedge_face_[i] = fm(halfedge_face_[h]);
  }
  for (auto* a : {&halfedge_vertex_, &halfedge_next_, &halfedge_prev_, &halfedge_face_})
    a->resize(hkept.size());
  for (size_t i = 0; i < vkept.size(); ++i)
    vertex_outgoing_[i] = hm(vertex_outgoing_[vkept[i]]);
  vertex_outgoing_.resize(vkept.size());
  for (size_t i = 0; i < fkept.size(); ++i) face_halfedge_[i] = hm(face_halfedge_[fkept[i]]);
  face_halfedge_.resize(fkept.size());
  vertex_deleted_.assign(vkept.size(), 0);
  edge_deleted_.assign(ekept.size(), 0);
  face_deleted_.assign(fkept.size(), 0);
  deleted_vertices_ = deleted_edges_ = deleted_faces_ = 0;
  vprops_.compact(vkept);
  hprops_.compact(hkept);
  eprops_.compact(ekept);
  fprops_.compact(fkept);
}

// ---- check ------------------------------------------------------------------------------
void HalfEdgeMesh::check() const {
  const uint32_t nh = halfedges_size(), nv = vertices_size(), nf = faces_size();
  if (halfedge_next_.size() != nh || halfedge_prev_.size() != nh ||
      halfedge_face_.size() != nh || nh != 2 * edges_size() || vertex_deleted_.size() != nv ||
      face_deleted_.size() != nf || vprops_.size() != nv || hprops_.size() != nh ||
      eprops_.size() != edges_size() || fprops_.size() != nf)
    fail("half-edge: array sizes disagree");
  auto count = [](const ArrayVector<uint8_t>& d) {
    return uint32_t(std::count(d.begin(), d.end(), uint8_t(1)));
  };
  if (count(vertex_deleted_) != deleted_vertices_ || count(edge_deleted_) != deleted_edges_ ||
      count(face_deleted_) != deleted_faces_)
    fail("half-edge: deleted counts disagree");
  auto live_h = [&](uint32_t h) { return h < nh && !edge_deleted_[h >> 1]; };
  std::vector<uint32_t> out_count(nv, 0);
  for (HalfedgeHandle h : halfedges()) {
    uint32_t n = halfedge_next_[h.idx], p = halfedge_prev_[h.idx];
    if (twin(twin(h)) != h) fail("half-edge {}: twin(twin) != itself", h.idx);
    if (!live_h(n) || !live_h(p)) fail("half-edge {}: next or prev dead or out of range", h.idx);
    if (halfedge_prev_[n] != h.idx) fail("half-edge {}: prev(next(h)) != h", h.idx);
    if (halfedge_next_[p] != h.idx) fail("half-edge {}: next(prev(h)) != h", h.idx);
    if (halfedge_face_[n] != halfedge_face_[h.idx])
      fail("half-edge {}: next lies in another face", h.idx);
    uint32_t v = halfedge_vertex_[h.idx];
    if (v >= nv || vertex_deleted_[v]) fail("half-edge {}: vertex dead or out of range", h.idx);
    if (halfedge_vertex_[twin(HalfedgeHandle(n)).idx] != v)
      fail("half-edge {}: from_vertex(next(h)) != to_vertex(h)", h.idx);
    if (v == halfedge_vertex_[h.idx ^ 1]) fail("half-edge {}: edge is a self-loop", h.idx);
    uint32_t f = halfedge_face_[h.idx];
    if (f != kInvalidIndex && (f >= nf || face_deleted_[f]))
      fail("half-edge {}: face dead or out of range", h.idx);
    if (f == kInvalidIndex && halfedge_face_[h.idx ^ 1] == kInvalidIndex)
      fail("edge {}: both sides are boundary (isolated edge)", h.idx >> 1);
    ++out_count[halfedge_vertex_[h.idx ^ 1]];
  }
  // Loops: every half-edge in exactly one loop; faces with >= 3 distinct vertices.
  std::vector<uint8_t> seen(nh, 0);
  std::vector<uint32_t> stamp(nv, kInvalidIndex);
  for (FaceHandle f : faces()) {
    uint32_t h0 = face_halfedge_[f.idx];
    if (!live_h(h0) || halfedge_face_[h0] != f.idx)
      fail("face {}: its half-edge is dead or not in it", f.idx);
    uint32_t h = h0, len = 0;
    do {
      if (seen[h]) fail("face {}: loop does not close", f.idx);
      seen[h] = 1;
      uint32_t v = halfedge_vertex_[h];
      if (stamp[v] == f.idx) fail("face {}: visits vertex {} twice", f.idx, v);
      stamp[v] = f.idx;
      ++len;
      h = halfedge_next_[h];
    } while (h != h0);
    if (len < 3) fail("face {}: has {} sides", f.idx, len);
  }
  for (HalfedgeHandle h : halfedges()) {
    if (seen[h.idx]) continue;
    if (!is_boundary(h)) fail("half-edge {}: not in its face's loop", h.idx);
    uint32_t g = h.idx;
    do {
      if (seen[g] || !is_boundary(HalfedgeHandle(g)))
        fail("boundary loop through half-edge {} is broken", h.idx);
      seen[g] = 1;
      g = halfedge_next_[g];
    } while (g != h.idx);
  }
  // Vertices: one fan, boundary outgoing, no multi-edges.
  std::vector<uint32_t> nb_stamp(nv, kInvalidIndex);
  for (VertexHandle v : vertices()) {
    uint32_t h0 = vertex_outgoing_[v.idx];
    if (h0 == kInvalidIndex) {
      if (out_count[v.idx] != 0) fail("vertex {}: isolated but has half-edges", v.idx);
      continue;
    }
    if (!live_h(h0) || halfedge_vertex_[h0 ^ 1] != v.idx)
      fail("vertex {}: its half-edge is dead or does not start at it", v.idx);
    uint32_t h = h0, n = 0;
    bool any_boundary = false;
    do {
      if (++n > out_count[v.idx]) fail("vertex {}: rotation does not close", v.idx);
      any_boundary |= halfedge_face_[h] == kInvalidIndex;
      uint32_t w = halfedge_vertex_[h];
      if (nb_stamp[w] == v.idx) fail("vertices {} and {}: joined by two edges", v.idx, w);
      nb_stamp[w] = v.idx;
      h = halfedge_prev_[h] ^ 1u;
    } while (h != h0);
    if (n != out_count[v.idx])
      fail("vertex {}: non-manifold ({} of {} half-edges in its fan)", v.idx, n,
           out_count[v.idx]);
    if (any_boundary && halfedge_face_[h0] != kInvalidIndex)
      fail("vertex {}: on the boundary but its half-edge is not", v.idx);
  }
}

}  // namespace cgpipe::mesh
