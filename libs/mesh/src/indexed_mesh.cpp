// IndexedMesh invariants, welding, soup conversions and attribute rebinding.
#include "cgpipe/mesh/indexed_mesh.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cgpipe/core/error.hpp"

namespace cgpipe::mesh {

VertexHandle IndexedMesh::add_vertex(const glm::vec3& p) {
  positions.push_back(p);
  return VertexHandle(uint32_t(positions.size() - 1));
}

FaceHandle IndexedMesh::add_face(std::span<const uint32_t> vertices) {
  face_vertices.insert(face_vertices.end(), vertices.begin(), vertices.end());
  face_offsets.push_back(uint32_t(face_vertices.size()));
  if (!face_materials.empty()) face_materials.push_back(-1);
  return FaceHandle(num_faces() - 1);
}

bool IndexedMesh::is_triangle_mesh() const {
  for (uint32_t f = 0; f < num_faces(); ++f)
    if (face_offsets[f + 1] - face_offsets[f] != 3) return false;
  return true;
}

void IndexedMesh::clear() { *this = IndexedMesh{}; }

namespace {
template <class T>
void check_attribute(const Attribute<T>& a, const IndexedMesh& m, const char* name) {
  switch (a.binding) {
    case Binding::None:
      if (!a.values.empty() || !a.indices.empty()) fail("mesh: {} without binding has data", name);
      break;
    case Binding::PerVertex:
      if (a.values.size() != m.positions.size())
        fail("mesh: {} per vertex has {} values for {} vertices", name, a.values.size(),
             m.positions.size());
      if (!a.indices.empty()) fail("mesh: {} per vertex has corner indices", name);
      break;
    case Binding::PerCorner:
      if (a.indices.size() != m.face_vertices.size())
        fail("mesh: {} per corner has {} indices for {} corners", name, a.indices.size(),
             m.face_vertices.size());
      for (size_t c = 0; c < a.indices.size(); ++c)
        if (a.indices[c] >= a.values.size())
          fail("mesh: {} index {} at corner {} out of range", name, a.indices[c], c);
      break;
  }
}
}  // namespace

void IndexedMesh::check() const {
  if (face_offsets.empty() || face_offsets[0] != 0) fail("mesh: face offsets must start with 0");
  for (size_t f = 0; f + 1 < face_offsets.size(); ++f)
    if (face_offsets[f + 1] <= face_offsets[f]) fail("mesh: face {} is empty", f);
  if (face_offsets.back() != face_vertices.size())
    fail("mesh: face offsets end at {}, {} corners", face_offsets.back(), face_vertices.size());
  for (size_t c = 0; c < face_vertices.size(); ++c)
    if (face_vertices[c] >= positions.size())
      fail("mesh: vertex index {} at corner {} out of range", face_vertices[c], c);
  for (size_t v = 0; v < positions.size(); ++v)
    if (!std::isfinite(positions[v].x) || !std::isfinite(positions[v].y) ||
        !std::isfinite(positions[v].z))
      fail("mesh: vertex {} is not finite", v);
  check_attribute(normals, *this, "normals");
  check_attribute(uvs, *this, "uvs");
  check_attribute(colors, *this, "colors");
  if (!face_materials.empty()) {
    if (face_materials.size() != num_faces())
      fail("mesh: {} face materials for {} faces", face_materials.size(), num_faces());
    for (size_t f = 0; f < face_materials.size(); ++f)
      if (face_materials[f] < -1 || face_materials[f] >= int64_t(materials.size()))
        fail("mesh: material {} of face {} out of range", face_materials[f], f);
  }
}

// ---- welding --------------------------------------------------------------------------
namespace {

uint32_t float_key(float x) {
  if (x == 0.0f) x = 0.0f;  // +0 and -0 weld
  uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

uint64_t mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ull;
  h ^= h >> 33;
  return h;
}

uint64_t hash3(uint64_t a, uint64_t b, uint64_t c) {
  return mix(a * 0x9e3779b97f4a7c15ull ^ mix(b + 0x632be59bd9b4e019ull) ^ mix(c) * 31);
}

size_t table_size_for(size_t n) {
  size_t s = 16;
  while (s < 2 * n) s <<= 1;
  return s;
}

}  // namespace

uint32_t weld_points(std::span<const glm::vec3> points, const WeldOptions& opt,
                     std::vector<uint32_t>& remap) {
  remap.assign(points.size(), 0);
  uint32_t count = 0;
  if (points.empty()) return 0;
  std::vector<uint32_t> rep;  // representative point of each output vertex
  rep.reserve(points.size() / 4 + 1);
  if (opt.tolerance <= 0) {
    // Open addressing over point indices; equality on the bit patterns.
    size_t size = table_size_for(points.size());
    std::vector<uint32_t> table(size, kInvalidIndex);
    size_t mask = size - 1;
    for (size_t i = 0; i < points.size(); ++i) {
      uint32_t kx = float_key(points[i].x), ky = float_key(points[i].y), kz = float_key(points[i].z);
      size_t h = hash3(kx, ky, kz) & mask;
      for (;;) {
        uint32_t slot = table[h];
        if (slot == kInvalidIndex) {
          table[h] = uint32_t(i);
          remap[i] = count++;
          break;
        }
        const glm::vec3& q = points[slot];
        if (float_key(q.x) == kx && float_key(q.y) == ky && float_key(q.z) == kz) {
          remap[i] = remap[slot];
          break;
        }
        h = (h + 1) & mask;
      }
    }
    return count;
  }
  // Tolerance: a uniform grid of cell size `tolerance` in a hash table of cells; each cell
  // keeps a chain of representatives. A point looks at its 27 neighbor cells.
  const double cell = opt.tolerance;
  const double tol2 = double(opt.tolerance) * opt.tolerance;
  size_t size = table_size_for(points.size());
  size_t mask = size - 1;
  struct Cell {
    int64_t x, y, z;
    uint32_t head;
  };
  std::vector<Cell> cells(size, Cell{0, 0, 0, kInvalidIndex});
  std::vector<uint32_t> next;  // chain of representatives (by output vertex)
  auto coord = [&](float v) { return int64_t(std::floor(double(v) / cell)); };
  auto find_cell = [&](int64_t x, int64_t y, int64_t z, bool insert) -> Cell* {
    size_t h = hash3(uint64_t(x), uint64_t(y), uint64_t(z)) & mask;
    for (;;) {
      Cell& c = cells[h];
      if (c.head == kInvalidIndex) {
        if (!insert) return nullptr;
        c.x = x, c.y = y, c.z = z;
        return &c;
      }
      if (c.x == x && c.y == y && c.z == z) return &c;
      h = (h + 1) & mask;
    }
  };
  for (size_t i = 0; i < points.size(); ++i) {
    const glm::vec3& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail("weld: point {} is not finite", i);
    int64_t cx = coord(p.x), cy = coord(p.y), cz = coord(p.z);
    uint32_t best = kInvalidIndex;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          Cell* c = find_cell(cx + dx, cy + dy, cz + dz, false);
          if (!c) continue;
          // Earliest representative within tolerance in this cell chain (chains are in
          // increasing order, see below); keep the earliest over all cells.
          for (uint32_t r = c->head; r != kInvalidIndex; r = next[r]) {
            glm::dvec3 d = glm::dvec3(points[rep[r]]) - glm::dvec3(p);
            if (glm::dot(d, d) <= tol2) {
              if (best == kInvalidIndex || r < best) best = r;
              break;
            }
          }
        }
    if (best != kInvalidIndex) {
      remap[i] = best;
      continue;
    }
    uint32_t r = count++;
    rep.push_back(uint32_t(i));
    next.push_back(kInvalidIndex);
    Cell* c = find_cell(cx, cy, cz, true);
    // Append at the chain's tail so chains stay in increasing order.
    if (c->head == kInvalidIndex) {
      c->head = r;
    } else {
      uint32_t t = c->head;
      while (next[t] != kInvalidIndex) t = next[t];
      next[t] = r;
    }
    remap[i] = r;
  }
  return count;
}

// ---- soup conversions ------------------------------------------------------------------
namespace {

template <class T>
void dedupe_per_corner(const std::vector<T>& src, Attribute<T>& dst) {
  dst.binding = Binding::PerCorner;
  dst.values.clear();
  dst.indices.resize(src.size());
  // Exact dedupe with a hash over the raw bytes (T is a float vector).
  constexpr int kN = int(sizeof(T) / sizeof(float));
  size_t size = table_size_for(src.size());
  size_t mask = size - 1;
  std::vector<uint32_t> table(size, kInvalidIndex);
  for (size_t i = 0; i < src.size(); ++i) {
    uint32_t k[3] = {0, 0, 0};
    for (int j = 0; j < kN; ++j) k[j] = float_key(src[i][j]);
    size_t h = hash3(k[0], k[1], k[2]) & mask;
    for (;;) {
      uint32_t slot = table[h];
      if (slot == kInvalidIndex) {
        table[h] = uint32_t(dst.values.size());
        dst.indices[i] = uint32_t(dst.values.size());
        dst.values.push_back(src[i]);
        break;
      }
      bool same = true;
      for (int j = 0; j < kN; ++j) same = same && float_key(dst.values[slot][j]) == k[j];
      if (same) {
        dst.indices[i] = slot;
        break;
      }
      h = (h + 1) & mask;
    }
  }
}

}  // namespace

IndexedMesh from_soup(const TriangleSoup& soup, const WeldOptions& opt) {
  IndexedMesh m;
  std::vector<uint32_t> remap;
  uint32_t n = weld_points(soup.positions, opt, remap);
  m.positions.resize(n);
  std::vector<bool> seen(n, false);
  for (size_t i = 0; i < soup.positions.size(); ++i)
    if (!seen[remap[i]]) {
      seen[remap[i]] = true;
      m.positions[remap[i]] = soup.positions[i];
    }
  size_t nt = soup.positions.size() / 3;
  m.face_vertices.assign(remap.begin(), remap.begin() + ptrdiff_t(nt * 3));
  m.face_offsets.resize(nt + 1);
  for (size_t t = 0; t <= nt; ++t) m.face_offsets[t] = uint32_t(3 * t);
  size_t nc = nt * 3;
  if (soup.normals.size() >= nc && nc > 0)
    dedupe_per_corner(std::vector<glm::vec3>(soup.normals.begin(), soup.normals.begin() + ptrdiff_t(nc)), m.normals);
  if (soup.uvs.size() >= nc && nc > 0)
    dedupe_per_corner(std::vector<glm::vec2>(soup.uvs.begin(), soup.uvs.begin() + ptrdiff_t(nc)), m.uvs);
  if (soup.colors.size() >= nc && nc > 0)
    dedupe_per_corner(std::vector<glm::vec3>(soup.colors.begin(), soup.colors.begin() + ptrdiff_t(nc)), m.colors);
  if (soup.materials.size() >= nt && nt > 0)
    m.face_materials.assign(soup.materials.begin(), soup.materials.begin() + ptrdiff_t(nt));
  return m;
}

TriangleSoup to_soup(const IndexedMesh& mesh, const TriangulateOptions& opt) {
  IndexedMesh tri = triangulate(mesh, opt);
  TriangleSoup s;
  uint32_t nc = tri.num_corners();
  s.positions.resize(nc);
  for (uint32_t c = 0; c < nc; ++c) s.positions[c] = tri.positions[tri.face_vertices[c]];
  auto fill = [&](const auto& attr, auto& out) {
    if (!attr.present()) return;
    out.resize(nc);
    for (uint32_t c = 0; c < nc; ++c) out[c] = attr.at(c, tri.face_vertices[c]);
  };
  fill(tri.normals, s.normals);
  fill(tri.uvs, s.uvs);
  fill(tri.colors, s.colors);
  s.materials = tri.face_materials;
  return s;
}

// ---- attribute rebinding ----------------------------------------------------------------
IndexedMesh split_attribute_seams(const IndexedMesh& mesh, std::vector<uint32_t>* original_vertex) {
  const uint32_t nc = mesh.num_corners();
  // Key of a corner: (vertex, normal idx, uv idx, color idx) with per-vertex or absent = 0.
  auto idx = [&](const auto& a, uint32_t c) -> uint32_t {
    return a.binding == Binding::PerCorner ? a.indices[c] : 0;
  };
  IndexedMesh out;
  out.face_offsets = mesh.face_offsets;
  out.face_vertices.resize(nc);
  out.face_materials = mesh.face_materials;
  out.materials = mesh.materials;
  std::vector<uint32_t> src_vertex, src_corner;
  // Vertices keep their index when their first corner is seen (or never referenced), so the
  // mesh without per-corner attributes comes back unchanged.
  const uint32_t nv = mesh.num_vertices();
  std::vector<uint32_t> first_key_corner(nv, kInvalidIndex);
  src_vertex.resize(nv);
  src_corner.assign(nv, kInvalidIndex);
  for (uint32_t v = 0; v < nv; ++v) src_vertex[v] = v;
  size_t size = table_size_for(nc);
  size_t mask = size - 1;
  std::vector<uint32_t> table(size, kInvalidIndex);  // -> new vertex
  for (uint32_t c = 0; c < nc; ++c) {
    uint32_t v = mesh.face_vertices[c];
    uint32_t kn = idx(mesh.normals, c), ku = idx(mesh.uvs, c), kc = idx(mesh.colors, c);
    size_t h = hash3(v, uint64_t(kn) << 32 | ku, kc) & mask;
    uint32_t found = kInvalidIndex;
    for (;;) {
      uint32_t nvx = table[h];
      if (nvx == kInvalidIndex) break;
      uint32_t sc = src_corner[nvx];
      if (src_vertex[nvx] == v && idx(mesh.normals, sc) == kn && idx(mesh.uvs, sc) == ku &&
          idx(mesh.colors, sc) == kc) {
        found = nvx;
        break;
      }
      h = (h + 1) & mask;
    }
    if (found == kInvalidIndex) {
      if (src_corner[v] == kInvalidIndex) {
        found = v;
      } else {
        found = uint32_t(src_vertex.size());
        src_vertex.push_back(v);
        src_corner.push_back(kInvalidIndex);
      }
      src_corner[found] = c;
      table[h] = found;
    }
    out.face_vertices[c] = found;
  }
  const size_t n_out = src_vertex.size();
  out.positions.resize(n_out);
  for (size_t i = 0; i < n_out; ++i) out.positions[i] = mesh.positions[src_vertex[i]];
  auto rebind = [&](const auto& a, auto& o) {
    if (!a.present()) return;
    o.binding = Binding::PerVertex;
    o.values.resize(n_out);
    for (size_t i = 0; i < n_out; ++i) {
      if (a.binding == Binding::PerVertex)
        o.values[i] = a.values[src_vertex[i]];
      else if (src_corner[i] != kInvalidIndex)
        o.values[i] = a.values[a.indices[src_corner[i]]];
      else
        o.values[i] = {};
    }
  };
  rebind(mesh.normals, out.normals);
  rebind(mesh.uvs, out.uvs);
  rebind(mesh.colors, out.colors);
  if (original_vertex) *original_vertex = std::move(src_vertex);
  return out;
}

void simplify_attribute_bindings(IndexedMesh& mesh) {
  auto try_attr = [&](auto& a) {
    if (a.binding != Binding::PerCorner) return;
    std::vector<uint32_t> of_vertex(mesh.num_vertices(), kInvalidIndex);
    for (uint32_t c = 0; c < mesh.num_corners(); ++c) {
      uint32_t v = mesh.face_vertices[c];
      if (of_vertex[v] == kInvalidIndex)
        of_vertex[v] = a.indices[c];
      else if (of_vertex[v] != a.indices[c] && a.values[of_vertex[v]] != a.values[a.indices[c]])
        return;
    }
    using T = typename std::decay_t<decltype(a.values)>::value_type;
    std::vector<T> vals(mesh.num_vertices(), T{});
    for (uint32_t v = 0; v < mesh.num_vertices(); ++v)
      if (of_vertex[v] != kInvalidIndex) vals[v] = a.values[of_vertex[v]];
    a.values = std::move(vals);
    a.indices.clear();
    a.binding = Binding::PerVertex;
  };
  try_attr(mesh.normals);
  try_attr(mesh.uvs);
  try_attr(mesh.colors);
}

void remove_unreferenced_vertices(IndexedMesh& mesh) {
  std::vector<uint32_t> remap(mesh.num_vertices(), kInvalidIndex);
  uint32_t n = 0;
  for (uint32_t v : mesh.face_vertices)
    if (remap[v] == kInvalidIndex) remap[v] = 0;
  for (uint32_t v = 0; v < mesh.num_vertices(); ++v)
    if (remap[v] != kInvalidIndex) remap[v] = n++;
  if (n == mesh.num_vertices()) return;
  auto compact = [&](auto& vec) {
    for (uint32_t v = 0; v < remap.size(); ++v)
      if (remap[v] != kInvalidIndex) vec[remap[v]] = vec[v];
    vec.resize(n);
  };
  compact(mesh.positions);
  if (mesh.normals.binding == Binding::PerVertex) compact(mesh.normals.values);
  if (mesh.uvs.binding == Binding::PerVertex) compact(mesh.uvs.values);
  if (mesh.colors.binding == Binding::PerVertex) compact(mesh.colors.values);
  for (uint32_t& v : mesh.face_vertices) v = remap[v];
}

}  // namespace cgpipe::mesh
