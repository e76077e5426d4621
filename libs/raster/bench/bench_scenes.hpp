// The scenes of bench_raster (issue 4's cases a, b, e) and bench_shadows' textured scene
// (c, s0, s1), shared with raster_profile (the callgrind driver), so the profiled frames are
// the benchmarked ones.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::bench {

inline constexpr int kWidth = 1920, kHeight = 1080;

inline mesh::IndexedMesh fill_quad(float z) {
  mesh::IndexedMesh m;
  m.positions = {{-50, -50, z}, {50, -50, z}, {50, 50, z}, {-50, 50, z}};
  m.add_face({0, 1, 2});
  m.add_face({0, 2, 3});
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values.assign(4, glm::vec3(0, 0, 1));
  return m;
}

// (a) 64 full-screen depth-tested quads, back to front or front to back.
inline scene::Scene fill_scene(bool back_to_front) {
  scene::Scene s;
  s.image.width = kWidth;
  s.image.height = kHeight;
  s.camera.eye = {0, 0, 1};
  s.camera.target = {0, 0, 0};
  s.lights.push_back({.type = scene::LightType::Directional, .direction = {0, 0, -1}});
  for (int i = 0; i < 64; ++i) {
    scene::Object o;
    o.mesh = fill_quad(back_to_front ? -10.0f + 0.1f * float(i) : -3.7f - 0.1f * float(i));
    s.objects.push_back(std::move(o));
  }
  return s;
}

// (b) a ~1M-triangle lit Gouraud sphere.
inline scene::Scene sphere_scene() {
  const std::vector<std::string> o{"image.width=1920", "image.height=1080", "render.shading=gouraud",
                                   "render.aa.method=none",
                                   "objects=[{\"sphere\": {\"radius\": 1.5}, \"tessellation\": 1000}]"};
  return scene::showcase_scene(o);
}

inline std::string bunny_path() { return std::string(CGPIPE_DATA_DIR) + "/bunny.obj"; }

// (e) the bunny, Gouraud (needs bunny_path() to exist).
inline scene::Scene bunny_scene() {
  return scene::scene_from_mesh(bunny_path(),
                                std::vector<std::string>{"image.width=1920", "image.height=1080", "render.shading=gouraud"});
}

// bench_shadows (c), (s0), (s1): // Four textured primitives and a box and cylinder on a textured floor; lights in the order
// ambient, directional, point (so the directional light is the first shadowing light).
inline constexpr const char* kTexturedScene = R"({
  "image": {"width": 1920, "height": 1080, "background": [0.06, 0.07, 0.1]},
  "camera": {"eye": [0.6, 3.2, 8.5], "target": [0, 0.8, 0], "up": [0, 1, 0],
             "projection": "perspective", "fov_y": 42, "near": 0.1, "far": 30},
  "render": {"shading": "phong", "reflection": "blinn-phong", "aa": {"method": "none"}},
  "lights": [
    {"type": "ambient", "color": [0.1, 0.1, 0.12]},
    {"type": "directional", "direction": [-0.4, -1, -0.3], "color": [0.55, 0.55, 0.6]},
    {"type": "point", "position": [3, 5, 4], "color": [1.0, 0.92, 0.8], "attenuation": [1, 0.02, 0.005]}
  ],
  "materials": {
    "floor": {"ka": [0.8, 0.8, 0.8], "kd": [0.8, 0.8, 0.8], "ks": [0.25, 0.25, 0.25], "shininess": 24},
    "red":   {"ka": [0.8, 0.3, 0.25], "kd": [0.85, 0.3, 0.25], "ks": [0.7, 0.7, 0.7], "shininess": 80},
    "gold":  {"ka": [0.7, 0.6, 0.3], "kd": [0.85, 0.7, 0.3], "ks": [0.9, 0.8, 0.5], "shininess": 48},
    "blue":  {"ka": [0.3, 0.4, 0.8], "kd": [0.3, 0.45, 0.85], "ks": [0.5, 0.5, 0.6], "shininess": 32}
  },
  "objects": [
    {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor", "tessellation": 64},
    {"sphere": {"center": [-2.3, 1.0, 0.2], "radius": 1.0}, "material": "red", "tessellation": 270},
    {"torus": {"center": [0, 0, 0], "axis": [0, 0, 1], "major": 0.8, "minor": 0.28}, "material": "gold",
     "tessellation": 270, "transform": [{"translate": [0.3, 1.08, 0.9]}, {"rotate": {"axis": [0, 1, 0], "angle": -30}}]},
    {"sphere": {"center": [2.5, 0.9, -0.6], "radius": 0.9}, "material": "blue", "tessellation": 270},
    {"box": {"min": [-0.6, 0, -0.6], "max": [0.6, 1.2, 0.6]}, "material": "gold", "tessellation": 128,
     "transform": [{"translate": [0.2, 0, -2.2]}, {"rotate": {"axis": [0, 1, 0], "angle": 28}}]},
    {"cylinder": {"base": [0, 0, 0], "axis": [0, 1, 0], "radius": 0.45, "height": 1.6}, "material": "blue",
     "tessellation": 128, "transform": [{"translate": [-0.2, 0, 2.6]}]}
  ]
})";

inline scene::Scene textured_scene() {
  scene::Scene s = scene::load_scene_text(kTexturedScene, scene::LoadOptions{.path = "", .allow_files = false});
  auto tex = std::make_shared<const scene::Texture>(
      scene::checker_texture(1024, 64, glm::vec3(0.85f, 0.85f, 0.8f), glm::vec3(0.2f, 0.22f, 0.25f)));
  for (scene::Material& m : s.materials) {
    m.kd_map = tex;
    m.sampler = {scene::Wrap::Repeat, scene::Filter::Trilinear};
  }
  return s;
}

// The directional light's map: orthographic along the light, fit to a sphere around the
// non-plane meshes' world bounds (the floor is clipped at the map's edges, as a fit to the
// view volume would clip it).
inline glm::mat4 directional_clip_from_world(const raster::RasterScene& rs, glm::vec3 direction) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const raster::RasterMesh& m : rs.meshes) {
    if (m.is_plane()) continue;
    for (const glm::vec3& p : m.positions) {
      glm::vec4 w = m.world_from_object * glm::vec4(p, 1.0f);
      lo = glm::min(lo, glm::vec3(w) / w.w);
      hi = glm::max(hi, glm::vec3(w) / w.w);
    }
  }
  const glm::vec3 c = 0.5f * (lo + hi);
  const float r = 0.5f * glm::length(hi - lo) * 1.2f;
  const glm::vec3 d = glm::normalize(direction);
  const glm::vec3 up = std::abs(d.y) > 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::ortho(-r, r, -r, r, 0.1f * r, 3.0f * r) * glm::lookAt(c - 2.0f * r * d, c, up);
}

}  // namespace cgpipe::bench
