// Entry point of decimation and the shared half-edge machinery (simplify_support.hpp).
#include "cgpipe/geometry/simplify.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <optional>
#include <vector>

#include "cgpipe/core/bbox.hpp"
#include "cgpipe/core/counting_sort.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "simplify_support.hpp"

namespace cgpipe::geometry {

namespace detail {

DecimationMesh::DecimationMesh(const mesh::IndexedMesh& input, const SimplifyOptions& opt,
                               PhaseTimer* phases)
    : keep_boundary_(opt.keep_boundary), keep_seams_(opt.keep_seams) {
  mesh = HalfEdgeMesh::from_indexed(input, {.repair = opt.repair});
  if (phases) phases->mark("from_indexed");
  huv_ = mesh.get_halfedge_property<glm::vec2>(mesh::kHalfedgeUvProperty);
  hnormal_ = mesh.get_halfedge_property<glm::vec3>(mesh::kHalfedgeNormalProperty);
  hcolor_ = mesh.get_halfedge_property<glm::vec3>(mesh::kHalfedgeColorProperty);
  vuv_ = mesh.get_vertex_property<glm::vec2>(mesh::kVertexUvProperty);
  vnormal_ = mesh.get_vertex_property<glm::vec3>(mesh::kVertexNormalProperty);
  vcolor_ = mesh.get_vertex_property<glm::vec3>(mesh::kVertexColorProperty);
  faces = mesh.n_faces();
  // Both loops write only their own element (the same values for any thread count).
  kind.assign(mesh.vertices_size(), VertexKind::Locked);
  parallel_for(mesh.vertices_size(), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i)
      if (VertexHandle v{uint32_t(i)}; !mesh.is_deleted(v)) classify(v);
  });
  // Each face's area vector once, then each vertex sums its faces' in its own fan order (any
  // thread count, same sums).
  input_face_area.reset(mesh.faces_size());
  parallel_for(mesh.faces_size(), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t f = begin; f < end; ++f)
      input_face_area[size_t(f)] = face_area_vector(FaceHandle(uint32_t(f)));
  });
  region_normal.assign(mesh.vertices_size(), glm::vec3(0.0f));
  parallel_for(mesh.vertices_size(), 8192, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      VertexHandle v{uint32_t(i)};
      if (mesh.is_deleted(v) || mesh.is_isolated(v)) continue;
      glm::dvec3 sum(0.0);
      for (HalfedgeHandle h : mesh.outgoing_halfedges(v))
        if (FaceHandle f = mesh.face(h); f.valid()) sum += input_face_area[f.idx];
      region_normal[v.idx] = glm::vec3(0.5 * sum);
    }
  });
  if (phases) phases->mark("classify+normals");
}

glm::dvec3 DecimationMesh::face_area_vector(FaceHandle f) const {
  HalfedgeHandle h = mesh.halfedge(f);
  glm::dvec3 a(mesh.position(mesh.to_vertex(h))), b(mesh.position(mesh.to_vertex(mesh.next(h)))),
      c(mesh.position(mesh.to_vertex(mesh.next(mesh.next(h)))));
  return area_vector(a, b, c);
}

CornerValue DecimationMesh::corner(HalfedgeHandle h) const {
  CornerValue c;
  if (huv_) c.uv = huv_[h];
  if (hnormal_) c.normal = hnormal_[h];
  if (hcolor_) c.color = hcolor_[h];
  return c;
}

void DecimationMesh::set_corner(HalfedgeHandle h, const CornerValue& v) {
  if (huv_) huv_[h] = v.uv;
  if (hnormal_) hnormal_[h] = v.normal;
  if (hcolor_) hcolor_[h] = v.color;
}

bool DecimationMesh::same(const CornerValue& a, const CornerValue& b) const {
  return (!huv_ || a.uv == b.uv) && (!hnormal_ || a.normal == b.normal) &&
         (!hcolor_ || a.color == b.color);
}

bool DecimationMesh::same_corner(HalfedgeHandle a, HalfedgeHandle b) const {
  return (!huv_ || huv_[a] == huv_[b]) && (!hnormal_ || hnormal_[a] == hnormal_[b]) &&
         (!hcolor_ || hcolor_[a] == hcolor_[b]);
}

CornerValue DecimationMesh::lerp(const CornerValue& a, const CornerValue& b, float t) const {
  CornerValue c;
  c.uv = a.uv + (b.uv - a.uv) * t;
  c.color = a.color + (b.color - a.color) * t;
  c.normal = a.normal + (b.normal - a.normal) * t;
  float len = glm::length(c.normal);
  if (len > 0) c.normal /= len;
  return c;
}

void DecimationMesh::lerp_vertex(VertexHandle keep, VertexHandle gone, float t) {
  if (vuv_) vuv_[keep] += (vuv_[gone] - vuv_[keep]) * t;
  if (vcolor_) vcolor_[keep] += (vcolor_[gone] - vcolor_[keep]) * t;
  if (vnormal_) {
    glm::vec3 n = vnormal_[keep] + (vnormal_[gone] - vnormal_[keep]) * t;
    float len = glm::length(n);
    vnormal_[keep] = len > 0 ? n / len : vnormal_[keep];
  }
}

bool DecimationMesh::is_seam_edge(HalfedgeHandle h) const {
  if (!keep_seams_ || !has_corner_attributes()) return false;
  HalfedgeHandle o = HalfEdgeMesh::twin(h);
  if (mesh.is_boundary(h) || mesh.is_boundary(o)) return false;
  // h: a -> b. At b: h (in face(h)) vs prev(o) (in face(o)); at a: prev(h) vs o.
  return !same_corner(h, mesh.prev(o)) || !same_corner(mesh.prev(h), o);
}

void DecimationMesh::classify(VertexHandle v) {
  if (mesh.is_isolated(v)) {
    kind[v.idx] = VertexKind::Locked;
    return;
  }
  bool boundary = mesh.is_boundary(v);
  int seams = 0;
  if (keep_seams_ && has_corner_attributes()) {
    for (HalfedgeHandle h : mesh.outgoing_halfedges(v)) {
      HalfedgeHandle o = HalfEdgeMesh::twin(h);
      if (mesh.is_boundary(h) || mesh.is_boundary(o)) continue;
      // The corners of v on the two sides of edge h: prev(h) in face(h), o in face(o).
      if (!same_corner(mesh.prev(h), o)) ++seams;
    }
  }
  VertexKind k;
  if (boundary)
    k = (seams == 0 && !keep_boundary_) ? VertexKind::Boundary : VertexKind::Locked;
  else
    k = seams == 0 ? VertexKind::Interior : seams == 2 ? VertexKind::Seam : VertexKind::Locked;
  kind[v.idx] = k;
}

HalfedgeHandle DecimationMesh::some_corner(VertexHandle v) const {
  for (HalfedgeHandle h : mesh.outgoing_halfedges(v))
    if (!mesh.is_boundary(h)) return mesh.prev(h);
  return {};
}

mesh::IndexedMesh DecimationMesh::to_indexed() {
  // No garbage collection first: to_indexed walks the live elements in index order, which
  // numbers them as the (order-keeping) collection would, so the mesh is the same without
  // the compaction's serial passes over every half-edge of the input.
  mesh::IndexedMesh out = mesh.to_indexed();
  mesh::remove_unreferenced_vertices(out);
  return out;
}

bool triangle_ok(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                 const glm::dvec3& reference, double min_cos) {
  glm::dvec3 n = area_vector(a, b, c);
  double n2 = glm::dot(n, n);
  double longest = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b),
                             glm::dot(a - c, a - c)});
  // Zero-area (or, in float output, collapsing) triangles: |n| tiny against the edge².
  if (!(n2 > 1e-10 * longest * longest)) return false;
  double r2 = glm::dot(reference, reference);
  if (r2 == 0) return true;
  double d = glm::dot(n, reference);
  return d > 0 && d * d >= min_cos * min_cos * n2 * r2;
}

PhaseTimer::PhaseTimer() : on_(std::getenv("CGPIPE_SIMPLIFY_PHASES") != nullptr) {
  if (on_) {
    wall_ = wall_ms();
    cpu_ = cpu_ms();
  }
}

double PhaseTimer::wall_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

double PhaseTimer::cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

void PhaseTimer::mark(const char* name) {
  if (!on_) return;
  double w = wall_ms(), c = cpu_ms();
  std::fprintf(stderr, "simplify phase %-18s %8.1f ms wall %8.1f ms CPU\n", name, w - wall_, c - cpu_);
  wall_ = w;
  cpu_ = c;
}

}  // namespace detail

namespace {

// Spreads the low 10 bits of x to every third bit (Morton code interleave).
uint32_t spread_bits(uint32_t x) {
  x &= 0x3ff;
  x = (x | (x << 16)) & 0x030000ff;
  x = (x | (x << 8)) & 0x0300f00f;
  x = (x | (x << 4)) & 0x030c30c3;
  x = (x | (x << 2)) & 0x09249249;
  return x;
}

// Sorts the indices 0..n-1 of `key` by key, ties in index order: a least-significant-digit
// radix sort, 10 bits a pass over the low `bits` bits, each pass a stable counting sort.
DefaultInitVector<uint32_t> stable_order_by(const DefaultInitVector<uint32_t>& key, int bits) {
  constexpr uint32_t kDigits = 1024;
  const uint32_t n = uint32_t(key.size());
  DefaultInitVector<uint32_t> order(n), scratch(n);  // (each written whole)
  std::vector<uint32_t> offsets;
  parallel_for(n, 1 << 16, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) order[size_t(i)] = uint32_t(i);
  });
  for (int shift = 0; shift < bits; shift += 10) {
    stable_counting_sort(n, kDigits, offsets, [&](uint32_t i) { return key[order[i]] >> shift & (kDigits - 1); },
                         [&](uint32_t i, uint32_t at) { scratch[at] = order[i]; });
    order.swap(scratch);
  }
  return order;
}

// Renumbers the vertices of a triangle mesh along a Morton (Z-order) curve of their positions
// and orders the faces by their first vertex's new number, so that the elements of one
// neighbourhood (its positions, quadrics, half-edges) share cache lines. Decimation pops its
// collapses in cost order, all over the surface; each one then touches one neighbourhood, and
// in the input's own order (a scan, or subdivision's appended midpoints) that is a dozen
// scattered cache lines. Ties keep the input order (stable sorts), so the result depends on
// the input alone (the parallel loops write their own elements; the bounds are a min/max). Attributes
// follow their vertices and corners.
mesh::IndexedMesh spatial_order(const mesh::IndexedMesh& in) {
  constexpr int64_t kGrain = 1 << 14;
  uint32_t nv = in.num_vertices(), nf = in.num_faces();
  int64_t bound_chunks = (int64_t(nv) + kGrain - 1) / kGrain;
  std::vector<Bbox3f> chunk_box(static_cast<size_t>(bound_chunks));
  parallel_for(bound_chunks, 1, [&](int64_t b, int64_t e) {
    for (int64_t ch = b; ch < e; ++ch)
      for (int64_t v = ch * kGrain, end = std::min(int64_t(nv), v + kGrain); v < end; ++v)
        chunk_box[size_t(ch)].expand(in.positions[size_t(v)]);
  });
  Bbox3f box;
  for (const Bbox3f& b : chunk_box) box.expand(b);
  const glm::vec3 lo = box.min, hi = box.max;
  glm::vec3 extent = hi - lo;
  float scale = std::max({extent.x, extent.y, extent.z});
  float to_grid = scale > 0 ? 1023.0f / scale : 0.0f;
  DefaultInitVector<uint32_t> code(nv);  // (the arrays of this function are written whole)
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t v = b; v < e; ++v) {
      glm::vec3 g = (in.positions[size_t(v)] - lo) * to_grid;
      auto cell = [](float x) { return x >= 0 ? (x <= 1023 ? uint32_t(x) : 1023u) : 0u; };
      code[size_t(v)] =
          spread_bits(cell(g.x)) | spread_bits(cell(g.y)) << 1 | spread_bits(cell(g.z)) << 2;
    }
  });
  DefaultInitVector<uint32_t> order = stable_order_by(code, 30);
  DefaultInitVector<uint32_t>().swap(code);
  DefaultInitVector<uint32_t> new_of(nv);
  mesh::IndexedMesh out;
  reserve_huge(out.positions, nv);
  out.positions.resize(nv);
  parallel_for(nv, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      uint32_t v = order[size_t(i)];
      new_of[v] = uint32_t(i);
      out.positions[size_t(i)] = in.positions[v];
    }
  });
  // Faces by their first vertex's new number, ties in input order (a counting sort: one pass
  // of nv buckets costs less than the radix sort's two or more).
  std::vector<uint32_t> first;
  DefaultInitVector<uint32_t> face_order(nf);
  stable_counting_sort(nf, nv, first, [&](uint32_t f) { return new_of[in.face_vertices[in.face_offsets[f]]]; },
                       [&](uint32_t f, uint32_t at) { face_order[at] = f; });
  reserve_huge(out.face_offsets, size_t(nf) + 1);
  out.face_offsets.resize(size_t(nf) + 1);
  reserve_huge(out.face_vertices, in.face_vertices.size());
  out.face_vertices.resize(in.face_vertices.size());
  auto reorder_attribute = [&](const auto& a, auto& b) {
    b.binding = a.binding;
    if (a.binding == mesh::Binding::PerVertex) {
      b.values.resize(a.values.size());
      for (uint32_t v = 0; v < nv; ++v) b.values[new_of[v]] = a.values[v];
    } else if (a.binding == mesh::Binding::PerCorner) {
      b.values = a.values;
      b.indices.resize(a.indices.size());
    }
  };
  reorder_attribute(in.normals, out.normals);
  reorder_attribute(in.uvs, out.uvs);
  reorder_attribute(in.colors, out.colors);
  out.materials = in.materials;
  if (!in.face_materials.empty()) out.face_materials.resize(nf);
  parallel_for(int64_t(nf) + 1, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) out.face_offsets[size_t(i)] = 3 * uint32_t(i);
  });
  parallel_for(nf, kGrain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      uint32_t f = face_order[size_t(i)];
      for (uint32_t k = 0; k < 3; ++k) {
        uint32_t c = in.face_offsets[f] + k, d = 3 * uint32_t(i) + k;
        out.face_vertices[d] = new_of[in.face_vertices[c]];
        if (in.normals.binding == mesh::Binding::PerCorner) out.normals.indices[d] = in.normals.indices[c];
        if (in.uvs.binding == mesh::Binding::PerCorner) out.uvs.indices[d] = in.uvs.indices[c];
        if (in.colors.binding == mesh::Binding::PerCorner) out.colors.indices[d] = in.colors.indices[c];
      }
      if (!in.face_materials.empty()) out.face_materials[size_t(i)] = in.face_materials[f];
    }
  });
  return out;
}

}  // namespace

uint32_t simplify_target_faces(uint32_t faces, const SimplifyOptions& opt) {
  if (opt.target_faces > 0) return opt.target_faces;
  if (opt.ratio > 0) return uint32_t(std::lround(opt.ratio * double(faces)));
  return 0;
}

SimplifyResult simplify(const mesh::IndexedMesh& input, const SimplifyOptions& opt) {
  if (!(opt.ratio >= 0 && opt.ratio <= 1))
    fail("simplify: ratio {} is outside [0, 1]", opt.ratio);
  if (!(opt.max_error >= 0))
    fail("simplify: max error {} is negative", opt.max_error);
  bool has_target = opt.target_faces > 0 || opt.ratio > 0;
  if (!has_target && std::isinf(opt.max_error))
    throw Error("simplify: give a target face count, a ratio or a maximum error");
  if (!(opt.boundary_weight >= 0) || !(opt.max_normal_change_deg > 0) ||
      !(opt.max_normal_change_deg <= 180))
    throw Error("simplify: boundary weight must be >= 0 and the normal change in (0, 180]");
  detail::PhaseTimer phases;
  input.check();  // indices in range before they are renumbered
  mesh::IndexedMesh tri = input.is_triangle_mesh() ? spatial_order(input)
                                                   : spatial_order(mesh::triangulate(input));
  phases.mark("spatial_order");
  std::optional<detail::DecimationMesh> built;
  try {
    built.emplace(tri, opt, &phases);
  } catch (const Error&) {
    // Refused (non-manifold): the message names vertices, so it is made again on the input's
    // own numbering (the same mesh, so the same refusal).
    mesh::IndexedMesh own = input.is_triangle_mesh() ? input : mesh::triangulate(input);
    mesh::HalfEdgeMesh::from_indexed(own, {.repair = opt.repair});
    throw;
  }
  detail::DecimationMesh& dm = *built;
  uint32_t target = simplify_target_faces(dm.faces, opt);
  SimplifyResult r = opt.method == SimplifyMethod::Qem
                         ? detail::simplify_qem(dm, target, opt, phases)
                         : detail::simplify_vertex_removal(dm, target, opt);
  phases.mark("collapses");
  r.faces_in = tri.num_faces();
  r.faces_out = dm.faces;
  r.mesh = dm.to_indexed();
  phases.mark("to_indexed");
  return r;
}

}  // namespace cgpipe::geometry
