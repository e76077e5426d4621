// The 3D raster pipeline of OpenGL's fixed-function model (SPEC.md sections 1, 3, 7):
// vertex stage (model, view, projection; per-vertex lighting for Gouraud) -> homogeneous
// clipping -> perspective divide and viewport -> back-face culling -> triangle setup ->
// binning to 64x64 tiles -> per tile, in parallel: scan conversion (edge functions or
// scanline), perspective-correct interpolation, depth test, shading (flat / Gouraud /
// Phong), texturing, multisampling -> resolve. Akenine-Möller et al., "Real-Time
// Rendering" 4th ed., chapters 2, 23; Foley et al., CGPP 2nd ed., chapters 15-16.
//
// Triangles are binned in drawing order and each tile replays its bin in that order, so
// the image is the same for any thread count.
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "cgpipe/image/image.hpp"
#include "cgpipe/raster/lighting.hpp"
#include "cgpipe/scene/scene.hpp"

namespace cgpipe {
class Progress;
}

namespace cgpipe::raster {

// One object's triangles with a single material, vertices in object space (the scene's
// per-corner attributes are split into vertices here).
struct RasterMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // unit, one per vertex
  std::vector<glm::vec2> uvs;      // one per vertex (zero when the source has none)
  std::vector<uint32_t> indices;   // three per triangle, counter-clockwise from outside
  // Unit tangent (xyz) and handedness (w = ±1: bitangent = w · cross(normal, tangent)), one
  // per vertex, in object space; filled (mapping.hpp) only when the material bump-maps.
  std::vector<glm::vec4> tangents;
  int material = 0;                // index into RasterScene::materials
  uint32_t object = 0;             // index of the scene object it came from
  // For `plane` objects: the world-space plane (n, d) with n·x + d = 0, n unit, n the side
  // the plane faces (receivers of planar shadows); w = 0 and n = 0 otherwise.
  glm::vec4 plane{0.0f};
  bool is_plane() const { return plane.x != 0 || plane.y != 0 || plane.z != 0; }
  glm::mat4 world_from_object{1.0f};
  glm::mat3 normal_from_object{1.0f};  // the normal matrix (inverse transpose)
  uint32_t num_triangles() const { return uint32_t(indices.size() / 3); }
};

// A triangle (or a piece of one, for the BSP tree) in drawing order. `piece` indexes a
// table of three barycentric points per piece in the source triangle (-1: the whole).
struct DrawPrimitive {
  uint32_t mesh = 0;
  uint32_t triangle = 0;
  int32_t piece = -1;
};
using Piece = std::array<glm::vec3, 3>;

class BspTree;
struct VolumeTopologies;

// One scene object as RasterScene holds it: RasterMeshes of one material each (one vertex per
// distinct corner, polygons fanned), displaced (mapping.hpp, displace_mesh with the default
// edge length) where the material has a displacement_map, and with tangent frames where it
// has a bump or normal map. object_index is the object's index in the scene. The ray tracers
// build their triangles of mapped objects from it, so both renderers see the same surface.
std::vector<RasterMesh> prepare_object_meshes(const scene::Object& obj, uint32_t object_index,
                                              std::span<const scene::Material> materials);

// A scene prepared for rasterizing: meshes split by material, lights converted. Built once
// per scene; frames are rendered from it (the BSP tree is built on first use).
struct RasterScene {
  explicit RasterScene(const scene::Scene& s);
  ~RasterScene();
  RasterScene(RasterScene&&) noexcept;

  scene::ImageSettings image;
  scene::Camera camera;
  scene::ShadowMapSettings shadow_map;
  std::optional<scene::Environment> environment;
  std::vector<scene::Material> materials;
  std::vector<LightSource> lights;
  std::vector<RasterMesh> meshes;
  uint64_t num_triangles() const;

  // The BSP tree of the world-space triangles (built on first call).
  const BspTree& bsp() const;
  // The stencil shadow volumes' light-independent part (shadow_volume.cpp: each object welded
  // and its edges paired), built on first call. Both caches assume the meshes are not changed
  // after the first frame; each is built once, also under concurrent frames.
  const VolumeTopologies& volume_topologies() const;

 private:
  friend struct FramePoolAccess;
  mutable std::unique_ptr<BspTree> bsp_;
  mutable std::shared_ptr<const VolumeTopologies> volumes_;  // (shared_ptr: the type stays incomplete here)
  // The working memory of the last frame (vertex streams, bins, depth buffer), kept for the
  // next one so that a frame does not fault in tens of megabytes of fresh pages (pipeline.cpp;
  // a frame rendered while another holds it allocates its own).
  struct FramePool;
  std::unique_ptr<FramePool> pool_;
};

// Float outputs of SPEC.md section 7 (bit flags for RasterOptions::aovs).
enum AovFlags : unsigned {
  kAovDepth = 1,     // eye-space distance along -z of the visible surface; +inf where empty
  kAovNormal = 2,    // world-space shading normal (3 channels)
  kAovAlbedo = 4,    // kd after its texture (3 channels)
  kAovOverdraw = 8,  // fragments rasterized per pixel (before the depth test)
  kAovOrder = 16,    // drawing-order index of the primitive last written (-1 where empty)
  kAovShadowMap = 32,  // the first shadowing light's depth map (shadows.hpp)
};

// Tile-based deferred shading of opaque tiles in the fast state (one sample, z-buffer, flat or
// Gouraud without textures, shadows, bump or environment, no AOVs): visibility of every
// triangle first, then one shading per pixel. The image is the same either way; Auto takes it
// where a tile's triangles add up to more than two layers (overdraw), Always wherever allowed.
enum class DeferredTiles { Auto, Never, Always };

struct RasterOptions {
  scene::Shading shading = scene::Shading::Gouraud;
  scene::Reflection reflection = scene::Reflection::BlinnPhong;
  scene::Visibility visibility = scene::Visibility::ZBuffer;
  bool cull_backfaces = true;
  scene::RasterizerKind rasterizer = scene::RasterizerKind::Edge;
  scene::Shadows shadows = scene::Shadows::None;
  scene::AntiAliasing aa;
  unsigned aovs = 0;       // AovFlags wanted
  int tile_size = 64;      // 8..64
  DeferredTiles deferred = DeferredTiles::Auto;
  Progress* progress = nullptr;  // advanced once per tile, may be null

  static RasterOptions from_settings(const scene::RenderSettings& r);
};

struct RasterStats {
  uint64_t primitives = 0;      // triangles (or BSP pieces) submitted
  uint64_t clipped = 0;         // primitives that needed clipping
  uint64_t culled = 0;          // back faces dropped
  uint64_t setup = 0;           // triangles set up for rasterization (after clip/cull)
  uint64_t fragments = 0;       // pixels (per triangle) reached by the rasterizer
  uint64_t bin_entries = 0;     // (triangle, tile) pairs
};

struct RasterImage {
  ImageF color;  // linear RGB, width x height x 3
  ImageF depth, normal, albedo, overdraw, order;  // as asked in RasterOptions::aovs
  ImageF shadowmap;  // kAovShadowMap: window depth in [0, 1] of the first light's map
  RasterStats stats;
};

// The MSAA sample positions in 1/16 pixel from the pixel's lower-left corner, window (y-up)
// coordinates: Direct3D 11's standard patterns for 1, 2, 4, 8 and 16 samples, mirrored
// vertically (D3D counts y downward). Other counts use an n x m ordered grid.
std::vector<glm::ivec2> msaa_sample_positions(int samples);
// The SSAA grid for `samples` per pixel: sx x sy sub-pixels with sx·sy = samples, sx >= sy,
// as square as possible (4 = 2x2, 8 = 4x2, 16 = 4x4).
glm::ivec2 ssaa_grid(int samples);

// Renders one frame of width x height pixels with the scene's camera.
RasterImage render_raster(const RasterScene& scene, const RasterOptions& opt, int width, int height);

// ---- depth passes (the shadow techniques draw the scene from the lights) ----------------
struct DepthPassOptions {
  bool cull_backfaces = false;  // drop back faces (as seen through clip_from_world)
  bool cull_frontfaces = false; // drop front faces (second-depth shadow maps)
  // glPolygonOffset(factor, units): window depth += factor · max(|dz/dx|, |dz/dy|) + units ·
  // 2^-24 per triangle, before the depth test (OpenGL 4.6 section 14.6.5).
  float offset_factor = 0.0f, offset_units = 0.0f;
  bool want_object = false;     // fill DepthImage::object
};
struct DepthImage {
  int width = 0, height = 0;
  // Window depth of the nearest surface at each pixel center, 1 where empty; row 0 = bottom.
  // (A vector whose growth does not zero-fill: render_depth's tiles write every value.)
  std::vector<float, DefaultInitAllocator<float>> depth;
  std::vector<uint32_t> object;  // RasterMesh::object + 1 of that surface, 0 where empty (when asked)
  float at(int x, int y) const { return depth[size_t(y) * size_t(width) + size_t(x)]; }
};
// Draws every mesh of the scene through clip_from_world (near/far clipping as the camera's
// frustum, same rasterization rules) into a depth-only image of width x height pixels,
// z-buffered (strict less), tile-parallel.
DepthImage render_depth(const RasterScene& scene, const glm::mat4& clip_from_world, int width, int height,
                        const DepthPassOptions& opt);
// render_depth into `out`, keeping its storage where it is large enough (as a program draws
// into the same depth texture every frame): repeated passes fault no fresh pages.
void render_depth_into(DepthImage& out, const RasterScene& scene, const glm::mat4& clip_from_world, int width,
                       int height, const DepthPassOptions& opt);

// The drawing order the visibility setting asks for: z-buffer: the scene's order;
// painter: by decreasing farthest eye depth (painter.hpp); BSP: back to front from the
// eye (bsp.hpp). `pieces` receives the BSP pieces referred to by DrawPrimitive::piece.
std::vector<DrawPrimitive> draw_order(const RasterScene& scene, scene::Visibility visibility,
                                      const glm::mat4& view_from_world, std::vector<Piece>& pieces);

}  // namespace cgpipe::raster
