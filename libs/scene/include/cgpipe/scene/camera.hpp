// The scene camera of SPEC.md section 3: an eye looking at a target (gluLookAt) with a
// perspective (gluPerspective) or orthographic (glOrtho) projection. The matrices are core's
// OpenGL-exact ones (cgpipe/core/camera.hpp; the red book, appendix F).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace cgpipe::scene {

enum class Projection { Perspective, Orthographic };

struct Camera {
  glm::vec3 eye{0.0f, 1.0f, 4.0f};
  glm::vec3 target{0.0f, 0.0f, 0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  Projection projection = Projection::Perspective;
  float fov_y = 45.0f;        // perspective: full vertical field of view, degrees, in (0, 180)
  float ortho_height = 2.0f;  // orthographic: full height of the view volume (world units);
                              // width = height * aspect. Default 2 = glOrtho(-1, 1, ...)'s volume.
  float near = 0.1f;          // perspective: 0 < near < far; orthographic: near != far
  float far = 100.0f;

  // view_from_world = look_at(eye, target, up). Throws cgpipe::Error when eye == target or
  // up is parallel to the viewing direction.
  glm::mat4 view_from_world() const;
  // clip_from_view for aspect = width / height: perspective(fov_y, aspect, near, far) or
  // orthographic(-w/2, w/2, -h/2, h/2, near, far) with h = ortho_height, w = h * aspect.
  glm::mat4 clip_from_view(float aspect) const;
  // clip_from_view(aspect) * view_from_world().
  glm::mat4 clip_from_world(float aspect) const;
  // Unit viewing direction (target - eye, normalized): the camera's -z axis in world space.
  glm::vec3 forward() const;
};

// Throws cgpipe::Error naming the first bad field (non-finite values, eye == target, up
// parallel to the view direction, fov_y outside (0, 180), ortho_height <= 0, bad near/far).
void validate(const Camera& camera);

}  // namespace cgpipe::scene
