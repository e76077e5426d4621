// The four raster shadow techniques of render.shadows (SPEC.md section 3, the s_i term of
// the lighting equation): each gives, per shading point and per shadowing light, s in [0, 1]
// (1 = lit). The pipeline (pipeline.cpp) builds the technique's state once per frame and
// reads it while shading:
//   map         ShadowMaps::visibility(light, p, n)              depth maps seen from the lights
//   projective  ShadowTextures::visibility(light, p, object)     occluder textures projected on receivers
//   volume      shadow_volume_masks(...)  bit per light per pixel  stencil shadow volumes, z-fail
//   planar      planar_shadow_masks(...)  bit per light per pixel  projection onto ground planes
// Ambient lights are never shadowed; only the first kMaxShadowLights other lights cast
// shadows (the others light everything).
// References: Williams 1978 (shadow maps); Reeves, Salesin, Cook 1987 (PCF); Crow 1977,
// Heidmann 1991, Everitt & Kilgard 2002 (stencil volumes, z-fail, caps at infinity);
// Blinn 1988 "Me and my (fake) shadow" (planar projection); Segal et al. 1992 (projective
// textures); Akenine-Möller et al., "Real-Time Rendering" 4th ed., chapter 7.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

#include "cgpipe/image/image.hpp"
#include "cgpipe/raster/pipeline.hpp"

namespace cgpipe::raster {

constexpr int kMaxShadowLights = 32;

// Indices into RasterScene::lights of the lights that cast shadows: every non-ambient light,
// the first kMaxShadowLights of them, in scene order. Bit i of a shadow mask is light
// shadow_lights(scene)[i].
std::vector<int> shadow_lights(const RasterScene& scene);

// ---- map: shadow maps -------------------------------------------------------------------
// One depth image seen from a light: window depth in [0, 1] through clip_from_world.
struct ShadowMapFace {
  glm::mat4 clip_from_world{1.0f};
  DepthImage depth;
};
struct LightShadowMap {
  int light = -1;                    // index into RasterScene::lights
  std::vector<ShadowMapFace> faces;  // 1; point lights (and spots wider than 60°): 6, in CubeFace order
};

class ShadowMaps {
 public:
  // Draws a map of settings.size² texels for every shadowing light with render_depth and
  // glPolygonOffset(slope_bias, bias), both faces of every triangle: directional lights
  // orthographic, fit to the scene's bounds as seen from the light, clipped sideways to the
  // camera's view volume (camera_clip_from_world), near/far from the scene's bounds; spot
  // lights perspective over the cone (+0.5° and a few texels for the PCF taps), aspect 1;
  // point lights, and spots wider than 60° or without a cone, a cube of six 90° faces
  // oriented as scene::cube_face's table. Perspective near/far: from the distance to the
  // scene's bounding box (at least far/1000) to its farthest corner. Should all the maps
  // exceed 2^29 texels, every map is halved in size until they fit. A scene without
  // triangles gets no maps. Bad settings throw cgpipe::Error.
  static ShadowMaps build(const RasterScene& scene, const glm::mat4& camera_clip_from_world,
                          const scene::ShadowMapSettings& settings);
  // The fraction of the pcf x pcf percentage-closer taps around p's texel that see p lit
  // (p: world position of the shading point, n: its unit normal, either sign; pass the
  // interpolated geometric normal, not a bump-mapped one). A tap is lit when the receiver's
  // depth at the tap's texel center is <= the stored depth, the receiver's depth there
  // extrapolated from p's window depth along the tangent plane of n (receiver-plane depth
  // bias, slopes capped at 85°, allowing n 6° of tilt: interpolated normals are off their
  // facets; a zero or non-finite n compares p's own depth). Lights without a map (ambient,
  // beyond kMaxShadowLights) give 1; points outside a directional/spot map, beyond its far
  // plane, behind the light, or not finite are lit. Cubes pick the face by cube_face(p -
  // light position). No allocation: called per pixel, from many threads.
  float visibility(int light, glm::vec3 p, glm::vec3 n) const;
  // The first map as an image (one channel, window depth, 1 where empty) for --aov
  // shadowmap: size x size (row 0 = the map's row 0), or a cube's six faces side by side (px
  // nx py ny pz nz), 6·size x size, each as a cube-map file holds it (t = 0 on the top row,
  // so the side faces stand upright). Faces too large for one image (6 x 16384²) are shrunk
  // by the smallest integer factor that fits, each texel the minimum of its block. Empty when
  // no light casts.
  ImageF debug_image() const;
  const std::vector<LightShadowMap>& maps() const { return maps_; }

 private:
  // Per face, what visibility() would otherwise recompute per call: for affine faces
  // (orthographic: clip w = 1) the window-space Jacobian is constant, so the cofactor rows
  // giving the receiver plane (Nx, Ny, Nz = cof_i · n) and the 45° depth step s45 (and its
  // inverse) are too.
  void prepare_faces();  // fills face_const_ and face_base_ from maps_
  struct FaceConst {
    bool affine = false;
    glm::dvec3 cof_x{0}, cof_y{0}, cof_z{0};
    double s45 = 0, inv_s45 = 0;
  };
  std::vector<LightShadowMap> maps_;
  std::vector<FaceConst> face_const_;  // per map: 1 or 6 entries from face_base_[map]
  std::vector<size_t> face_base_;
  std::vector<int> map_of_light_;  // per RasterScene::lights: index into maps_ or -1
  std::vector<glm::vec3> origin_;  // per map: the light's position (picks a cube's face)
  int pcf_ = 3;
};

// ---- projective: shadow textures ----------------------------------------------------------
// Per shadowing light, the scene drawn from the light (render_depth with want_object, no
// culling) into a settings.size² texture holding, per texel, the object nearest the light
// (RasterMesh::object + 1, 0 = none): directional lights orthographic, fit to the light-space
// bounds of the non-plane meshes (planes only widen the depth range); spots up to 60°
// perspective over the cone; point lights and wider spots six 90° faces in CubeFace order
// (oriented as scene::cube_face's table). Should all the faces exceed 2^29 texels, every face
// is halved in size until they fit. A receiver point is shadowed where its projection lands
// on a texel of another object: no depth comparison, so no acne and no bias, but no
// self-shadowing (an object never darkens itself), and a receiver between the light and the
// occluder is darkened where it does not own its texel itself: geometry thinner than a texel
// or edge-on to the light, and texels at silhouettes (the technique's drawbacks, documented
// and shown in examples/). Points behind the light (w <= 0) and points outside a
// directional/spot map are lit.
// camera_clip_from_world is not used (the map covers the whole scene).
class ShadowTextures {
 public:
  static ShadowTextures build(const RasterScene& scene, const glm::mat4& camera_clip_from_world,
                              const scene::ShadowMapSettings& settings);
  // s for the point p (world) of scene object `object` (RasterMesh::object): the fraction of
  // the settings.pcf x pcf texels around p's texel showing no object or `object` itself
  // (taps off a directional/spot map count as lit; a cube face's taps clamp to its edges).
  float visibility(int light, glm::vec3 p, uint32_t object) const;
  const std::vector<LightShadowMap>& maps() const { return maps_; }  // depth + object

 private:
  std::vector<LightShadowMap> maps_;
  std::vector<int> map_of_light_;
  std::vector<glm::vec3> eyes_;  // per map: the light's position (selects the cube face)
  int size_ = 0;
  int pcf_ = 1;
};

// ---- volume: stencil shadow volumes ------------------------------------------------------
// The shadow volume of one closed mesh from one light, in world homogeneous coordinates
// (world_from_object applied): the light-facing triangles (near cap, w = 1), each silhouette
// edge (between a light-facing and a back-facing triangle) extruded away from the light to
// infinity (w = 0: p - L for point and spot lights, the light's direction for directional
// ones), and the back-facing triangles projected to infinity (far cap; directional lights
// need none, their points at infinity being all one point). Every triangle faces out of the
// volume: each edge, points at infinity included, has exactly two triangles running it in
// opposite directions. A triangle faces the light when the light position (directional:
// -direction) is strictly on the outer side of its plane. The mesh is welded by position
// value first (RasterMesh splits vertices at normal and uv seams); open meshes (an edge with
// one face, three or more, or two running it the same way) and non-finite ones cast no
// volume (empty result). Ambient lights cast none either.
struct ShadowVolume {
  std::vector<glm::vec4> positions;
  std::vector<uint32_t> indices;  // three per triangle
  uint64_t silhouette_edges = 0;
};
ShadowVolume shadow_volume(const RasterMesh& mesh, const LightSource& light);

// Per-pixel masks from stencil shadow volumes counted z-fail (Carmack's reverse) against the
// camera's depth image (render_depth through clip_from_world at the frame size): the volume
// triangles are clipped against the near plane and the guard band only and drawn with depth
// clamping instead of far clipping (GL_DEPTH_CLAMP), with render_depth's rasterization rules;
// a fragment whose depth is >= the scene's (the depth test fails) counts +1 on back-facing
// and -1 on front-facing triangles, so the camera may stand inside a volume. Bit i of
// mask[y * width + x] is set where the count for shadow_lights(scene)[i] is non-zero and
// something was drawn (depth < 1). The volumes are shadow_volume's, one per scene object:
// its raster meshes (one per material) are welded and closed together. Lights are counted
// one after the other (memory: one light's volumes and their tile bins), each tile-parallel
// in int counters: the same masks for any thread count. `fill`, when not null, receives the
// number of volume fragments rasterized over all lights (the fill cost). A depth image whose
// vector does not hold width x height values throws cgpipe::Error.
std::vector<uint32_t> shadow_volume_masks(const RasterScene& scene, const glm::mat4& clip_from_world,
                                          const DepthImage& camera_depth, uint64_t* fill = nullptr);

// ---- planar: projected ground shadows ------------------------------------------------------
// The matrix that projects points from the light onto the plane (n, d) (n·x + d = 0):
// M = (P·L) I - L P^T with P = (n, d) and L = (position, 1) for point/spot lights or
// (-direction, 0) for directional ones (Blinn 1988).
glm::mat4 planar_shadow_matrix(glm::vec4 plane, glm::vec4 light);

// Per-pixel masks of planar shadows: every non-plane mesh is projected from each shadowing
// light onto each `plane` receiver (RasterMesh::is_plane) lying on the far side of the mesh
// from the light; the projection is drawn into bit i only at pixels whose visible surface
// (camera_depth.object, render_depth with want_object) is that receiver, so a shadow never
// spills past the receiver or darkens twice, and needs no depth test (no z-fighting).
// Only the part of a mesh strictly on the light's side of the plane casts (for point and
// spot lights also strictly nearer to the plane than the light: what lies beyond the light
// would project to a false shadow); a receiver facing away from the light (the light behind
// or in its plane) gets none. Coverage follows the pipeline's rasterization rules.
// mask.size() = camera_depth.width · height; camera_depth without object ids is an Error.
std::vector<uint32_t> planar_shadow_masks(const RasterScene& scene, const glm::mat4& clip_from_world,
                                          const DepthImage& camera_depth);

}  // namespace cgpipe::raster
