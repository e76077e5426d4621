// A scene prepared for ray tracing: every mesh triangle in world space (watertight test)
// and every analytic primitive and CSG tree (exact, in its object frame; csg.hpp) under one
// BVH (bvh.hpp); infinite planes and unbounded CSG trees are tested apart. Nearest-hit and shadow (all-crossings, early-out) queries, and the
// camera rays of SPEC.md sections 1 and 3 (pixel centers; orthographic rays from the eye plane).
// Objects with displacement, bump or normal maps are prepared as the rasterizer prepares them
// (raster/mapping.hpp): the same displaced triangles and the same tangent frames.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <vector>

#include "cgpipe/raytrace/bvh.hpp"
#include "cgpipe/raytrace/bvh4.hpp"
#include "cgpipe/raytrace/csg.hpp"
#include "cgpipe/scene/scene.hpp"

namespace cgpipe::raytrace {

struct Ray {
  glm::vec3 origin;
  glm::vec3 direction;  // unit
};

struct Hit {
  float t = 0;
  int object = -1;     // index into Scene::objects
  int material = 0;    // index into Scene::materials
  glm::vec3 point{0};
  glm::vec3 p_error{0};        // absolute error bound of point, per axis
  glm::vec3 geometric_normal{0};  // unit, outward (triangle winding; analytic: exact)
  glm::vec3 shading_normal{0};    // unit (interpolated for meshes)
  glm::vec2 uv{0};  // analytic primitives: 0 unless their material has a texture (kd, bump or normal map)
  // World-space tangent frame for bump and normal maps: xyz unit along dp/du, w = ±1 the
  // handedness (bitangent = w · cross(shading_normal, xyz)), as raster/mapping.hpp's
  // compute_tangents. Zero where the surface has none (unmapped meshes, singular points).
  glm::vec4 tangent{0};
};

struct WorldTriangle {
  glm::vec3 v[3];
  glm::vec3 ng;    // unit geometric normal, cross(v1 - v0, v2 - v0) normalized ((0, 0, 1) if degenerate)
  glm::vec3 n[3];  // world-space vertex normals (unit)
  glm::vec2 uv[3];
  int object;
  int material;
  int32_t tangents = -1;  // first of its 3 vertex tangents in TraceScene's table; -1: none
};

struct AnalyticObject {
  scene::PrimitiveShape shape;
  glm::dmat4 world_from_object;
  glm::dmat4 object_from_world;
  glm::dmat3 normal_from_object;
  int object;
  int material;
  std::shared_ptr<const CsgSolid> csg;  // CSG objects (shape holds the scene::Csg)
  bool mapped = false;                  // a bump- or normal-mapped material: hits get tangents
  glm::dmat3 frame{1.0};                // primitive_frame of a plane's normal / cylinder's, torus's axis
  bool identity = false;                // world_from_object is the identity
  bool uv = true;                       // hits need uv: a textured material (kd, bump or normal map)
};

// One object that uses a mesh several objects share (instancing): the ray is moved into the
// object frame and traced against the mesh's own bottom-level TraceScene.
struct MeshInstance {
  glm::mat4 world_from_object;
  glm::mat4 object_from_world;
  glm::mat3 normal_from_object;  // inverse transpose
  float orientation;             // sign of det(world_from_object): geometric normals flip with it
  int object;
  int material;
  uint32_t mesh;  // index into TraceScene's shared meshes
};

class TraceScene {
 public:
  explicit TraceScene(const scene::Scene& s, const BvhOptions& bvh = {});
  ~TraceScene();
  TraceScene(TraceScene&&) noexcept;

  // Nearest hit with 0 < t < t_max.
  bool intersect(const Ray& ray, float t_max, Hit& hit) const;
  // Four rays at once (a 2x2 pixel block of camera rays): the hits of four intersect() calls
  // (found[i], hits[i]); traced as one packet when the rays share their direction signs and
  // dominant axis, else one by one.
  void intersect4(const Ray* rays, float t_max, Hit* hits, bool* found) const;
  // The same by looping over every primitive (the reference for tests).
  bool intersect_brute_force(const Ray& ray, float t_max, Hit& hit) const;
  // SPEC's s_i: the product of `transmit` over the distinct objects the segment
  // origin + t dir, 0 < t < t_max, crosses (an opaque one gives 0 at once). `seen` is scratch.
  float transmittance(const Ray& ray, float t_max, std::vector<int>& seen) const;

  const Bvh& bvh() const { return bvh_; }
  size_t num_triangles() const { return triangles_.size(); }
  size_t num_primitives() const { return triangles_.size() + analytic_.size() + planes_.size(); }
  // Instancing (BvhOptions::instance_min_triangles): objects traced through a shared mesh, and
  // the triangles stored for the shared meshes (each distinct mesh once).
  size_t num_instances() const { return instances_.size(); }
  size_t num_shared_mesh_triangles() const;

 private:
  bool hit_primitive(uint32_t prim, const Ray& ray, const void* wray, float t_max, Hit& hit) const;
  void fill_triangle_hit(const WorldTriangle& tri, float t, float b0, float b1, float b2, Hit& hit) const;
  // Any-hit enumeration behind transmittance: fn(ctx, object, material) for every primitive
  // crossed (a material of -1 in a shared mesh means the instance's); false from fn stops.
  struct HitVisitor {
    bool (*fn)(void* ctx, int object, int material);
    void* ctx;
  };
  bool visit_hits(const Ray& ray, float t_max, HitVisitor visit) const;
  // trace_instances.cpp
  std::vector<int> find_shared_meshes(const scene::Scene& s, const BvhOptions& opt) const;
  void build_instances(const scene::Scene& s, const std::vector<int>& shared, const BvhOptions& opt);
  bool hit_instance(uint32_t i, const Ray& ray, float t_max, Hit& hit, bool brute_force) const;
  bool visit_instance(uint32_t i, const Ray& ray, float t_max, HitVisitor visit) const;
  int instance_material(const MeshInstance& in) const;  // placeholder material index of its mesh

  const scene::Scene* scene_;
  std::vector<WorldTriangle> triangles_;
  std::vector<glm::vec4> tangents_;  // world vertex tangents of mapped triangles (3 each)
  std::vector<AnalyticObject> analytic_;  // bounded: under the BVH after the triangles
  std::vector<AnalyticObject> planes_;    // infinite planes and unbounded CSG trees
  Bvh bvh_;
  Bvh4 bvh4_;  // the traversed tree, collapsed from bvh_
  // Scenes of at most kSmallScene bounded analytic objects and nothing else under the BVH
  // test each object's own box (4 per node, in the BVH's leaf order) instead of traversing.
  static constexpr size_t kSmallScene = 8;
  std::vector<Bvh4Node> small_boxes_;    // empty: traverse bvh4_
  std::vector<uint32_t> small_objects_;  // lane 4 k + i of small_boxes_[k]: index into analytic_
  // Instancing: under the BVH after the analytic objects; each shared mesh is a one-object
  // scene (object space, a placeholder material for the instance's) with its own TraceScene.
  std::vector<MeshInstance> instances_;
  std::vector<std::unique_ptr<const scene::Scene>> shared_scenes_;
  std::vector<std::unique_ptr<const TraceScene>> shared_meshes_;
};

// True when TraceScene builds object `ob` of s from triangles: meshes, and primitives whose
// material has a displacement map (the rasterizer's displaced tessellation; CSG objects are
// never displaced).
bool traced_as_triangles(const scene::Scene& s, const scene::Object& ob);

// Appends the world-space triangles of mesh object s.objects[object] as TraceScene traces
// them (fanned faces; objects with a displacement, bump or normal map through
// raster::prepare_object_meshes, with their vertex tangents appended to `tangents`).
void append_world_triangles(const scene::Scene& s, int object, std::vector<WorldTriangle>& out,
                            std::vector<glm::vec4>& tangents);

// The shading normal of `hit` on material m: hit.shading_normal tilted by m's normal map, else
// its height map (raster/mapping.hpp's normal_map_normal and bump_normal at level 0, in the
// hit's tangent frame); hit.shading_normal unchanged without maps or tangent.
glm::vec3 mapped_normal(const scene::Material& m, const Hit& hit);

// Camera ray through window point (x, y) (pixel (i, j) has its center at (i + 0.5, j + 0.5),
// row 0 at the bottom) of a width x height image. Perspective rays start at the eye;
// orthographic rays on the plane through the eye, along the view direction.
Ray camera_ray(const scene::Camera& camera, int width, int height, double x, double y);

// camera_ray with its per-image constants (the inverse view matrix, the frustum's extent)
// computed once: the renderers' ray generator; rays are bit-identical to camera_ray's.
class CameraRays {
 public:
  CameraRays(const scene::Camera& camera, int width, int height);
  Ray operator()(double x, double y) const;

 private:
  glm::dmat4 world_from_view_;
  double width_, height_;
  double half_w_, half_h_;  // perspective: aspect, tan(fov/2); orthographic: w/2, h/2
  glm::vec3 eye_;           // world_from_view_ applied to the view origin, once
  bool perspective_;
};

}  // namespace cgpipe::raytrace
