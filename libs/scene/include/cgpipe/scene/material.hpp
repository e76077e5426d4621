// Surface materials: the OpenGL fixed-function material (glMaterialfv: ambient, diffuse,
// specular, emission, shininess; OpenGL 2.1 spec 2.14.1, defaults there) plus the texture
// maps and the Whitted ray tracer's reflect / transmit / ior (SPEC.md section 3).
#pragma once

#include <glm/vec3.hpp>

#include <memory>
#include <string>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/scene/texture.hpp"

namespace cgpipe::scene {

struct Material {
  std::string name;
  glm::vec3 ka{0.2f};        // OpenGL defaults (SPEC section 3)
  glm::vec3 kd{0.8f};
  glm::vec3 ks{0.0f};
  glm::vec3 emission{0.0f};  // ke
  float shininess = 0.0f;    // >= 0 (0^0 = 1); not capped at OpenGL's 128

  // Diffuse texture: multiplies ka and kd (not ks, not ke). Null when absent. Its texels are
  // linear (decoded at load when kd_map_encoding is srgb).
  std::shared_ptr<const Texture> kd_map;
  Encoding kd_map_encoding = Encoding::Linear;
  Sampler sampler;  // "wrap" (default repeat, as OpenGL) and "filter" (default trilinear)

  // Bump mapping: a height map (its red channel, in [0, 1]) whose gradient over the surface,
  // times bump_scale (heights in object-space units per unit of height value), tilts the
  // shading normal; or a tangent-space normal map (RGB = (n + 1) / 2, +z out of the surface,
  // OpenGL / Mikktspace convention, y up the v direction). Null when absent; a normal map
  // wins when both are given.
  std::shared_ptr<const Texture> bump_map;
  float bump_scale = 1.0f;
  std::shared_ptr<const Texture> normal_map;
  // Displacement mapping: the height map's red channel times displacement_scale moves the
  // tessellated surface along its normal before visibility.
  std::shared_ptr<const Texture> displacement_map;
  float displacement_scale = 0.05f;

  float reflect = 0.0f;   // Whitted weights in [0, 1]
  float transmit = 0.0f;
  float ior = 1.5f;       // > 0
  // Whitted only: split `transmit` by the exact dielectric Fresnel reflectance F of `ior`
  // (reflected ray transmit·F more, refracted ray transmit·(1 − F)); false: SPEC's fixed
  // weights. The path tracer's glass always uses Fresnel.
  bool fresnel = false;
  bool environment = false;  // reflect the scene's environment cube map (issue 5)
};

}  // namespace cgpipe::scene
