// Environment lookups: equirectangular and sphere maps, and the dispatch over the three
// kinds (texture.hpp). Seamless cube filtering is sample_seamless.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cgpipe/scene/texture.hpp"

namespace cgpipe::scene {

glm::vec2 equirect_coord(glm::vec3 d) {
  const float pi = std::numbers::pi_v<float>;
  float s = 0.5f + std::atan2(d.x, -d.z) / (2.0f * pi);
  float t = 0.5f + std::asin(std::clamp(d.y, -1.0f, 1.0f)) / pi;
  return {s, t};
}

glm::vec2 sphere_map_coord(glm::vec3 r) {
  float m = 2.0f * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0f) * (r.z + 1.0f));
  if (!(m > 0.0f)) return {1.0f, 0.5f};  // r = (0, 0, -1): the rim, any point of it
  return {r.x / m + 0.5f, r.y / m + 0.5f};
}

glm::vec3 sample_environment(const Environment& env, glm::vec3 direction, float lambda) {
  float len = glm::length(direction);
  if (!(len > 0.0f) || !std::isfinite(len)) return glm::vec3(0.0f);
  glm::vec3 d = direction / len;
  switch (env.kind) {
    case EnvironmentKind::Cube:
      return sample_seamless(env.cube, d, lambda);
    case EnvironmentKind::Equirect: {
      glm::vec2 st = equirect_coord(d);
      st.y = std::clamp(st.y, 0.0f, 1.0f);
      return sample(env.map, Sampler{Wrap::Repeat, Filter::Trilinear}, st, lambda);
    }
    case EnvironmentKind::Sphere:
      return sample(env.map, Sampler{Wrap::Clamp, Filter::Trilinear}, sphere_map_coord(d), lambda);
  }
  return glm::vec3(0.0f);
}

// TEMPORARY (being replaced by the seamless filter in this session): the per-face lookup.
glm::vec3 sample_seamless(const CubeMap& cube, glm::vec3 direction, float /*lambda*/) {
  return sample(cube, direction);
}

}  // namespace cgpipe::scene
