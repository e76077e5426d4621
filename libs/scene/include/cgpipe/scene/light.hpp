// Light sources of the OpenGL 1.x fixed-function model (SPEC.md section 3, "Lighting"):
// ambient, point, directional and spot lights with constant/linear/quadratic attenuation
// and a spot cone (glLightfv: GL_POSITION, GL_SPOT_DIRECTION, GL_SPOT_CUTOFF,
// GL_SPOT_EXPONENT, GL_*_ATTENUATION; OpenGL 2.1 spec section 2.14.1).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>

namespace cgpipe::scene {

enum class LightType { Ambient, Point, Directional, Spot };

struct Light {
  LightType type = LightType::Point;
  // Ambient lights: their `color` (La; summed over all ambient lights). Zero for the others.
  glm::vec3 ambient{0.0f};
  // Ld and Ls. `color` sets both, "diffuse"/"specular" set them apart. Default white;
  // zero for ambient lights.
  glm::vec3 diffuse{1.0f};
  glm::vec3 specular{1.0f};
  glm::vec3 position{0.0f};                // point and spot lights, world space
  glm::vec3 direction{0.0f, 0.0f, -1.0f};  // directional and spot: UNIT vector, where the
                                           // light travels (so l = -direction)
  glm::vec3 attenuation{1.0f, 0.0f, 0.0f};  // [a0, a1, a2]: att = 1 / (a0 + a1 d + a2 d^2)
  float cutoff = 180.0f;  // spot half-angle in degrees: 180 (a point light) or in [0, 90]
  float exponent = 0.0f;  // spot exponent in [0, 128]

  bool is_positional() const { return type == LightType::Point || type == LightType::Spot; }
  // A spot light whose cutoff is 180 behaves exactly as a point light.
  bool has_cone() const { return type == LightType::Spot && cutoff < 180.0f; }
};

// att for a light at distance d: 1 / (a0 + a1 d + a2 d^2) for point and spot lights, 1 for
// directional and ambient ones.
inline float light_attenuation(const Light& light, float d) {
  if (!light.is_positional()) return 1.0f;
  const glm::vec3& a = light.attenuation;
  return 1.0f / (a.x + a.y * d + a.z * d * d);
}

// The spot factor for unit l (surface point toward the light): 1 without a cone, else
// max(-l·direction, 0)^exponent inside the cone (angle between -l and direction at most
// cutoff), 0 outside. 0^0 = 1 (exponent 0 gives 1 inside the cone).
inline float spot_factor(const Light& light, const glm::vec3& l) {
  if (!light.has_cone()) return 1.0f;
  float c = -glm::dot(l, light.direction);
  float cos_cutoff = std::cos(light.cutoff * 0.017453292519943295f);
  if (c < cos_cutoff) return 0.0f;
  if (light.exponent == 0.0f) return 1.0f;
  return std::pow(c > 0.0f ? c : 0.0f, light.exponent);
}

}  // namespace cgpipe::scene
