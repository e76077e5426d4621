// Small scenes built in code for the raster tests: quads, a geodesic sphere, a jittered grid.
#pragma once

#include <glm/geometric.hpp>

#include <cmath>
#include <vector>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/scene.hpp"

namespace cgpipe::raster::testing {

inline mesh::IndexedMesh quad_mesh(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3) {
  mesh::IndexedMesh m;
  m.positions = {p0, p1, p2, p3};
  m.add_face({0, 1, 2});
  m.add_face({0, 2, 3});
  glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values = {n, n, n, n};
  m.uvs.binding = mesh::Binding::PerVertex;
  m.uvs.values = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return m;
}

// A closed convex mesh: the octahedron subdivided `levels` times, projected to the sphere.
inline mesh::IndexedMesh geodesic_sphere(int levels, float radius = 1.0f) {
  std::vector<glm::vec3> p = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<glm::uvec3> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::vector<glm::uvec3> g;
    for (auto t : f) {
      uint32_t m[3];
      for (int k = 0; k < 3; ++k) {
        p.push_back(glm::normalize(p[t[k]] + p[t[(k + 1) % 3]]));
        m[k] = uint32_t(p.size() - 1);
      }
      g.push_back({t[0], m[0], m[2]});
      g.push_back({m[0], t[1], m[1]});
      g.push_back({m[2], m[1], t[2]});
      g.push_back({m[0], m[1], m[2]});
    }
    f = g;
  }
  mesh::IndexedMesh out;
  for (auto& q : p) out.positions.push_back(q * radius);
  for (auto t : f) out.add_face({t[0], t[1], t[2]});
  out.normals.binding = mesh::Binding::PerVertex;
  for (auto& q : p) out.normals.values.push_back(glm::normalize(q));
  return out;
}

inline scene::Object object_of(mesh::IndexedMesh m, int material = 0, glm::mat4 world = glm::mat4(1.0f)) {
  scene::Object o;
  o.mesh = std::move(m);
  o.material = material;
  o.world_from_object = world;
  return o;
}

inline scene::Scene base_scene(int w, int h) {
  scene::Scene s;
  s.image.width = w;
  s.image.height = h;
  s.image.background = {0, 0, 0};
  s.camera.eye = {0, 0, 4};
  s.camera.target = {0, 0, 0};
  s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(0.2f), .diffuse = glm::vec3(0),
                      .specular = glm::vec3(0)});
  s.lights.push_back({.type = scene::LightType::Directional, .direction = glm::normalize(glm::vec3(-1, -1, -1))});
  return s;
}

// The scene rendered at its own image size.
inline RasterImage render(const scene::Scene& s, const RasterOptions& opt) {
  RasterScene rs(s);
  return render_raster(rs, opt, s.image.width, s.image.height);
}

}  // namespace cgpipe::raster::testing
