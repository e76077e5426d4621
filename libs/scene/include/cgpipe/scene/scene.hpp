// A scene as SPEC.md section 3 describes it: image and output settings, the camera, the
// render settings, lights, materials, and objects (meshes and analytic primitives placed by
// world_from_object), plus an optional environment cube map. Plain data: the renderers
// (raster, raytrace) read it, the loader (scene_loader.hpp) fills it.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"
#include "cgpipe/scene/camera.hpp"
#include "cgpipe/scene/light.hpp"
#include "cgpipe/scene/material.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::scene {

struct ImageSettings {
  int width = 800;   // check_image_size-valid, >= 1
  int height = 600;
  glm::vec3 background{0.05f, 0.05f, 0.08f};  // linear RGB where nothing is drawn
};

struct OutputSettings {
  Encoding encoding = Encoding::Linear;  // "linear": round(clamp(c) 255); "srgb"
};

enum class Renderer { Raster, Raytrace, Pathtrace };
enum class Shading { Flat, Gouraud, Phong };
enum class Reflection { Phong, BlinnPhong };
enum class Visibility { ZBuffer, Painter, Bsp };
enum class Shadows { None, Planar, Projective, Volume, Map };
enum class AaMethod { None, Ssaa, Msaa };
enum class AaFilter { Box, Tent, Gaussian };
// Coverage by edge functions (half-space) or by a scanline walk; both give the same pixels.
enum class RasterizerKind { Edge, Scanline };

struct AntiAliasing {
  AaMethod method = AaMethod::None;
  int samples = 4;  // samples per pixel, 1..64
  AaFilter filter = AaFilter::Box;
};

// "render.shadow_map" (SPEC is silent; cgpipe's keys): the depth maps of render.shadows "map"
// and the shadow textures of "projective". Offsets as glPolygonOffset(slope_bias, bias) while
// the map is drawn; pcf is the width in texels of the percentage-closer filter (1: none).
struct ShadowMapSettings {
  int size = 2048;         // texels per side, 16..16384
  int pcf = 3;             // odd, 1..15
  float bias = 2.0f;       // units of the depth resolution, >= 0
  float slope_bias = 1.5f; // times max |dz/dx|, |dz/dy|, >= 0
};

// "render": defaults as in SPEC section 3's example.
struct RenderSettings {
  Renderer renderer = Renderer::Raster;
  Shading shading = Shading::Gouraud;
  Reflection reflection = Reflection::BlinnPhong;
  Visibility visibility = Visibility::ZBuffer;
  bool cull_backfaces = true;
  Shadows shadows = Shadows::None;
  ShadowMapSettings shadow_map;
  AntiAliasing aa;
  RasterizerKind rasterizer = RasterizerKind::Edge;  // "rasterizer": "edge" | "scanline"
  int max_depth = 5;          // ray bounces, 0..64
  float min_weight = 0.001f;  // [0, 1]
  int spp = 64;               // path tracer samples per pixel, 1..65536
};

enum class ObjectKind { Mesh, Sphere, Plane, Box, Cylinder, Torus, Csg };
const char* object_kind_name(ObjectKind k);  // "mesh", "sphere", ...

// The exact description of an analytic primitive, in object space (monostate for meshes).
// Csg objects are ray traced only: their `mesh` is empty (the rasterizer refuses them).
using PrimitiveShape = std::variant<std::monostate, Sphere, Plane, Box, Cylinder, Torus, Csg>;

struct Object {
  ObjectKind kind = ObjectKind::Mesh;
  // The object's frame: "transform" list composed last-listed-first, or "matrix".
  glm::mat4 world_from_object{1.0f};
  // Index into Scene::materials (0 = the default material).
  int material = 0;
  // The geometry to rasterize, in object space: triangles only, faces counter-clockwise
  // from outside; `normals` always present (from the file, normalized, else SPEC's vertex
  // normals: normalized sum of incident unit face normals); `uvs` where the source has them
  // (always for primitives). Attributes may be PerVertex or PerCorner: read them with
  // Attribute::at(corner, vertex). `face_materials`, when not empty, holds one Scene::materials
  // index per triangle (from an OBJ's MTL when the object names no material); when empty
  // every face uses `material`.
  mesh::IndexedMesh mesh;
  // Exact shape for the ray tracer (planes are infinite there; `mesh` holds the finite
  // stand-in of primitives.hpp).
  PrimitiveShape shape;
  int tessellation = kDefaultTessellation;  // level used for `mesh` (primitives)
  std::string source;  // mesh file path (meshes), for messages
  int line = 0;        // line of the object in the scene file (0 when built in code)
};

struct Scene {
  ImageSettings image;
  OutputSettings output;
  Camera camera;
  RenderSettings render;
  std::vector<Light> lights;
  // materials[0] is "default" (OpenGL's defaults), unless the file defines a material of
  // that name, which then takes index 0; the file's other materials follow in file order.
  std::vector<Material> materials{Material{.name = "default"}};
  std::vector<Object> objects;
  std::optional<Environment> environment;
  std::string path;  // scene file ("" for built-in scenes), for messages

  // Index of the material named `name`, or -1.
  int find_material(const std::string& name) const;
  float aspect() const { return float(image.width) / float(image.height); }
};

}  // namespace cgpipe::scene
