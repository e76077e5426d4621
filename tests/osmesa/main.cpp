// osmesa_agreement: cgpipe's raster pipeline against Mesa's OpenGL (llvmpipe through OSMesa),
// pixel by pixel; README.md states the agreement reached. Exit status 0 when every case is
// within its limits, 1 otherwise, 2 on an error.
#include <fmt/core.h>

#include <exception>

#include "cases.hpp"
#include "cgpipe/core/error.hpp"

int main() {
  try {
    cgpipe::osmesa::GlContext ctx(256, 256);
    fmt::print("OpenGL: {}, depth bits {}\n", ctx.renderer(), ctx.depth_bits());
    bool ok = cgpipe::osmesa::run_fixed_function(ctx);
    ok &= cgpipe::osmesa::run_cube_maps(ctx);
    ok &= cgpipe::osmesa::run_shadow_maps(ctx);
    fmt::print("{}\n", ok ? "all cases within limits" : "SOME CASES EXCEED THEIR LIMITS");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "osmesa_agreement: {}\n", e.what());
    return 2;
  }
}
