// The scenes of bench_raster (issue 4's cases a, b, e), shared with raster_profile (the
// callgrind driver), so the profiled frames are the benchmarked ones.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "cgpipe/scene/scene_loader.hpp"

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

}  // namespace cgpipe::bench
