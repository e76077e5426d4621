// A driver for profiling the raster pipeline under callgrind (instruction counts are
// repeatable on a loaded machine, wall times are not): renders one of bench_raster's scenes
// a few times and prints a hash of the float colour image, so an optimisation can be checked
// to leave the output bit for bit unchanged.
//   bench_raster_profile CASE [frames (1) [threads (1) [width height]]]
//   (CGPIPE_DEFERRED=never|always overrides RasterOptions::deferred)
//   CASE: a (fill back to front), f (fill front to back), b (1M-tri sphere), e (bunny),
//         d (depth-only 2048² pass of the sphere through an orthographic light view),
//         c (bench_shadows' textured Phong scene), m (its shadow maps: ShadowMaps::build),
//         p (that scene with shadow maps, PCF 3x3), s (bench_shadows' (s0): its depth-only
//         2048² pass from the directional light, polygon offset 1.5 / 2)
#include <glm/gtc/matrix_transform.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "bench_scenes.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"

namespace {

uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cgpipe;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s a|f|b|e|d [frames [threads [width height]]]\n", argv[0]);
    return 2;
  }
  const char which = argv[1][0];
  const int frames = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
  const int threads = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;
  const int width = argc > 5 ? std::atoi(argv[4]) : bench::kWidth;
  const int height = argc > 5 ? std::atoi(argv[5]) : bench::kHeight;
  scene::Scene s = which == 'a' || which == 'f'              ? bench::fill_scene(which == 'a')
                   : which == 'e'                            ? bench::bunny_scene()
                   : which == 'c' || which == 'm' || which == 'p' || which == 's' ? bench::textured_scene()
                                                             : bench::sphere_scene();
  ThreadLimit limit(threads);
  raster::RasterScene rs(s);
  uint64_t h = 0;
  raster::RasterStats st;
  raster::DepthImage d;  // depth cases: drawn into every frame
  for (int i = 0; i < frames; ++i) {
    if (which == 'm') {
      const raster::ShadowMaps maps =
          raster::ShadowMaps::build(rs, rs.camera.clip_from_world(float(width) / float(height)), rs.shadow_map);
      const ImageF dbg = maps.debug_image();
      h = fnv1a(dbg.data(), size_t(dbg.width()) * size_t(dbg.height()) * size_t(dbg.channels()) * sizeof(float));
    } else if (which == 'd' || which == 's') {
      const glm::mat4 light = which == 's' ? bench::directional_clip_from_world(rs, rs.lights[1].direction)
                                           : glm::ortho(-2.f, 2.f, -2.f, 2.f, 0.1f, 10.f) *
                                                 glm::lookAt(glm::vec3(2, 3, 2), glm::vec3(0), glm::vec3(0, 1, 0));
      raster::render_depth_into(d, rs, light, 2048, 2048, {.offset_factor = 1.5f, .offset_units = 2});
      if (i + 1 == frames) h = fnv1a(d.depth.data(), d.depth.size() * sizeof(float));  // the last frame: not profiled
    } else {
      raster::RasterOptions opt;
      opt.shading = which == 'c' || which == 'p' ? scene::Shading::Phong : scene::Shading::Gouraud;
      if (which == 'p') opt.shadows = scene::Shadows::Map;
      if (const char* d = std::getenv("CGPIPE_DEFERRED"))
        opt.deferred = std::string(d) == "never" ? raster::DeferredTiles::Never : raster::DeferredTiles::Always;
      raster::RasterImage img = raster::render_raster(rs, opt, width, height);
      h = fnv1a(img.color.data(), size_t(img.color.width()) * size_t(img.color.height()) * 3 * sizeof(float));
      st = img.stats;
    }
  }
  std::printf("case %c %dx%d: hash %016llx setup %llu bins %llu fragments %llu\n", which, width, height,
              static_cast<unsigned long long>(h), static_cast<unsigned long long>(st.setup),
              static_cast<unsigned long long>(st.bin_entries), static_cast<unsigned long long>(st.fragments));
  return 0;
}
