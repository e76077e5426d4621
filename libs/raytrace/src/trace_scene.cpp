// Scene preparation (world-space triangles, analytic objects with their frames), BVH
// traversal (ordered, stack of 64) and the camera rays.
#include "cgpipe/raytrace/trace_scene.hpp"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "cgpipe/core/default_init.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/mapping.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "bvh4_traverse.hpp"

namespace cgpipe::raytrace {
namespace {

bool has_map(const std::shared_ptr<const scene::Texture>& t) { return t && !t->empty(); }
bool bumps(const scene::Material& m) { return has_map(m.bump_map) || has_map(m.normal_map); }
bool maps(const scene::Material& m) { return bumps(m) || has_map(m.displacement_map); }

// Does any material of the object (its own, or a face's) satisfy pred?
template <class Pred>
bool object_uses(const scene::Scene& s, const scene::Object& ob, Pred pred) {
  if (pred(s.materials[size_t(ob.material)])) return true;
  for (int f : ob.mesh.face_materials)
    if (f >= 0 && size_t(f) < s.materials.size() && pred(s.materials[size_t(f)])) return true;
  return false;
}

// The world tangent frame from the parametrization's derivatives at a point with world unit
// normal n: dp/du made perpendicular to n; handedness from dp/dv.
glm::vec4 tangent_frame(const glm::dmat3& world_from_object, const SurfaceDerivatives& sd, glm::vec3 n) {
  const glm::dvec3 nd(n);
  glm::dvec3 tu = world_from_object * sd.dpdu;
  const glm::dvec3 tv = world_from_object * sd.dpdv;
  tu -= nd * glm::dot(nd, tu);
  const double len = glm::length(tu);
  if (!(len > 0) || !std::isfinite(len)) return glm::vec4(0);
  return glm::vec4(glm::vec3(tu / len), glm::dot(glm::cross(nd, tu), tv) < 0 ? -1.0f : 1.0f);
}


// Half extents along x, y, z of a unit disc perpendicular to unit axis a.
glm::dvec3 disc_extent(const glm::dvec3& a) {
  glm::dvec3 e;
  for (int i = 0; i < 3; ++i) e[i] = std::sqrt(std::max(0.0, 1 - a[i] * a[i]));
  return e;
}

Bbox3f local_bounds(const scene::PrimitiveShape& shape) {
  Bbox3f b;
  if (auto* s = std::get_if<scene::Sphere>(&shape)) {
    b = Bbox3f(s->center - s->radius, s->center + s->radius);
  } else if (auto* x = std::get_if<scene::Box>(&shape)) {
    b = Bbox3f(x->min, x->max);
  } else if (auto* c = std::get_if<scene::Cylinder>(&shape)) {
    // The end discs' exact extents, radius · sqrt(1 - axis_i^2) along axis i.
    const glm::dvec3 a = glm::normalize(glm::dvec3(c->axis));
    const glm::vec3 e = glm::vec3(double(c->radius) * disc_extent(a) * (1 + 1e-6));
    glm::vec3 top = c->base + c->height * glm::normalize(c->axis);
    b = Bbox3f(c->base - e, c->base + e);
    b.expand(Bbox3f(top - e, top + e));
  } else if (auto* t = std::get_if<scene::Torus>(&shape)) {
    // The exact box: the ring's disc extents plus the tube radius in every direction.
    const glm::dvec3 a = glm::normalize(glm::dvec3(t->axis));
    const glm::vec3 e = glm::vec3((double(t->major) * disc_extent(a) + double(t->minor)) * (1 + 1e-6));
    b = Bbox3f(t->center - e, t->center + e);
  }
  return b;
}

Bbox3f transform_box(const Bbox3f& b, const glm::dmat4& m) {
  Bbox3f r;
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 p((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
    glm::dvec3 q = glm::dvec3(m * glm::dvec4(p, 1.0));
    r.expand(glm::vec3(q));
  }
  // One float ulp of slack for the double -> float rounding.
  glm::vec3 pad = (glm::abs(r.min) + glm::abs(r.max)) * 1e-6f;
  r.min -= pad;
  r.max += pad;
  return r;
}

// An analytic object's hit in its own space: only its t for every candidate along a ray
// (intersect_t), completed to the surface point, normal and uv (surface_at) and made a
// world-space Hit (finish_analytic) only for the one that stays nearest; shadow rays never
// complete theirs. CSG trees find their surface hit at once.
// No member initializers but SurfaceT's (a candidate is constructed once per query, not per
// test): every field is written before it is read.
struct AnalyticCandidate {
  SurfaceT st;      // written by intersect_t (each fills what its surface_at reads)
  glm::dvec3 o, d;  // the ray in object space
  int material;
  float t;  // st.t rounded to float, in (0, t_max)
};
struct CsgCandidate {
  glm::dvec3 point, normal, dpdu, dpdv;
  glm::dvec2 uv;
};

bool analytic_candidate(const AnalyticObject& a, const Ray& ray, float t_max, AnalyticCandidate& c,
                        CsgCandidate* csg_hit = nullptr) {
  // Objects placed without a transform (most scenes' primitives) skip the two matrix products.
  const glm::dvec3 o = a.identity ? glm::dvec3(ray.origin)
                                  : glm::dvec3(a.object_from_world * glm::dvec4(glm::dvec3(ray.origin), 1.0));
  const glm::dvec3 d = a.identity ? glm::dvec3(ray.direction)
                                  : glm::dvec3(a.object_from_world * glm::dvec4(glm::dvec3(ray.direction), 0.0));
  const double tm = double(t_max);  // (exact, infinity included)
  int material = a.material;
  bool ok;
  if (a.csg) {
    CsgHit ch;
    ok = a.csg->intersect(o, d, 0.0, tm, ch);
    c.st.t = ch.t;
    if (ok && csg_hit) *csg_hit = {ch.point, ch.normal, ch.dpdu, ch.dpdv, ch.uv};
    if (ch.material >= 0) material = ch.material;
  } else {
    SurfaceT& st = c.st;  // intersect_t writes the candidate's own fields (no copy per test)
    ok = std::visit(
        [&](const auto& s) -> bool {
          using S = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<S, std::monostate> || std::is_same_v<S, scene::Csg>) return false;
          else if constexpr (std::is_same_v<S, scene::Plane> || std::is_same_v<S, scene::Cylinder> ||
                             std::is_same_v<S, scene::Torus>)
            return intersect_t(s, a.frame, o, d, 0.0, tm, st);  // the frame derived once, not per ray
          else return intersect_t(s, o, d, 0.0, tm, st);
        },
        a.shape);
  }
  if (!ok) return false;
  c.o = o;
  c.d = d;
  c.t = float(c.st.t);
  c.material = material;
  return c.t > 0 && c.t < t_max;
}

// The world-space hit of a candidate, with pbrt-style error bounds.
void finish_analytic(const AnalyticObject& a, const AnalyticCandidate& c, const CsgCandidate* csg_hit, Hit& hit) {
  SurfaceHit sh;
  SurfaceDerivatives sd;
  if (a.csg) {
    sh.t = c.st.t;
    sh.point = csg_hit->point;
    sh.normal = csg_hit->normal;
    sh.uv = csg_hit->uv;
    sd = {csg_hit->dpdu, csg_hit->dpdv};
  } else {
    std::visit(
        [&](const auto& s) {
          using S = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<S, scene::Plane> || std::is_same_v<S, scene::Cylinder> ||
                        std::is_same_v<S, scene::Torus>)
            surface_at(s, a.frame, c.o, c.d, c.st, sh, a.uv);
          else if constexpr (!std::is_same_v<S, std::monostate> && !std::is_same_v<S, scene::Csg>)
            surface_at(s, c.o, c.d, c.st, sh, a.uv);
        },
        a.shape);
  }
  // Untransformed objects skip the products with the identity (the same values, but for the
  // sign of zero coordinates).
  const glm::dvec3 pw = a.identity ? sh.point : glm::dvec3(a.world_from_object * glm::dvec4(sh.point, 1.0));
  hit.t = c.t;
  hit.object = a.object;
  hit.material = c.material;
  hit.point = glm::vec3(pw);
  // The surface point is exact to ~1e-15 relative in double; the error is the rounding to
  // float of the world point plus the transform's rounding, bounded by gamma(4)|M||p|.
  glm::dvec3 mag(0);
  if (a.identity) {
    mag = glm::abs(sh.point);
  } else {
    for (int col = 0; col < 3; ++col)
      for (int r = 0; r < 3; ++r) mag[r] += std::abs(a.world_from_object[col][r] * sh.point[col]);
    mag += glm::abs(glm::dvec3(a.world_from_object[3]));
  }
  hit.p_error = glm::vec3(mag) * gamma_bound(4) + glm::abs(hit.point) * gamma_bound(1);
  glm::vec3 n = glm::vec3(glm::normalize(a.identity ? sh.normal : a.normal_from_object * sh.normal));
  hit.geometric_normal = n;
  hit.shading_normal = n;
  hit.uv = glm::vec2(sh.uv);
  hit.tangent = glm::vec4(0);
  if (a.mapped) {
    if (!a.csg)
      std::visit(
          [&](const auto& s) {
            using S = std::decay_t<decltype(s)>;
            if constexpr (!std::is_same_v<S, std::monostate> && !std::is_same_v<S, scene::Csg>)
              sd = surface_derivatives(s, sh.point, sh.normal);
          },
          a.shape);
    hit.tangent = tangent_frame(glm::dmat3(a.world_from_object), sd, n);
  }
}

bool hit_analytic(const AnalyticObject& a, const Ray& ray, float t_max, Hit& hit) {
  AnalyticCandidate c;
  CsgCandidate csg;
  if (!analytic_candidate(a, ray, t_max, c, &csg)) return false;
  finish_analytic(a, c, &csg, hit);
  return true;
}

}  // namespace

bool traced_as_triangles(const scene::Scene& s, const scene::Object& ob) {
  if (ob.kind == scene::ObjectKind::Mesh) return true;
  if (std::holds_alternative<scene::Csg>(ob.shape) || ob.mesh.num_faces() == 0) return false;
  return has_map(s.materials[size_t(ob.material)].displacement_map);
}

namespace {
// (Computed once per triangle: a hit used to compute it, now fill_triangle_hit copies it.)
glm::vec3 unit_geometric_normal(const glm::vec3 v[3]) {
  const glm::vec3 ng = glm::cross(v[1] - v[0], v[2] - v[0]);
  const float len = glm::length(ng);
  return len > 0 ? ng / len : glm::vec3(0, 0, 1);
}
}  // namespace

void append_world_triangles(const scene::Scene& s, int object, std::vector<WorldTriangle>& out,
                            std::vector<glm::vec4>& tangents) {
  const scene::Object& ob = s.objects[size_t(object)];
  if (object_uses(s, ob, maps)) {
    // As the rasterizer prepares it (raster/pipeline.cpp's vertex stage for the frames).
    for (const raster::RasterMesh& rm : raster::prepare_object_meshes(ob, uint32_t(object), s.materials)) {
      const glm::mat3 linear(rm.world_from_object);
      const float handedness = glm::determinant(linear) < 0 ? -1.0f : 1.0f;
      for (size_t k = 0; k + 2 < rm.indices.size(); k += 3) {
        WorldTriangle t;
        t.object = object;
        t.material = rm.material;
        if (!rm.tangents.empty()) {
          if (tangents.size() > size_t(std::numeric_limits<int32_t>::max() - 3))
            throw Error("too many bump-mapped triangles", s.path, ob.line);
          t.tangents = int32_t(tangents.size());
        }
        for (int i = 0; i < 3; ++i) {
          const uint32_t v = rm.indices[k + size_t(i)];
          const glm::vec4 w = rm.world_from_object * glm::vec4(rm.positions[v], 1.0f);
          t.v[i] = glm::vec3(w) / w.w;
          const glm::vec3 n = rm.normal_from_object * rm.normals[v];
          const float len = glm::length(n);
          t.n[i] = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0);
          t.uv[i] = rm.uvs[v];
          if (!rm.tangents.empty()) {
            const glm::vec3 tw = linear * glm::vec3(rm.tangents[v]);
            const float tl = glm::length(tw);
            tangents.push_back(glm::vec4(tl > 0 ? tw / tl : glm::vec3(0), rm.tangents[v].w * handedness));
          }
        }
        t.ng = unit_geometric_normal(t.v);
        out.push_back(t);
      }
    }
    return;
  }
  const mesh::IndexedMesh& m = ob.mesh;
  const glm::mat3 nm = glm::inverseTranspose(glm::mat3(ob.world_from_object));
  // Each face's fan of size - 2 triangles (none below 3 corners), in face order: face f's
  // first triangle follows the fans of the faces before it (a prefix sum). The array grows
  // once (on huge pages when large; its resize still value-initializes serially) and the
  // triangles are written in parallel, with the same values as one loop.
  const uint32_t nf = m.num_faces();
  ArrayVector<uint64_t> first_tri(size_t(nf) + 1, 0);
  for (uint32_t f = 0; f < nf; ++f) {
    const uint32_t size = m.face_offsets[f + 1] - m.face_offsets[f];
    first_tri[f + 1] = first_tri[f] + (size >= 3 ? size - 2 : 0);
  }
  const uint64_t count = first_tri[nf];
  const size_t base = out.size();
  reserve_huge(out, base + count);
  out.resize(base + count);
  WorldTriangle* dst = out.data() + base;
  parallel_for(nf, 4096, [&](int64_t b, int64_t e) {
    for (int64_t fi = b; fi < e; ++fi) {
      const uint32_t f = uint32_t(fi);
      const uint32_t first = m.face_offsets[f], size = m.face_offsets[f + 1] - first;
      WorldTriangle* t = dst + first_tri[f];
      for (uint32_t k = 1; k + 1 < size; ++k, ++t) {  // fan
        const uint32_t corners[3] = {first, first + k, first + k + 1};
        for (int i = 0; i < 3; ++i) {
          const uint32_t c = corners[i], v = m.face_vertices[c];
          t->v[i] = glm::vec3(ob.world_from_object * glm::vec4(m.positions[v], 1.0f));
          glm::vec3 n = m.normals.present() ? nm * m.normals.at(c, v) : glm::vec3(0);
          float len = glm::length(n);
          t->n[i] = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0);
          t->uv[i] = m.uvs.present() ? m.uvs.at(c, v) : glm::vec2(0);
        }
        t->ng = unit_geometric_normal(t->v);
        t->object = object;
        t->material = m.face_materials.empty() || m.face_materials[f] < 0 ? ob.material : m.face_materials[f];
      }
    }
  });
}

glm::vec3 mapped_normal(const scene::Material& m, const Hit& hit) {
  const bool normal_map = has_map(m.normal_map);
  const scene::Texture* tex = normal_map ? m.normal_map.get() : has_map(m.bump_map) ? m.bump_map.get() : nullptr;
  const glm::vec3 n = hit.shading_normal;
  if (!tex) return n;
  const glm::vec3 tg(hit.tangent);
  glm::vec3 t = tg - n * glm::dot(n, tg);
  const float tl = glm::length(t);
  if (!(tl > 1e-12f)) return n;
  t /= tl;
  const glm::vec3 b = (hit.tangent.w < 0 ? -1.0f : 1.0f) * glm::cross(n, t);
  return normal_map ? raster::normal_map_normal(*tex, m.sampler, hit.uv, 0.0f, n, t, b)
                    : raster::bump_normal(*tex, m.sampler, hit.uv, 0.0f, m.bump_scale, n, t, b);
}

TraceScene::TraceScene(const scene::Scene& s, const BvhOptions& bvh_opt) : scene_(&s) {
  const std::vector<int> shared = find_shared_meshes(s, bvh_opt);  // trace_instances.cpp
  for (size_t oi = 0; oi < s.objects.size(); ++oi) {
    const scene::Object& ob = s.objects[oi];
    const glm::dmat4 w(ob.world_from_object);
    const int object = int(oi);
    if (!traced_as_triangles(s, ob)) {
      AnalyticObject a{ob.shape, w, glm::inverse(w), glm::inverseTranspose(glm::dmat3(w)), object, ob.material};
      // CSG leaves may name their own materials: tangents whenever any material bumps.
      a.mapped = std::holds_alternative<scene::Csg>(ob.shape)
                     ? std::any_of(s.materials.begin(), s.materials.end(), bumps)
                     : bumps(s.materials[size_t(ob.material)]);
      a.identity = w == glm::dmat4(1.0);
      const scene::Material& om = s.materials[size_t(ob.material)];
      a.uv = has_map(om.kd_map) || bumps(om);
      if (const auto* pl = std::get_if<scene::Plane>(&ob.shape)) a.frame = primitive_frame(pl->normal);
      if (const auto* cy = std::get_if<scene::Cylinder>(&ob.shape)) a.frame = primitive_frame(cy->axis);
      if (const auto* to = std::get_if<scene::Torus>(&ob.shape)) a.frame = primitive_frame(to->axis);
      if (!std::all_of(&a.object_from_world[0][0], &a.object_from_world[0][0] + 16,
                       [](double v) { return std::isfinite(v); }))
        throw Error("object transform is singular", s.path, ob.line);
      bool unbounded = ob.kind == scene::ObjectKind::Plane;
      if (const auto* csg = std::get_if<scene::Csg>(&ob.shape)) {
        try {
          a.csg = std::make_shared<const CsgSolid>(*csg);
        } catch (Error& e) {
          e.with_file(s.path).with_line(ob.line);
          throw;
        }
        unbounded = !a.csg->bounded();
      }
      (unbounded ? planes_ : analytic_).push_back(std::move(a));
      continue;
    }
    if (shared[oi] >= 0) continue;  // an instance of a shared mesh, built below
    try {
      append_world_triangles(s, object, triangles_, tangents_);
    } catch (Error& e) {
      if (e.file().empty()) e.with_file(s.path).with_line(ob.line);
      throw;
    }
  }
  build_instances(s, shared, bvh_opt);
  const size_t nt = triangles_.size();
  ArrayVector<Bbox3f> boxes(nt + analytic_.size() + instances_.size());  // (each set below)
  parallel_for(int64_t(nt), 1 << 14, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      const WorldTriangle& t = triangles_[size_t(i)];
      Bbox3f box(t.v[0], t.v[1]);
      box.expand(t.v[2]);
      boxes[size_t(i)] = box;
    }
  });
  size_t next = nt;
  for (const AnalyticObject& a : analytic_)
    boxes[next++] = transform_box(a.csg ? a.csg->bounds() : local_bounds(a.shape), a.world_from_object);
  for (const MeshInstance& in : instances_) {
    const BvhNode& root = shared_meshes_[in.mesh]->bvh_.nodes[0];
    boxes[next++] = transform_box(Bbox3f(root.min, root.max), glm::dmat4(in.world_from_object));
  }
  BvhOptions opt = bvh_opt;
  opt.first_single = uint32_t(triangles_.size());  // analytic objects and instances: one test each
  bvh_ = build_bvh(boxes, opt);
  bvh4_ = collapse_bvh4(bvh_, [&](uint32_t prim, glm::vec3 v[3]) {
    if (prim >= triangles_.size()) return false;
    for (int i = 0; i < 3; ++i) v[i] = triangles_[prim].v[i];
    return true;
  });
  if (triangles_.empty() && instances_.empty() && !analytic_.empty() && analytic_.size() <= kSmallScene) {
    // The leaves' order (every lane an analytic object), so any-hit visits keep traverse_any's.
    // (No triangles: prim i is analytic_[i].)
    for (const PrimPack4& pack : bvh4_.packs)
      for (int lane = 0; lane < 4; ++lane)
        if (pack.prim[lane] != kNoPrim) small_objects_.push_back(pack.prim[lane]);
    small_boxes_.resize((small_objects_.size() + 3) / 4);
    for (size_t k = 0; k < small_boxes_.size() * 4; ++k) {
      Bvh4Node& nd = small_boxes_[k / 4];
      const size_t lane = k % 4;
      nd.child[lane] = kBvh4Empty;
      for (int a = 0; a < 3; ++a) {
        nd.lo[a][lane] = k < small_objects_.size() ? boxes[small_objects_[k]].min[a] : std::numeric_limits<float>::infinity();
        nd.hi[a][lane] = k < small_objects_.size() ? boxes[small_objects_[k]].max[a] : -std::numeric_limits<float>::infinity();
      }
    }
  }
}

// The float layout the hit completion reads and writes in 16-byte pieces.
static_assert(offsetof(WorldTriangle, v) == 0 && offsetof(WorldTriangle, ng) == 36 && offsetof(WorldTriangle, n) == 48 &&
              offsetof(WorldTriangle, uv) == 84 && offsetof(WorldTriangle, object) == 108 &&
              sizeof(WorldTriangle) >= 112);
static_assert(offsetof(Hit, point) == 12 && offsetof(Hit, p_error) == 24 && offsetof(Hit, geometric_normal) == 36 &&
              offsetof(Hit, shading_normal) == 48 && offsetof(Hit, uv) == 60 && offsetof(Hit, tangent) == 68 &&
              sizeof(Hit) == 84 && sizeof(TriangleHit) == 16);

// The Hit of triangle tri at t with barycentrics b0, b1, b2:
//   point = b0 v0 + b1 v1 + b2 v2, p_error = gamma(7) (|b0 v0| + |b1 v1| + |b2 v2|) (pbrt-v4's
//   bound for barycentric interpolation), the stored unit geometric normal, the shading normal
//   b0 n0 + b1 n1 + b2 n2 normalized (the geometric normal where that is 0 or not finite), uv
//   and the tangent interpolated alike (0 without tangents).
// Each vector is one F4 per field (x, y, z in lanes 0-2, lane 3 the next field's first float,
// computed and overwritten): the same float operations per component in the same order as the
// scalar form (sums left to right; the length's sqrt and the division correctly rounded), so
// the same bits. The 16-byte stores run in field order, each overwriting the previous one's
// fourth lane.
void TraceScene::fill_triangle_hit(const WorldTriangle& tri, float t, float b0, float b1, float b2, Hit& hit) const {
  using detail::F4;
  const char* p = reinterpret_cast<const char*>(&tri);
  char* out = reinterpret_cast<char*>(&hit);
  const F4 c0 = F4::all(b0), c1 = F4::all(b1), c2 = F4::all(b2);
  hit.t = t;
  hit.object = tri.object;
  hit.material = tri.material;
  const F4 p0 = c0 * F4::loadu(p), p1 = c1 * F4::loadu(p + 12), p2 = c2 * F4::loadu(p + 24);
  ((p0 + p1) + p2).storeu(out + offsetof(Hit, point));
  (F4::all(gamma_bound(7)) * ((F4::abs(p0) + F4::abs(p1)) + F4::abs(p2))).storeu(out + offsetof(Hit, p_error));
  const F4 ng = F4::loadu(p + offsetof(WorldTriangle, ng));
  ng.storeu(out + offsetof(Hit, geometric_normal));
  const char* n = p + offsetof(WorldTriangle, n);
  const F4 ns = (c0 * F4::loadu(n) + c1 * F4::loadu(n + 12)) + c2 * F4::loadu(n + 24);
  const float ls = std::sqrt((ns * ns).hsum3());
  (ls > 0 && std::isfinite(ls) ? ns / F4::all(ls) : ng).storeu(out + offsetof(Hit, shading_normal));
  const char* uv = p + offsetof(WorldTriangle, uv);
  ((c0 * F4::load2(uv) + c1 * F4::load2(uv + 8)) + c2 * F4::load2(uv + 16)).store2(out + offsetof(Hit, uv));
  if (tri.tangents >= 0) {
    const glm::vec4* tg = &tangents_[size_t(tri.tangents)];
    ((c0 * F4::loadu(&tg[0]) + c1 * F4::loadu(&tg[1])) + c2 * F4::loadu(&tg[2])).storeu(&hit.tangent);
  } else {
    hit.tangent = glm::vec4(0);
  }
}

bool TraceScene::hit_primitive(uint32_t prim, const Ray& ray, const void* wray, float t_max, Hit& hit) const {
  if (prim < triangles_.size()) {
    const WorldTriangle& tri = triangles_[prim];
    TriangleHit th;
    if (!intersect_triangle(*static_cast<const WatertightRay*>(wray), tri.v[0], tri.v[1], tri.v[2], t_max, th))
      return false;
    fill_triangle_hit(tri, th.t, th.b0, th.b1, th.b2, hit);
    return true;
  }
  if (prim < triangles_.size() + analytic_.size()) return hit_analytic(analytic_[prim - triangles_.size()], ray, t_max, hit);
  return hit_instance(uint32_t(prim - triangles_.size() - analytic_.size()), ray, t_max, hit, false);
}

bool TraceScene::intersect(const Ray& ray, float t_max, Hit& hit) const {
  bool found = false;
  float best = t_max;
  // The watertight test's constants only once there are triangles to test (set at the first
  // pack that has some: most camera rays of a sparse scene meet none).
  WatertightRay wr;
  bool sheared = false;
  // Triangle and analytic hits keep what they found and fill `hit` once at the end, for the
  // nearest; instance hits fill it directly.
  const AnalyticObject* best_a = nullptr;
  // Two candidates, the scratch one and the best so far: taking a hit swaps their roles
  // instead of copying (the copy right after the stores was a store-forwarding stall).
  AnalyticCandidate cands[2];
  int cur = 0;  // cands[cur] is the scratch; cands[cur ^ 1] the best once best_a is set
  CsgCandidate csg, best_csg;  // CSG trees' surface hits (the others complete theirs at the end)
  auto take = [&](const AnalyticObject& a) {
    best_a = &a;
    cur ^= 1;
    if (a.csg) best_csg = csg;
  };
  for (const AnalyticObject& p : planes_)
    if (analytic_candidate(p, ray, best, cands[cur], &csg)) found = true, best = cands[cur].t, take(p);
  if (!small_boxes_.empty()) {
    // Each object's box, the nearest entry first, until the entries pass the nearest hit.
    const detail::Ray4 r4(ray.origin, ray.direction);
    float tn[kSmallScene];
    int mask = 0;
    for (size_t k = 0; k < small_boxes_.size(); ++k) mask |= detail::hit_boxes(small_boxes_[k], r4, best, tn + 4 * k) << (4 * k);
    while (mask) {
      int k = detail::first_lane(mask);
      for (int m = mask & (mask - 1); m; m &= m - 1)
        if (tn[detail::first_lane(m)] < tn[k]) k = detail::first_lane(m);
      if (tn[k] > best) break;
      mask &= ~(1 << k);
      const AnalyticObject& a = analytic_[small_objects_[size_t(k)]];
      if (analytic_candidate(a, ray, best, cands[cur], &csg)) found = true, best = cands[cur].t, take(a);
    }
    if (best_a) finish_analytic(*best_a, cands[cur ^ 1], &best_csg, hit);
    return found;
  }
  uint32_t best_tri = kNoPrim;
  TriangleHit best_th{};
  detail::Ray4 r4(ray.origin, ray.direction);  // the shear added at the first pack with triangles
  const size_t num_tris = triangles_.size(), analytic_end = num_tris + analytic_.size();
  detail::traverse_nearest(bvh4_, r4, best, [&](const PrimPack4& pack, float& t) {
    if (!sheared && !(pack.flags & kPackNoTriangles)) {
      wr = WatertightRay(ray.origin, ray.direction);
      r4.shear(wr);
      sheared = true;
    }
    detail::LaneHits lh;
    for (int mask = detail::triangle_candidates(pack, r4, t, lh) | int(pack.flags & 0xf); mask; mask &= mask - 1) {
      const int lane = detail::first_lane(mask);
      const uint32_t prim = pack.prim[lane];
      if (pack.flags & (1u << lane)) {  // analytic or instance
        if (prim >= num_tris && prim < analytic_end) {
          const AnalyticObject& a = analytic_[prim - num_tris];
          if (analytic_candidate(a, ray, t, cands[cur], &csg)) found = true, t = cands[cur].t, best_tri = kNoPrim, take(a);
        } else if (hit_primitive(prim, ray, &wr, t, hit)) {
          found = true, t = hit.t, best_tri = kNoPrim, best_a = nullptr;
        }
        continue;
      }
      TriangleHit th;
      if (detail::pack_triangle_hit(pack, lane, lh, wr, t, th))
        found = true, t = th.t, best_tri = prim, best_th = th, best_a = nullptr;
    }
  });
  if (best_tri != kNoPrim) fill_triangle_hit(triangles_[best_tri], best_th.t, best_th.b0, best_th.b1, best_th.b2, hit);
  else if (best_a) finish_analytic(*best_a, cands[cur ^ 1], &best_csg, hit);
  return found;
}

bool TraceScene::intersect_brute_force(const Ray& ray, float t_max, Hit& hit) const {
  bool found = false;
  float best = t_max;
  const WatertightRay wr(ray.origin, ray.direction);
  for (const AnalyticObject& p : planes_)
    if (hit_analytic(p, ray, best, hit)) found = true, best = hit.t;
  for (uint32_t i = 0; i < triangles_.size() + analytic_.size(); ++i)
    if (hit_primitive(i, ray, &wr, best, hit)) found = true, best = hit.t;
  for (uint32_t i = 0; i < instances_.size(); ++i)
    if (hit_instance(i, ray, best, hit, true)) found = true, best = hit.t;
  return found;
}

void TraceScene::intersect4(const Ray* rays, float t_max, Hit* hits, bool* found) const {
  // The watertight axes now (the packet needs them shared), the shear at the first pack with
  // triangles; the inverse directions for the box tests and the sign check.
  WatertightRay wr[4];
  using detail::F4;
  F4 dir[3];  // per axis, the four rays' components (built in registers: no store-forwarding stalls)
  detail::Packet4 p;
  int negative[3];
  for (int a = 0; a < 3; ++a) {
    p.o[a] = F4::set(rays[0].origin[a], rays[1].origin[a], rays[2].origin[a], rays[3].origin[a]);
    dir[a] = F4::set(rays[0].direction[a], rays[1].direction[a], rays[2].direction[a], rays[3].direction[a]);
    p.inv[a] = F4::all(1.0f) / dir[a];  // correctly rounded per lane: the scalar quotients
    negative[a] = (p.inv[a] < F4::all(0.0f)).mask();
  }
  // WatertightRay::set_axes of the four rays at once (the same comparisons; |x| by the sign
  // bit, which compares as its conditional negation does): a packet needs one kz for all four
  // and one sign of direction[kz] (the kx, ky swap).
  const F4 mag[3] = {F4::abs(dir[0]), F4::abs(dir[1]), F4::abs(dir[2])};
  const int x_ge_y = (mag[1] <= mag[0]).mask(), x_ge_z = (mag[2] <= mag[0]).mask(), y_ge_z = (mag[2] <= mag[1]).mask();
  const int z_is_x = x_ge_y & x_ge_z, z_is_y = ~x_ge_y & y_ge_z & 0xf;
  const int kz = z_is_x == 0xf ? 0 : z_is_y == 0xf ? 1 : (z_is_x | z_is_y) == 0 ? 2 : -1;
  bool coherent = kz >= 0 && bvh4_.root != kBvh4Empty && !(bvh4_.root & kBvh4Leaf);
  for (int a = 0; a < 3; ++a) coherent = coherent && (negative[a] == 0 || negative[a] == 0xf);
  if (coherent) {
    const int swap = (dir[kz] < F4::all(0.0f)).mask();
    coherent = swap == 0 || swap == 0xf;
    int kx = kz == 2 ? 0 : kz + 1, ky = kx == 2 ? 0 : kx + 1;
    if (swap) std::swap(kx, ky);
    for (int i = 0; i < 4; ++i) wr[i].origin = rays[i].origin, wr[i].kx = kx, wr[i].ky = ky, wr[i].kz = kz;
  }
  if (!coherent) {
    for (int i = 0; i < 4; ++i) found[i] = intersect(rays[i], t_max, hits[i]);
    return;
  }
  alignas(16) float best[4];
  uint32_t best_tri[4];
  TriangleHit best_th[4];
  for (int i = 0; i < 4; ++i) {
    found[i] = false;
    best[i] = t_max;
    best_tri[i] = kNoPrim;
    for (const AnalyticObject& pl : planes_)
      if (hit_analytic(pl, rays[i], best[i], hits[i])) found[i] = true, best[i] = hits[i].t;
  }
  for (int a = 0; a < 3; ++a) p.neg[a] = negative[a] & 1;
  p.kx = wr[0].kx, p.ky = wr[0].ky, p.kz = wr[0].kz;
  bool sheared = false;  // p's shear is added at the first pack with triangles
  detail::traverse_packet(bvh4_, p, best, [&](const PrimPack4& pack, float* t) {
    if (!sheared && !(pack.flags & kPackNoTriangles)) {
      // WatertightRay::set_shear of the four rays (their axes are the packet's), each quotient
      // one division for the four
      p.sx = dir[p.kx] / dir[p.kz], p.sy = dir[p.ky] / dir[p.kz], p.sz = F4::all(1.0f) / dir[p.kz];
      alignas(16) float s[3][4];
      p.sx.store(s[0]), p.sy.store(s[1]), p.sz.store(s[2]);
      for (int i = 0; i < 4; ++i) wr[i].sx = s[0][i], wr[i].sy = s[1][i], wr[i].sz = s[2][i];
      sheared = true;
    }
    for (int j = 0; j < 4; ++j) {
      const uint32_t prim = pack.prim[j];
      if (prim == kNoPrim) continue;
      if (pack.flags & (1u << j)) {  // analytic or instance: ray by ray
        for (int i = 0; i < 4; ++i)
          if (hit_primitive(prim, rays[i], &wr[i], t[i], hits[i])) found[i] = true, t[i] = hits[i].t, best_tri[i] = kNoPrim;
        continue;
      }
      const glm::vec3 v0(pack.v[0][0][j], pack.v[0][1][j], pack.v[0][2][j]);
      const glm::vec3 v1(pack.v[1][0][j], pack.v[1][1][j], pack.v[1][2][j]);
      const glm::vec3 v2(pack.v[2][0][j], pack.v[2][1][j], pack.v[2][2][j]);
      detail::LaneHits lh;  // lanes are rays
      for (int m = detail::packet_triangle_candidates(pack, j, p, detail::F4::load(t), lh); m; m &= m - 1) {
        const int i = detail::first_lane(m);
        // th stays in registers: the out-of-line scalar test writes its own (filled lane by lane
        // in memory, th was read back whole: a store-forwarding stall, 4% of the packets' time)
        TriangleHit th;
        bool hit;
        if (lh.zero & (1 << i)) {
          TriangleHit scalar;
          hit = intersect_triangle(wr[i], v0, v1, v2, t[i], scalar);
          if (hit) th = scalar;  // (unwritten on a miss)
        } else {
          hit = detail::finish_lane(lh, i, t[i], th);
        }
        if (hit) found[i] = true, t[i] = th.t, best_tri[i] = prim, best_th[i] = th;
      }
    }
  });
  for (int i = 0; i < 4; ++i)
    if (best_tri[i] != kNoPrim)
      fill_triangle_hit(triangles_[best_tri[i]], best_th[i].t, best_th[i].b0, best_th[i].b1, best_th[i].b2, hits[i]);
}

float TraceScene::transmittance(const Ray& ray, float t_max, std::vector<int>& seen) const {
  seen.clear();
  struct Ctx {
    const TraceScene* ts;
    std::vector<int>* seen;
    float s;
  } ctx{this, &seen, 1.0f};
  auto cross = [](void* c, int object, int material) {  // false: fully blocked
    Ctx& x = *static_cast<Ctx*>(c);
    if (std::find(x.seen->begin(), x.seen->end(), object) != x.seen->end()) return true;
    x.seen->push_back(object);
    x.s *= x.ts->scene_->materials[size_t(material)].transmit;
    return x.s > 0;
  };
  AnalyticCandidate c;
  for (const AnalyticObject& p : planes_)
    if (analytic_candidate(p, ray, t_max, c) && !cross(&ctx, p.object, c.material)) return 0;
  return visit_hits(ray, t_max, {cross, &ctx}) ? ctx.s : 0.0f;
}

bool TraceScene::visit_hits(const Ray& ray, float t_max, HitVisitor visit) const {
  if (!small_boxes_.empty()) {  // traverse_any's order: the leaves'
    const detail::Ray4 r4(ray.origin, ray.direction);
    float tn[kSmallScene];
    int mask = 0;
    for (size_t k = 0; k < small_boxes_.size(); ++k) mask |= detail::hit_boxes(small_boxes_[k], r4, t_max, tn + 4 * k) << (4 * k);
    AnalyticCandidate c;
    for (; mask; mask &= mask - 1) {
      const AnalyticObject& a = analytic_[small_objects_[size_t(detail::first_lane(mask))]];
      if (analytic_candidate(a, ray, t_max, c) && !visit.fn(visit.ctx, a.object, c.material)) return false;
    }
    return true;
  }
  // (Shadow rays start on surfaces and nearly all reach a leaf with triangles: no lazy shear.)
  const bool tris = !triangles_.empty();
  const WatertightRay wr = tris ? WatertightRay(ray.origin, ray.direction) : WatertightRay();
  const detail::Ray4 r4 = tris ? detail::Ray4(ray.origin, ray.direction, wr) : detail::Ray4(ray.origin, ray.direction);
  AnalyticCandidate c;
  return detail::traverse_any(bvh4_, r4, t_max, [&](const PrimPack4& pack) {
    detail::LaneHits lh;
    for (int mask = detail::triangle_candidates(pack, r4, t_max, lh) | int(pack.flags & 0xf); mask; mask &= mask - 1) {
      const int lane = detail::first_lane(mask);
      const uint32_t prim = pack.prim[lane];
      int object, material;
      if (prim < triangles_.size()) {
        const WorldTriangle& tri = triangles_[prim];
        TriangleHit th;
        if (!detail::pack_triangle_hit(pack, lane, lh, wr, t_max, th)) continue;
        object = tri.object;
        material = tri.material;
      } else if (prim < triangles_.size() + analytic_.size()) {
        const AnalyticObject& a = analytic_[prim - triangles_.size()];
        if (!analytic_candidate(a, ray, t_max, c)) continue;
        object = a.object;
        material = c.material;
      } else {
        if (!visit_instance(uint32_t(prim - triangles_.size() - analytic_.size()), ray, t_max, visit)) return false;
        continue;
      }
      if (!visit.fn(visit.ctx, object, material)) return false;  // any-hit early-out
    }
    return true;
  });
}

Ray camera_ray(const scene::Camera& cam, int width, int height, double x, double y) {
  return CameraRays(cam, width, height)(x, y);
}

CameraRays::CameraRays(const scene::Camera& cam, int width, int height)
    : world_from_view_(glm::inverse(glm::dmat4(cam.view_from_world()))),
      width_(width),
      height_(height),
      perspective_(cam.projection == scene::Projection::Perspective) {
  const double aspect = double(width) / double(height);
  eye_ = glm::vec3(world_from_view_ * glm::dvec4(0.0, 0.0, 0.0, 1.0));  // every perspective ray's origin
  if (perspective_) {
    const double th = std::tan(double(cam.fov_y) * 3.14159265358979323846 / 360.0);
    half_w_ = aspect;  // d = (nx·th·aspect, ny·th, -1), multiplied in camera_ray's order
    half_h_ = th;
  } else {
    const double h = cam.ortho_height, w = h * aspect;
    half_w_ = w / 2;
    half_h_ = h / 2;
  }
}

Ray CameraRays::operator()(double x, double y) const {
  const double nx = 2.0 * x / width_ - 1.0, ny = 2.0 * y / height_ - 1.0;
  glm::dvec3 o_view(0), d_view;
  if (perspective_) {
    d_view = {nx * half_h_ * half_w_, ny * half_h_, -1.0};
  } else {
    o_view = {nx * half_w_, ny * half_h_, 0.0};
    d_view = {0, 0, -1};
  }
  Ray r;
  r.origin = perspective_ ? eye_ : glm::vec3(world_from_view_ * glm::dvec4(o_view, 1.0));
  r.direction = glm::vec3(glm::normalize(glm::dvec3(world_from_view_ * glm::dvec4(d_view, 0.0))));
  return r;
}

}  // namespace cgpipe::raytrace
