// Golden images of the raster pipeline (tests/golden/raster/NAME.png + NAME.json rule),
// one per feature, rendered from the built-in showcase with --set-style overrides; each
// reference was looked at before it was committed. CGPIPE_BLESS=1 regenerates them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "golden.hpp"

namespace cgpipe::raster {
namespace {

Image8 render_showcase(std::vector<std::string> sets, unsigned aov = 0) {
  sets.insert(sets.begin(), {"image.width=160", "image.height=120", "render.aa.method=none"});
  scene::Scene s = scene::showcase_scene(sets);
  RasterScene rs(s);
  RasterOptions opt = RasterOptions::from_settings(s.render);
  opt.aovs = aov;
  RasterImage img = render_raster(rs, opt, s.image.width, s.image.height);
  if (aov == kAovOverdraw) {
    ImageF v(img.overdraw.width(), img.overdraw.height(), 1);
    for (size_t i = 0; i < v.size(); ++i) v.data()[i] = img.overdraw.data()[i] / 4.0f;
    return to_8bit(v);
  }
  QuantizeOptions q;
  q.encoding = s.output.encoding;
  return to_8bit(img.color, q);
}

struct Case {
  const char* name;
  std::vector<std::string> sets;
};

TEST(Golden, RasterFeatures) {
  const std::vector<Case> cases = {
      {"flat", {"render.shading=flat"}},
      {"gouraud", {"render.shading=gouraud"}},
      {"phong_blinn", {"render.shading=phong", "render.reflection=blinn-phong"}},
      {"phong_phong", {"render.shading=phong", "render.reflection=phong"}},
      {"scanline", {"render.rasterizer=scanline"}},
      {"no_cull_two_sided", {"render.cull_backfaces=false", "camera.eye=[0.5, 0.4, 1.2]", "camera.target=[0, 0, -1]"}},
      {"msaa4", {"render.aa.method=msaa", "render.aa.samples=4"}},
      {"ssaa4_tent", {"render.aa.method=ssaa", "render.aa.samples=4", "render.aa.filter=tent"}},
      {"ssaa16_gaussian", {"render.aa.method=ssaa", "render.aa.samples=16", "render.aa.filter=gaussian"}},
      {"painter", {"render.visibility=painter"}},
      {"bsp", {"render.visibility=bsp", "render.shading=flat"}},
      {"ortho", {"camera.projection=orthographic", "camera.ortho_height=6"}},
      {"srgb", {"output.encoding=srgb"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    expect_golden(render_showcase(c.sets), std::string("raster/") + c.name);
  }
  expect_golden(render_showcase({}, kAovOverdraw), "raster/overdraw");
}

}  // namespace
}  // namespace cgpipe::raster
