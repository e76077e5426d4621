// Instancing (pbrt-v4 7.1.4, "Object Instancing"): mesh objects with equal content (the
// loader copies a mesh file once per object that names it) are found by hashing and comparing
// their arrays; each distinct mesh becomes a one-object scene in object space with its own
// TraceScene (bottom level), and every object using it an instance under the top-level BVH.
// Objects with bump, normal or displacement maps stay flattened (per-material geometry).
// Rays go into the object frame unnormalized (t is then the world ray's t); points go back by
// the transform with pbrt's error bound, normals by the inverse transpose.
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/matrix.hpp>

#include <array>
#include <climits>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/trace_scene.hpp"
#include "bvh4_traverse.hpp"

namespace cgpipe::raytrace {
namespace {

struct Fnv {
  uint64_t h = 1469598103934665603ull;
  template <class T>
  void add(const std::vector<T>& v) {
    add_bytes(v.size());
    const auto* p = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < v.size() * sizeof(T); ++i) h = (h ^ p[i]) * 1099511628211ull;
  }
  void add_bytes(uint64_t x) {
    for (int i = 0; i < 8; ++i) h = (h ^ ((x >> (8 * i)) & 0xff)) * 1099511628211ull;
  }
};

template <class T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The arrays TraceScene reads from a mesh, compared bit for bit.
bool same_geometry(const mesh::IndexedMesh& a, const mesh::IndexedMesh& b) {
  return same(a.positions, b.positions) && same(a.face_offsets, b.face_offsets) &&
         same(a.face_vertices, b.face_vertices) && a.normals.binding == b.normals.binding &&
         same(a.normals.values, b.normals.values) && same(a.normals.indices, b.normals.indices) &&
         a.uvs.binding == b.uvs.binding && same(a.uvs.values, b.uvs.values) && same(a.uvs.indices, b.uvs.indices) &&
         same(a.face_materials, b.face_materials);
}

uint64_t geometry_hash(const mesh::IndexedMesh& m) {
  Fnv f;
  f.add(m.positions);
  f.add(m.face_offsets);
  f.add(m.face_vertices);
  f.add_bytes(uint64_t(m.normals.binding));
  f.add(m.normals.values);
  f.add(m.normals.indices);
  f.add_bytes(uint64_t(m.uvs.binding));
  f.add(m.uvs.values);
  f.add(m.uvs.indices);
  f.add(m.face_materials);
  return f.h;
}

size_t fan_triangles(const mesh::IndexedMesh& m) {
  size_t n = 0;
  for (uint32_t f = 0; f < m.num_faces(); ++f) {
    const uint32_t size = m.face_offsets[f + 1] - m.face_offsets[f];
    n += size >= 3 ? size - 2 : 0;
  }
  return n;
}

bool has_map(const std::shared_ptr<const scene::Texture>& t) { return t && !t->empty(); }
bool maps(const scene::Material& m) {
  return has_map(m.bump_map) || has_map(m.normal_map) || has_map(m.displacement_map);
}
// Mapped materials make per-material triangles (displacement) and tangent tables: such
// objects stay flattened.
bool uses_maps(const scene::Scene& s, const scene::Object& ob) {
  if (ob.material >= 0 && size_t(ob.material) < s.materials.size() && maps(s.materials[size_t(ob.material)]))
    return true;
  for (int f : ob.mesh.face_materials)
    if (f >= 0 && size_t(f) < s.materials.size() && maps(s.materials[size_t(f)])) return true;
  return false;
}

bool invertible(const glm::mat4& m) {
  const glm::dmat4 inv = glm::inverse(glm::dmat4(m));
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(inv[c][r])) return false;
  return std::abs(glm::determinant(glm::dmat3(m))) > 0;
}

}  // namespace

TraceScene::~TraceScene() = default;
TraceScene::TraceScene(TraceScene&&) noexcept = default;

std::vector<int> TraceScene::find_shared_meshes(const scene::Scene& s, const BvhOptions& opt) const {
  std::vector<int> group(s.objects.size(), -1);
  std::unordered_map<uint64_t, std::vector<size_t>> by_hash;  // hash -> representatives
  std::vector<size_t> rep_of(s.objects.size());
  std::vector<int> members(s.objects.size(), 0);
  std::vector<size_t> candidates;
  // Meshes can only be equal with equal array sizes: only those whose sizes another candidate
  // shares are hashed (a scene of distinct meshes hashes nothing).
  auto sizes = [](const mesh::IndexedMesh& m) {
    return std::array<size_t, 3>{m.positions.size(), m.face_offsets.size(), m.face_vertices.size()};
  };
  std::map<std::array<size_t, 3>, int> size_count;
  for (size_t oi = 0; oi < s.objects.size(); ++oi) {
    const scene::Object& ob = s.objects[oi];
    if (ob.kind != scene::ObjectKind::Mesh || opt.instance_min_triangles == INT_MAX) continue;
    if (fan_triangles(ob.mesh) < size_t(std::max(1, opt.instance_min_triangles))) continue;
    if (!invertible(ob.world_from_object) || uses_maps(s, ob)) continue;
    candidates.push_back(oi);
    ++size_count[sizes(ob.mesh)];
  }
  std::erase_if(candidates, [&](size_t oi) { return size_count[sizes(s.objects[oi].mesh)] < 2; });
  for (size_t oi : candidates) {
    const scene::Object& ob = s.objects[oi];
    std::vector<size_t>& reps = by_hash[geometry_hash(ob.mesh)];
    size_t rep = oi;
    for (size_t r : reps)
      if (same_geometry(s.objects[r].mesh, ob.mesh)) {
        rep = r;
        break;
      }
    if (rep == oi) reps.push_back(oi);
    rep_of[oi] = rep;
    ++members[rep];
  }
  // Groups of two or more, numbered in the order of their first object.
  std::vector<int> id(s.objects.size(), -1);
  int next = 0;
  for (size_t oi : candidates) {
    const size_t rep = rep_of[oi];
    if (members[rep] < 2) continue;
    if (id[rep] < 0) id[rep] = next++;
    group[oi] = id[rep];
  }
  return group;
}

void TraceScene::build_instances(const scene::Scene& s, const std::vector<int>& shared, const BvhOptions& opt) {
  BvhOptions sub = opt;
  sub.instance_min_triangles = INT_MAX;
  for (size_t oi = 0; oi < s.objects.size(); ++oi) {
    const int g = shared[oi];
    if (g < 0) continue;
    const scene::Object& ob = s.objects[oi];
    if (size_t(g) == shared_meshes_.size()) {  // the group's first object: build the mesh once
      // The scene's materials plus one without maps standing for "the instance's material".
      auto one = std::make_unique<scene::Scene>();
      one->materials = s.materials;
      one->materials.push_back(scene::Material{.name = "instance"});
      scene::Object o;
      o.mesh = ob.mesh;
      o.material = int(one->materials.size()) - 1;  // resolved per instance
      o.source = ob.source;
      o.line = ob.line;
      one->objects.push_back(std::move(o));
      one->path = s.path;
      shared_meshes_.push_back(std::make_unique<const TraceScene>(*one, sub));
      shared_scenes_.push_back(std::move(one));
    }
    if (shared_meshes_[size_t(g)]->bvh_.nodes.empty()) continue;  // nothing to hit
    MeshInstance in;
    const glm::dmat4 w(ob.world_from_object);
    in.world_from_object = ob.world_from_object;
    in.object_from_world = glm::mat4(glm::inverse(w));
    in.normal_from_object = glm::mat3(glm::inverseTranspose(glm::dmat3(w)));
    in.orientation = glm::determinant(glm::dmat3(w)) < 0 ? -1.0f : 1.0f;
    in.object = int(oi);
    in.material = ob.material;
    in.mesh = uint32_t(g);
    instances_.push_back(in);
  }
}

int TraceScene::instance_material(const MeshInstance& in) const {
  return int(shared_scenes_[in.mesh]->materials.size()) - 1;
}

size_t TraceScene::num_shared_mesh_triangles() const {
  size_t n = 0;
  for (const auto& m : shared_meshes_) n += m->num_triangles();
  return n;
}

namespace {

Ray to_object(const MeshInstance& in, const Ray& ray) {
  return {glm::vec3(in.object_from_world * glm::vec4(ray.origin, 1.0f)),
          glm::mat3(in.object_from_world) * ray.direction};  // unnormalized: the same t
}

}  // namespace

bool TraceScene::hit_instance(uint32_t i, const Ray& ray, float t_max, Hit& hit, bool brute_force) const {
  const MeshInstance& in = instances_[i];
  const TraceScene& mesh = *shared_meshes_[in.mesh];  // triangles only
  const Ray local = to_object(in, ray);
  const WatertightRay wr(local.origin, local.direction);
  float best = t_max;
  uint32_t best_tri = kNoPrim;
  TriangleHit best_th{};
  auto test = [&](uint32_t prim, glm::vec3 v0, glm::vec3 v1, glm::vec3 v2) {
    TriangleHit th;
    if (intersect_triangle(wr, v0, v1, v2, best, th)) best = th.t, best_tri = prim, best_th = th;
  };
  if (brute_force) {
    for (uint32_t p = 0; p < mesh.triangles_.size(); ++p)
      test(p, mesh.triangles_[p].v[0], mesh.triangles_[p].v[1], mesh.triangles_[p].v[2]);
  } else {
    const detail::Ray4 r4(local.origin, local.direction, wr);
    detail::traverse_nearest(mesh.bvh4_, r4, best, [&](const PrimPack4& pack, float& t) {
      detail::LaneHits lh;
      for (int m = detail::triangle_candidates(pack, r4, t, lh); m; m &= m - 1) {
        const int l = detail::first_lane(m);
        TriangleHit th;
        if (detail::pack_triangle_hit(pack, l, lh, wr, best, th)) best = th.t, best_tri = pack.prim[l], best_th = th;
      }
      t = best;
    });
  }
  if (best_tri == kNoPrim) return false;
  const WorldTriangle& tri = mesh.triangles_[best_tri];
  Hit h;
  mesh.fill_triangle_hit(tri, best_th.t, best_th.b0, best_th.b1, best_th.b2, h);
  hit = h;
  hit.object = in.object;
  hit.material = h.material == instance_material(in) ? in.material : h.material;
  const glm::mat4& m = in.world_from_object;
  hit.point = glm::vec3(m * glm::vec4(h.point, 1.0f));
  // pbrt-v4's bound for a transformed point with error: (1 + g3) |M| e + g3 (|M| |p| + |t|).
  const float g3 = gamma_bound(3);
  for (int r = 0; r < 3; ++r) {
    float mp = std::abs(m[3][r]), me = 0;
    for (int c = 0; c < 3; ++c) {
      mp += std::abs(m[c][r] * h.point[c]);
      me += std::abs(m[c][r]) * h.p_error[c];
    }
    hit.p_error[r] = (1 + g3) * me + g3 * mp;
  }
  hit.geometric_normal = in.orientation * glm::normalize(in.normal_from_object * h.geometric_normal);
  // Shading normal as the flattened scene makes it: vertex normals to world space, unit, then
  // interpolated (under a non-uniform scale this differs from transforming the interpolated one).
  glm::vec3 ns(0);
  const float b[3] = {best_th.b0, best_th.b1, best_th.b2};
  for (int k = 0; k < 3; ++k) {
    const glm::vec3 n = in.normal_from_object * tri.n[k];
    const float len = glm::length(n);
    ns += b[k] * (len > 0 && std::isfinite(len) ? n / len : glm::vec3(0));
  }
  const float ls = glm::length(ns);
  hit.shading_normal = ls > 0 && std::isfinite(ls) ? ns / ls : hit.geometric_normal;
  return true;
}

bool TraceScene::visit_instance(uint32_t i, const Ray& ray, float t_max, HitVisitor visit) const {
  const MeshInstance& in = instances_[i];
  struct Remap {
    HitVisitor parent;
    int object, material, placeholder;
  } remap{visit, in.object, in.material, instance_material(in)};
  auto fn = [](void* c, int, int material) {
    const Remap& r = *static_cast<const Remap*>(c);
    return r.parent.fn(r.parent.ctx, r.object, material == r.placeholder ? r.material : material);
  };
  return shared_meshes_[in.mesh]->visit_hits(to_object(in, ray), t_max, {fn, &remap});
}

}  // namespace cgpipe::raytrace
