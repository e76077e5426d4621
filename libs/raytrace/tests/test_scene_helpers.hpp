// Scenes for the ray tracer tests, written as JSON (the loader is the scene module's).
#pragma once

#include <string>

#include "cgpipe/scene/scene_loader.hpp"

namespace cgpipe::raytrace::testing {

inline scene::Scene scene_from_json(const std::string& text) {
  scene::LoadOptions lo;
  lo.allow_files = false;
  return scene::load_scene_text(text, lo);
}

}  // namespace cgpipe::raytrace::testing
