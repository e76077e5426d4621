// Viewing and projection matrices, exactly OpenGL's (gluLookAt, gluPerspective, glOrtho,
// glFrustum, glViewport + glDepthRange): "OpenGL Programming Guide" (the red book),
// appendix "Homogeneous Coordinates and Transformation Matrices". Camera looks down -z;
// clip -> NDC in [-1,1]^3 -> window with depth in [0,1] (SPEC.md section 1).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace cgpipe {

// view_from_world for an eye at `eye` looking at `target` with `up` roughly up (gluLookAt).
// eye == target, or up parallel to the viewing direction, throws cgpipe::Error.
glm::mat4 look_at(glm::vec3 eye, glm::vec3 target, glm::vec3 up);

// clip_from_view, perspective with vertical field of view `fov_y_degrees` in (0, 180),
// aspect = width / height > 0, 0 < near < far (gluPerspective). Bad values throw.
glm::mat4 perspective(float fov_y_degrees, float aspect, float near, float far);
// clip_from_view for the view volume [left,right] x [bottom,top] x [-near,-far] (glOrtho);
// left != right, bottom != top, near != far, all finite, else cgpipe::Error.
glm::mat4 orthographic(float left, float right, float bottom, float top, float near, float far);
// clip_from_view for the perspective frustum whose near-plane window is
// [left,right] x [bottom,top] at distance near, 0 < near < far (glFrustum).
glm::mat4 frustum(float left, float right, float bottom, float top, float near, float far);

// A window rectangle in pixels and its depth range (glViewport, glDepthRange).
struct Viewport {
  float x = 0, y = 0, width = 0, height = 0;
  float depth_near = 0, depth_far = 1;
};
// window_from_ndc: x_w = x + (x_ndc + 1) width / 2, y_w = y + (y_ndc + 1) height / 2,
// z_w = depth_near + (z_ndc + 1) (depth_far - depth_near) / 2.
glm::mat4 window_from_ndc(const Viewport& vp);

// A clip-space point to window coordinates (perspective divide, then the viewport map).
// w must be non-zero (clip first).
inline glm::vec3 window_from_clip(const Viewport& vp, glm::vec4 clip) {
  float inv_w = 1.0f / clip.w;
  return {vp.x + (clip.x * inv_w + 1.0f) * 0.5f * vp.width,
          vp.y + (clip.y * inv_w + 1.0f) * 0.5f * vp.height,
          vp.depth_near + (clip.z * inv_w + 1.0f) * 0.5f * (vp.depth_far - vp.depth_near)};
}

}  // namespace cgpipe
