// The scene camera's matrices: core's gluLookAt / gluPerspective / glOrtho equivalents.
#include "cgpipe/scene/camera.hpp"

#include <glm/geometric.hpp>

#include <cmath>

#include "cgpipe/core/camera.hpp"
#include "cgpipe/core/error.hpp"

namespace cgpipe::scene {

glm::mat4 Camera::view_from_world() const { return look_at(eye, target, up); }

glm::mat4 Camera::clip_from_view(float aspect) const {
  if (projection == Projection::Perspective) return perspective(fov_y, aspect, near, far);
  float h = 0.5f * ortho_height, w = h * aspect;
  return orthographic(-w, w, -h, h, near, far);
}

glm::mat4 Camera::clip_from_world(float aspect) const {
  return clip_from_view(aspect) * view_from_world();
}

glm::vec3 Camera::forward() const { return glm::normalize(target - eye); }

namespace {
bool finite3(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

void validate(const Camera& c) {
  if (!finite3(c.eye)) fail("camera 'eye' must be finite");
  if (!finite3(c.target)) fail("camera 'target' must be finite");
  if (!finite3(c.up)) fail("camera 'up' must be finite");
  glm::dvec3 d = glm::dvec3(c.target) - glm::dvec3(c.eye);
  if (glm::length(d) == 0.0) fail("camera 'eye' and 'target' coincide");
  glm::dvec3 u(c.up);
  if (glm::length(u) == 0.0) fail("camera 'up' is zero");
  if (glm::length(glm::cross(glm::normalize(d), glm::normalize(u))) < 1e-6)
    fail("camera 'up' is parallel to the viewing direction");
  if (!std::isfinite(c.near) || !std::isfinite(c.far)) fail("camera 'near' and 'far' must be finite");
  if (c.projection == Projection::Perspective) {
    if (!(c.fov_y > 0.0f && c.fov_y < 180.0f)) fail("camera 'fov_y' must be in (0, 180), found {}", c.fov_y);
    if (!(c.near > 0.0f)) fail("camera 'near' must be > 0 for a perspective camera, found {}", c.near);
    if (!(c.far > c.near)) fail("camera 'far' must be > 'near' ({} <= {})", c.far, c.near);
  } else {
    if (!(c.ortho_height > 0.0f) || !std::isfinite(c.ortho_height))
      fail("camera 'ortho_height' must be > 0, found {}", c.ortho_height);
    if (!(c.far > c.near)) fail("camera 'far' must be > 'near' ({} <= {})", c.far, c.near);
  }
}

}  // namespace cgpipe::scene
