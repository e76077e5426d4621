// Which lights cast shadows (shadows.hpp); the techniques are in shadow_*.cpp.
#include "cgpipe/raster/shadows.hpp"

namespace cgpipe::raster {

std::vector<int> shadow_lights(const RasterScene& scene) {
  std::vector<int> out;
  for (size_t i = 0; i < scene.lights.size() && out.size() < size_t(kMaxShadowLights); ++i)
    if (scene.lights[i].type != LightType::Ambient) out.push_back(int(i));
  return out;
}

}  // namespace cgpipe::raster
