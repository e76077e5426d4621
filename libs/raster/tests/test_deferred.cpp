// Deferred tiles (RasterOptions::deferred) against the forward pipeline as the reference:
// bit-identical colors for stacks of quads drawn back to front and front to back, coincident
// surfaces (depth ties: the first drawn must win, as with a strict-less depth test),
// interpenetrating tilted triangles, a sphere, flat and Gouraud, one and two threads; and the
// fragment count shows the deferred path (and its reversed visibility pass) was taken.
#include <gtest/gtest.h>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/texture.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;

RasterImage render(const scene::Scene& s, RasterOptions opt) {
  RasterScene rs(s);
  return render_raster(rs, opt, s.image.width, s.image.height);
}

// n screen-filling quads of distinct colors, each followed by a coincident twin of another
// color (a tie at every pixel), ordered back to front or front to back; plus tilted
// triangles crossing them and a sphere.
scene::Scene layered_scene(bool back_to_front, uint64_t seed) {
  scene::Scene s = base_scene(150, 100);
  s.camera.eye = {0, 0, 3};
  Pcg32 rng(seed);
  auto uni = [&](float lo = 0.0f, float hi = 1.0f) { return lo + (hi - lo) * rng.uniform_float(); };
  auto material = [&](glm::vec3 kd) {
    s.materials.push_back({.name = "m" + std::to_string(s.materials.size()), .ka = kd, .kd = kd});
    return int(s.materials.size() - 1);
  };
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    const float z = back_to_front ? -2.0f + 0.3f * float(i) : -0.5f - 0.3f * float(i);
    const mesh::IndexedMesh q = quad_mesh({-4, -3, z}, {4, -3, z}, {4, 3, z}, {-4, 3, z});
    s.objects.push_back(object_of(q, material({uni(), uni(), uni()})));
    s.objects.push_back(object_of(q, material({uni(), uni(), uni()})));  // its twin
  }
  for (int t = 0; t < 20; ++t) {
    mesh::IndexedMesh m;
    for (int k = 0; k < 3; ++k)
      m.positions.push_back({uni(-1.5f, 1.5f), uni(-1.2f, 1.2f), uni(-2.2f, 0.0f)});
    m.add_face({0, 1, 2});
    m.normals.binding = mesh::Binding::PerVertex;
    for (int k = 0; k < 3; ++k) m.normals.values.push_back(glm::normalize(glm::vec3(uni(-1, 1), uni(-1, 1), 1)));
    s.objects.push_back(object_of(m, material({uni(), uni(), uni()})));
  }
  s.objects.push_back(object_of(geodesic_sphere(3, 0.4f), material({0.9f, 0.8f, 0.2f}),
                                xform3d::translate({0.3f, -0.2f, -0.9f})));
  return s;
}

TEST(DeferredTiles, SameImageAsForwardShading) {
  for (bool b2f : {true, false})
    for (auto shading : {scene::Shading::Gouraud, scene::Shading::Flat})
      for (bool cull : {true, false}) {
        const scene::Scene s = layered_scene(b2f, b2f ? 11 : 12);
        RasterOptions fwd;
        fwd.shading = shading;
        fwd.cull_backfaces = cull;
        fwd.tile_size = 16;
        fwd.deferred = DeferredTiles::Never;
        RasterOptions def = fwd;
        def.deferred = DeferredTiles::Always;
        RasterOptions aut = fwd;
        aut.deferred = DeferredTiles::Auto;
        const RasterImage a = render(s, fwd);
        RasterImage b, c;
        {
          ThreadLimit one(1);
          b = render(s, def);
        }
        {
          ThreadLimit two(2);
          c = render(s, aut);
        }
        EXPECT_TRUE(a.color == b.color) << "b2f " << b2f << " shading " << int(shading) << " cull " << cull;
        EXPECT_TRUE(a.color == c.color) << "b2f " << b2f << " shading " << int(shading) << " cull " << cull;
        // Back to front, the reversed visibility pass meets the nearest quads first and
        // hierarchical z skips the others: far fewer fragments rasterized.
        if (b2f) EXPECT_LT(2 * b.stats.fragments, a.stats.fragments);
      }
}

// A tile holding a textured triangle (not the fast state) is drawn forward; the image is the
// same as with deferred tiles off.
TEST(DeferredTiles, MixedTilesFallBackToForward) {
  scene::Scene s = layered_scene(true, 13);
  scene::Material tex{.name = "checker", .kd = glm::vec3(0.8f)};
  tex.kd_map = std::make_shared<const scene::Texture>(scene::checker_texture(64, 8, glm::vec3(1), glm::vec3(0.1f)));
  s.materials.push_back(tex);
  s.objects.push_back(object_of(quad_mesh({-0.5f, -0.5f, -0.2f}, {0.2f, -0.5f, -0.2f}, {0.2f, 0.2f, -0.2f},
                                          {-0.5f, 0.2f, -0.2f}),
                                int(s.materials.size() - 1)));
  RasterOptions fwd;
  fwd.deferred = DeferredTiles::Never;
  RasterOptions def = fwd;
  def.deferred = DeferredTiles::Always;
  EXPECT_TRUE(render(s, fwd).color == render(s, def).color);
}

}  // namespace
}  // namespace cgpipe::raster
