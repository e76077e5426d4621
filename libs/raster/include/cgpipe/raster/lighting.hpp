// The lighting equation of every renderer: OpenGL 1.x fixed-function lighting (SPEC.md
// section 3; "OpenGL 2.1 specification", section 2.14.1 "Lighting"; Phong 1975, Blinn 1977):
//   I = ke + ka·La + Σ att·spot·s·(kd·Ld·max(n·l, 0) + ks·Ls·spec)
// One function, used by flat, Gouraud and Phong shading and by the ray tracers.
#pragma once

#include <glm/vec3.hpp>

#include <span>
#include <vector>

#include "cgpipe/scene/light.hpp"

namespace cgpipe::raster {

enum class LightType { Ambient, Point, Directional, Spot };

// One light in world space. `direction` (directional, spot) is where the light travels and
// must be unit length; cos_cutoff = cos(cutoff) (cutoff 180: the spot is a point light).
struct LightSource {
  LightType type = LightType::Point;
  glm::vec3 position{0};
  glm::vec3 direction{0, 0, -1};
  glm::vec3 diffuse{1};   // Ld (ambient lights: their color, added to La)
  glm::vec3 specular{1};  // Ls
  glm::vec3 attenuation{1, 0, 0};  // a0, a1, a2: att = 1 / (a0 + a1 d + a2 d²)
  float cos_cutoff = -1;  // -1: no cone
  float exponent = 0;
};

enum class Reflection { Phong, BlinnPhong };

struct SurfaceMaterial {
  glm::vec3 ka{0.2f}, kd{0.8f}, ks{0.0f}, ke{0.0f};
  float shininess = 0;
};

// The equation split where a kd_map enters: I = unmodulated + t ⊙ modulated, with
// modulated = ka·La + Σ att·spot·s·kd·Ld·max(n·l,0) (what the texture color t multiplies)
// and unmodulated = ke + Σ att·spot·s·ks·Ls·spec.
struct LightingResult {
  glm::vec3 modulated{0};
  glm::vec3 unmodulated{0};
  glm::vec3 total(glm::vec3 t = glm::vec3(1)) const { return unmodulated + t * modulated; }
};

struct LightingInput {
  glm::vec3 position;  // the surface point (world)
  glm::vec3 normal;    // unit shading normal (flipped already for back faces)
  glm::vec3 eye;       // the eye position (local viewer: v = normalize(eye - position))
};

// Evaluates the equation. `shadow`, when non-empty, holds s_i per light (1 = lit); ambient
// lights are never shadowed. spec = 0 where n·l <= 0; pow(0, 0) = 1.
LightingResult evaluate_lighting(const LightingInput& in, const SurfaceMaterial& m,
                                 std::span<const LightSource> lights, Reflection reflection,
                                 std::span<const float> shadow = {});

// The scene's lights in the form the equation reads (cos of the spot cutoff precomputed;
// ambient lights carry their color in `diffuse`).
LightSource to_light_source(const scene::Light& light);
std::vector<LightSource> to_light_sources(std::span<const scene::Light> lights);

}  // namespace cgpipe::raster
