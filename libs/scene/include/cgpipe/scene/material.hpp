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

  // Height maps for issue 5 (bump / displacement mapping); null when absent.
  std::shared_ptr<const Texture> bump_map;
  float bump_scale = 1.0f;
  std::shared_ptr<const Texture> displacement_map;
  float displacement_scale = 0.05f;

  float reflect = 0.0f;   // Whitted weights in [0, 1]
  float transmit = 0.0f;
  float ior = 1.5f;       // > 0
  bool environment = false;  // reflect the scene's environment cube map (issue 5)
};

}  // namespace cgpipe::scene
