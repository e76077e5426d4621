// Fuzz target: arbitrary bytes loaded as a scene file (SPEC.md section 3) from memory, with
// file references refused (a scene from bytes touches no file). Expected failures are
// cgpipe::Error. Images and tessellations are bounded by the loader's own limits; the
// default tessellation keeps each primitive small enough for a fuzzing rate.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/scene/scene_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cgpipe;
  if (size > 1 << 16) return 0;
  try {
    scene::Scene s = scene::load_scene_text(std::string_view(reinterpret_cast<const char*>(data), size),
                                            {.path = "fuzz.json", .allow_files = false});
    // Touch what a renderer would read first.
    for (const scene::Object& o : s.objects) o.mesh.check();
    (void)s.camera.clip_from_world(s.aspect());
  } catch (const Error&) {
  }
  return 0;
}
