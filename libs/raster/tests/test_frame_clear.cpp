// Frame set-up: color and depth are allocated uninitialized and each tile clears its own
// samples (clear_tile). Checked against the definition of a cleared frame: every sample no
// triangle covers shows the background exactly, whatever the tile size, the frame size (tile
// rows not a multiple of the SIMD width), the anti-aliasing mode and the frame drawn before;
// the anti-aliasing resolves give the same image on one thread and on several. A RasterScene
// keeps a frame's working memory for the next (its frame pool): a frame after frames of other
// sizes, states and passes is the one a fresh RasterScene draws.
#include <gtest/gtest.h>

#include <cmath>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::geodesic_sphere;
using testing::object_of;

// A small sphere in the lower left: most tiles have no triangle.
scene::Scene small_sphere_scene(int w, int h, glm::vec3 background) {
  scene::Scene s = base_scene(w, h);
  s.image.background = background;
  glm::mat4 world(0.45f);
  world[3] = glm::vec4(-0.9f, -0.5f, 0.0f, 1.0f);
  s.objects.push_back(object_of(geodesic_sphere(3), 0, world));
  return s;
}

// A frame whose colors fill the whole image, drawn first so that the buffers the tested frame
// reuses from the heap hold other values.
void draw_full_frame(int w, int h) {
  scene::Scene s = base_scene(w, h);
  s.image.background = {0.9f, 0.1f, 0.3f};
  s.objects.push_back(object_of(geodesic_sphere(2, 3.0f)));
  RasterScene rs(s);
  RasterOptions opt;
  opt.cull_backfaces = false;
  const RasterImage img = render_raster(rs, opt, w, h);
  ASSERT_EQ(img.color.width(), w);
}

bool is_background(const float* c, glm::vec3 bg) { return c[0] == bg.r && c[1] == bg.g && c[2] == bg.b; }

TEST(FrameClear, UncoveredPixelsAreExactlyBackgroundForEveryTileSize) {
  const glm::vec3 bg(0.2f, 0.4f, 0.6f);
  for (glm::ivec2 size : {glm::ivec2(203, 117), glm::ivec2(130, 67), glm::ivec2(64, 64)}) {
    const scene::Scene s = small_sphere_scene(size.x, size.y, bg);
    RasterScene rs(s);
    // The pixels the sphere covers: finite depth AOV (a frame with AOVs takes the general loops).
    RasterOptions aov_opt;
    aov_opt.aovs = kAovDepth;
    draw_full_frame(size.x, size.y);
    const RasterImage ref = render_raster(rs, aov_opt, size.x, size.y);
    int64_t uncovered = 0, covered = 0;
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x) {
        if (std::isfinite(ref.depth.at(x, y))) {
          ++covered;
          continue;
        }
        ASSERT_TRUE(is_background(ref.color.pixel(x, y), bg)) << x << "," << y;
        ++uncovered;
      }
    EXPECT_GT(covered, 200);
    EXPECT_GT(uncovered, covered);
    for (int tile : {8, 16, 24, 64}) {
      RasterOptions opt;
      opt.tile_size = tile;
      draw_full_frame(size.x, size.y);
      const RasterImage img = render_raster(rs, opt, size.x, size.y);
      ASSERT_EQ(img.color.width(), size.x);
      EXPECT_TRUE(img.color == ref.color) << "tile " << tile << ", " << size.x << "x" << size.y;
    }
  }
}

TEST(FrameClear, AntiAliasedFramesClearEverySample) {
  const glm::vec3 bg(0.25f, 0.5f, 0.125f);  // sums of four and means by 4 are exact
  const int w = 150, h = 90;
  const scene::Scene s = small_sphere_scene(w, h, bg);
  RasterScene rs(s);
  RasterOptions aov_opt;
  aov_opt.aovs = kAovDepth;
  const RasterImage ref = render_raster(rs, aov_opt, w, h);
  for (scene::AaMethod method : {scene::AaMethod::Msaa, scene::AaMethod::Ssaa}) {
    RasterOptions opt;
    opt.aa.method = method;
    opt.aa.samples = 4;
    opt.aa.filter = scene::AaFilter::Box;
    draw_full_frame(w * 2, h * 2);
    const RasterImage img = render_raster(rs, opt, w, h);
    ASSERT_EQ(img.color.width(), w);
    // Pixels farther than one pixel from every covered pixel center have no covered sample.
    int64_t checked = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        bool near = false;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            near = near || (ref.depth.contains(x + dx, y + dy) && std::isfinite(ref.depth.at(x + dx, y + dy)));
        if (near) continue;
        ASSERT_TRUE(is_background(img.color.pixel(x, y), bg)) << int(method) << ": " << x << "," << y;
        ++checked;
      }
    EXPECT_GT(checked, w * h / 2);
    // The resolves run rows in parallel: the same image on one thread.
    RasterImage one;
    {
      ThreadLimit limit(1);
      one = render_raster(rs, opt, w, h);
    }
    EXPECT_TRUE(one.color == img.color) << int(method);
  }
}

// Two meshes (one with no triangle between them, so the scene order spans mesh boundaries in
// a chunk) at two sizes: every frame of a mixed sequence on one RasterScene is compared with
// the same frame drawn by a fresh RasterScene.
TEST(FrameClear, ReusedFramePoolDrawsWhatAFreshSceneDraws) {
  scene::Scene s = small_sphere_scene(203, 117, {0.2f, 0.4f, 0.6f});
  s.objects.push_back(object_of(mesh::IndexedMesh{}));
  glm::mat4 world(0.6f);
  world[3] = glm::vec4(0.7f, 0.3f, -0.5f, 1.0f);
  s.objects.push_back(object_of(geodesic_sphere(4), 0, world));
  RasterScene reused(s);
  struct Step {
    int w, h;
    RasterOptions opt;
  };
  std::vector<Step> steps;
  for (glm::ivec2 size : {glm::ivec2(203, 117), glm::ivec2(64, 300), glm::ivec2(203, 117)}) {
    RasterOptions gouraud, flat, two_sided, msaa, painter, aov;
    flat.shading = scene::Shading::Flat;
    two_sided.cull_backfaces = false;
    msaa.aa.method = scene::AaMethod::Msaa;
    msaa.aa.samples = 4;
    painter.visibility = scene::Visibility::Painter;
    aov.aovs = kAovDepth | kAovOrder;
    for (const RasterOptions& o : {gouraud, flat, two_sided, msaa, painter, aov, gouraud})
      steps.push_back({size.x, size.y, o});
  }
  for (size_t i = 0; i < steps.size(); ++i) {
    const Step& st = steps[i];
    if (i % 3 == 1) {  // a depth pass in between (render_depth takes the pool too)
      const DepthImage d = render_depth(reused, glm::mat4(0.5f), 97, 61, {});
      ASSERT_EQ(d.depth.size(), size_t(97 * 61));
    }
    const RasterImage a = render_raster(reused, st.opt, st.w, st.h);
    const RasterImage b = render_raster(RasterScene(s), st.opt, st.w, st.h);
    EXPECT_TRUE(a.color == b.color) << "step " << i;
    EXPECT_TRUE(a.depth == b.depth && a.order == b.order) << "step " << i;
    EXPECT_EQ(a.stats.setup, b.stats.setup) << "step " << i;
    EXPECT_EQ(a.stats.bin_entries, b.stats.bin_entries) << "step " << i;
    EXPECT_GT(a.stats.setup, 100u);
  }
}

}  // namespace
}  // namespace cgpipe::raster
