// render_depth (the depth passes of the shadow techniques): depth values against the
// window-space plane equation, glPolygonOffset against its definition, object ids, culling.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::object_of;
using testing::quad_mesh;

// An orthographic view down -z over [-1, 1]^2, near 0.5, far 4.5 (eye at z = 2.5).
glm::mat4 ortho_view() {
  return glm::ortho(-1.0f, 1.0f, -1.0f, 1.0f, 0.5f, 4.5f) *
         glm::lookAt(glm::vec3(0, 0, 2.5f), glm::vec3(0), glm::vec3(0, 1, 0));
}

TEST(DepthPass, DepthIsTheWindowPlaneAndIdsNameTheNearestObject) {
  scene::Scene s = base_scene(32, 32);
  // A tilted quad z = 0.25 x covering the view, and a small quad in front of it.
  s.objects.push_back(object_of(quad_mesh({-2, -2, -0.5f}, {2, -2, 0.5f}, {2, 2, 0.5f}, {-2, 2, -0.5f})));
  s.objects.push_back(object_of(quad_mesh({-0.25f, -0.25f, 1}, {0.25f, -0.25f, 1}, {0.25f, 0.25f, 1}, {-0.25f, 0.25f, 1})));
  RasterScene rs(s);
  DepthImage d = render_depth(rs, ortho_view(), 32, 32, {.want_object = true});
  ASSERT_EQ(d.depth.size(), 32u * 32u);
  ASSERT_EQ(d.object.size(), 32u * 32u);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      // Pixel center in NDC, world x; eye depth 2.5 - z; window depth (d - near) / (far - near).
      float wx = (x + 0.5f) / 16.0f - 1.0f, wy = (y + 0.5f) / 16.0f - 1.0f;
      bool small = std::fabs(wx) < 0.25f && std::fabs(wy) < 0.25f;
      float z = small ? 1.0f : 0.25f * wx;
      float expect = (2.5f - z - 0.5f) / 4.0f;
      EXPECT_NEAR(d.at(x, y), expect, 2e-6f) << x << "," << y;
      EXPECT_EQ(d.object[size_t(y) * 32 + size_t(x)], small ? 2u : 1u);
    }
}

TEST(DepthPass, PolygonOffsetAddsFactorTimesSlopePlusUnits) {
  scene::Scene s = base_scene(16, 16);
  s.objects.push_back(object_of(quad_mesh({-2, -2, -0.5f}, {2, -2, 0.5f}, {2, 2, 0.5f}, {-2, 2, -0.5f})));
  RasterScene rs(s);
  DepthImage a = render_depth(rs, ortho_view(), 16, 16, {});
  DepthImage b = render_depth(rs, ortho_view(), 16, 16, {.offset_factor = 2.0f, .offset_units = 1000.0f});
  // Window depth changes by -0.25 / 4 per world x unit, world x by 2/16 per pixel: |dz/dx|
  // = 0.25 / 4 / 8 per pixel; dz/dy = 0.
  const double slope = 0.25 / 4.0 / 8.0;
  const double o = 2.0 * slope + 1000.0 * 0x1p-24;
  for (size_t i = 0; i < a.depth.size(); ++i) EXPECT_NEAR(double(b.depth[i]) - a.depth[i], o, 1e-6);
}

TEST(DepthPass, CullingFrontOrBackFaces) {
  scene::Scene s = base_scene(8, 8);
  // Counter-clockwise seen from +z (the eye): a front face.
  s.objects.push_back(object_of(quad_mesh({-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0})));
  RasterScene rs(s);
  DepthImage front = render_depth(rs, ortho_view(), 8, 8, {.cull_backfaces = true});
  DepthImage none = render_depth(rs, ortho_view(), 8, 8, {.cull_frontfaces = true});
  for (float v : front.depth) EXPECT_NEAR(v, 0.5f, 1e-6f);
  for (float v : none.depth) EXPECT_EQ(v, 1.0f);
  EXPECT_TRUE(none.object.empty());
}

}  // namespace
}  // namespace cgpipe::raster
