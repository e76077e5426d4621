// Fuzz target: arbitrary bytes parsed and rendered as a drawing (SPEC.md section 4). Expected
// failures are cgpipe::Error; the image is capped small here so every input stays fast.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/json.hpp"
#include "cgpipe/raster2d/drawing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cgpipe;
  try {
    raster2d::Drawing d =
        raster2d::parse_drawing(json::parse(std::string_view(reinterpret_cast<const char*>(data), size)));
    if (d.width > 96) d.width = 96;
    if (d.height > 96) d.height = 96;
    if (d.shapes.size() > 64) d.shapes.resize(64);
    raster2d::render_drawing(d);
  } catch (const Error&) {
  }
  return 0;
}
