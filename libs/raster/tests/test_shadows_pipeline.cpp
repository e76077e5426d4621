// The four shadow techniques through render_raster (issue 5): a point under an occluder is
// shadowed and one outside it is lit, for every technique and light type; the same scene
// rendered with each technique agrees (volume, planar and projective exactly where they apply,
// the map within its resolution); golden images of the shadow and mapping examples.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <memory>
#include <string>

#include "cgpipe/image/quantize.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raster/shadows.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "cgpipe/scene/scene_loader.hpp"
#include "golden.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

// A unit box standing on the plane y = -1 and a light whose rays travel along (1, -1, 0)
// (directional) or come from (-3, 3, 0) above-left (point, spot): the shadow covers x in
// about [0.5, 2.5] on the floor (directional). The camera sees the floor at x = 1.5 and at
// x = -2.5 unobstructed.
scene::Scene occluder_scene(scene::LightType type) {
  scene::Scene s = testing::base_scene(160, 120);
  s.lights.clear();
  s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(0.1f), .diffuse = glm::vec3(0),
                      .specular = glm::vec3(0)});
  scene::Light l;
  l.type = type;
  l.direction = glm::normalize(glm::vec3(1, -1, 0));
  l.position = glm::vec3(-2, 2, 0);  // rays through the box top (y = 1) reach the floor beyond x = 0.5
  if (type == scene::LightType::Spot) l.cutoff = 80.0f;
  s.lights.push_back(l);
  s.camera.eye = {0.5f, 3.0f, 6.0f};
  s.camera.target = {0.5f, -1.0f, 0.0f};
  s.camera.fov_y = 50;
  scene::Object floor;
  floor.kind = scene::ObjectKind::Plane;
  scene::Plane plane{{0, -1, 0}, {0, 1, 0}};
  floor.shape = plane;
  floor.mesh = scene::tessellate(plane, scene::PlaneExtent{{0, -1, 0}, 20.0f}, 8);
  s.objects.push_back(std::move(floor));
  scene::Object box;
  box.kind = scene::ObjectKind::Box;
  scene::Box b{{-0.5f, -1.0f, -0.5f}, {0.5f, 1.0f, 0.5f}};
  box.shape = b;
  box.mesh = scene::tessellate(b);
  s.objects.push_back(std::move(box));
  s.render.shading = scene::Shading::Phong;
  return s;
}

glm::vec3 pixel_at(const RasterImage& img, const glm::mat4& clip_from_world, glm::vec3 p) {
  glm::vec4 c = clip_from_world * glm::vec4(p, 1.0f);
  int x = int((c.x / c.w * 0.5f + 0.5f) * float(img.color.width()));
  int y = int((c.y / c.w * 0.5f + 0.5f) * float(img.color.height()));
  const float* v = img.color.pixel(x, y);
  return {v[0], v[1], v[2]};
}

TEST(ShadowsPipeline, UnderTheOccluderShadowedOutsideLitForEveryTechniqueAndLight) {
  const scene::Shadows techniques[] = {scene::Shadows::Planar, scene::Shadows::Projective, scene::Shadows::Volume,
                                       scene::Shadows::Map};
  const scene::LightType types[] = {scene::LightType::Directional, scene::LightType::Point, scene::LightType::Spot};
  for (scene::LightType type : types) {
    scene::Scene s = occluder_scene(type);
    RasterScene rs(s);
    const glm::mat4 clip = s.camera.clip_from_view(s.aspect()) * s.camera.view_from_world();
    // Floor points: (1.5, -1, 0) is in the box's shadow for all three lights; (-2.5, -1, 0) is lit.
    const glm::vec3 under(1.5f, -1.0f, 0.0f), outside(-2.5f, -1.0f, 0.0f);
    RasterOptions none = RasterOptions::from_settings(s.render);
    RasterImage unshadowed = render_raster(rs, none, 160, 120);
    const glm::vec3 ambient = glm::vec3(0.2f * 0.1f);  // ka · La
    EXPECT_GT(pixel_at(unshadowed, clip, under).r, ambient.r + 0.05f) << "the light reaches the floor";
    for (scene::Shadows t : techniques) {
      SCOPED_TRACE(int(t) * 10 + int(type));
      RasterOptions o = none;
      o.shadows = t;
      RasterImage img = render_raster(rs, o, 160, 120);
      glm::vec3 u = pixel_at(img, clip, under), v = pixel_at(img, clip, outside);
      EXPECT_NEAR(u.r, ambient.r, 1e-5f) << "shadowed: ambient only";
      glm::vec3 lit = pixel_at(unshadowed, clip, outside);
      EXPECT_NEAR(v.r, lit.r, 1e-6f) << "lit: as without shadows";
    }
  }
}

double fraction_differing(const Image8& a, const Image8& b, int tol) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += std::abs(int(a.data()[i]) - int(b.data()[i])) > tol;
  return double(n) / double(a.size());
}

Image8 render_example(const std::string& file, std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"image.width=240", "image.height=160", "render.aa.method=none", "render.shadow_map.size=1024"});
  scene::Scene s = scene::load_scene(std::string(CGPIPE_DATA_DIR) + "/../../examples/" + file, sets);
  RasterScene rs(s);
  RasterImage img = render_raster(rs, RasterOptions::from_settings(s.render), s.image.width, s.image.height);
  return to_8bit(img.color);
}

TEST(ShadowsPipeline, TechniquesAgreeOnTheExampleScene) {
  Image8 volume = render_example("50-shadows/scene.json", {"render.shadows=volume"});
  Image8 map = render_example("50-shadows/scene.json", {"render.shadows=map"});
  Image8 none = render_example("50-shadows/scene.json", {"render.shadows=none"});
  // The map differs from the exact volumes only along shadow edges (PCF, texel size).
  EXPECT_LT(fraction_differing(volume, map, 24), 0.03);
  EXPECT_GT(fraction_differing(volume, none, 24), 0.10) << "the scene has shadows to compare";
}

// A lit, textured quad facing the camera (Phong), optionally height-mapped.
scene::Scene quad_scene(std::shared_ptr<const scene::Texture> bump, std::shared_ptr<const scene::Texture> disp,
                        float disp_scale) {
  scene::Scene s = testing::base_scene(64, 64);
  s.render.shading = scene::Shading::Phong;
  scene::Material m;
  m.kd = {0.7f, 0.5f, 0.3f};
  m.ks = glm::vec3(0.4f);
  m.shininess = 20;
  m.bump_map = std::move(bump);
  m.bump_scale = 3.0f;
  m.displacement_map = std::move(disp);
  m.displacement_scale = disp_scale;
  s.materials.push_back(m);
  s.objects.push_back(testing::object_of(testing::quad_mesh({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}), 1));
  return s;
}

std::shared_ptr<const scene::Texture> constant_texture(float v) {
  return std::make_shared<const scene::Texture>(ImageF(16, 16, 1, v));
}

TEST(MappingPipeline, ConstantBumpMapChangesNothing) {
  scene::Scene plain = quad_scene(nullptr, nullptr, 0);
  scene::Scene bumped = quad_scene(constant_texture(0.6f), nullptr, 0);
  RasterScene a(plain), b(bumped);
  ASSERT_FALSE(b.meshes[0].tangents.empty()) << "the bump-mapped mesh gets tangent frames";
  RasterOptions o = RasterOptions::from_settings(plain.render);
  o.aovs = kAovNormal;
  RasterImage ia = render_raster(a, o, 64, 64), ib = render_raster(b, o, 64, 64);
  ASSERT_EQ(ia.color.size(), ib.color.size());
  for (size_t i = 0; i < ia.color.size(); ++i) ASSERT_EQ(ia.color.data()[i], ib.color.data()[i]) << i;
  for (size_t i = 0; i < ia.normal.size(); ++i) ASSERT_EQ(ia.normal.data()[i], ib.normal.data()[i]) << i;
  // And a varying height map does change the shading (the test can fail).
  ImageF ramp(16, 16, 1);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) ramp.pixel(x, y)[0] = float((x * 7 + y * 3) % 16) / 15.0f;
  scene::Scene varied = quad_scene(std::make_shared<const scene::Texture>(ramp), nullptr, 0);
  RasterScene c(varied);
  RasterImage ic = render_raster(c, o, 64, 64);
  double diff = 0;
  for (size_t i = 0; i < ia.color.size(); ++i) diff += std::fabs(ia.color.data()[i] - ic.color.data()[i]);
  EXPECT_GT(diff / double(ia.color.size()), 1e-3);
}

TEST(MappingPipeline, ConstantDisplacementMovesTheSurfaceByExactlyThatAmount) {
  // Height 0.5 times scale 0.4 moves the quad 0.2 toward the eye (its normal is +z): the depth
  // AOV (eye distance along -z, eye at z = 4) drops from 4 to 3.8 at every covered pixel.
  scene::Scene flat = quad_scene(nullptr, nullptr, 0);
  scene::Scene moved = quad_scene(nullptr, constant_texture(0.5f), 0.4f);
  RasterScene a(flat), b(moved);
  EXPECT_GT(b.meshes[0].num_triangles(), a.meshes[0].num_triangles()) << "tessellated before displacing";
  RasterOptions o = RasterOptions::from_settings(flat.render);
  o.aovs = kAovDepth;
  RasterImage ia = render_raster(a, o, 64, 64), ib = render_raster(b, o, 64, 64);
  int covered = 0;
  for (size_t i = 0; i < ia.depth.size(); ++i) {
    const float da = ia.depth.data()[i], db = ib.depth.data()[i];
    if (!std::isfinite(da) || !std::isfinite(db)) continue;
    ++covered;
    EXPECT_NEAR(da, 4.0f, 1e-5f);
    EXPECT_NEAR(db, 3.8f, 1e-5f);
  }
  EXPECT_GT(covered, 500);
}

TEST(Golden, ShadowTechniquesAndMapping) {
  for (const char* t : {"planar", "projective", "volume", "map"}) {
    SCOPED_TRACE(t);
    expect_golden(render_example("50-shadows/scene.json", {std::string("render.shadows=") + t}),
                  std::string("raster/shadows_") + t);
  }
  expect_golden(render_example("51-mapping/scene.json", {"image.width=280", "image.height=150"}), "raster/mapping");
}

}  // namespace
}  // namespace cgpipe::raster
