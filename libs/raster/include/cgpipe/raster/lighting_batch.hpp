// Gouraud's per-vertex work of the vertex stage (pipeline.cpp's vertex_shading) for a run of
// vertices: the world normal (normal matrix, normalized) and evaluate_lighting for the front
// side and, when asked, the back side (flipped normal). An AVX2 path lights eight vertices per
// step, chosen at run time when the CPU has it and the frame's exponents are ones power()
// takes exactly (0, 1 or an integer up to 256); it evaluates the lighting equation term by
// term in evaluate_lighting's order without FMA, lane masks in place of its branches, so both
// paths give bit-identical results (tested: test_lighting_batch.cpp).
#pragma once

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

#include "cgpipe/raster/lighting.hpp"
#include "cgpipe/raster/vertex_batch.hpp"

namespace cgpipe::raster {

struct VertexLighting {
  SurfaceMaterial material;
  std::span<const LightSource> lights;
  Reflection reflection = Reflection::BlinnPhong;
  glm::vec3 eye{0.0f};
  glm::mat3 normal_from_object{1.0f};
};

// For the vertices i in [0, n) with used[i] != 0: normal_out[i] = normalize(normal_from_object ·
// normals[i]) (0 for a zero normal), front[i] = evaluate_lighting at (world[i], normal_out[i]),
// and back[i] (when back is not null) with -normal_out[i]. Other entries are left as they are.
void light_vertices(const VertexLighting& l, const glm::vec3* world, const glm::vec3* normals, const uint8_t* used,
                    size_t n, glm::vec3* normal_out, LightingResult* front, LightingResult* back,
                    VertexPath path = VertexPath::Auto);
// Whether the AVX2 path would be taken for l (CPU and exponents).
bool light_vertices_simd(const VertexLighting& l);

}  // namespace cgpipe::raster
