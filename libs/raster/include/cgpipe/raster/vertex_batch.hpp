// The vertex stage's transform of a run of vertices (pipeline.cpp's vertex_stage): object ->
// world (with the divide by w) -> clip, the clip outcode, and for vertices inside the view
// volume with a finite w the window position the front end uses (fixed point x, y, depth
// clamped to [0, 1], 1 / w). An AVX2 path does eight vertices per step, chosen at run time
// when the CPU has AVX2; it evaluates every expression in the scalar path's order without
// FMA, so both give bit-identical results (tested: test_vertex_batch.cpp).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/raster/homogeneous_clip.hpp"

namespace cgpipe::raster {

struct VertexTransform {
  glm::mat4 world_from_object{1.0f}, clip_from_world{1.0f};
  Viewport viewport;
  ClipVolume volume;
};

struct WindowVertex {
  int32_t x, y;  // fixed point (to_fixed)
  float z;       // window depth clamped to [0, 1]
  float inv_w;
};

// Outputs for vertices [0, n): world, clip, outcode, win_ok (outcode 0 and w finite) and, where
// win_ok, win (elsewhere win is unspecified).
struct VertexOutputs {
  glm::vec3* world;
  glm::vec4* clip;
  uint8_t* outcode;
  uint8_t* win_ok;
  WindowVertex* win;
};

enum class VertexPath { Auto, Scalar };

// Transforms positions[0, n) into out; Auto takes the AVX2 path when the CPU has it.
void transform_vertices(const VertexTransform& t, const glm::vec3* positions, size_t n, const VertexOutputs& out,
                        VertexPath path = VertexPath::Auto);
bool vertex_simd_available();

}  // namespace cgpipe::raster
