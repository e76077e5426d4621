// Fuzz target: arbitrary bytes as a .bpt Bezier patch file (bezier_patch.hpp), read and
// tessellated (uniform and adaptive, welded). Bad input must end in cgpipe::Error.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/geometry/bezier_patch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;
  try {
    std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto patches = cgpipe::geometry::read_bpt(text);
    if (patches.size() > 64) return 0;
    cgpipe::geometry::tessellate_patches(patches, {.level = 3}).check();
    cgpipe::geometry::tessellate_patches(patches, {.tolerance = 0.05, .max_level = 8}).check();
  } catch (const cgpipe::Error&) {
  }
  return 0;
}
