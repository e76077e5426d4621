// The raster pipeline; see pipeline.hpp. The stages appear in the order of the textbook
// pipeline: vertex_stage, front_end (clip, divide, viewport, cull, setup, bin), back_end
// (per tile: scan conversion, interpolation, depth test, shading), then the resolve.
#include "cgpipe/raster/pipeline.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/progress.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/bsp.hpp"
#include "cgpipe/raster/homogeneous_clip.hpp"
#include "cgpipe/raster/lighting_batch.hpp"
#include "cgpipe/raster/rasterizer.hpp"
#include "cgpipe/raster/mapping.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/raster/vertex_batch.hpp"
#include "cgpipe/scene/texture.hpp"
#include "depth_kernel.hpp"

namespace cgpipe::raster {

// ---- scene preparation ----------------------------------------------------------------

namespace {

// The most triangles displacement tessellates one mesh to.
constexpr uint64_t kMaxDisplacedTriangles = uint64_t(1) << 22;

// One vertex per distinct (position, normal, uv) index triple of a mesh with per-corner
// attributes: corner_vertex[c] is corner c's vertex, numbered in order of first occurrence,
// and source_corner[v] the first corner of vertex v. An open-addressing table of those
// representative corners (4 bytes a slot, the keys read back from the corners), sized for
// twice the position count and doubled whenever it is half full, so about 8-16 bytes per
// distinct key; std::unordered_map allocated a node per key (9 s of a 35M-corner sweep).
void number_corner_vertices(const mesh::IndexedMesh& im, std::vector<uint32_t>& corner_vertex,
                            std::vector<uint32_t>& source_corner) {
  const uint32_t corners = im.num_corners();
  const bool pn = im.normals.binding == mesh::Binding::PerCorner, pu = im.uvs.binding == mesh::Binding::PerCorner;
  auto n_of = [&](uint32_t c) { return pn ? im.normals.indices[c] : 0u; };
  auto u_of = [&](uint32_t c) { return pu ? im.uvs.indices[c] : 0u; };
  auto hash = [&](uint32_t c) {
    const uint64_t h = (uint64_t(im.face_vertices[c]) * 0x9E3779B97F4A7C15ull) ^
                       (uint64_t(n_of(c)) * 0xC2B2AE3D27D4EB4Full) ^ (uint64_t(u_of(c)) * 0x165667B19E3779F9ull);
    return h ^ (h >> 29);
  };
  constexpr uint32_t kFree = ~0u;
  size_t size = std::bit_ceil(std::max<size_t>(16, 2 * size_t(im.num_vertices())));
  std::vector<uint32_t> table(size, kFree);
  corner_vertex.resize(corners);
  source_corner.clear();
  for (uint32_t c = 0; c < corners; ++c) {
    for (size_t slot = hash(c) & (size - 1);; slot = (slot + 1) & (size - 1)) {
      const uint32_t r = table[slot];
      if (r == kFree) {
        table[slot] = c;
        corner_vertex[c] = uint32_t(source_corner.size());
        source_corner.push_back(c);
        break;
      }
      if (im.face_vertices[r] == im.face_vertices[c] && n_of(r) == n_of(c) && u_of(r) == u_of(c)) {
        corner_vertex[c] = corner_vertex[r];
        break;
      }
    }
    if (2 * source_corner.size() > size) {  // half full: the representatives into twice the slots
      size *= 2;
      table.assign(size, kFree);
      for (uint32_t r : source_corner) {
        size_t slot = hash(r) & (size - 1);
        while (table[slot] != kFree) slot = (slot + 1) & (size - 1);
        table[slot] = r;
      }
    }
  }
}

// Splits one scene object into RasterMeshes of one material each, with one vertex per
// distinct (position, normal, uv) corner; polygons are fanned (SPEC section 3).
void add_object(const scene::Object& obj, uint32_t object_index, int num_materials, std::vector<RasterMesh>& out) {
  const mesh::IndexedMesh& im = obj.mesh;
  // Meshes built in code too: indices in range, attributes sized as their binding says (the
  // file readers guarantee it; face_materials index the scene's materials, checked below).
  for (uint32_t v : im.face_vertices)
    if (v >= im.positions.size()) fail("mesh object {}: vertex index {} out of range", object_index, v);
  auto check_attribute = [&](const auto& a, const char* what) {
    if (a.binding == mesh::Binding::PerVertex && a.values.size() != im.positions.size())
      fail("mesh object {}: {} {} for {} vertices", object_index, a.values.size(), what, im.positions.size());
    if (a.binding == mesh::Binding::PerCorner) {
      if (a.indices.size() != im.face_vertices.size())
        fail("mesh object {}: {} {} indices for {} corners", object_index, a.indices.size(), what,
             im.face_vertices.size());
      for (uint32_t i : a.indices)
        if (i >= a.values.size()) fail("mesh object {}: {} index {} out of range", object_index, what, i);
    }
  };
  check_attribute(im.normals, "normals");
  check_attribute(im.uvs, "uvs");
  const bool per_corner = im.normals.binding == mesh::Binding::PerCorner || im.uvs.binding == mesh::Binding::PerCorner;
  std::vector<uint32_t> corner_vertex;
  std::vector<uint32_t> vertex_source_corner;  // a corner of each new vertex
  if (!per_corner) corner_vertex.assign(im.face_vertices.begin(), im.face_vertices.end());
  else number_corner_vertices(im, corner_vertex, vertex_source_corner);
  const uint32_t num_vertices = per_corner ? uint32_t(vertex_source_corner.size()) : im.num_vertices();
  auto source_position = [&](uint32_t v) {
    return per_corner ? im.positions[im.face_vertices[vertex_source_corner[v]]] : im.positions[v];
  };

  // Vertex normals: the file's, else SPEC's normalized sum of incident unit face normals.
  std::vector<glm::vec3> normals(num_vertices, glm::vec3(0));
  if (im.normals.present()) {
    for (uint32_t v = 0; v < num_vertices; ++v) {
      uint32_t c = per_corner ? vertex_source_corner[v] : 0;
      uint32_t pv = per_corner ? im.face_vertices[c] : v;
      normals[v] = im.normals.at(c, pv);
    }
  } else {
    std::vector<glm::vec3> acc(im.num_vertices(), glm::vec3(0));
    for (uint32_t f = 0; f < im.num_faces(); ++f) {
      auto face = im.face(mesh::FaceHandle(f));
      if (face.size() < 3) continue;
      glm::vec3 n(0);
      for (size_t i = 0; i < face.size(); ++i) {  // Newell's normal
        const glm::vec3& a = im.positions[face[i]];
        const glm::vec3& b = im.positions[face[(i + 1) % face.size()]];
        n += glm::vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
      }
      float len = glm::length(n);
      if (len > 0) for (uint32_t v : face) acc[v] += n / len;
    }
    for (uint32_t v = 0; v < num_vertices; ++v) {
      uint32_t pv = per_corner ? im.face_vertices[vertex_source_corner[v]] : v;
      normals[v] = acc[pv];
    }
  }
  for (auto& n : normals) {
    float len = glm::length(n);
    n = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0);
  }
  std::vector<glm::vec2> uvs(num_vertices, glm::vec2(0));
  if (im.uvs.present())
    for (uint32_t v = 0; v < num_vertices; ++v) {
      uint32_t c = per_corner ? vertex_source_corner[v] : 0;
      uint32_t pv = per_corner ? im.face_vertices[c] : v;
      uvs[v] = im.uvs.at(c, pv);
    }

  // Triangles grouped by material, in face order within each group.
  std::vector<int> group_of(size_t(num_materials), -1);
  std::vector<std::vector<uint32_t>> groups;  // corner-vertex triples
  std::vector<int> group_material;
  for (uint32_t f = 0; f < im.num_faces(); ++f) {
    uint32_t n = im.face_size(mesh::FaceHandle(f));
    if (n < 3) continue;
    int mat = obj.material;
    if (!im.face_materials.empty() && im.face_materials[f] >= 0) mat = im.face_materials[f];
    CGPIPE_CHECK(mat >= 0 && mat < num_materials);
    if (group_of[size_t(mat)] < 0) {
      group_of[size_t(mat)] = int(groups.size());
      groups.emplace_back();
      group_material.push_back(mat);
    }
    auto& g = groups[size_t(group_of[size_t(mat)])];
    uint32_t c0 = im.first_corner(mesh::FaceHandle(f));
    for (uint32_t k = 1; k + 1 < n; ++k) {
      g.push_back(corner_vertex[c0]);
      g.push_back(corner_vertex[c0 + k]);
      g.push_back(corner_vertex[c0 + k + 1]);
    }
  }
  const glm::mat3 nm = xform3d::normal_matrix(obj.world_from_object);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    RasterMesh rm;
    rm.material = group_material[gi];
    rm.object = object_index;
    if (const auto* pl = std::get_if<scene::Plane>(&obj.shape)) {
      // The receiver plane in world space: point and normal carried by the object's frame.
      glm::vec3 p = glm::vec3(obj.world_from_object * glm::vec4(pl->point, 1.0f));
      glm::vec3 n = nm * pl->normal;
      float len = glm::length(n);
      if (len > 0 && std::isfinite(len)) {
        n /= len;
        rm.plane = glm::vec4(n, -glm::dot(n, p));
      }
    }
    rm.world_from_object = obj.world_from_object;
    rm.normal_from_object = nm;
    if (groups.size() == 1) {
      rm.positions.resize(num_vertices);
      for (uint32_t v = 0; v < num_vertices; ++v) rm.positions[v] = source_position(v);
      rm.normals = normals;
      rm.uvs = uvs;
      rm.indices = std::move(groups[gi]);
    } else {
      std::vector<uint32_t> local(num_vertices, mesh::kInvalidIndex);
      for (uint32_t v : groups[gi]) {
        if (local[v] == mesh::kInvalidIndex) {
          local[v] = uint32_t(rm.positions.size());
          rm.positions.push_back(source_position(v));
          rm.normals.push_back(normals[v]);
          rm.uvs.push_back(uvs[v]);
        }
        rm.indices.push_back(local[v]);
      }
    }
    out.push_back(std::move(rm));
  }
}

}  // namespace

// (RasterScene's constructor and destructor are below the frame's types: its FramePool holds them.)

std::vector<RasterMesh> prepare_object_meshes(const scene::Object& obj, uint32_t object_index,
                                              std::span<const scene::Material> materials) {
  std::vector<RasterMesh> out;
  add_object(obj, object_index, int(materials.size()), out);
  for (RasterMesh& m : out) {
    const scene::Material& mat = materials[size_t(m.material)];
    // Displacement moves the surface before visibility (so silhouettes and shadows change);
    // bump and normal maps need tangent frames, computed after it.
    if (mat.displacement_map && !mat.displacement_map->empty())
      displace_mesh(m, *mat.displacement_map, mat.sampler, mat.displacement_scale, default_displacement_edge(m),
                    kMaxDisplacedTriangles);
    if ((mat.bump_map && !mat.bump_map->empty()) || (mat.normal_map && !mat.normal_map->empty()))
      m.tangents = compute_tangents(m.positions, m.normals, m.uvs, m.indices);
  }
  return out;
}

uint64_t RasterScene::num_triangles() const {
  uint64_t n = 0;
  for (const auto& m : meshes) n += m.num_triangles();
  return n;
}

RasterOptions RasterOptions::from_settings(const scene::RenderSettings& r) {
  RasterOptions o;
  o.shading = r.shading;
  o.reflection = r.reflection;
  o.visibility = r.visibility;
  o.cull_backfaces = r.cull_backfaces;
  o.rasterizer = r.rasterizer;
  o.shadows = r.shadows;
  o.aa = r.aa;
  return o;
}

glm::ivec2 ssaa_grid(int samples) {
  CGPIPE_CHECK(samples >= 1);
  int sy = int(std::sqrt(double(samples)));
  while (samples % sy != 0) --sy;
  return {samples / sy, sy};
}

std::vector<glm::ivec2> msaa_sample_positions(int samples) {
  // Direct3D 11 standard sample positions, in 1/16 pixel from the center, y downward.
  static constexpr int k2[][2] = {{4, 4}, {-4, -4}};
  static constexpr int k4[][2] = {{-2, -6}, {6, -2}, {-6, 2}, {2, 6}};
  static constexpr int k8[][2] = {{1, -3}, {-1, 3}, {5, 1}, {-3, -5}, {-5, 5}, {-7, -1}, {3, 7}, {7, -7}};
  static constexpr int k16[][2] = {{1, 1},   {-1, -3}, {-3, 2}, {4, -1}, {-5, -2}, {2, 5},   {5, 3},   {3, -5},
                                   {-2, 6},  {0, -7},  {-4, -6}, {-6, 4}, {-8, 0},  {7, -4},  {6, 7},   {-7, -8}};
  std::vector<glm::ivec2> out;
  auto from = [&](const int (*tab)[2], int n) {
    for (int i = 0; i < n; ++i) out.push_back({(8 + tab[i][0]) * 16, (8 - tab[i][1]) * 16});
  };
  switch (samples) {
    case 1: out.push_back({128, 128}); break;
    case 2: from(k2, 2); break;
    case 4: from(k4, 4); break;
    case 8: from(k8, 8); break;
    case 16: from(k16, 16); break;
    default: {
      glm::ivec2 g = ssaa_grid(samples);
      for (int j = 0; j < g.y; ++j)
        for (int i = 0; i < g.x; ++i)
          out.push_back({(2 * i + 1) * kSubpixelOne / (2 * g.x), (2 * j + 1) * kSubpixelOne / (2 * g.y)});
    }
  }
  return out;
}

// ---- the frame ----------------------------------------------------------------------

namespace {

constexpr int64_t kChunk = 4096;        // primitives per front-end chunk (fixed: determinism)
constexpr float kGuardBandPixels = float(1 << 20);
constexpr double kDeferredOverdraw = 2.0;  // layers of a tile's area above which it is shaded deferred

// Output of the vertex stage for one mesh.
struct VertexStream {
  std::vector<glm::vec4> clip;
  std::vector<glm::vec3> world, normal;
  std::vector<LightingResult> lit_front, lit_back;  // Gouraud: per-vertex lighting
  // Gouraud with shadows: each shadowing light's own term per vertex (stride = number of
  // shadowing lights), so a pixel's s_i can take it out: I = total - Σ (1 - s_i) term_i.
  std::vector<LightingResult> terms_front, terms_back;
  std::vector<glm::vec4> tangent;  // world-space tangent frames (bump-mapped materials)
  std::vector<uint8_t> outcode;  // clip_outcode of each vertex (shared by its triangles)
  // Window position of each vertex inside the view volume with a finite w (kWinOk in
  // win_ok): what the front end computes for an unclipped triangle, done once per vertex.
  using Win = WindowVertex;  // fixed-point x, y; depth clamped to [0, 1]; 1 / w
  std::vector<Win> win;
  std::vector<uint8_t> win_ok;
  // Set by the front end (relaxed atomic byte stores: every writer stores 1) for the
  // vertices of the triangles it keeps; vertex_shading computes only those.
  std::vector<uint8_t> used;
};

// A triangle after clipping, the divide, the viewport, culling and setup: window space,
// counter-clockwise, fixed point.
struct TriRecord {
  int32_t x[3], y[3];
  float z[3];      // window depth in [0, 1]
  float inv_w[3];  // 1 / w_clip
  uint32_t mesh, triangle;
  uint32_t order;   // index in the drawing order
  int32_t bary;     // -1: vertex k is source vertex k; else index into Chunk::bary
  int32_t flat;     // flat shading: index into Chunk::flat
  uint32_t back;    // 1 when back-facing (drawn with the flipped normal)
  int32_t xmin, ymin, xmax, ymax;  // pixel box tightened to the samples (tighten_to_samples)
  float area;  // in pixels
};

using detail::DepthTri;
static_assert(detail::kDepthSubpixelBits == kSubpixelBits);

struct Chunk {
  std::vector<TriRecord, DefaultInitAllocator<TriRecord>> tris;  // (emplace_back leaves a record unset)
  std::vector<DepthTri> depth_tris;  // depth passes: instead of tris
  std::vector<Piece> bary;
  std::vector<LightingResult> flat;
  std::vector<LightingResult> flat_terms;  // with shadows: per flat slot, one per shadowing light
  std::vector<glm::vec3> flat_normal;
  std::vector<uint64_t> bins;  // (tile << 32) | triangle, sorted
  std::vector<uint32_t> tile_start;  // bins of tile t: [tile_start[t], tile_start[t + 1])
  // With deferred tiles possible (Frame::deferred), per tile: the sum of the binned triangles'
  // areas, each capped at its box's part in the tile, and whether one is not in the fast state.
  std::vector<float> tile_area;
  std::vector<uint8_t> tile_slow;
  RasterStats stats;
};

inline SurfaceMaterial surface_of(const scene::Material& m) {
  return {m.ka, m.kd, m.ks, m.emission, m.shininess};
}

// What a mesh's material asks of the back end, found once per frame (not per triangle).
struct MeshState {
  const RasterMesh* mesh = nullptr;
  const scene::Material* material = nullptr;
  SurfaceMaterial surface;
  const scene::Texture* bump = nullptr;  // the height or normal map
  bool normal_map = false, env = false, rich = false, textured = false;
  bool need_pos = false, need_nrm = false, need_uv = false;
  bool fast = false;  // draw_span_fast's state (neither rich nor textured)
  float env_weight = 1.0f;
  uint32_t object = 0;
};

struct Frame {
  const RasterScene* scene;
  RasterOptions opt;
  int width, height, samples;
  std::vector<glm::ivec2> sample_pos;
  glm::ivec2 sample_lo, sample_hi;  // the range of sample_pos per axis
  glm::mat4 view_from_world, clip_from_world;
  glm::vec3 eye;
  Viewport viewport;
  ClipVolume volume;
  int tile, tiles_x, tiles_y;
  int tile_shift = -1;  // log2(tile) when a power of two
  Reflection reflection;
  bool want_color = true;
  unsigned aovs = 0;
  // Depth passes (render_depth): no shading at all, a caller-given view, polygon offset.
  bool depth_only = false;
  bool depth_kernel = false;  // detail::depth_box_kernel_available(), once per frame
  bool custom_view = false;  // clip_from_world set by the caller (view_from_world unused)
  bool cull_front = false;
  float offset_factor = 0.0f, offset_units = 0.0f;
  std::vector<uint32_t>* object_out = nullptr;  // per pixel RasterMesh::object + 1

  // Shadows (shadows.hpp): the technique, its lights (bit i = light shadow_light[i]) and
  // its state: maps or textures built per render_raster call, masks per frame.
  scene::Shadows shadows = scene::Shadows::None;
  std::vector<int> shadow_light;
  std::vector<int> shadow_bit;  // per light: its bit, or -1
  const ShadowMaps* maps = nullptr;
  const ShadowTextures* textures = nullptr;
  std::vector<uint32_t> masks;  // volume, planar: per pixel

  std::vector<VertexStream> streams;
  std::vector<MeshState> mesh_state;
  // draw_span_fast's frame-wide conditions (one sample, color only, z-buffer, flat or
  // Gouraud); with MeshState::fast a triangle takes the fast loops.
  bool fast_state = false;
  // Deferred tiles: per pixel the slot of its visible triangle (uninitialized; each deferred
  // tile clears its own pixels).
  bool deferred = false;  // tri_ids holds tri_ids_size slots
  std::unique_ptr<uint32_t[]> tri_ids;
  size_t tri_ids_size = 0;
  std::vector<DrawPrimitive> order;  // empty with scene_order
  bool scene_order = false;          // the scene's order (z-buffer, depth passes): meshes in turn, triangles in turn
  std::vector<uint64_t> mesh_first;  // scene_order: first primitive of each mesh, then the total
  int64_t num_prims = 0;
  std::vector<Piece> pieces;
  std::vector<Chunk> chunks;

  // Buffers: per sample color (RGB) and depth; per pixel AOVs.
  // Color and depth are allocated uninitialized and each tile clears its own samples right
  // before it rasterizes them (clear_tile: the clear stays in cache and runs in parallel);
  // depth passes write depth_out (render_depth's result) the same way, every tile.
  ImageF color;  // (width·samples) x height x 3: the samples of a pixel side by side
  ImageF depth_buf;  // (width·samples) x height x 1
  std::vector<float, DefaultInitAllocator<float>> depth_out;
  float* depth = nullptr;  // depth_buf's or depth_out's values
  bool clear_depth_in_tiles = false, clear_color_in_tiles = false;
  ImageF aov_depth, aov_normal, aov_albedo, aov_overdraw, aov_order;
  uint64_t fragments = 0;
  RasterStats stats;  // summed by render_frame
};

}  // namespace

struct RasterScene::FramePool {
  std::mutex mutex;
  std::vector<VertexStream> streams;
  std::vector<Chunk> chunks;
  ImageF depth_buf;
  std::unique_ptr<uint32_t[]> tri_ids;
  size_t tri_ids_size = 0;
};

// A frame takes the scene's pool (leaving it empty to a frame rendered meanwhile) and gives
// it back when done. The vectors are cleared, not freed: a frame fills them as a fresh one
// would, in pages already mapped.
struct FramePoolAccess {
  static void take(Frame& f) {
    RasterScene::FramePool* pool = f.scene->pool_.get();
    if (!pool) return;
    {
      std::lock_guard lock(pool->mutex);
      f.streams.swap(pool->streams);
      f.chunks.swap(pool->chunks);
      f.depth_buf = std::move(pool->depth_buf);
      f.tri_ids = std::move(pool->tri_ids);
      f.tri_ids_size = std::exchange(pool->tri_ids_size, 0);
    }
    // The per-vertex arrays every frame resizes to its vertex count and writes where it reads
    // them (clip, world, outcode, win_ok; win where win_ok; normal and lit_front at the used
    // vertices) keep their size: resizing them again constructs nothing, no zero-fill of tens
    // of megabytes. The others are cleared (their emptiness tells what the frame computed).
    for (VertexStream& vs : f.streams) {
      for (auto* v : {&vs.lit_back, &vs.terms_front, &vs.terms_back}) v->clear();
      vs.tangent.clear();
      vs.used.clear();
    }
    for (Chunk& ch : f.chunks) {
      ch.tris.clear();
      ch.depth_tris.clear();
      ch.bary.clear();
      ch.flat.clear();
      ch.flat_terms.clear();
      ch.flat_normal.clear();
      ch.bins.clear();
      ch.tile_start.clear();
      ch.tile_area.clear();
      ch.tile_slow.clear();
      ch.stats = {};
    }
  }
  static void give(Frame& f) {
    RasterScene::FramePool* pool = f.scene->pool_.get();
    if (!pool) return;
    std::lock_guard lock(pool->mutex);
    pool->streams.swap(f.streams);
    pool->chunks.swap(f.chunks);
    pool->depth_buf = std::move(f.depth_buf);
    pool->tri_ids = std::move(f.tri_ids);
    pool->tri_ids_size = std::exchange(f.tri_ids_size, 0);
  }
};

RasterScene::RasterScene(const scene::Scene& s)
    : image(s.image),
      camera(s.camera),
      shadow_map(s.render.shadow_map),
      environment(s.environment),
      materials(s.materials),
      lights(to_light_sources(s.lights)),
      pool_(std::make_unique<FramePool>()) {
  for (size_t i = 0; i < s.objects.size(); ++i)
    for (RasterMesh& m : prepare_object_meshes(s.objects[i], uint32_t(i), materials)) meshes.push_back(std::move(m));
}
RasterScene::~RasterScene() = default;
RasterScene::RasterScene(RasterScene&&) noexcept = default;

namespace {


// -- vertex stage: model, view, projection (vertex_stage, before the front end); normals and
// per-vertex lighting for Gouraud (vertex_shading, after it, only for the vertices of
// triangles the front end kept: back faces culled and triangles covering no sample cost no
// lighting). The values of a vertex do not depend on when they are computed.
void vertex_stage(Frame& f) {
  const RasterScene& s = *f.scene;
  f.streams.resize(s.meshes.size());
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    const RasterMesh& mesh = s.meshes[m];
    VertexStream& vs = f.streams[m];
    const size_t n = mesh.positions.size();
    vs.clip.resize(n);
    vs.world.resize(n);
    vs.outcode.resize(n);
    vs.win.resize(n);
    vs.win_ok.resize(n);
    vs.used.assign(f.depth_only ? 0 : n, 0);
    const VertexTransform t{mesh.world_from_object, f.clip_from_world, f.viewport, f.volume};
    parallel_for(int64_t(n), 4096, [&](int64_t b, int64_t e) {
      const size_t i = size_t(b);
      transform_vertices(t, mesh.positions.data() + i, size_t(e - b),
                         {vs.world.data() + i, vs.clip.data() + i, vs.outcode.data() + i, vs.win_ok.data() + i,
                          vs.win.data() + i});
    });
  }
}

void vertex_shading(Frame& f) {
  const RasterScene& s = *f.scene;
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    const RasterMesh& mesh = s.meshes[m];
    VertexStream& vs = f.streams[m];
    const size_t n = mesh.positions.size();
    vs.normal.resize(n);
    const bool gouraud = f.opt.shading == scene::Shading::Gouraud;
    vs.lit_front.resize(gouraud ? n : 0);
    vs.lit_back.resize(gouraud && !f.opt.cull_backfaces ? n : 0);
    const SurfaceMaterial mat = surface_of(s.materials[size_t(mesh.material)]);
    const size_t L = f.shadow_light.size();
    const bool terms = gouraud && L > 0;
    vs.terms_front.resize(terms ? n * L : 0);
    vs.terms_back.resize(terms && !f.opt.cull_backfaces ? n * L : 0);
    SurfaceMaterial mat_terms = mat;
    mat_terms.ke = glm::vec3(0.0f);  // a single non-ambient light's term: no ke, no ka·La
    const bool tangents = !mesh.tangents.empty();
    vs.tangent.resize(tangents ? n : 0);
    const glm::mat3 tangent_from_object(mesh.world_from_object);
    const float handedness = glm::determinant(tangent_from_object) < 0 ? -1.0f : 1.0f;
    if (gouraud && !terms && !tangents) {  // normals and lighting only: light_vertices (SIMD)
      const VertexLighting vl{mat, s.lights, f.reflection, f.eye, mesh.normal_from_object};
      parallel_for(int64_t(n), 4096, [&](int64_t b, int64_t e) {
        const size_t i = size_t(b);
        light_vertices(vl, vs.world.data() + i, mesh.normals.data() + i, vs.used.data() + i, size_t(e - b),
                       vs.normal.data() + i, vs.lit_front.data() + i,
                       f.opt.cull_backfaces ? nullptr : vs.lit_back.data() + i);
      });
      continue;
    }
    parallel_for(int64_t(n), 4096, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        if (!vs.used[size_t(i)]) continue;
        const glm::vec3 world = vs.world[size_t(i)];
        glm::vec3 nrm = mesh.normal_from_object * mesh.normals[size_t(i)];
        float len = glm::length(nrm);
        nrm = len > 0 ? nrm / len : glm::vec3(0);
        vs.normal[size_t(i)] = nrm;
        if (gouraud) {
          vs.lit_front[size_t(i)] = evaluate_lighting({world, nrm, f.eye}, mat, s.lights, f.reflection);
          if (!f.opt.cull_backfaces)
            vs.lit_back[size_t(i)] = evaluate_lighting({world, -nrm, f.eye}, mat, s.lights, f.reflection);
        }
        for (size_t j = 0; terms && j < L; ++j) {
          std::span<const LightSource> one(&s.lights[size_t(f.shadow_light[j])], 1);
          vs.terms_front[size_t(i) * L + j] = evaluate_lighting({world, nrm, f.eye}, mat_terms, one, f.reflection);
          if (!f.opt.cull_backfaces)
            vs.terms_back[size_t(i) * L + j] = evaluate_lighting({world, -nrm, f.eye}, mat_terms, one, f.reflection);
        }
        if (tangents) {
          const glm::vec4& t = mesh.tangents[size_t(i)];
          glm::vec3 tw = tangent_from_object * glm::vec3(t);
          float tl = glm::length(tw);
          vs.tangent[size_t(i)] = glm::vec4(tl > 0 ? tw / tl : glm::vec3(0), t.w * handedness);
        }
      }
    });
  }
}

// Does the triangle reach tile [x0, x1) x [y0, y1) (pixels)? Each edge function at the
// tile corner where it is largest, over the sample square of the tile.
inline bool triangle_meets_tile(const EdgeSetup& e, int x0, int y0, int x1, int y1) {
  for (int i = 0; i < 3; ++i) {
    int64_t px = e.a[i] > 0 ? int64_t(x1) * kSubpixelOne : int64_t(x0) * kSubpixelOne;
    int64_t py = e.b[i] > 0 ? int64_t(y1) * kSubpixelOne : int64_t(y0) * kSubpixelOne;
    if (e.a[i] * px + e.b[i] * py + e.c[i] - e.bias[i] < 0) return false;
  }
  return true;
}

// Small-triangle culling at the samples: with one sample per pixel, a triangle whose box has
// at most kSampleTestBox pixels is dropped when it covers none of their centers (the back end's
// coverage test, exact in integers: it would draw nothing). Most triangles of a dense mesh
// are that small, and a third of them cover no pixel center. Sets e's edge functions.
constexpr int kSampleTestBox = 4;
inline bool covers_a_center(const Frame& f, EdgeSetup& e, const int32_t tx[3], const int32_t ty[3]) {
  if (f.samples != 1 || (e.xmax - e.xmin + 1) * (e.ymax - e.ymin + 1) > kSampleTestBox) return true;
  setup_edge_functions(tx, ty, e);
  for (int y = e.ymin; y <= e.ymax; ++y) {
    const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
    for (int x = e.xmin; x <= e.xmax; ++x) {
      const int64_t px = int64_t(x) * kSubpixelOne + kSubpixelOne / 2;
      const int64_t e0 = e.a[0] * px + e.b[0] * py + e.c[0] - e.bias[0], e1 = e.a[1] * px + e.b[1] * py + e.c[1] - e.bias[1],
                    e2 = e.a[2] * px + e.b[2] * py + e.c[2] - e.bias[2];
      if ((e0 | e1 | e2) >= 0) return true;
    }
  }
  return false;
}

// Triangle c (clip space) clipped to the view volume (or c itself when it is inside every
// plane and finite: clip_triangle's trivial accept), and the polygon's window positions: fixed
// point x, y and depth clamped to [0, 1]. Returns the vertex count (0: nothing left).
inline int clip_to_window(const Frame& f, const glm::vec4 c[3], bool clipped, ClippedVertex poly[kMaxClippedVertices],
                          int32_t* wx, int32_t* wy, float* wz) {
  int n;
  if (!clipped && std::isfinite(c[0].w) && std::isfinite(c[1].w) && std::isfinite(c[2].w)) {
    poly[0] = {c[0], glm::vec3(1, 0, 0)};
    poly[1] = {c[1], glm::vec3(0, 1, 0)};
    poly[2] = {c[2], glm::vec3(0, 0, 1)};
    n = 3;
  } else {
    n = clip_triangle(c, f.volume, poly);
  }
  for (int v = 0; v < n; ++v) {
    const glm::vec3 win = window_from_clip(f.viewport, poly[v].clip);  // perspective divide + viewport
    wx[v] = to_fixed(win.x);
    wy[v] = to_fixed(win.y);
    wz[v] = std::clamp(win.z, 0.0f, 1.0f);
  }
  return n;
}

// The box of a counter-clockwise fixed-point triangle, tightened to the samples (small-
// triangle culling) and, with one sample, to a covered pixel center; then the record's window
// position, box and area. False when the triangle covers no sample. (e's edge functions are
// set where covers_a_center tests a small box, else by binning for boxes over several tiles.)
inline bool setup_record(const Frame& f, const int32_t tx[3], const int32_t ty[3], glm::ivec2 sample_lo,
                         glm::ivec2 sample_hi, EdgeSetup& e, TriRecord& r) {
  if (!setup_box(tx, ty, f.width, f.height, e)) return false;
  if (!tighten_to_samples(e, sample_lo, sample_hi)) return false;
  if (!covers_a_center(f, e, tx, ty)) return false;
  r.xmin = e.xmin;
  r.ymin = e.ymin;
  r.xmax = e.xmax;
  r.ymax = e.ymax;
  r.area = float(double(e.area2) * (0.5 / double(kSubpixelOne * kSubpixelOne)));
  for (int j = 0; j < 3; ++j) {
    r.x[j] = tx[j];
    r.y[j] = ty[j];
  }
  return true;
}

// setup_record for one sample per pixel at its center, in registers: area2 > 0 is the
// triangle's (counter-clockwise), the box is setup_box's tightened to the pixel centers (the
// centers in the fixed-point box, clamped to the screen: setup_box's box always holds it), and a
// box of at most kSampleTestBox pixels is kept when some center in it is covered (covers_a_center,
// its pixels enumerated without loops: pixel k of a w-wide box is (k mod w, k div w)). The same
// integers as setup_record, so the same triangles and boxes; sets e's box only.
inline bool setup_record_center(const Frame& f, const int32_t tx[3], const int32_t ty[3], int64_t area2, EdgeSetup& e,
                                TriRecord& r) {
  constexpr int32_t kHalf = kSubpixelOne / 2;
  const int32_t bx0 = std::min(std::min(tx[0], tx[1]), tx[2]), bx1 = std::max(std::max(tx[0], tx[1]), tx[2]);
  const int32_t by0 = std::min(std::min(ty[0], ty[1]), ty[2]), by1 = std::max(std::max(ty[0], ty[1]), ty[2]);
  // ceil((b0 - half) / one) = floor((b0 - half + one - 1) / one); floor((b1 - half) / one)
  const int xmin = std::max(0, (bx0 - kHalf + kSubpixelOne - 1) >> kSubpixelBits);
  const int ymin = std::max(0, (by0 - kHalf + kSubpixelOne - 1) >> kSubpixelBits);
  const int xmax = std::min(f.width - 1, (bx1 - kHalf) >> kSubpixelBits);
  const int ymax = std::min(f.height - 1, (by1 - kHalf) >> kSubpixelBits);
  if (xmin > xmax || ymin > ymax) return false;
  const int w = xmax - xmin + 1, n = w * (ymax - ymin + 1);
  if (n <= kSampleTestBox) {
    static_assert(kSampleTestBox == 4);
    // Pixel k < n of the box: column kCol[w][k], row kRow[w][k].
    static constexpr uint8_t kCol[5][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 1, 0, 1}, {0, 1, 2, 0}, {0, 1, 2, 3}};
    static constexpr uint8_t kRow[5][4] = {{0, 0, 0, 0}, {0, 1, 2, 3}, {0, 0, 1, 1}, {0, 0, 0, 1}, {0, 0, 0, 0}};
    const int64_t px = int64_t(xmin) * kSubpixelOne + kHalf, py = int64_t(ymin) * kSubpixelOne + kHalf;
    int64_t v[3], sx[3], sy[3];
    for (int i = 0; i < 3; ++i) {  // setup_edge_functions' edge i (vertex j -> k), minus its bias
      const int j = i == 2 ? 0 : i + 1, k = i == 0 ? 2 : i - 1;
      const int64_t dx = int64_t(tx[k]) - tx[j], dy = int64_t(ty[k]) - ty[j];
      const int64_t bias = dy < 0 || (dy == 0 && dx < 0) ? 0 : 1;
      v[i] = -dy * px + dx * py + (dy * tx[j] - dx * ty[j]) - bias;
      sx[i] = -dy * kSubpixelOne;
      sy[i] = dx * kSubpixelOne;
    }
    bool any = false;
    for (int k = 0; k < kSampleTestBox; ++k) {
      const int64_t c = kCol[w][k], rr = kRow[w][k];
      const int64_t e0 = v[0] + c * sx[0] + rr * sy[0], e1 = v[1] + c * sx[1] + rr * sy[1],
                    e2 = v[2] + c * sx[2] + rr * sy[2];
      any |= (k < n) & ((e0 | e1 | e2) >= 0);
    }
    if (!any) return false;
  }
  e.xmin = r.xmin = xmin;
  e.ymin = r.ymin = ymin;
  e.xmax = r.xmax = xmax;
  e.ymax = r.ymax = ymax;
  r.area = float(double(area2) * (0.5 / double(kSubpixelOne * kSubpixelOne)));
  for (int j = 0; j < 3; ++j) {
    r.x[j] = tx[j];
    r.y[j] = ty[j];
  }
  return true;
}

// glPolygonOffset: the depth slope m = max(|dz/dx|, |dz/dy|) of the window-space plane of
// the fixed-point triangle (tx, ty, z), then z += factor · m + units · r with r = 2^-24; the
// fragment depth is clamped to [0, 1] (OpenGL 4.6 14.6.5), not the vertex's: the plane keeps
// its slope. inv_area2 = 1 / |area2| (fixed point², so 1 / |det| in pixels² is 2^16 times
// it): one division per triangle, shared with the rasterizer's barycentrics.
inline void polygon_offset(const int32_t tx[3], const int32_t ty[3], double inv_area2, float z[3], float factor,
                           float units) {
  const double inv_one = 1.0 / double(kSubpixelOne);
  const double x1 = (tx[1] - tx[0]) * inv_one, y1 = (ty[1] - ty[0]) * inv_one;
  const double x2 = (tx[2] - tx[0]) * inv_one, y2 = (ty[2] - ty[0]) * inv_one;
  const double z1 = double(z[1]) - z[0], z2 = double(z[2]) - z[0];
  const double slope = std::max(std::fabs(z1 * y2 - z2 * y1), std::fabs(x1 * z2 - x2 * z1)) *
                       (double(kSubpixelOne * kSubpixelOne) * inv_area2);
  const double o = double(factor) * slope + double(units) * 0x1p-24;
  for (int j = 0; j < 3; ++j) z[j] = float(double(z[j]) + o);
}

// The bins of a chunk (tile << 32 | triangle) sorted by tile: a stable counting sort (the
// entries of a tile are already in triangle order), and where each tile's entries start.
void sort_bins(const Frame& f, Chunk& ch) {
  const size_t tiles = size_t(f.tiles_x) * size_t(f.tiles_y);
  ch.tile_start.assign(tiles + 1, 0);
  uint32_t* const start = ch.tile_start.data();
  for (uint64_t b : ch.bins) ++start[size_t(b >> 32) + 1];
  for (size_t t = 0; t < tiles; ++t) start[t + 1] += start[t];
  std::vector<uint32_t> next(ch.tile_start.begin(), ch.tile_start.end() - 1);
  std::vector<uint64_t> sorted(ch.bins.size());
  for (uint64_t b : ch.bins) sorted[next[size_t(b >> 32)]++] = b;
  ch.bins.swap(sorted);
  ch.stats.bin_entries = ch.bins.size();
}

// The tiles a triangle with pixel box [xmin, xmax] x [ymin, ymax] reaches, as bins of
// triangle ti (edge functions tested for boxes over several tiles); with rec, and deferred tiles
// possible, each tile's sums for the deferred choice (Chunk::tile_area, tile_slow).
inline void bin_triangle(const Frame& f, Chunk& ch, uint32_t ti, const int32_t tx[3], const int32_t ty[3],
                         EdgeSetup& e, const TriRecord* rec = nullptr) {
  // (Boxes are non-negative: a shift divides by a power-of-two tile size.)
  const int tx0 = f.tile_shift >= 0 ? e.xmin >> f.tile_shift : e.xmin / f.tile;
  const int tx1 = f.tile_shift >= 0 ? e.xmax >> f.tile_shift : e.xmax / f.tile;
  const int ty0 = f.tile_shift >= 0 ? e.ymin >> f.tile_shift : e.ymin / f.tile;
  const int ty1 = f.tile_shift >= 0 ? e.ymax >> f.tile_shift : e.ymax / f.tile;
  auto add = [&](int tx_, int ty_) {
    const int t = ty_ * f.tiles_x + tx_;
    ch.bins.push_back((uint64_t(t) << 32) | ti);
    if (rec && f.deferred) {  // (depth passes never defer)
      const TriRecord& r = *rec;
      const int box = (std::min(r.xmax + 1, std::min(f.width, (tx_ + 1) * f.tile)) - std::max(r.xmin, tx_ * f.tile)) *
                      (std::min(r.ymax + 1, std::min(f.height, (ty_ + 1) * f.tile)) - std::max(r.ymin, ty_ * f.tile));
      ch.tile_area[size_t(t)] += std::min(float(box), r.area);
      if (!f.mesh_state[r.mesh].fast) ch.tile_slow[size_t(t)] = 1;
    }
  };
  if (tx0 == tx1 && ty0 == ty1) {  // one tile: no edge test
    add(tx0, ty0);
    return;
  }
  setup_edge_functions(tx, ty, e);
  for (int ty_ = ty0; ty_ <= ty1; ++ty_)
    for (int tx_ = tx0; tx_ <= tx1; ++tx_)
      if (triangle_meets_tile(e, tx_ * f.tile, ty_ * f.tile, (tx_ + 1) * f.tile, (ty_ + 1) * f.tile)) add(tx_, ty_);
}

// The front end's common case, in a loop of its own: scene order, back faces culled, no
// polygon offset, not flat shaded, and a whole triangle whose three vertices are inside the
// view volume with window positions from the vertex stage (what front_end_chunk does for such
// a triangle, step for step). Takes primitives [p, end) of the scene order starting in mesh
// `mesh`, and returns the first it cannot take (a triangle to clip, with an infinite w, or
// outside) for the general path, or end.
// kCenter: one sample per pixel (setup_record_center).
template <bool kCenter>
int64_t front_end_fast(Frame& f, Chunk& ch, uint32_t& mesh, int64_t p, int64_t end) {
  const RasterScene& s = *f.scene;
  const glm::ivec2 sample_lo = f.sample_lo, sample_hi = f.sample_hi;
  const bool mark_used = !f.depth_only;
  const bool deferred = f.deferred;
  const int tile_shift = f.tile_shift;
  uint64_t primitives = 0, culled = 0;
  while (p < end) {
    while (uint64_t(p) >= f.mesh_first[mesh + 1]) ++mesh;
    const int64_t mesh_end = std::min(end, int64_t(f.mesh_first[mesh + 1]));
    const int64_t first = int64_t(f.mesh_first[mesh]);
    const uint32_t* const indices = s.meshes[mesh].indices.data();
    VertexStream& vs = f.streams[mesh];
    const uint8_t* const outcode = vs.outcode.data();
    const uint8_t* const win_ok = vs.win_ok.data();
    const VertexStream::Win* const win = vs.win.data();
    uint8_t* const used = vs.used.data();
    const bool mesh_fast = f.depth_only || f.mesh_state[mesh].fast;  // (depth passes never defer)
    for (; p < mesh_end; ++p) {
      const uint32_t t = uint32_t(p - first);
      const uint32_t* idx = indices + 3 * size_t(t);
      const uint32_t i0 = idx[0], i1 = idx[1], i2 = idx[2];
      const unsigned o0 = outcode[i0], o1 = outcode[i1], o2 = outcode[i2];
      if (o0 & o1 & o2) {  // all outside one plane: rejected
        ++primitives;
        continue;
      }
      if ((o0 | o1 | o2) != 0 || !(win_ok[i0] & win_ok[i1] & win_ok[i2])) goto general;
      ++primitives;
      {
        const VertexStream::Win &w0 = win[i0], &w1 = win[i1], &w2 = win[i2];
        const int32_t tx[3] = {w0.x, w1.x, w2.x}, ty[3] = {w0.y, w1.y, w2.y};
        const int64_t area2 = signed_area2(tx, ty);
        if (area2 == 0) continue;
        if (area2 < 0) {  // a back face (clockwise in window space)
          ++culled;
          continue;
        }
        EdgeSetup e;
        TriRecord& r = ch.tris.emplace_back();  // (taken back below when the triangle covers no sample)
        if (kCenter ? !setup_record_center(f, tx, ty, area2, e, r) : !setup_record(f, tx, ty, sample_lo, sample_hi, e, r)) {
          ch.tris.pop_back();
          continue;
        }
        r.z[0] = w0.z;
        r.z[1] = w1.z;
        r.z[2] = w2.z;
        r.inv_w[0] = w0.inv_w;
        r.inv_w[1] = w1.inv_w;
        r.inv_w[2] = w2.inv_w;
        r.mesh = mesh;
        r.triangle = t;
        r.order = uint32_t(p);
        r.back = 0;
        r.bary = -1;
        r.flat = -1;
        if (mark_used) {
          std::atomic_ref<uint8_t>(used[i0]).store(1, std::memory_order_relaxed);
          std::atomic_ref<uint8_t>(used[i1]).store(1, std::memory_order_relaxed);
          std::atomic_ref<uint8_t>(used[i2]).store(1, std::memory_order_relaxed);
        }
        ++ch.stats.setup;
        const uint32_t ti = uint32_t(ch.tris.size() - 1);
        if (tile_shift >= 0 && (e.xmin >> tile_shift) == (e.xmax >> tile_shift) &&
            (e.ymin >> tile_shift) == (e.ymax >> tile_shift)) {
          // One tile (most triangles): bin_triangle's one-tile case, inline; the box's part in
          // the tile is the whole box.
          const size_t tile = size_t((e.ymin >> tile_shift) * f.tiles_x + (e.xmin >> tile_shift));
          ch.bins.push_back((uint64_t(tile) << 32) | ti);
          if (deferred) {
            ch.tile_area[tile] += std::min(float((e.xmax + 1 - e.xmin) * (e.ymax + 1 - e.ymin)), r.area);
            if (!mesh_fast) ch.tile_slow[tile] = 1;
          }
        } else {
          bin_triangle(f, ch, ti, tx, ty, e, &r);
        }
      }
    }
  }
general:
  ch.stats.primitives += primitives;
  ch.stats.culled += culled;
  return p;
}

// -- front end: primitive assembly, clipping, divide + viewport, culling, setup, binning
void front_end_chunk(Frame& f, int64_t chunk_index) {
  const RasterScene& s = *f.scene;
  Chunk& ch = f.chunks[size_t(chunk_index)];
  const int64_t begin = chunk_index * kChunk;
  const int64_t end = std::min<int64_t>(begin + kChunk, f.num_prims);
  // The scene's order (z-buffer) is not stored: primitive p is triangle p - mesh_first[m] of
  // the mesh m holding it.
  uint32_t scene_mesh = 0;
  if (f.scene_order)
    scene_mesh = uint32_t(std::upper_bound(f.mesh_first.begin(), f.mesh_first.end(), uint64_t(begin)) - f.mesh_first.begin() - 1);
  const Piece identity{glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
  ClippedVertex poly[kMaxClippedVertices];
  ch.tris.reserve(size_t(end - begin));  // most primitives make one triangle in one or two tiles
  if (f.deferred) {
    ch.tile_area.assign(size_t(f.tiles_x) * size_t(f.tiles_y), 0.0f);
    ch.tile_slow.assign(size_t(f.tiles_x) * size_t(f.tiles_y), 0);
  }
  ch.bins.reserve(size_t(end - begin) * 2);
  const bool fast = f.scene_order && f.opt.cull_backfaces && !f.cull_front && f.offset_factor == 0.0f &&
                    f.offset_units == 0.0f && (f.opt.shading != scene::Shading::Flat || f.depth_only);
  for (int64_t p = begin; p < end; ++p) {
    if (fast) {
      p = f.samples == 1 ? front_end_fast<true>(f, ch, scene_mesh, p, end) : front_end_fast<false>(f, ch, scene_mesh, p, end);
      if (p == end) break;
    }
    DrawPrimitive prim;
    if (f.scene_order) {
      while (uint64_t(p) >= f.mesh_first[scene_mesh + 1]) ++scene_mesh;
      prim = {scene_mesh, uint32_t(uint64_t(p) - f.mesh_first[scene_mesh]), -1};
    } else {
      prim = f.order[size_t(p)];
    }
    const RasterMesh& mesh = s.meshes[prim.mesh];
    const VertexStream& vs = f.streams[prim.mesh];
    uint8_t* const used = f.streams[prim.mesh].used.data();
    const uint32_t* idx = &mesh.indices[3 * size_t(prim.triangle)];
    const Piece& B = prim.piece >= 0 ? f.pieces[size_t(prim.piece)] : identity;
    glm::vec4 c[3];
    ++ch.stats.primitives;
    // Outcodes once: a triangle inside every plane (and finite) is clip_triangle's trivial
    // accept, taken here without the call.
    unsigned codes;
    if (prim.piece < 0) {
      const unsigned o0 = vs.outcode[idx[0]], o1 = vs.outcode[idx[1]], o2 = vs.outcode[idx[2]];
      if (o0 & o1 & o2) continue;  // all outside one plane: clip_triangle's trivial reject
      codes = o0 | o1 | o2;
    } else {
      for (int k = 0; k < 3; ++k)
        c[k] = B[k].x * vs.clip[idx[0]] + B[k].y * vs.clip[idx[1]] + B[k].z * vs.clip[idx[2]];
      codes = clip_outcode(c[0], f.volume) | clip_outcode(c[1], f.volume) | clip_outcode(c[2], f.volume);
    }
    const bool clipped = codes != 0;
    int32_t wx[kMaxClippedVertices], wy[kMaxClippedVertices];
    float wz[kMaxClippedVertices], iw[kMaxClippedVertices];
    glm::vec3 src_bary[kMaxClippedVertices];
    int n;
    if (!clipped && prim.piece < 0 && vs.win_ok[idx[0]] && vs.win_ok[idx[1]] && vs.win_ok[idx[2]]) {
      // Trivially accepted whole triangle: the vertex stage's window positions.
      for (int k = 0; k < 3; ++k) {
        const VertexStream::Win& w = vs.win[idx[k]];
        wx[k] = w.x;
        wy[k] = w.y;
        wz[k] = w.z;
        iw[k] = w.inv_w;
        src_bary[k] = identity[k];
      }
      n = 3;
    } else {
      if (prim.piece < 0)
        for (int k = 0; k < 3; ++k) c[k] = vs.clip[idx[k]];
      n = clip_to_window(f, c, clipped, poly, wx, wy, wz);
      for (int v = 0; v < n; ++v) {
        iw[v] = 1.0f / poly[v].clip.w;
        const glm::vec3& b = poly[v].bary;
        src_bary[v] = b.x * B[0] + b.y * B[1] + b.z * B[2];
      }
    }
    if (n == 0) continue;
    ch.stats.clipped += clipped ? 1 : 0;
    int32_t flat_front = -1, flat_back = -1;
    for (int k = 1; k + 1 < n; ++k) {
      int sv[3] = {0, k, k + 1};
      int32_t tx[3] = {wx[0], wx[k], wx[k + 1]}, ty[3] = {wy[0], wy[k], wy[k + 1]};
      int64_t area2 = signed_area2(tx, ty);
      if (area2 == 0) continue;
      const bool back = area2 < 0;  // front faces are counter-clockwise in window space
      if ((back && f.opt.cull_backfaces) || (!back && f.cull_front)) {
        ++ch.stats.culled;
        continue;
      }
      if (back) {
        std::swap(sv[1], sv[2]);
        std::swap(tx[1], tx[2]);
        std::swap(ty[1], ty[2]);
      }
      EdgeSetup e;
      TriRecord r;
      if (!setup_record(f, tx, ty, f.sample_lo, f.sample_hi, e, r)) continue;
      for (int j = 0; j < 3; ++j) {
        r.z[j] = wz[sv[j]];
        r.inv_w[j] = iw[sv[j]];
      }
      r.mesh = prim.mesh;
      r.triangle = prim.triangle;
      r.order = uint32_t(p);
      r.back = back ? 1 : 0;
      const bool identity_bary = !back && !clipped && prim.piece < 0;
      if (identity_bary) {
        r.bary = -1;
      } else {
        r.bary = int32_t(ch.bary.size());
        ch.bary.push_back({src_bary[sv[0]], src_bary[sv[1]], src_bary[sv[2]]});
      }
      r.flat = -1;
      if (f.opt.shading == scene::Shading::Flat && !f.depth_only) {
        int32_t& slot = back ? flat_back : flat_front;
        if (slot < 0) {
          // One evaluation per triangle at its centroid with the face normal.
          const glm::vec3 &p0 = vs.world[idx[0]], &p1 = vs.world[idx[1]], &p2 = vs.world[idx[2]];
          glm::vec3 nf = glm::cross(p1 - p0, p2 - p0);
          float len = glm::length(nf);
          nf = len > 0 ? nf / len : glm::vec3(0);
          if (back) nf = -nf;
          glm::vec3 centroid = (p0 + p1 + p2) / 3.0f;
          slot = int32_t(ch.flat.size());
          const SurfaceMaterial fm = surface_of(s.materials[size_t(mesh.material)]);
          ch.flat.push_back(evaluate_lighting({centroid, nf, f.eye}, fm, s.lights, f.reflection));
          ch.flat_normal.push_back(nf);
          if (!f.shadow_light.empty()) {
            SurfaceMaterial ft = fm;
            ft.ke = glm::vec3(0.0f);
            for (int li : f.shadow_light)
              ch.flat_terms.push_back(evaluate_lighting({centroid, nf, f.eye}, ft, std::span(&s.lights[size_t(li)], 1),
                                                        f.reflection));
          }
        }
        r.flat = slot;
      }
      if (!f.depth_only)
        for (int j = 0; j < 3; ++j) std::atomic_ref<uint8_t>(used[idx[j]]).store(1, std::memory_order_relaxed);
      const uint32_t ti = uint32_t(ch.tris.size());
      ch.tris.push_back(r);
      ++ch.stats.setup;
      bin_triangle(f, ch, ti, tx, ty, e, &ch.tris.back());
    }
  }
  sort_bins(f, ch);
}

// -- front end of a depth pass: the same assembly, clipping, divide + viewport, culling,
// setup and binning as front_end_chunk (z-buffer order, no BSP pieces, nothing for shading),
// into compact DepthTri records with the polygon offset applied. Chunk c holds primitives
// [c·kChunk, (c + 1)·kChunk) of the meshes' triangles in scene order (f.mesh_first).
void depth_front_end_chunk(Frame& f, int64_t chunk_index) {
  const RasterScene& s = *f.scene;
  Chunk& ch = f.chunks[size_t(chunk_index)];
  const uint64_t begin = uint64_t(chunk_index) * kChunk;
  const uint64_t end = std::min<uint64_t>(begin + kChunk, f.mesh_first.back());
  const bool offset = f.offset_factor != 0.0f || f.offset_units != 0.0f;
  CGPIPE_CHECK(f.samples == 1 && f.sample_lo == glm::ivec2(kSubpixelOne / 2));  // pixel centers (the box below)
  ClippedVertex poly[kMaxClippedVertices];
  ch.depth_tris.reserve(size_t(end - begin));
  ch.bins.reserve(size_t(end - begin) * 2);
  size_t m = size_t(std::upper_bound(f.mesh_first.begin(), f.mesh_first.end(), begin) - f.mesh_first.begin()) - 1;
  for (uint64_t p = begin; p < end; ++m) {
    const uint64_t stop = std::min(end, f.mesh_first[m + 1]);
    if (p >= stop) continue;  // an empty mesh
    const RasterMesh& mesh = s.meshes[m];
    const VertexStream& vs = f.streams[m];
    const uint32_t id = mesh.object + 1;
    for (const uint32_t* idx = &mesh.indices[3 * size_t(p - f.mesh_first[m])]; p < stop; ++p, idx += 3) {
      ++ch.stats.primitives;
      int32_t wx[kMaxClippedVertices], wy[kMaxClippedVertices];
      float wz[kMaxClippedVertices];
      int n;
      // Three vertices with window positions are inside every plane (win_ok implies a zero
      // outcode): accepted without the outcodes.
      if (vs.win_ok[idx[0]] & vs.win_ok[idx[1]] & vs.win_ok[idx[2]]) {
        for (int k = 0; k < 3; ++k) {
          const VertexStream::Win& w = vs.win[idx[k]];
          wx[k] = w.x;
          wy[k] = w.y;
          wz[k] = w.z;
        }
        n = 3;
      } else {
        const unsigned o0 = vs.outcode[idx[0]], o1 = vs.outcode[idx[1]], o2 = vs.outcode[idx[2]];
        if (o0 & o1 & o2) continue;  // all outside one plane: clip_triangle's trivial reject
        const bool clipped = (o0 | o1 | o2) != 0;
        const glm::vec4 c[3] = {vs.clip[idx[0]], vs.clip[idx[1]], vs.clip[idx[2]]};
        n = clip_to_window(f, c, clipped, poly, wx, wy, wz);
        ch.stats.clipped += clipped && n > 0 ? 1 : 0;
      }
      for (int k = 1; k + 1 < n; ++k) {
        FanTriangle t;
        if (!fan_triangle(wx, wy, k, t)) continue;
        if ((t.back && f.opt.cull_backfaces) || (!t.back && f.cull_front)) {
          ++ch.stats.culled;
          continue;
        }
        const int32_t* const tx = t.x;
        const int32_t* const ty = t.y;
        // setup_box and tighten_to_samples for one sample at the pixel center: the pixels
        // whose center lies in the fixed-point box, clamped to the screen; none: culled.
        EdgeSetup e;
        e.area2 = t.area2;
        const int32_t bx0 = std::min({tx[0], tx[1], tx[2]}), bx1 = std::max({tx[0], tx[1], tx[2]});
        const int32_t by0 = std::min({ty[0], ty[1], ty[2]}), by1 = std::max({ty[0], ty[1], ty[2]});
        constexpr int32_t kCenter = kSubpixelOne / 2;
        e.xmin = std::max(0, (bx0 - kCenter + kSubpixelOne - 1) >> kSubpixelBits);
        e.ymin = std::max(0, (by0 - kCenter + kSubpixelOne - 1) >> kSubpixelBits);
        e.xmax = std::min(f.width - 1, (bx1 - kCenter) >> kSubpixelBits);
        e.ymax = std::min(f.height - 1, (by1 - kCenter) >> kSubpixelBits);
        if (e.xmin > e.xmax || e.ymin > e.ymax) continue;
        DepthTri& d = ch.depth_tris.emplace_back();
        for (int j = 0; j < 3; ++j) {
          d.x[j] = tx[j];
          d.y[j] = ty[j];
          d.z[j] = wz[t.sv[j]];
        }
        const double inv_area2 = 1.0 / double(e.area2);
        d.inv_area = float(inv_area2);
        if (offset) polygon_offset(tx, ty, inv_area2, d.z, f.offset_factor, f.offset_units);
        d.xmin = uint16_t(e.xmin);
        d.ymin = uint16_t(e.ymin);
        d.xmax = uint16_t(e.xmax);
        d.ymax = uint16_t(e.ymax);
        d.id = id;
        ++ch.stats.setup;
        bin_triangle(f, ch, uint32_t(ch.depth_tris.size() - 1), tx, ty, e);
      }
    }
  }
  sort_bins(f, ch);
}

// -- back end, fast state: the fragments of one row span, four at a time. The edge values
// are carried in doubles, exact while |E| < 2^53 (the caller checks), so float(E) rounds
// as float(int64 E) does; every other operation is the scalar one lane-wise (no FMA), so
// the result is bit-identical to the scalar loop.
struct SpanInput {
  int64_t e[3], s[3];  // edge values at pixel `first` and their per-pixel steps
  float inv_area, z[3], inv_w[3];
  float mod[3][3], unmod[3][3];  // Gouraud: per vertex
  float flat[3];                 // flat: the color
  bool gouraud;
  uint64_t covered;
  int first, last;
  float* depth;  // row base (pixel x0)
  float* color;
};

typedef double D4 __attribute__((vector_size(32)));
typedef float F4 __attribute__((vector_size(16)));
typedef int32_t M4 __attribute__((vector_size(16)));

// The clamped depths of four consecutive pixels from their edge values (in doubles, exact),
// which are then stepped four pixels on: the scalar loop's float operations lane by lane.
__attribute__((always_inline)) inline F4 next_depths4(D4 ed[3], const D4 sd[3], float ia, const float z[3]) {
  F4 l0 = __builtin_convertvector(ed[0], F4) * ia;
  F4 l1 = __builtin_convertvector(ed[1], F4) * ia;
  F4 l2 = __builtin_convertvector(ed[2], F4) * ia;
  ed[0] += sd[0];
  ed[1] += sd[1];
  ed[2] += sd[2];
  F4 zf = l0 * z[0] + l1 * z[1] + l2 * z[2];
  zf = zf < 0.0f ? F4{0, 0, 0, 0} : zf;
  zf = 1.0f < zf ? F4{1, 1, 1, 1} : zf;
  return zf;
}

// Four pixels' colors (c: r, g, b lanes) stored interleaved at dst.
inline void store_rgb4(float* dst, const F4 c[3]) {
  for (int j = 0; j < 4; ++j) {
    dst[3 * j] = c[0][j];
    dst[3 * j + 1] = c[1][j];
    dst[3 * j + 2] = c[2][j];
  }
}

// The colors of four pixels from their screen-space barycentrics l_i (Gouraud: made
// perspective-correct, then the per-vertex lighting interpolated; flat: the constant).
__attribute__((always_inline)) inline void span_colors(const SpanInput& in, F4 l0, F4 l1, F4 l2, F4 c[3]) {
  if (in.gouraud) {
    const F4 q0 = l0 * in.inv_w[0], q1 = l1 * in.inv_w[1], q2 = l2 * in.inv_w[2];
    const F4 sinv = 1.0f / (q0 + q1 + q2);
    const F4 b0 = q0 * sinv, b1 = q1 * sinv, b2 = q2 * sinv;
    for (int ch = 0; ch < 3; ++ch) {
      const F4 m = b0 * in.mod[0][ch] + b1 * in.mod[1][ch] + b2 * in.mod[2][ch];
      const F4 u = b0 * in.unmod[0][ch] + b1 * in.unmod[1][ch] + b2 * in.unmod[2][ch];
      c[ch] = u + m;
    }
  } else {
    for (int ch = 0; ch < 3; ++ch) c[ch] = F4{in.flat[ch], in.flat[ch], in.flat[ch], in.flat[ch]};
  }
}

// Deferred tiles (back_end_tile): the colors of the pixels in `covered` (any subset of
// [first, last], their depth test already decided), the same operations as shade_span.
__attribute__((target_clones("avx2", "default")))
void color_span(const SpanInput& in) {
  D4 ed[3];
  D4 sd[3];
  for (int i = 0; i < 3; ++i) {
    const double e0 = double(in.e[i]), s0 = double(in.s[i]);
    ed[i] = D4{e0, e0 + s0, e0 + 2 * s0, e0 + 3 * s0};
    sd[i] = D4{s0, s0, s0, s0} * 4.0;
  }
  const float ia = in.inv_area;
  for (int k = in.first; k <= in.last; k += 4) {
    const uint64_t lanes = (in.covered >> k) & 0xF;
    if (lanes == 0) {
      ed[0] += sd[0];
      ed[1] += sd[1];
      ed[2] += sd[2];
      continue;
    }
    const F4 l0 = __builtin_convertvector(ed[0], F4) * ia;
    const F4 l1 = __builtin_convertvector(ed[1], F4) * ia;
    const F4 l2 = __builtin_convertvector(ed[2], F4) * ia;
    ed[0] += sd[0];
    ed[1] += sd[1];
    ed[2] += sd[2];
    F4 c[3];
    span_colors(in, l0, l1, l2, c);
    float* dst = in.color + 3 * size_t(k);
    if (lanes == 0xF && k + 3 <= in.last) {
      store_rgb4(dst, c);
      continue;
    }
    for (int j = 0; j < 4; ++j) {
      if (!((lanes >> j) & 1) || k + j > in.last) continue;
      dst[3 * j] = c[0][j];
      dst[3 * j + 1] = c[1][j];
      dst[3 * j + 2] = c[2][j];
    }
  }
}

__attribute__((target_clones("avx2", "default")))
void shade_span(const SpanInput& in) {
  const double step = 4.0;
  D4 ed[3];
  D4 sd[3];
  for (int i = 0; i < 3; ++i) {
    const double e0 = double(in.e[i]), s0 = double(in.s[i]);
    ed[i] = D4{e0, e0 + s0, e0 + 2 * s0, e0 + 3 * s0};
    sd[i] = D4{s0, s0, s0, s0} * step;
  }
  const float ia = in.inv_area;
  for (int k = in.first; k <= in.last; k += 4) {
    // l_i are needed below (Gouraud); recomputed from the same edge values before stepping.
    F4 l0 = __builtin_convertvector(ed[0], F4) * ia;
    F4 l1 = __builtin_convertvector(ed[1], F4) * ia;
    F4 l2 = __builtin_convertvector(ed[2], F4) * ia;
    const F4 zf = next_depths4(ed, sd, ia, in.z);
    F4 d;
    M4 live;
    // Four covered pixels (the inside of a span): one vector load of their depths.
    const bool full = k + 3 <= in.last && ((in.covered >> k) & 0xF) == 0xF;
    if (full) {
      std::memcpy(&d, in.depth + k, sizeof(d));
      live = M4{-1, -1, -1, -1};
    } else {
      for (int j = 0; j < 4; ++j) {
        const bool covered = k + j <= in.last && ((in.covered >> (k + j)) & 1);
        live[j] = covered ? -1 : 0;
        d[j] = covered ? in.depth[k + j] : 0.0f;
      }
    }
    const M4 pass = (zf < d) & live;
    if (!(pass[0] | pass[1] | pass[2] | pass[3])) continue;
    F4 c[3];
    span_colors(in, l0, l1, l2, c);
    if (full && (pass[0] & pass[1] & pass[2] & pass[3])) {  // all four written: no per-lane tests
      std::memcpy(in.depth + k, &zf, sizeof(zf));
      float* dst = in.color + 3 * size_t(k);
      store_rgb4(dst, c);
      continue;
    }
    for (int j = 0; j < 4; ++j) {
      if (!pass[j]) continue;
      in.depth[k + j] = zf[j];
      float* dst = in.color + 3 * size_t(k + j);
      dst[0] = c[0][j];
      dst[1] = c[1][j];
      dst[2] = c[2][j];
    }
  }
}

// -- back end, depth passes: the depth test and store of one row span [0, n), four at a
// time, the same float operations as the scalar loop (so the same depths); ids when asked.
// kReverse (deferred tiles drawn last triangle first, back_end_tile): a fragment also wins a
// tie with a depth some triangle wrote (ids[k] != kNoId), so that the first triangle in
// drawing order reaching the least depth wins, as in a forward pass with a strict less test.
inline constexpr uint32_t kNoId = ~uint32_t(0);

template <bool kReverse>
__attribute__((always_inline)) inline void depth_span_body(const int64_t e[3], const int64_t step[3], float ia,
                                                           const float z[3], int n, float* depth, uint32_t* ids,
                                                           uint32_t id) {
  D4 ed[3], sd[3];
  for (int i = 0; i < 3; ++i) {
    const double e0 = double(e[i]), s0 = double(step[i]);
    ed[i] = D4{e0, e0 + s0, e0 + 2 * s0, e0 + 3 * s0};
    sd[i] = D4{s0, s0, s0, s0} * 4.0;
  }
  const M4 idv = M4{int32_t(id), int32_t(id), int32_t(id), int32_t(id)};
  const M4 none = M4{-1, -1, -1, -1};
  int k = 0;
  for (; k + 4 <= n; k += 4) {  // four pixels: a vector test, blend and store
    const F4 zf = next_depths4(ed, sd, ia, z);
    F4 d;
    std::memcpy(&d, depth + k, sizeof(d));
    M4 pass = zf < d;
    M4 cur{};
    if (ids) std::memcpy(&cur, ids + k, sizeof(cur));
    if constexpr (kReverse) pass |= (zf == d) & (cur != none);
    if (!(pass[0] | pass[1] | pass[2] | pass[3])) continue;
    d = pass ? zf : d;
    std::memcpy(depth + k, &d, sizeof(d));
    if (ids) {
      cur = pass ? idv : cur;
      std::memcpy(ids + k, &cur, sizeof(cur));
    }
  }
  if (k < n) {
    const F4 zf = next_depths4(ed, sd, ia, z);
    for (int j = 0; j < n - k; ++j) {
      const bool pass = zf[j] < depth[k + j] || (kReverse && zf[j] == depth[k + j] && ids[k + j] != kNoId);
      if (!pass) continue;
      depth[k + j] = zf[j];
      if (ids) ids[k + j] = id;
    }
  }
}

// The fused coverage + depth test of the n <= 64 pixels [0, n) of a box row: a pixel is
// covered when every exact edge value (in doubles) is >= its bias, i.e. E - bias >= 0 as in
// edge_row_mask; returns the number covered.
typedef int64_t L4 __attribute__((vector_size(32)));
template <bool kReverse>
__attribute__((always_inline)) inline int depth_row_body(const int64_t e[3], const int64_t step[3], const int64_t bias[3],
                                                         float ia, const float z[3], int n, float* depth, uint32_t* ids,
                                                         uint32_t id) {
  D4 ed[3], sd[3], bd[3];
  for (int i = 0; i < 3; ++i) {
    const double e0 = double(e[i]), s0 = double(step[i]);
    ed[i] = D4{e0, e0 + s0, e0 + 2 * s0, e0 + 3 * s0};
    sd[i] = D4{s0, s0, s0, s0} * 4.0;
    const double b = double(bias[i]);
    bd[i] = D4{b, b, b, b};
  }
  const M4 idv = M4{int32_t(id), int32_t(id), int32_t(id), int32_t(id)};
  const M4 none = M4{-1, -1, -1, -1};
  int covered = 0;
  for (int k = 0; k < n; k += 4) {
    const L4 in4 = (ed[0] >= bd[0]) & (ed[1] >= bd[1]) & (ed[2] >= bd[2]);
    const F4 zf = next_depths4(ed, sd, ia, z);
    const M4 cov = __builtin_convertvector(in4, M4);
    if (!(cov[0] | cov[1] | cov[2] | cov[3])) continue;
    if (k + 4 <= n) {
      covered += (cov[0] & 1) + (cov[1] & 1) + (cov[2] & 1) + (cov[3] & 1);
      F4 d;
      std::memcpy(&d, depth + k, sizeof(d));
      M4 pass = zf < d;
      M4 cur{};
      if (ids) std::memcpy(&cur, ids + k, sizeof(cur));
      if constexpr (kReverse) pass |= (zf == d) & (cur != none);
      pass &= cov;
      if (!(pass[0] | pass[1] | pass[2] | pass[3])) continue;
      d = pass ? zf : d;
      std::memcpy(depth + k, &d, sizeof(d));
      if (ids) {
        cur = pass ? idv : cur;
        std::memcpy(ids + k, &cur, sizeof(cur));
      }
    } else {
      for (int j = 0; j < n - k; ++j) {
        if (!cov[j]) continue;
        ++covered;
        const bool pass = zf[j] < depth[k + j] || (kReverse && zf[j] == depth[k + j] && ids[k + j] != kNoId);
        if (!pass) continue;
        depth[k + j] = zf[j];
        if (ids) ids[k + j] = id;
      }
    }
  }
  return covered;
}

__attribute__((target_clones("avx2", "default")))
int depth_row(const int64_t e[3], const int64_t step[3], const int64_t bias[3], float ia, const float z[3], int n,
              float* depth, uint32_t* ids, uint32_t id) {
  return depth_row_body<false>(e, step, bias, ia, z, n, depth, ids, id);
}

__attribute__((target_clones("avx2", "default")))
int depth_row_reverse(const int64_t e[3], const int64_t step[3], const int64_t bias[3], float ia, const float z[3], int n,
                      float* depth, uint32_t* ids, uint32_t id) {
  return depth_row_body<true>(e, step, bias, ia, z, n, depth, ids, id);
}

__attribute__((target_clones("avx2", "default")))
void depth_span(const int64_t e[3], const int64_t step[3], float ia, const float z[3], int n, float* depth,
                uint32_t* ids, uint32_t id) {
  depth_span_body<false>(e, step, ia, z, n, depth, ids, id);
}

__attribute__((target_clones("avx2", "default")))
void depth_span_reverse(const int64_t e[3], const int64_t step[3], float ia, const float z[3], int n, float* depth,
                        uint32_t* ids, uint32_t id) {
  depth_span_body<true>(e, step, ia, z, n, depth, ids, id);
}

// -- back end: one triangle over one tile
struct TileRaster {
  Frame& f;
  int tx0, ty0, tx1, ty1;  // tile pixel rect [tx0, tx1) x [ty0, ty1)
  uint64_t fragments = 0;

  // Per-triangle state
  EdgeSetup e;
  float inv_area;
  float z[3], inv_w[3];
  glm::vec3 pos[3], nrm[3], mod[3], unmod[3];
  glm::vec2 uv[3];
  float zv[3];  // eye depth (-z_view) at the vertices
  LightingResult flat;
  glm::vec3 flat_normal;
  const scene::Material* material;
  SurfaceMaterial surface;
  uint32_t order;

  // The general fragment path (shade_rich): shadows, bump / normal maps, environment.
  bool rich = false;
  const scene::Texture* bump = nullptr;  // the height or normal map
  bool normal_map = false;
  bool env = false;
  float env_weight = 0.0f;
  uint32_t object = 0;
  glm::vec4 tan[3];
  LightingResult term[3][kMaxShadowLights];  // Gouraud with shadows: per vertex, per shadowing light
  const LightingResult* flat_terms = nullptr;  // flat with shadows: per shadowing light
  mutable std::vector<float> shadow_buf;       // s_i per scene light

  // The span loops' per-triangle constants (edge steps, depths, 1/w, colors); e, covered,
  // first, last and the row pointers are the caller's.
  template <scene::Shading kShade>
  SpanInput span_constants(const glm::vec3& flat_color) const {
    SpanInput in;
    for (int i = 0; i < 3; ++i) {
      in.s[i] = e.a[i] * kSubpixelOne;
      in.z[i] = z[i];
      in.inv_w[i] = inv_w[i];
      for (int c = 0; c < 3; ++c) {
        in.mod[i][c] = mod[i][c];
        in.unmod[i][c] = unmod[i][c];
      }
      in.flat[i] = flat_color[i];
    }
    in.inv_area = inv_area;
    in.gouraud = kShade == scene::Shading::Gouraud;
    return in;
  }

  inline void lambdas(int64_t px, int64_t py, float l[3]) const {
    for (int i = 0; i < 3; ++i) l[i] = float(e.a[i] * px + e.b[i] * py + e.c[i]) * inv_area;
  }
  // Perspective-correct barycentrics from screen-space ones (b_i ∝ λ_i / w_i).
  inline void perspective(const float l[3], float b[3]) const {
    float q0 = l[0] * inv_w[0], q1 = l[1] * inv_w[1], q2 = l[2] * inv_w[2];
    float s = 1.0f / (q0 + q1 + q2);
    b[0] = q0 * s;
    b[1] = q1 * s;
    b[2] = q2 * s;
  }
  inline glm::vec2 uv_at(int x, int y) const {
    float l[3], b[3];
    lambdas(int64_t(x) * kSubpixelOne + kSubpixelOne / 2, int64_t(y) * kSubpixelOne + kSubpixelOne / 2, l);
    perspective(l, b);
    return b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2];
  }

  void prepare(const Chunk& ch, const TriRecord& r) {
    const MeshState& ms = f.mesh_state[r.mesh];
    const RasterMesh& mesh = *ms.mesh;
    const VertexStream& vs = f.streams[r.mesh];
    const uint32_t* idx = &mesh.indices[3 * size_t(r.triangle)];
    material = ms.material;
    surface = ms.surface;
    order = r.order;
    object = ms.object;
    bump = ms.bump;
    normal_map = ms.normal_map;
    env = ms.env;
    env_weight = ms.env_weight;
    rich = ms.rich;
    const bool gouraud = f.opt.shading == scene::Shading::Gouraud;
    const float sign = r.back ? -1.0f : 1.0f;
    const bool need_pos = ms.need_pos, need_nrm = ms.need_nrm, need_uv = ms.need_uv;
    const size_t L = f.shadow_light.size();
    const bool terms = gouraud && rich && L > 0;
    if (shadow_buf.size() != f.scene->lights.size()) shadow_buf.assign(f.scene->lights.size(), 1.0f);
    const LightingResult* lit = gouraud ? (r.back ? vs.lit_back.data() : vs.lit_front.data()) : nullptr;
    if (r.bary < 0 && !bump && !terms) {
      // Vertex k is source vertex idx[k] (weight 1): the general sums below reduce to 0 + value.
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = idx[k];
        z[k] = r.z[k];
        inv_w[k] = r.inv_w[k];
        pos[k] = need_pos ? glm::vec3(0.0f) + vs.world[v] : glm::vec3(0.0f);
        nrm[k] = (need_nrm ? glm::vec3(0.0f) + vs.normal[v] : glm::vec3(0.0f)) * sign;
        uv[k] = need_uv ? glm::vec2(0.0f) + mesh.uvs[v] : glm::vec2(0.0f);
        tan[k] = glm::vec4(0.0f);
        if (gouraud) {
          mod[k] = glm::vec3(0.0f) + lit[v].modulated;
          unmod[k] = glm::vec3(0.0f) + lit[v].unmodulated;
        } else {
          mod[k] = unmod[k] = glm::vec3(0.0f);
        }
        if (need_pos) zv[k] = -(f.view_from_world * glm::vec4(pos[k], 1.0f)).z;
      }
    } else {
      const Piece identity{glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
      const Piece& B = r.bary >= 0 ? ch.bary[size_t(r.bary)] : identity;
      for (int k = 0; k < 3; ++k) {
        z[k] = r.z[k];
        inv_w[k] = r.inv_w[k];
        pos[k] = nrm[k] = mod[k] = unmod[k] = glm::vec3(0);
        uv[k] = glm::vec2(0);
        tan[k] = glm::vec4(0);
        for (size_t j = 0; terms && j < L; ++j) term[k][j] = LightingResult{};
        for (int j = 0; j < 3; ++j) {
          float w = B[k][j];
          if (w == 0.0f) continue;
          uint32_t v = idx[j];
          if (need_pos) pos[k] += w * vs.world[v];
          if (need_nrm) nrm[k] += w * vs.normal[v];
          if (need_uv) uv[k] += w * mesh.uvs[v];
          if (bump) tan[k] += w * vs.tangent[v];
          for (size_t i = 0; terms && i < L; ++i) {
            const LightingResult& t = r.back ? vs.terms_back[v * L + i] : vs.terms_front[v * L + i];
            term[k][i].modulated += w * t.modulated;
            term[k][i].unmodulated += w * t.unmodulated;
          }
          if (gouraud) {
            const LightingResult& lr = lit[v];
            mod[k] += w * lr.modulated;
            unmod[k] += w * lr.unmodulated;
          }
        }
        nrm[k] *= sign;
        if (need_pos) {
          glm::vec4 pv = f.view_from_world * glm::vec4(pos[k], 1.0f);
          zv[k] = -pv.z;
        }
      }
    }
    if (r.flat >= 0) {
      flat = ch.flat[size_t(r.flat)];
      flat_normal = ch.flat_normal[size_t(r.flat)];
      flat_terms = L > 0 ? &ch.flat_terms[size_t(r.flat) * L] : nullptr;
    }
  }

  // prepare() for write_fast_fragment: a whole triangle (r.bary < 0) of a mesh in the fast
  // state reads only depth, 1 / w and the vertex colours (Gouraud) or the face's (flat); the
  // same values prepare() gives them (0 + value, as its sums).
  template <scene::Shading kShade>
  void prepare_fast(const Chunk& ch, const TriRecord& r) {
    for (int k = 0; k < 3; ++k) {
      z[k] = r.z[k];
      inv_w[k] = r.inv_w[k];
    }
    if constexpr (kShade == scene::Shading::Gouraud) {
      const VertexStream& vs = f.streams[r.mesh];
      const uint32_t* idx = &f.mesh_state[r.mesh].mesh->indices[3 * size_t(r.triangle)];
      const LightingResult* lit = r.back ? vs.lit_back.data() : vs.lit_front.data();
      for (int k = 0; k < 3; ++k) {
        mod[k] = glm::vec3(0.0f) + lit[idx[k]].modulated;
        unmod[k] = glm::vec3(0.0f) + lit[idx[k]].unmodulated;
      }
    } else {
      flat = ch.flat[size_t(r.flat)];
    }
  }

  // s for shadowing light bit j (light index li) at world point p with normal n, pixel pix.
  inline float shadow_factor(int j, int li, glm::vec3 p, glm::vec3 n, size_t pix) const {
    switch (f.shadows) {
      case scene::Shadows::Map:
        return f.maps->visibility(li, p, n);
      case scene::Shadows::Projective:
        return f.textures->visibility(li, p, object);
      case scene::Shadows::Volume:
      case scene::Shadows::Planar:
        return (f.masks[pix] >> j) & 1u ? 0.0f : 1.0f;
      case scene::Shadows::None:
        break;
    }
    return 1.0f;
  }

  // The general fragment: every attribute per pixel; the shading normal tilted by the bump or
  // normal map; s_i from the shadow technique (Gouraud and flat keep their per-vertex / per-face
  // evaluation and take each shadowed light's own term out); plus reflect · environment(r).
  template <scene::Shading kShade, bool kTex>
  glm::vec3 shade_rich(int x, int y, const float b[3], glm::vec3* normal_out, glm::vec3* albedo_out) const {
    glm::vec2 st = b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2];
    glm::vec2 du(0), dv(0);
    const bool trilinear_kd = kTex && material->sampler.filter == scene::Filter::Trilinear;
    if (trilinear_kd || (bump && material->sampler.filter == scene::Filter::Trilinear)) {
      int qx = x & ~1, qy = y & ~1;  // derivatives over the 2x2 quad, as OpenGL's dFdx/dFdy
      glm::vec2 u00 = uv_at(qx, qy);
      du = uv_at(qx + 1, qy) - u00;
      dv = uv_at(qx, qy + 1) - u00;
    }
    glm::vec3 t(1.0f);
    if constexpr (kTex) {
      float lambda = trilinear_kd ? scene::mip_lambda(du, dv, material->kd_map->width(), material->kd_map->height()) : 0.0f;
      t = scene::sample(*material->kd_map, material->sampler, st, lambda);
    }
    if (albedo_out) *albedo_out = surface.kd * t;
    const glm::vec3 p = b[0] * pos[0] + b[1] * pos[1] + b[2] * pos[2];
    glm::vec3 n;
    if constexpr (kShade == scene::Shading::Flat) {
      n = flat_normal;
    } else {
      n = b[0] * nrm[0] + b[1] * nrm[1] + b[2] * nrm[2];
      float len = glm::length(n);
      n = len > 0 ? n / len : n;
    }
    const glm::vec3 n_geo = n;
    if (bump) {
      glm::vec4 tg = b[0] * tan[0] + b[1] * tan[1] + b[2] * tan[2];
      glm::vec3 tt = glm::vec3(tg) - n * glm::dot(n, glm::vec3(tg));
      float tl = glm::length(tt);
      if (tl > 1e-12f) {
        tt /= tl;
        glm::vec3 bt = (tg.w < 0 ? -1.0f : 1.0f) * glm::cross(n, tt);
        float lambda = material->sampler.filter == scene::Filter::Trilinear
                           ? scene::mip_lambda(du, dv, bump->width(), bump->height())
                           : 0.0f;
        n = normal_map ? normal_map_normal(*bump, material->sampler, st, lambda, n, tt, bt)
                       : bump_normal(*bump, material->sampler, st, lambda, material->bump_scale, n, tt, bt);
      }
    }
    if (normal_out) *normal_out = n;
    const size_t pix = size_t(y) * size_t(f.width) + size_t(x);
    const size_t L = f.shadow_light.size();
    float s_local[kMaxShadowLights];
    for (size_t j = 0; j < L; ++j) s_local[j] = shadow_factor(int(j), f.shadow_light[j], p, n_geo, pix);
    glm::vec3 c;
    if (kShade == scene::Shading::Phong || bump) {
      for (size_t j = 0; j < L; ++j) shadow_buf[size_t(f.shadow_light[j])] = s_local[j];
      c = evaluate_lighting({p, n, f.eye}, surface, f.scene->lights, f.reflection,
                            L ? std::span<const float>(shadow_buf) : std::span<const float>())
              .total(t);
    } else if constexpr (kShade == scene::Shading::Gouraud) {
      glm::vec3 m = b[0] * mod[0] + b[1] * mod[1] + b[2] * mod[2];
      glm::vec3 u = b[0] * unmod[0] + b[1] * unmod[1] + b[2] * unmod[2];
      for (size_t j = 0; j < L; ++j) {
        if (s_local[j] >= 1.0f) continue;
        const float k = 1.0f - s_local[j];
        m -= k * (b[0] * term[0][j].modulated + b[1] * term[1][j].modulated + b[2] * term[2][j].modulated);
        u -= k * (b[0] * term[0][j].unmodulated + b[1] * term[1][j].unmodulated + b[2] * term[2][j].unmodulated);
      }
      c = u + t * m;
    } else {
      c = flat.total(t);
      for (size_t j = 0; j < L; ++j)
        if (s_local[j] < 1.0f) c -= (1.0f - s_local[j]) * flat_terms[j].total(t);
    }
    if (env) {
      glm::vec3 v = f.eye - p;
      float vl = glm::length(v);
      if (vl > 0) {
        v /= vl;
        glm::vec3 refl = 2.0f * glm::dot(n, v) * n - v;
        c += env_weight * scene::sample_environment(*f.scene->environment, refl);
      }
    }
    return c;
  }

  // Shades the fragment at pixel (x, y) with perspective-correct barycentrics b.
  template <scene::Shading kShade, bool kTex>
  inline glm::vec3 shade(int x, int y, const float b[3], glm::vec3* normal_out, glm::vec3* albedo_out) const {
    if (rich) return shade_rich<kShade, kTex>(x, y, b, normal_out, albedo_out);
    glm::vec3 t(1.0f);
    if constexpr (kTex) {
      glm::vec2 st = b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2];
      float lambda = 0.0f;
      if (material->sampler.filter == scene::Filter::Trilinear) {
        // Derivatives over the 2x2 pixel quad holding (x, y), as OpenGL's dFdx/dFdy.
        int qx = x & ~1, qy = y & ~1;
        glm::vec2 u00 = uv_at(qx, qy), u10 = uv_at(qx + 1, qy), u01 = uv_at(qx, qy + 1);
        lambda = scene::mip_lambda(u10 - u00, u01 - u00, material->kd_map->width(), material->kd_map->height());
      }
      t = scene::sample(*material->kd_map, material->sampler, st, lambda);
    }
    if (albedo_out) *albedo_out = surface.kd * t;
    if constexpr (kShade == scene::Shading::Flat) {
      if (normal_out) *normal_out = flat_normal;
      return flat.total(t);
    } else if constexpr (kShade == scene::Shading::Gouraud) {
      if (normal_out) {
        glm::vec3 n = b[0] * nrm[0] + b[1] * nrm[1] + b[2] * nrm[2];
        float len = glm::length(n);
        *normal_out = len > 0 ? n / len : n;
      }
      glm::vec3 m = b[0] * mod[0] + b[1] * mod[1] + b[2] * mod[2];
      glm::vec3 u = b[0] * unmod[0] + b[1] * unmod[1] + b[2] * unmod[2];
      return u + t * m;
    } else {
      glm::vec3 p = b[0] * pos[0] + b[1] * pos[1] + b[2] * pos[2];
      glm::vec3 n = b[0] * nrm[0] + b[1] * nrm[1] + b[2] * nrm[2];
      float len = glm::length(n);
      n = len > 0 ? n / len : n;  // renormalized
      if (normal_out) *normal_out = n;
      return evaluate_lighting({p, n, f.eye}, surface, f.scene->lights, f.reflection).total(t);
    }
  }

  // Coverage of n pixels from x0 in row y at sample offset (ox, oy).
  inline uint64_t row_mask(int x0, int y, int n, int32_t ox, int32_t oy) const {
    // Wide boxes take the scanline walk (three divisions) rather than n edge evaluations:
    // the two give the same coverage (tested), so this is a speed choice only.
    if (f.opt.rasterizer == scene::RasterizerKind::Scanline || n > 32) {
      int xb, xe;
      scanline_span(e, y, &xb, &xe, ox, oy);
      xb = std::max(xb, x0);
      xe = std::min(xe, x0 + n);
      if (xb >= xe) return 0;
      int len = xe - xb;
      uint64_t m = len >= 64 ? ~uint64_t(0) : ((uint64_t(1) << len) - 1);
      return m << (xb - x0);
    }
    return edge_row_mask(e, x0, y, n, ox, oy);
  }

  // The fragments of row y in `covered` (bit k: pixel x0 + k) for the fast state: the edge
  // functions are stepped exactly in integers from pixel to pixel, and the depth, the
  // perspective-correct barycentrics and the color are the same operations as in draw().
  template <scene::Shading kShade>
  void draw_span_fast(int x0, int y, uint64_t covered) {
    const int first = std::countr_zero(covered), last = 63 - std::countl_zero(covered);
    const int64_t px = int64_t(x0 + first) * kSubpixelOne + kSubpixelOne / 2;
    const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
    int64_t e0 = e.a[0] * px + e.b[0] * py + e.c[0];
    int64_t e1 = e.a[1] * px + e.b[1] * py + e.c[1];
    int64_t e2 = e.a[2] * px + e.b[2] * py + e.c[2];
    const int64_t s0 = e.a[0] * kSubpixelOne, s1 = e.a[1] * kSubpixelOne, s2 = e.a[2] * kSubpixelOne;
    const size_t row = size_t(y) * size_t(f.width) + size_t(x0);
    float* const depth = f.depth;
    float* const color = f.color.data();
    const float ia = inv_area;
    glm::vec3 flat_color(0);
    if constexpr (kShade == scene::Shading::Flat) flat_color = flat.total(glm::vec3(1.0f));
    fragments += uint64_t(std::popcount(covered));
    {
      // Four at a time when the edge values over the span stay exact in doubles.
      constexpr int64_t kExact = int64_t(1) << 52;
      const int64_t n4 = ((last - first) / 4 + 1) * 4;  // lanes the vector loop steps over
      bool exact = true;
      const int64_t ev[3] = {e0, e1, e2}, sv[3] = {s0, s1, s2};
      for (int i = 0; i < 3; ++i) {
        const int64_t end = ev[i] + sv[i] * n4;
        exact = exact && ev[i] > -kExact && ev[i] < kExact && end > -kExact && end < kExact;
      }
      if (exact) {
        SpanInput in = span_constants<kShade>(flat_color);
        for (int i = 0; i < 3; ++i) in.e[i] = ev[i];
        in.covered = covered;
        in.first = first;
        in.last = last;
        in.depth = depth + row;
        in.color = color + 3 * row;
        shade_span(in);
        return;
      }
    }
    for (int k = first; k <= last; ++k, e0 += s0, e1 += s1, e2 += s2) {
      if (!((covered >> k) & 1)) continue;
      write_fast_fragment<kShade>(row + size_t(k), float(e0) * ia, float(e1) * ia, float(e2) * ia, flat_color,
                                  depth, color);
    }
  }

  // One fragment of the fast state at pixel `pix`, l0..l2 its edge values times 1/area: the
  // strict-less depth test, then the flat colour or the perspective-correct Gouraud colour
  // (the scalar form of shade_span's lanes).
  template <scene::Shading kShade>
  void write_fast_fragment(size_t pix, float l0, float l1, float l2, glm::vec3 flat_color, float* depth,
                           float* color) const {
    const float zf = std::clamp(l0 * z[0] + l1 * z[1] + l2 * z[2], 0.0f, 1.0f);
    if (!(zf < depth[pix])) return;
    depth[pix] = zf;
    glm::vec3 c;
    if constexpr (kShade == scene::Shading::Flat) {
      c = flat_color;
    } else {
      const float q0 = l0 * inv_w[0], q1 = l1 * inv_w[1], q2 = l2 * inv_w[2];
      const float sinv = 1.0f / (q0 + q1 + q2);
      const float b[3] = {q0 * sinv, q1 * sinv, q2 * sinv};
      glm::vec3 m = b[0] * mod[0] + b[1] * mod[1] + b[2] * mod[2];
      glm::vec3 u = b[0] * unmod[0] + b[1] * unmod[1] + b[2] * unmod[2];
      c = u + glm::vec3(1.0f) * m;
    }
    float* dst = color + 3 * pix;
    dst[0] = c.r;
    dst[1] = c.g;
    dst[2] = c.b;
  }

  template <scene::Shading kShade, bool kTex, bool kMulti>
  void draw() {
    const int x0 = std::max(e.xmin, tx0), x1 = std::min(e.xmax, tx1 - 1);
    const int y0 = std::max(e.ymin, ty0), y1 = std::min(e.ymax, ty1 - 1);
    if (x0 > x1 || y0 > y1) return;
    const int n = x1 - x0 + 1;
    const int S = f.samples;
    const bool depth_test = f.opt.visibility == scene::Visibility::ZBuffer;
    const bool want_normal = f.aovs & kAovNormal, want_albedo = f.aovs & kAovAlbedo;
    const int W = f.width;
    // The common state (one sample, color only, z-buffer, flat or Gouraud without a
    // texture) takes a loop without the per-fragment option tests; same arithmetic.
    const bool fast =
        !kMulti && !kTex && !rich && kShade != scene::Shading::Phong && f.aovs == 0 && f.want_color && depth_test;
    uint64_t masks[64];
    for (int y = y0; y <= y1; ++y) {
      uint64_t any = 0;
      if constexpr (kMulti) {
        for (int s = 0; s < S; ++s) {
          masks[s] = row_mask(x0, y, n, f.sample_pos[size_t(s)].x, f.sample_pos[size_t(s)].y);
          any |= masks[s];
        }
      } else {
        any = row_mask(x0, y, n, kSubpixelOne / 2, kSubpixelOne / 2);
      }
      if constexpr (!kMulti) {
        if (fast && any) {
          draw_span_fast<kShade>(x0, y, any);
          continue;
        }
      }
      while (any) {
        const int bit = std::countr_zero(any);
        any &= any - 1;
        const int x = x0 + bit;
        const size_t pix = size_t(y) * size_t(W) + size_t(x);
        ++fragments;
        float l[3], b[3];
        lambdas(int64_t(x) * kSubpixelOne + kSubpixelOne / 2, int64_t(y) * kSubpixelOne + kSubpixelOne / 2, l);
        if constexpr (!kMulti) {
          if (f.aovs & kAovOverdraw) f.aov_overdraw.data()[pix] += 1.0f;
          float zf = std::clamp(l[0] * z[0] + l[1] * z[1] + l[2] * z[2], 0.0f, 1.0f);
          if (depth_test && !(zf < f.depth[pix])) continue;
          f.depth[pix] = zf;
          perspective(l, b);
          glm::vec3 nrm_out(0), alb_out(0);
          glm::vec3 c = shade<kShade, kTex>(x, y, b, want_normal ? &nrm_out : nullptr,
                                            want_albedo ? &alb_out : nullptr);
          if (f.want_color) {
            float* dst = &f.color.data()[3 * pix];
            dst[0] = c.r;
            dst[1] = c.g;
            dst[2] = c.b;
          }
          if (f.aovs & kAovDepth) f.aov_depth.data()[pix] = b[0] * zv[0] + b[1] * zv[1] + b[2] * zv[2];
          if (want_normal) {
            float* d = f.aov_normal.pixel(x, y);
            d[0] = nrm_out.x;
            d[1] = nrm_out.y;
            d[2] = nrm_out.z;
          }
          if (want_albedo) {
            float* d = f.aov_albedo.pixel(x, y);
            d[0] = alb_out.x;
            d[1] = alb_out.y;
            d[2] = alb_out.z;
          }
          if (f.aovs & kAovOrder) f.aov_order.data()[pix] = float(order);
        } else {
          // Multisampling: shade once per pixel at its center, test and store per sample.
          perspective(l, b);
          bool shaded = false;
          glm::vec3 c(0);
          for (int s = 0; s < S; ++s) {
            if (!((masks[s] >> bit) & 1)) continue;
            float ls[3];
            lambdas(int64_t(x) * kSubpixelOne + f.sample_pos[size_t(s)].x,
                    int64_t(y) * kSubpixelOne + f.sample_pos[size_t(s)].y, ls);
            float zs = std::clamp(ls[0] * z[0] + ls[1] * z[1] + ls[2] * z[2], 0.0f, 1.0f);
            const size_t si = pix * size_t(S) + size_t(s);
            if (depth_test && !(zs < f.depth[si])) continue;
            f.depth[si] = zs;
            if (!shaded) {
              c = shade<kShade, kTex>(x, y, b, nullptr, nullptr);
              shaded = true;
            }
            float* dst = &f.color.data()[3 * si];
            dst[0] = c.r;
            dst[1] = c.g;
            dst[2] = c.b;
          }
        }
      }
    }
  }

  template <bool kMulti>
  void dispatch_shading(bool textured) {
    switch (f.opt.shading) {
      case scene::Shading::Flat:
        textured ? draw<scene::Shading::Flat, true, kMulti>() : draw<scene::Shading::Flat, false, kMulti>();
        break;
      case scene::Shading::Gouraud:
        textured ? draw<scene::Shading::Gouraud, true, kMulti>() : draw<scene::Shading::Gouraud, false, kMulti>();
        break;
      case scene::Shading::Phong:
        textured ? draw<scene::Shading::Phong, true, kMulti>() : draw<scene::Shading::Phong, false, kMulti>();
        break;
    }
  }

  // Depth passes: coverage, depth test (strict less) and an id per pixel (ids may be null);
  // nothing else. Also the visibility pass of deferred tiles (ids: the triangle's slot).
  void run_depth_only(const float zr[3], uint32_t* const ids, const uint32_t id, const bool reverse = false) {
    const float z0 = zr[0], z1 = zr[1], z2 = zr[2];
    const int x0 = std::max(e.xmin, tx0), x1 = std::min(e.xmax, tx1 - 1);
    const int y0 = std::max(e.ymin, ty0), y1 = std::min(e.ymax, ty1 - 1);
    if (x0 > x1 || y0 > y1) return;
    const int n = x1 - x0 + 1;
    float* const depth = f.depth;
    if (f.depth_kernel) {
      // The box's part in the tile (at most 64 x 64) in one call, eight pixels per operation,
      // when every edge value in it fits in 32 bits: the linear E_i are extreme at the corners.
      const int64_t px0 = int64_t(x0) * kSubpixelOne + kSubpixelOne / 2, py0 = int64_t(y0) * kSubpixelOne + kSubpixelOne / 2;
      const int64_t wx = int64_t(x1 - x0) * kSubpixelOne, wy = int64_t(y1 - y0) * kSubpixelOne;
      constexpr int64_t kLimit = int64_t(1) << 31;
      bool fits = true;
      int32_t e0[3], sx[3], sy[3], bias[3];
      for (int i = 0; i < 3; ++i) {
        const int64_t v = e.a[i] * px0 + e.b[i] * py0 + e.c[i], dx = e.a[i] * wx, dy = e.b[i] * wy;
        const int64_t lo = v + std::min<int64_t>(dx, 0) + std::min<int64_t>(dy, 0);
        const int64_t hi = v + std::max<int64_t>(dx, 0) + std::max<int64_t>(dy, 0);
        fits = fits && lo > -kLimit && hi < kLimit;
        e0[i] = int32_t(uint32_t(uint64_t(v)));  // low 32 bits (the kernel's steps wrap)
        sx[i] = int32_t(uint32_t(uint64_t(e.a[i] * kSubpixelOne)));
        sy[i] = int32_t(uint32_t(uint64_t(e.b[i] * kSubpixelOne)));
        bias[i] = int32_t(e.bias[i]);
      }
      if (fits) {
        const size_t at = size_t(y0) * size_t(f.width) + size_t(x0);
        fragments += uint64_t(detail::depth_box_avx2(e0, sx, sy, bias, inv_area, zr, n, y1 - y0 + 1, tx1 - x0, depth + at,
                                                     size_t(f.width), ids ? ids + at : nullptr, id, reverse));
        return;
      }
    }
    if (n * (y1 - y0 + 1) <= kTinyBox) {
      // A few pixels: each sample tested on its own (the scalar loop's operations below).
      for (int y = y0; y <= y1; ++y) {
        const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
        for (int x = x0; x <= x1; ++x) {
          const int64_t px = int64_t(x) * kSubpixelOne + kSubpixelOne / 2;
          const int64_t e0 = e.a[0] * px + e.b[0] * py + e.c[0], e1 = e.a[1] * px + e.b[1] * py + e.c[1],
                        e2 = e.a[2] * px + e.b[2] * py + e.c[2];
          if (((e0 - e.bias[0]) | (e1 - e.bias[1]) | (e2 - e.bias[2])) < 0) continue;
          ++fragments;
          const float zf =
              std::clamp(float(e0) * inv_area * z0 + float(e1) * inv_area * z1 + float(e2) * inv_area * z2, 0.0f, 1.0f);
          const size_t pix = size_t(y) * size_t(f.width) + size_t(x);
          if (!(zf < depth[pix] || (reverse && zf == depth[pix] && ids[pix] != kNoId))) continue;
          depth[pix] = zf;
          if (ids) ids[pix] = id;
        }
      }
      return;
    }
    constexpr int64_t kExact = int64_t(1) << 52;
    const float zz[3] = {z0, z1, z2};
    const int64_t step[3] = {e.a[0] * kSubpixelOne, e.a[1] * kSubpixelOne, e.a[2] * kSubpixelOne};
    // Exact everywhere when exact at the corners of the box widened by the vector loop's four
    // lanes (the edge functions are linear): then no row needs the check below.
    bool box_exact = true;
    for (int64_t cy : {int64_t(y0), int64_t(y1)})
      for (int64_t cx : {int64_t(x0), int64_t(x1) + 4})
        for (int i = 0; i < 3; ++i) {
          const int64_t v = e.a[i] * (cx * kSubpixelOne + kSubpixelOne / 2) + e.b[i] * (cy * kSubpixelOne + kSubpixelOne / 2) + e.c[i];
          box_exact = box_exact && v > -kExact && v < kExact;
        }
    if (box_exact && n <= 32) {
      // Narrow boxes: coverage and depth test fused over the box row.
      const int64_t px = int64_t(x0) * kSubpixelOne + kSubpixelOne / 2;
      for (int y = y0; y <= y1; ++y) {
        const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
        const int64_t ev[3] = {e.a[0] * px + e.b[0] * py + e.c[0], e.a[1] * px + e.b[1] * py + e.c[1],
                               e.a[2] * px + e.b[2] * py + e.c[2]};
        const size_t row = size_t(y) * size_t(f.width) + size_t(x0);
        fragments += uint64_t((reverse ? depth_row_reverse : depth_row)(ev, step, e.bias, inv_area, zz, n, depth + row,
                                                                        ids ? ids + row : nullptr, id));
      }
      return;
    }
    for (int y = y0; y <= y1; ++y) {
      // The row's exact span (the scanline walk gives the edge functions' coverage), then the
      // depth test four pixels at a time while the edge values stay exact in doubles.
      // (A row of a triangle is one run of pixels: narrow boxes take the edge-function mask,
      // cheaper than the scanline walk's divisions.)
      int xb, xe;
      if (n <= 32) {
        const uint64_t m = edge_row_mask(e, x0, y, n, kSubpixelOne / 2, kSubpixelOne / 2);
        if (!m) continue;
        xb = x0 + std::countr_zero(m);
        xe = x0 + 64 - std::countl_zero(m);
      } else {
        scanline_span(e, y, &xb, &xe, kSubpixelOne / 2, kSubpixelOne / 2);
        xb = std::max(xb, x0);
        xe = std::min(xe, x1 + 1);
      }
      if (xb >= xe) continue;
      const int len = xe - xb;
      const int64_t px = int64_t(xb) * kSubpixelOne + kSubpixelOne / 2;
      const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
      int64_t ev[3];
      bool exact = true;
      for (int i = 0; i < 3; ++i) ev[i] = e.a[i] * px + e.b[i] * py + e.c[i];
      for (int i = 0; i < 3 && !box_exact; ++i) {
        const int64_t end = ev[i] + step[i] * (int64_t(len) + 3);
        exact = exact && ev[i] > -kExact && ev[i] < kExact && end > -kExact && end < kExact;
      }
      if (exact) {
        fragments += uint64_t(len);
        const size_t row = size_t(y) * size_t(f.width) + size_t(xb);
        (reverse ? depth_span_reverse : depth_span)(ev, step, inv_area, zz, len, depth + row, ids ? ids + row : nullptr, id);
        continue;
      }
      uint64_t covered = row_mask(x0, y, n, kSubpixelOne / 2, kSubpixelOne / 2);
      if (!covered) continue;
      fragments += uint64_t(std::popcount(covered));
      const size_t row = size_t(y) * size_t(f.width) + size_t(x0);
      while (covered) {
        const int k = std::countr_zero(covered);
        covered &= covered - 1;
        float l[3];
        lambdas(int64_t(x0 + k) * kSubpixelOne + kSubpixelOne / 2, int64_t(y) * kSubpixelOne + kSubpixelOne / 2, l);
        const float zf = std::clamp(l[0] * z0 + l[1] * z1 + l[2] * z2, 0.0f, 1.0f);
        const size_t pix = row + size_t(k);
        if (!(zf < depth[pix] || (reverse && zf == depth[pix] && ids[pix] != kNoId))) continue;
        depth[pix] = zf;
        if (ids) ids[pix] = id;
      }
    }
  }

  // Hierarchical z (one level: the tile). hiz bounds every depth (and sample depth) of the
  // tile from above; a triangle whose depth plane stays at or above it over the whole tile
  // rectangle fails every depth test there and is skipped. hiz only falls when a triangle
  // covers the whole tile: every depth is then at most that triangle's plane maximum. The
  // margin covers the rounding of the per-fragment depth (|error| < 1e-6 for z in [0, 1]).
  bool use_hiz = false;
  float hiz = 1.0f;
  static constexpr float kHizMargin = 1e-5f;
  static constexpr int64_t kHizMinBox = detail::kDepthTileMaxBox;  // pixels of the triangle's box in the tile

  // -1: occluded over the tile (skip); 0: draw; 1: draw, and it covers the whole tile with
  // depths at most *zmax.
  int hiz_test(const float zr[3], float* zmax) const {
    const int64_t xs[2] = {int64_t(tx0) * kSubpixelOne, int64_t(tx1) * kSubpixelOne};
    const int64_t ys[2] = {int64_t(ty0) * kSubpixelOne, int64_t(ty1) * kSubpixelOne};
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    bool full = true;
    const double inv_area2 = 1.0 / double(e.area2);  // (the margin covers its rounding too)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        double zc = 0;
        for (int k = 0; k < 3; ++k) {
          const int64_t ev = e.a[k] * xs[i] + e.b[k] * ys[j] + e.c[k];
          full = full && ev - e.bias[k] >= 0;
          zc += double(ev) * inv_area2 * double(zr[k]);
        }
        lo = std::min(lo, float(zc));
        hi = std::max(hi, float(zc));
      }
    if (std::clamp(lo, 0.0f, 1.0f) - kHizMargin >= hiz) return -1;
    *zmax = std::min(1.0f, std::clamp(hi, 0.0f, 1.0f) + kHizMargin);
    return full ? 1 : 0;
  }

  // The triangle's edge functions and box from its record.
  void set_edges(const TriRecord& r) {
    setup_edge_functions(r.x, r.y, e);
    e.xmin = r.xmin;
    e.ymin = r.ymin;
    e.xmax = r.xmax;
    e.ymax = r.ymax;
    inv_area = float(1.0 / double(e.area2));
  }

  // set_edges and the hierarchical-z test: -1 occluded over the tile (skip), else hiz_test's
  // answer (0 when not tested).
  int begin(const TriRecord& r, float* zmax) {
    set_edges(r);
    *zmax = 1.0f;
    // Small boxes are cheaper to rasterize than to test (and never cover the whole tile):
    // skipping the test draws the same pixels.
    const int64_t box = int64_t(std::min(e.xmax, tx1 - 1) - std::max(e.xmin, tx0) + 1) *
                        int64_t(std::min(e.ymax, ty1 - 1) - std::max(e.ymin, ty0) + 1);
    return use_hiz && box >= kHizMinBox ? hiz_test(r.z, zmax) : 0;
  }

  // A triangle whose box in the tile has at most kTinyBox pixels, in the fast state: its
  // samples tested one by one, and prepare() only when one is covered (most such triangles of
  // a dense mesh cover none). The fragments are those of draw_span_fast's scalar loop.
  static constexpr int kTinyBox = 16;
  template <scene::Shading kShade>
  void run_tiny(const Chunk& ch, const TriRecord& r, int x0, int y0, int x1, int y1) {
    struct Hit {
      int x, y;
      int64_t e[3];
    } hits[kTinyBox];
    int nh = 0;
    for (int y = y0; y <= y1; ++y) {
      const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
      for (int x = x0; x <= x1; ++x) {
        const int64_t px = int64_t(x) * kSubpixelOne + kSubpixelOne / 2;
        const int64_t e0 = e.a[0] * px + e.b[0] * py + e.c[0], e1 = e.a[1] * px + e.b[1] * py + e.c[1],
                      e2 = e.a[2] * px + e.b[2] * py + e.c[2];
        if (((e0 - e.bias[0]) | (e1 - e.bias[1]) | (e2 - e.bias[2])) < 0) continue;
        hits[nh++] = {x, y, {e0, e1, e2}};
      }
    }
    if (nh == 0) return;
    fragments += uint64_t(nh);
    if (r.bary < 0)
      prepare_fast<kShade>(ch, r);
    else
      prepare(ch, r);
    float* const depth = f.depth;
    float* const color = f.color.data();
    const float ia = inv_area;
    glm::vec3 flat_color(0);
    if constexpr (kShade == scene::Shading::Flat) flat_color = flat.total(glm::vec3(1.0f));
    for (int i = 0; i < nh; ++i)
      write_fast_fragment<kShade>(size_t(hits[i].y) * size_t(f.width) + size_t(hits[i].x), float(hits[i].e[0]) * ia,
                                  float(hits[i].e[1]) * ia, float(hits[i].e[2]) * ia, flat_color, depth, color);
  }

  // One triangle of a depth pass: run() for a DepthTri.
  void run_depth_tri(const DepthTri& d, uint32_t* const ids) {
    setup_edge_functions(d.x, d.y, e);
    e.xmin = d.xmin;
    e.ymin = d.ymin;
    e.xmax = d.xmax;
    e.ymax = d.ymax;
    inv_area = d.inv_area;
    const int64_t box = int64_t(std::min(e.xmax, tx1 - 1) - std::max(e.xmin, tx0) + 1) *
                        int64_t(std::min(e.ymax, ty1 - 1) - std::max(e.ymin, ty0) + 1);
    float zmax = 1.0f;
    const int h = box >= kHizMinBox ? hiz_test(d.z, &zmax) : 0;
    if (h < 0) return;
    run_depth_only(d.z, ids, d.id);
    if (h > 0) hiz = std::min(hiz, zmax);
  }

  void run(const Chunk& ch, const TriRecord& r) {
    float zmax;
    const int h = begin(r, &zmax);
    if (h < 0) return;
    if (f.fast_state && f.mesh_state[r.mesh].fast) {
      const int x0 = std::max(e.xmin, tx0), x1 = std::min(e.xmax, tx1 - 1);
      const int y0 = std::max(e.ymin, ty0), y1 = std::min(e.ymax, ty1 - 1);
      if (x0 > x1 || y0 > y1) return;
      if ((x1 - x0 + 1) * (y1 - y0 + 1) <= kTinyBox) {
        if (f.opt.shading == scene::Shading::Flat)
          run_tiny<scene::Shading::Flat>(ch, r, x0, y0, x1, y1);
        else
          run_tiny<scene::Shading::Gouraud>(ch, r, x0, y0, x1, y1);
        return;  // never covers the whole tile: no hierarchical-z update
      }
    }
    if (f.depth_only) {
      run_depth_only(r.z, f.object_out ? f.object_out->data() : nullptr, f.scene->meshes[r.mesh].object + 1);
    } else {
      prepare(ch, r);
      const bool textured = f.mesh_state[r.mesh].textured;
      if (f.samples > 1)
        dispatch_shading<true>(textured);
      else
        dispatch_shading<false>(textured);
    }
    if (h > 0) hiz = std::min(hiz, zmax);
  }

  // -- deferred tiles (tile-based deferred shading, as PowerVR's hidden surface removal):
  // first every triangle's depth test, keeping per pixel the slot (index in the tile's list)
  // of the last triangle that passed it; then each surviving triangle shades only the pixels
  // it kept. In the fast state a fragment's color depends only on its triangle and pixel, and
  // the last fragment passing the depth test is the one whose color a forward pass leaves, so
  // the image is bit-identical to shading every fragment (same depths, same fragment counts).
  struct Slot {
    const Chunk* ch;
    const TriRecord* r;
  };
  static constexpr uint32_t kNoSlot = kNoId;

  template <scene::Shading kShade>
  void shade_kept(uint32_t slot, const uint32_t* ids) {
    const int x0 = std::max(e.xmin, tx0), x1 = std::min(e.xmax, tx1 - 1);
    const int y0 = std::max(e.ymin, ty0), y1 = std::min(e.ymax, ty1 - 1);
    if (x0 > x1 || y0 > y1) return;
    const int n = x1 - x0 + 1;
    glm::vec3 flat_color(0);
    if constexpr (kShade == scene::Shading::Flat) flat_color = flat.total(glm::vec3(1.0f));
    SpanInput in = span_constants<kShade>(flat_color);
    float* const color = f.color.data();
    constexpr int64_t kExact = int64_t(1) << 52;
    for (int y = y0; y <= y1; ++y) {
      const uint32_t* row_ids = ids + size_t(y) * size_t(f.width) + size_t(x0);
      uint64_t kept = 0;
      for (int k = 0; k < n; ++k) kept |= uint64_t(row_ids[k] == slot) << k;
      if (!kept) continue;
      const int first = std::countr_zero(kept), last = 63 - std::countl_zero(kept);
      const int64_t px = int64_t(x0 + first) * kSubpixelOne + kSubpixelOne / 2;
      const int64_t py = int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
      const size_t row = size_t(y) * size_t(f.width) + size_t(x0);
      bool exact = true;
      const int64_t n4 = ((last - first) / 4 + 1) * 4;
      for (int i = 0; i < 3; ++i) {
        in.e[i] = e.a[i] * px + e.b[i] * py + e.c[i];
        const int64_t end = in.e[i] + in.s[i] * n4;
        exact = exact && in.e[i] > -kExact && in.e[i] < kExact && end > -kExact && end < kExact;
      }
      if (exact) {
        in.covered = kept;
        in.first = first;
        in.last = last;
        in.color = color + 3 * row;
        color_span(in);
        continue;
      }
      for (int k = first; k <= last; ++k) {  // the scalar loop of draw_span_fast
        if (!((kept >> k) & 1)) continue;
        float l[3], b[3];
        lambdas(int64_t(x0 + k) * kSubpixelOne + kSubpixelOne / 2, py, l);
        glm::vec3 c;
        if constexpr (kShade == scene::Shading::Flat) {
          c = flat_color;
        } else {
          perspective(l, b);
          glm::vec3 m = b[0] * mod[0] + b[1] * mod[1] + b[2] * mod[2];
          glm::vec3 u = b[0] * unmod[0] + b[1] * unmod[1] + b[2] * unmod[2];
          c = u + glm::vec3(1.0f) * m;
        }
        float* dst = color + 3 * (row + size_t(k));
        dst[0] = c.r;
        dst[1] = c.g;
        dst[2] = c.b;
      }
    }
  }

  // reverse: the visibility pass takes the triangles last first (a back-to-front bin then
  // meets its nearest triangles first, and hierarchical z skips the rest); ties go to the
  // earlier triangle (depth_span_reverse), so the kept slots are those of the forward order.
  void run_deferred(const std::vector<Slot>& slots, uint32_t* ids, std::vector<uint8_t>& alive, bool reverse) {
    for (int y = ty0; y < ty1; ++y) std::fill_n(ids + size_t(y) * size_t(f.width) + size_t(tx0), tx1 - tx0, kNoSlot);
    const uint32_t ns = uint32_t(slots.size());
    for (uint32_t j = 0; j < ns; ++j) {
      const uint32_t i = reverse ? ns - 1 - j : j;
      float zmax;
      const int h = begin(*slots[i].r, &zmax);
      if (h < 0) continue;
      run_depth_only(slots[i].r->z, ids, i, reverse);
      if (h > 0) hiz = std::min(hiz, zmax);
    }
    alive.assign(slots.size(), 0);
    for (int y = ty0; y < ty1; ++y) {
      const uint32_t* row = ids + size_t(y) * size_t(f.width);
      for (int x = tx0; x < tx1; ++x)
        if (row[x] != kNoSlot) alive[row[x]] = 1;
    }
    for (uint32_t i = 0; i < uint32_t(slots.size()); ++i) {
      if (!alive[i]) continue;
      set_edges(*slots[i].r);
      prepare(*slots[i].ch, *slots[i].r);
      if (f.opt.shading == scene::Shading::Flat)
        shade_kept<scene::Shading::Flat>(i, ids);
      else
        shade_kept<scene::Shading::Gouraud>(i, ids);
    }
  }
};

// Writes n RGB triples of rgb at c. stream: with non-temporal stores where the target has
// them (the values go to memory without first reading the lines into cache: for pixels no
// triangle touches, which are not read again); the values written are the same either way.
void fill_rgb(float* c, size_t n, const float rgb[3], bool stream) {
  size_t i = 0, end = 3 * n;
#if defined(__SSE2__)
  if (stream) {
    for (; i < end && (reinterpret_cast<uintptr_t>(c + i) & 15) != 0; ++i) c[i] = rgb[i % 3];
    alignas(16) float pat[12];  // the pattern from this phase on: 4 pixels in 3 vectors
    for (int k = 0; k < 12; ++k) pat[k] = rgb[(i + size_t(k)) % 3];
    const __m128 v0 = _mm_load_ps(pat), v1 = _mm_load_ps(pat + 4), v2 = _mm_load_ps(pat + 8);
    for (; i + 12 <= end; i += 12) {
      _mm_stream_ps(c + i, v0);
      _mm_stream_ps(c + i + 4, v1);
      _mm_stream_ps(c + i + 8, v2);
    }
  }
#endif
  if (i == 0) {
    for (size_t p = 0; p < n; ++p) {
      c[3 * p] = rgb[0];
      c[3 * p + 1] = rgb[1];
      c[3 * p + 2] = rgb[2];
    }
    return;
  }
  for (; i < end; ++i) c[i] = rgb[i % 3];
}

// The frame clear of one tile (glClear of depth to 1 and color to the background, for the
// tile's samples only), right before the tile rasterizes: its rows are then in cache, and the
// clear is as parallel as the back end. Tiles cover the frame, so every sample is cleared
// once. drawn: some triangle is binned to the tile. Without one, no sample's depth is read
// (a color frame's depth buffer is not returned), so depth is not cleared, and the color is
// streamed to memory.
void clear_tile(Frame& f, int x0, int y0, int x1, int y1, bool drawn) {
  const size_t S = size_t(f.samples), W = size_t(f.width), n = (size_t(x1) - size_t(x0)) * S;
  if (f.clear_depth_in_tiles && drawn)
    for (int y = y0; y < y1; ++y) std::fill_n(f.depth + (size_t(y) * W + size_t(x0)) * S, n, 1.0f);
  if (f.clear_color_in_tiles) {
    const glm::vec3 bg = f.scene->image.background;
    const float rgb[3] = {bg.r, bg.g, bg.b};
    for (int y = y0; y < y1; ++y) fill_rgb(f.color.data() + 3 * (size_t(y) * W + size_t(x0)) * S, n, rgb, !drawn);
#if defined(__SSE2__)
    if (!drawn) _mm_sfence();  // streamed stores are weakly ordered: complete them before the tile is done
#endif
  }
}

void back_end_tile(Frame& f, int tile_index, uint64_t& fragments) {
  const int tx = tile_index % f.tiles_x, ty = tile_index / f.tiles_x;
  TileRaster tr{f, tx * f.tile, ty * f.tile, std::min(f.width, (tx + 1) * f.tile), std::min(f.height, (ty + 1) * f.tile)};
  size_t binned = 0;
  for (const Chunk& ch : f.chunks) binned += ch.tile_start[size_t(tile_index) + 1] - ch.tile_start[size_t(tile_index)];
  clear_tile(f, tr.tx0, tr.ty0, tr.tx1, tr.ty1, binned > 0);
  // Skipping occluded triangles changes nothing but the overdraw count (fragments before the
  // depth test), so hierarchical z is off when that is asked, and without a depth test.
  tr.use_hiz = f.opt.visibility == scene::Visibility::ZBuffer && !(f.aovs & kAovOverdraw);
  if (f.deferred) {
    // Deferred when every triangle is in the fast state and their areas add up to more than
    // kDeferredOverdraw layers of the tile (else shading as they come is cheaper). Either way
    // the image is the same; only the speed differs.
    const double tile_px = double(tr.tx1 - tr.tx0) * double(tr.ty1 - tr.ty0);
    const float enough = f.opt.deferred == DeferredTiles::Always ? -1.0f : float(kDeferredOverdraw * tile_px);
    float area = 0;  // pixels, each triangle's area capped at its box's part in the tile (summed by the front end)
    bool all_fast = true;
    size_t count = 0;
    for (const Chunk& ch : f.chunks) {
      const uint32_t b = ch.tile_start[size_t(tile_index)], e = ch.tile_start[size_t(tile_index) + 1];
      if (e == b) continue;
      count += e - b;
      area += ch.tile_area[size_t(tile_index)];
      all_fast = all_fast && !ch.tile_slow[size_t(tile_index)];
    }
    if (all_fast && count > 0 && area > enough) {
      std::vector<TileRaster::Slot> slots;
      slots.reserve(count);
      for (const Chunk& ch : f.chunks) {
        const uint32_t b = ch.tile_start[size_t(tile_index)], e = ch.tile_start[size_t(tile_index) + 1];
        for (uint32_t i = b; i < e; ++i) slots.push_back({&ch, &ch.tris[uint32_t(ch.bins[i] & 0xffffffffu)]});
      }
      double trend = 0;  // Σ (index - mean) · nearest depth: < 0 when later triangles lie nearer
      const double mid = 0.5 * double(slots.size() - 1);
      for (size_t i = 0; i < slots.size(); ++i) {
        const TriRecord& r = *slots[i].r;
        trend += (double(i) - mid) * double(std::min({r.z[0], r.z[1], r.z[2]}));
      }
      std::vector<uint8_t> alive;
      tr.run_deferred(slots, f.tri_ids.get(), alive, trend < 0);
      fragments = tr.fragments;
      return;
    }
  }
  for (const Chunk& ch : f.chunks) {
    const uint32_t b = ch.tile_start[size_t(tile_index)], e = ch.tile_start[size_t(tile_index) + 1];
    for (uint32_t i = b; i < e; ++i) tr.run(ch, ch.tris[uint32_t(ch.bins[i] & 0xffffffffu)]);
  }
  fragments = tr.fragments;
}

// The back end of a depth pass over one tile: the tile's DepthTris in drawing order.
void depth_back_end_tile(Frame& f, int tile_index, uint64_t& fragments) {
  const int tx = tile_index % f.tiles_x, ty = tile_index / f.tiles_x;
  TileRaster tr{f, tx * f.tile, ty * f.tile, std::min(f.width, (tx + 1) * f.tile), std::min(f.height, (ty + 1) * f.tile)};
  uint32_t* const ids = f.object_out ? f.object_out->data() : nullptr;
  // The returned image: every tile cleared here, right before it is drawn (in cache, parallel).
  for (int y = tr.ty0; y < tr.ty1; ++y) std::fill_n(f.depth + size_t(y) * size_t(f.width) + size_t(tr.tx0), tr.tx1 - tr.tx0, 1.0f);
  uint64_t kernel_fragments = 0;
  for (const Chunk& ch : f.chunks) {
    const uint32_t b = ch.tile_start[size_t(tile_index)], e = ch.tile_start[size_t(tile_index) + 1];
    for (uint32_t i = b; i < e; ++i) {
      if (f.depth_kernel) {
        // Small triangles in the AVX2 kernel's loop, up to the first it leaves to run_depth_tri.
        i = detail::depth_tile_avx2(ch.depth_tris.data(), ch.bins.data(), i, e, tr.tx0, tr.ty0, tr.tx1, tr.ty1,
                                    f.depth, size_t(f.width), ids, &kernel_fragments);
        if (i == e) break;
      }
      tr.run_depth_tri(ch.depth_tris[uint32_t(ch.bins[i] & 0xffffffffu)], ids);
    }
  }
  fragments = tr.fragments + kernel_fragments;
}

RasterStats sum_stats(const Frame& f) {
  RasterStats st;
  for (const Chunk& c : f.chunks) {
    st.primitives += c.stats.primitives;
    st.clipped += c.stats.clipped;
    st.culled += c.stats.culled;
    st.setup += c.stats.setup;
    st.bin_entries += c.stats.bin_entries;
  }
  st.fragments = f.fragments;
  return st;
}

void render_frame(Frame& f) {
  const RasterScene& s = *f.scene;
  CGPIPE_CHECK(f.opt.tile_size >= 8 && f.opt.tile_size <= 64);
  const float aspect = float(f.width) / float(f.height);
  if (!f.custom_view) {
    f.view_from_world = s.camera.view_from_world();
    f.clip_from_world = s.camera.clip_from_view(aspect) * f.view_from_world;
  }
  f.eye = s.camera.eye;
  f.depth_kernel = detail::depth_box_kernel_available();
  f.reflection = f.opt.reflection == scene::Reflection::Phong ? Reflection::Phong : Reflection::BlinnPhong;
  f.viewport = {0, 0, float(f.width), float(f.height), 0, 1};
  f.volume.guard_x = 1.0f + 2.0f * kGuardBandPixels / float(f.width);
  f.volume.guard_y = 1.0f + 2.0f * kGuardBandPixels / float(f.height);
  f.tile = f.opt.tile_size;
  f.tile_shift = std::has_single_bit(unsigned(f.tile)) ? std::countr_zero(unsigned(f.tile)) : -1;
  f.tiles_x = (f.width + f.tile - 1) / f.tile;
  f.tiles_y = (f.height + f.tile - 1) / f.tile;
  f.sample_pos = msaa_sample_positions(f.samples);
  f.sample_lo = f.sample_hi = f.sample_pos[0];
  for (const glm::ivec2& sp : f.sample_pos) {
    f.sample_lo = glm::min(f.sample_lo, sp);
    f.sample_hi = glm::max(f.sample_hi, sp);
  }

  if (!f.depth_only && f.shadows != scene::Shadows::None) {
    f.shadow_light = shadow_lights(s);
    f.shadow_bit.assign(s.lights.size(), -1);
    for (size_t j = 0; j < f.shadow_light.size(); ++j) f.shadow_bit[size_t(f.shadow_light[j])] = int(j);
    if (f.shadows == scene::Shadows::Volume || f.shadows == scene::Shadows::Planar) {
      // The stencil techniques count against the camera's depth (and, planar, the visible
      // object) at this frame's resolution: a depth pre-pass.
      DepthPassOptions dp;
      dp.cull_backfaces = f.opt.cull_backfaces;
      dp.want_object = f.shadows == scene::Shadows::Planar;
      DepthImage cam = render_depth(s, f.clip_from_world, f.width, f.height, dp);
      f.masks = f.shadows == scene::Shadows::Volume ? shadow_volume_masks(s, f.clip_from_world, cam)
                                                    : planar_shadow_masks(s, f.clip_from_world, cam);
    }
  }
  // What each mesh's material asks of the back end, and whether tiles may be deferred: known
  // before the front end, which sums each tile's triangle areas for that choice.
  if (!f.depth_only) {
    f.mesh_state.resize(s.meshes.size());
    for (size_t m = 0; m < s.meshes.size(); ++m) {
      MeshState& ms = f.mesh_state[m];
      const RasterMesh& mesh = s.meshes[m];
      // (vertex_shading fills the stream's tangents exactly when the mesh has them.)
      const bool has_tangents = !mesh.tangents.empty() && !mesh.positions.empty();
      ms.mesh = &mesh;
      ms.material = &s.materials[size_t(mesh.material)];
      ms.surface = surface_of(*ms.material);
      ms.object = mesh.object;
      if (ms.material->normal_map && !ms.material->normal_map->empty() && has_tangents) {
        ms.bump = ms.material->normal_map.get();
        ms.normal_map = true;
      } else if (ms.material->bump_map && !ms.material->bump_map->empty() && has_tangents) {
        ms.bump = ms.material->bump_map.get();
      }
      ms.env = ms.material->environment && s.environment.has_value();
      ms.env_weight = ms.material->reflect > 0.0f ? ms.material->reflect : 1.0f;
      ms.rich = f.shadows != scene::Shadows::None || ms.bump || ms.env;
      // Only the attributes this state reads (positions: Phong and the depth AOV; normals:
      // Phong and the normal AOV; uvs: textures).
      const bool phong = f.opt.shading == scene::Shading::Phong;
      ms.need_pos = phong || ms.rich || (f.aovs & kAovDepth);
      ms.need_nrm = phong || ms.rich || (f.aovs & kAovNormal);
      ms.textured = ms.material->kd_map && !ms.material->kd_map->empty();
      ms.need_uv = ms.textured || ms.bump;
      ms.fast = !ms.rich && !ms.textured;
    }
  }
  // Deferred tiles need the fast state frame-wide (one sample, color only, z-buffer, flat or
  // Gouraud); back_end_tile decides per tile.
  f.fast_state = !f.depth_only && f.samples == 1 && f.aovs == 0 && f.want_color &&
                 f.opt.visibility == scene::Visibility::ZBuffer && f.opt.shading != scene::Shading::Phong;
  f.deferred = f.fast_state && f.opt.deferred != DeferredTiles::Never &&
               std::any_of(f.mesh_state.begin(), f.mesh_state.end(), [](const MeshState& m) { return m.fast; });

  FramePoolAccess::take(f);
  vertex_stage(f);
  // Depth passes and the z-buffer draw in the scene's order (draw_order's, not stored).
  f.scene_order = f.depth_only || f.opt.visibility == scene::Visibility::ZBuffer;
  if (f.scene_order) {
    f.mesh_first.assign(1, 0);
    for (const RasterMesh& m : s.meshes) f.mesh_first.push_back(f.mesh_first.back() + m.num_triangles());
    f.num_prims = int64_t(f.mesh_first.back());
  } else {
    f.order = draw_order(s, f.opt.visibility, f.view_from_world, f.pieces);
    f.num_prims = int64_t(f.order.size());
  }
  const int64_t num_chunks = (f.num_prims + kChunk - 1) / kChunk;
  f.chunks.resize(size_t(num_chunks));
  parallel_for(num_chunks, 1, [&](int64_t b, int64_t e) {
    for (int64_t c = b; c < e; ++c) f.depth_only ? depth_front_end_chunk(f, c) : front_end_chunk(f, c);
  });
  if (!f.depth_only) {
    vertex_shading(f);
  }

  const size_t npix = size_t(f.width) * size_t(f.height);
  f.clear_color_in_tiles = f.want_color && !s.environment;
  if (f.want_color) {
    f.color.reset_uninitialized(f.width * f.samples, f.height, 3);  // every sample is written below or by clear_tile
    float* const c = f.color.data();
    if (s.environment) {
      // The background shows the environment along each pixel center's view ray.
      const glm::mat4 world_from_clip = glm::inverse(f.clip_from_world);
      const int S = f.samples;
      parallel_for(f.height, 4, [&](int64_t yb, int64_t ye) {
        for (int y = int(yb); y < int(ye); ++y)
          for (int x = 0; x < f.width; ++x) {
            const float nx = 2.0f * (x + 0.5f) / float(f.width) - 1.0f, ny = 2.0f * (y + 0.5f) / float(f.height) - 1.0f;
            glm::vec4 a = world_from_clip * glm::vec4(nx, ny, -1.0f, 1.0f);
            glm::vec4 b = world_from_clip * glm::vec4(nx, ny, 1.0f, 1.0f);
            glm::vec3 e = scene::sample_environment(*s.environment, glm::vec3(b) / b.w - glm::vec3(a) / a.w);
            float* dst = c + 3 * ((size_t(y) * size_t(f.width) + size_t(x)) * size_t(S));
            for (int k = 0; k < S; ++k) {
              dst[3 * k] = e.r;
              dst[3 * k + 1] = e.g;
              dst[3 * k + 2] = e.b;
            }
          }
      });
    }
  }
  f.clear_depth_in_tiles = !f.depth_only;
  if (f.depth_only) {
    f.depth_out.resize(npix * size_t(f.samples));  // uninitialized: depth_back_end_tile clears every tile
    f.depth = f.depth_out.data();
  } else {
    f.depth_buf.reset_uninitialized(f.width * f.samples, f.height, 1);
    f.depth = f.depth_buf.data();
  }
  if (f.aovs & kAovDepth) f.aov_depth.reset(f.width, f.height, 1, std::numeric_limits<float>::infinity());
  if (f.aovs & kAovNormal) f.aov_normal.reset(f.width, f.height, 3, 0.0f);
  if (f.aovs & kAovAlbedo) f.aov_albedo.reset(f.width, f.height, 3, 0.0f);
  if (f.aovs & kAovOverdraw) f.aov_overdraw.reset(f.width, f.height, 1, 0.0f);
  if (f.aovs & kAovOrder) f.aov_order.reset(f.width, f.height, 1, -1.0f);
  if (f.object_out) f.object_out->assign(npix, 0u);
  if (f.deferred && f.tri_ids_size != npix) {
    f.tri_ids.reset(new uint32_t[npix]);
    f.tri_ids_size = npix;
  }

  const int num_tiles = f.tiles_x * f.tiles_y;
  std::vector<uint64_t> tile_fragments(size_t(num_tiles), 0);
  parallel_for(num_tiles, 1, [&](int64_t b, int64_t e) {
    for (int64_t t = b; t < e; ++t) {
      if (f.depth_only)
        depth_back_end_tile(f, int(t), tile_fragments[size_t(t)]);
      else
        back_end_tile(f, int(t), tile_fragments[size_t(t)]);
      if (f.opt.progress) f.opt.progress->add(1);
    }
  });
  for (uint64_t v : tile_fragments) f.fragments += v;
  f.stats = sum_stats(f);
  FramePoolAccess::give(f);
}


void move_aovs(Frame& f, RasterImage& out) {
  out.depth = std::move(f.aov_depth);
  out.normal = std::move(f.aov_normal);
  out.albedo = std::move(f.aov_albedo);
  out.overdraw = std::move(f.aov_overdraw);
  out.order = std::move(f.aov_order);
}

// SSAA resolve: each pixel is a weighted mean of the sub-pixel samples around its center
// (box: the samples inside the pixel; tent: radius 1 pixel, weight (1-|dx|)(1-|dy|);
// Gaussian: sigma 0.5 pixel, truncated at 1.5 pixel).
ImageF resolve_ssaa(const ImageF& hi, int width, int height, glm::ivec2 g, scene::AaFilter filter) {
  ImageF out = ImageF::uninitialized(width, height, 3);  // every pixel is written below
  const int hw = width * g.x, hh = height * g.y;
  const float radius = filter == scene::AaFilter::Box ? 0.5f : filter == scene::AaFilter::Tent ? 1.0f : 1.5f;
  parallel_for(height, 8, [&](int64_t b, int64_t e) {
    for (int y = int(b); y < int(e); ++y)
      for (int x = 0; x < width; ++x) {
        const float cx = x + 0.5f, cy = y + 0.5f;
        int sx0 = std::max(0, int(std::floor((cx - radius) * g.x))), sx1 = std::min(hw - 1, int(std::ceil((cx + radius) * g.x)));
        int sy0 = std::max(0, int(std::floor((cy - radius) * g.y))), sy1 = std::min(hh - 1, int(std::ceil((cy + radius) * g.y)));
        glm::vec3 acc(0);
        float wsum = 0;
        for (int sy = sy0; sy <= sy1; ++sy)
          for (int sx = sx0; sx <= sx1; ++sx) {
            float dx = (sx + 0.5f) / g.x - cx, dy = (sy + 0.5f) / g.y - cy;
            float w;
            if (filter == scene::AaFilter::Box) {
              w = (sx / g.x == x && sy / g.y == y) ? 1.0f : 0.0f;
            } else if (filter == scene::AaFilter::Tent) {
              w = std::max(0.0f, 1.0f - std::fabs(dx)) * std::max(0.0f, 1.0f - std::fabs(dy));
            } else {
              w = (std::fabs(dx) <= radius && std::fabs(dy) <= radius) ? std::exp(-(dx * dx + dy * dy) / (2 * 0.25f)) : 0.0f;
            }
            if (w <= 0) continue;
            const float* c = &hi.data()[3 * (size_t(sy) * size_t(hw) + size_t(sx))];
            acc += w * glm::vec3(c[0], c[1], c[2]);
            wsum += w;
          }
        acc /= wsum;
        float* d = out.pixel(x, y);
        d[0] = acc.r;
        d[1] = acc.g;
        d[2] = acc.b;
      }
  });
  return out;
}

}  // namespace

DepthImage render_depth(const RasterScene& scene, const glm::mat4& clip_from_world, int width, int height,
                        const DepthPassOptions& opt) {
  DepthImage out;
  render_depth_into(out, scene, clip_from_world, width, height, opt);
  return out;
}

void render_depth_into(DepthImage& out, const RasterScene& scene, const glm::mat4& clip_from_world, int width,
                       int height, const DepthPassOptions& opt) {
  check_image_size(width, height, 1);
  RasterOptions ro;
  ro.cull_backfaces = opt.cull_backfaces;
  ro.shading = scene::Shading::Gouraud;
  Frame f{&scene, ro, width, height, 1};
  f.want_color = false;
  f.depth_only = true;
  f.custom_view = true;
  f.view_from_world = glm::mat4(1.0f);
  f.clip_from_world = clip_from_world;
  f.cull_front = opt.cull_frontfaces;
  f.offset_factor = opt.offset_factor;
  f.offset_units = opt.offset_units;
  f.depth_out = std::move(out.depth);  // its storage, when large enough, is drawn into again
  out.width = width;
  out.height = height;
  if (opt.want_object) {
    f.object_out = &out.object;
  } else {
    out.object.clear();
  }
  render_frame(f);
  out.depth = std::move(f.depth_out);
}

RasterImage render_raster(const RasterScene& scene, const RasterOptions& opt, int width, int height) {
  check_image_size(width, height, 3);
  if (opt.aa.method != scene::AaMethod::None && (opt.aa.samples < 1 || opt.aa.samples > 64))
    fail("render.aa.samples must be in 1..64 (got {})", opt.aa.samples);
  RasterImage out;
  const bool ssaa = opt.aa.method == scene::AaMethod::Ssaa && opt.aa.samples > 1;
  const bool msaa = opt.aa.method == scene::AaMethod::Msaa && opt.aa.samples > 1;
  // Shadow maps and shadow textures are seen from the lights: built once for all passes.
  std::optional<ShadowMaps> maps;
  std::optional<ShadowTextures> textures;
  const glm::mat4 camera_clip =
      scene.camera.clip_from_view(float(width) / float(height)) * scene.camera.view_from_world();
  if (opt.shadows == scene::Shadows::Map || (opt.aovs & kAovShadowMap))
    maps = ShadowMaps::build(scene, camera_clip, scene.shadow_map);
  if (opt.shadows == scene::Shadows::Projective) textures = ShadowTextures::build(scene, camera_clip, scene.shadow_map);
  if (maps && (opt.aovs & kAovShadowMap)) out.shadowmap = maps->debug_image();
  auto setup = [&](Frame& f) {
    f.shadows = opt.shadows;
    f.maps = maps ? &*maps : nullptr;
    f.textures = textures ? &*textures : nullptr;
  };
  if (!ssaa && !msaa) {
    Frame f{&scene, opt, width, height, 1};
    setup(f);
    f.aovs = opt.aovs;
    render_frame(f);
    out.color = std::move(f.color);
    out.stats = f.stats;
    move_aovs(f, out);
    return out;
  }
  if (ssaa) {
    glm::ivec2 g = ssaa_grid(opt.aa.samples);
    check_image_size(int64_t(width) * g.x, int64_t(height) * g.y, 3);
    Frame f{&scene, opt, width * g.x, height * g.y, 1};
    setup(f);
    render_frame(f);
    out.color = resolve_ssaa(f.color, width, height, g, opt.aa.filter);
    out.stats = f.stats;
  } else {
    Frame f{&scene, opt, width, height, opt.aa.samples};
    setup(f);
    render_frame(f);
    out.color.reset_uninitialized(width, height, 3);  // every pixel is written below
    const int S = opt.aa.samples;
    parallel_for(height, 8, [&](int64_t yb, int64_t ye) {  // box resolve, rows in parallel
      for (size_t p = size_t(yb) * size_t(width); p < size_t(ye) * size_t(width); ++p) {
        glm::vec3 acc(0);
        for (int s = 0; s < S; ++s) {
          const float* c = &f.color.data()[3 * (p * size_t(S) + size_t(s))];
          acc += glm::vec3(c[0], c[1], c[2]);
        }
        acc /= float(S);
        out.color.data()[3 * p] = acc.r;
        out.color.data()[3 * p + 1] = acc.g;
        out.color.data()[3 * p + 2] = acc.b;
      }
    });
    out.stats = f.stats;
  }
  if (opt.aovs & ~unsigned(kAovShadowMap)) {  // AOVs are point samples at pixel centers, from a pass without AA
    Frame a{&scene, opt, width, height, 1};
    setup(a);
    a.aovs = opt.aovs;
    a.want_color = false;
    render_frame(a);
    move_aovs(a, out);
  }
  return out;
}

}  // namespace cgpipe::raster
