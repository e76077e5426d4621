// Whitted shading against analytic results: depth AOV vs the rasterizer's and vs the
// analytic sphere, refraction through a slab (lateral displacement), total internal
// reflection, shadow attenuation through a transmit 0.5 slab, ray counts on two mirrors
// cut by max_depth and min_weight, determinism for 1 vs 2 threads.
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/raster/lighting.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

using testing::scene_from_json;

glm::dvec3 jvec(const json::Value& v) {
  const auto& a = v.as_array();
  return {a[0].as_number(), a[1].as_number(), a[2].as_number()};
}
const json::Value& child(const json::Value& ray, size_t i) { return ray.find("children")->as_array().at(i); }

// The showcase at w x h, 4x supersampled, every material a 0.3 mirror (rays of every kind).
scene::Scene reflective_showcase(int w, int h) {
  scene::Scene s = scene::showcase_scene();
  s.image.width = w;
  s.image.height = h;
  s.render.aa = {scene::AaMethod::Ssaa, 4, scene::AaFilter::Box};
  for (auto& m : s.materials) m.reflect = 0.3f;
  return s;
}

TEST(Whitted, DepthAovMatchesRasterOnAMeshScene) {
  // A tessellated sphere and box as MESHES (the rasterizer and the ray tracer see the same
  // triangles), perspective camera.
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 96, "height": 72},
    "camera": {"eye": [0.5, 1.2, 4], "target": [0, 0, 0], "fov_y": 45, "near": 0.1, "far": 50},
    "render": {"cull_backfaces": false},
    "lights": [{"type": "point", "position": [2, 4, 2]}],
    "objects": [{"sphere": {"radius": 1}, "tessellation": 24},
                {"box": {"min": [-2, -1.5, -2], "max": [2, -1, 1]}}]})");
  // Make them meshes: the loader keeps the tessellation in Object::mesh.
  for (auto& o : s.objects) o.kind = scene::ObjectKind::Mesh, o.shape = std::monostate{};
  RenderResult rt = render_whitted(s, WhittedOptions::from_settings(s.render));
  raster::RasterScene rs(s);
  raster::RasterOptions ro = raster::RasterOptions::from_settings(s.render);
  ro.aovs = raster::kAovDepth;
  raster::RasterImage ri = raster::render_raster(rs, ro, s.image.width, s.image.height);
  int both = 0, one = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      float a = rt.depth.at(x, y), b = ri.depth.at(x, y);
      if (std::isfinite(a) && std::isfinite(b)) {
        ++both;
        // The rasterizer snaps vertices to 1/256 pixel: allow the depth change over 1/64
        // pixel (the largest difference to a neighbour on the same surface) plus rounding.
        float grad = 0;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
          if (rt.depth.contains(x + dx, y + dy) && std::isfinite(rt.depth.at(x + dx, y + dy)))
            grad = std::max(grad, std::abs(rt.depth.at(x + dx, y + dy) - a));
        if (grad > 0.05f * a) continue;  // a depth discontinuity next to this pixel
        EXPECT_NEAR(a, b, 2e-6f * b + grad / 64) << x << "," << y;
      } else if (std::isfinite(a) != std::isfinite(b)) {
        ++one;
      }
    }
  EXPECT_GT(both, 2000);
  EXPECT_EQ(one, 0) << "pixel centers exactly on silhouettes are measure zero here";
}

TEST(Whitted, DepthAovOfAnalyticSphereAndOrthoPlane) {
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 64, "height": 48},
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov_y": 40},
    "objects": [{"sphere": {"center": [0.3, -0.2, 0], "radius": 1.2}}]})");
  RenderResult rt = render_whitted(s, {});
  int hits = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      Ray r = camera_ray(s.camera, 64, 48, x + 0.5, y + 0.5);
      glm::dvec3 o(r.origin), d(r.direction), c(0.3, -0.2, 0);
      double b = glm::dot(o - c, d), q = glm::dot(o - c, o - c) - 1.2 * 1.2, disc = b * b - q;
      if (disc < 0) {
        EXPECT_TRUE(std::isinf(rt.depth.at(x, y)));
        continue;
      }
      ++hits;
      double t = -b - std::sqrt(disc);
      // Float ray directions: the error grows toward the silhouette as r / sqrt(disc).
      EXPECT_NEAR(rt.depth.at(x, y), t * glm::dot(d, glm::dvec3(0, 0, -1)), 2e-6 * t * (1 + 1.2 / std::sqrt(disc)));
    }
  EXPECT_GT(hits, 300);
  // Orthographic onto a tilted plane: depth = distance along -z from the eye plane.
  s = scene_from_json(R"({
    "image": {"width": 32, "height": 32},
    "camera": {"eye": [0, 0, 3], "target": [0, 0, 0], "projection": "orthographic", "ortho_height": 2},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 0.6, 0.8]}}]})");
  rt = render_whitted(s, {});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      double wy = ((y + 0.5) / 32 * 2 - 1);  // world y of the ray; plane z = -0.75 y
      EXPECT_NEAR(rt.depth.at(x, y), 3 + 0.75 * wy, 1e-5);
    }
}

TEST(Whitted, RefractionThroughASlabDisplacesLaterally) {
  // Ortho camera looking down -z at a slab of thickness 0.5 rotated 30 degrees about y.
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 1, "height": 1},
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "projection": "orthographic", "ortho_height": 1},
    "render": {"max_depth": 5, "min_weight": 0},
    "materials": {"glass": {"kd": [0, 0, 0], "ka": [0, 0, 0], "transmit": 1, "ior": 1.5}},
    "objects": [{"box": {"min": [-3, -3, -0.25], "max": [3, 3, 0.25]}, "material": "glass",
                 "transform": [{"rotate": {"axis": [0, 1, 0], "angle": 30}}]}]})");
  TraceScene ts(s);
  const json::Value res = trace_pixel(ts, s, WhittedOptions::from_settings(s.render), 0, 0);
  const json::Value& tree = *res.find("tree");
  const json::Value& inside = child(tree, 0);
  EXPECT_EQ(inside.find("kind")->as_string(), "refracted");
  const json::Value& out = child(inside, 0);
  EXPECT_EQ(out.find("kind")->as_string(), "refracted");
  const double ti = 30 * M_PI / 180, tt = std::asin(std::sin(ti) / 1.5);
  // Inside: the angle with the slab normal is theta_t.
  glm::dvec3 n(std::sin(ti), 0, std::cos(ti));
  EXPECT_NEAR(std::abs(glm::dot(jvec(*inside.find("direction")), n)), std::cos(tt), 1e-6);
  // Out: parallel to the incoming ray, displaced by d sin(ti - tt) / cos(tt).
  glm::dvec3 dout = jvec(*out.find("direction")), oout = jvec(*out.find("origin"));
  EXPECT_NEAR(dout.z, -1.0, 1e-6);
  const double expected = 0.5 * std::sin(ti - tt) / std::cos(tt);
  EXPECT_NEAR(std::hypot(oout.x, oout.y), expected, 1e-5);
  EXPECT_LT(oout.x, 0) << "bent toward the normal, displaced to -x";
}

TEST(Whitted, TotalInternalReflectionTracesTheReflectedRayWithTheTransmitWeight) {
  // Eye inside a glass box (ior 1.5) looking at its -z face at 60 degrees: sin t = 1.3 > 1.
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 1, "height": 1},
    "camera": {"eye": [0, 0, 0], "target": [0.8660254037844386, 0, -0.5]},
    "render": {"max_depth": 1, "min_weight": 0},
    "materials": {"glass": {"transmit": 0.7, "reflect": 0, "ior": 1.5}},
    "objects": [{"box": {"min": [-1, -1, -1], "max": [100, 1, 1]}, "material": "glass"}]})");
  TraceScene ts(s);
  json::Value res = trace_pixel(ts, s, WhittedOptions::from_settings(s.render), 0, 0);
  const json::Value& tree = *res.find("tree");
  ASSERT_EQ(tree.find("children")->as_array().size(), 1u);
  const json::Value& r = child(tree, 0);
  EXPECT_EQ(r.find("kind")->as_string(), "reflected");
  EXPECT_TRUE(r.find("tir")->as_bool());
  EXPECT_NEAR(r.find("weight")->as_number(), 0.7, 1e-7);
  glm::dvec3 d = jvec(*r.find("direction"));
  EXPECT_NEAR(d.x, 0.8660254, 1e-6);
  EXPECT_NEAR(d.z, 0.5, 1e-6);
  EXPECT_EQ(res.find("rays")->find("refracted")->as_number(), 0);
}

scene::Scene wall_scene(bool with_slab) {
  std::string objects = R"({"plane": {"point": [0, 0, 0], "normal": [1, 0, 0]}, "material": "wall"})";
  if (with_slab)
    objects += R"(, {"box": {"min": [2, -0.5, -0.5], "max": [2.2, 0.5, 0.5]}, "material": "half"})";
  return scene_from_json(R"({
    "image": {"width": 1, "height": 1},
    "camera": {"eye": [4, 0, 4], "target": [0, 0, 0]},
    "render": {"max_depth": 0},
    "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [5, 0, 0]}],
    "materials": {"wall": {"ka": [0.5, 0.5, 0.5], "kd": [0.8, 0.6, 0.4]},
                  "half": {"transmit": 0.5}},
    "objects": [)" + objects + "]}");
}

TEST(Whitted, ShadowThroughAHalfTransparentSlabHalvesTheDiffuseTerm) {
  RenderResult lit = render_whitted(wall_scene(false), {.max_depth = 0});
  RenderResult half = render_whitted(wall_scene(true), {.max_depth = 0});
  const glm::vec3 kd(0.8f, 0.6f, 0.4f), ambient = 0.5f * glm::vec3(0.1f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(lit.color.at(0, 0, c), ambient[c] + kd[c], 1e-6f);
    EXPECT_NEAR(half.color.at(0, 0, c), ambient[c] + 0.5f * kd[c], 1e-6f);
  }
  EXPECT_EQ(half.stats.shadow, 1u);
}

TEST(Whitted, TwoMirrorsRayCountsFollowMaxDepthAndMinWeight) {
  auto counts = [](int max_depth, double min_weight) {
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 1, "height": 1},
      "camera": {"eye": [0, 0, 0.5], "target": [0, 0, -1]},
      "lights": [{"type": "point", "position": [0.3, 0.3, 0]}],
      "materials": {"mirror": {"reflect": 0.5}},
      "objects": [{"plane": {"point": [0, 0, -1], "normal": [0, 0, 1]}, "material": "mirror"},
                  {"plane": {"point": [0, 0, 1], "normal": [0, 0, -1]}, "material": "mirror"}]})");
    WhittedOptions o;
    o.max_depth = max_depth;
    o.min_weight = float(min_weight);
    return render_whitted(s, o).stats;
  };
  RayStats a = counts(10, 0.01);  // 0.5^6 >= 0.01 > 0.5^7
  EXPECT_EQ(a.primary, 1u);
  EXPECT_EQ(a.reflected, 6u);
  EXPECT_EQ(a.shadow, 7u);
  EXPECT_EQ(a.max_depth_reached, 6);
  RayStats b = counts(3, 0.001);
  EXPECT_EQ(b.reflected, 3u);
  EXPECT_EQ(b.shadow, 4u);
  EXPECT_EQ(b.max_depth_reached, 3);
  RayStats c = counts(0, 0.0);
  EXPECT_EQ(c.reflected, 0u);
  EXPECT_EQ(c.max_depth_reached, 0);
  RayStats d = counts(64, 0.0);  // weight 0.5^64 is still >= 0
  EXPECT_EQ(d.reflected, 64u);
}

TEST(Whitted, DeterministicForOneAndTwoThreads) {
  scene::Scene s = reflective_showcase(96, 72);
  TraceScene ts(s);
  RenderResult a, b;
  {
    ThreadLimit one(1);
    a = render_whitted(ts, s, WhittedOptions::from_settings(s.render));
  }
  {
    ThreadLimit two(2);
    b = render_whitted(ts, s, WhittedOptions::from_settings(s.render));
  }
  EXPECT_TRUE(a.color == b.color);
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_EQ(a.stats.primary, 96u * 72u * 4u);
  EXPECT_EQ(a.stats.reflected, b.stats.reflected);
}

TEST(Whitted, WithoutAovsTheSameColorAndNoExtraRays) {
  scene::Scene s = reflective_showcase(48, 36);
  TraceScene ts(s);
  WhittedOptions o = WhittedOptions::from_settings(s.render);
  const RenderResult a = render_whitted(ts, s, o);
  o.aovs = false;
  const RenderResult b = render_whitted(ts, s, o);
  EXPECT_TRUE(a.color == b.color);
  EXPECT_FALSE(a.depth.empty());
  EXPECT_TRUE(b.depth.empty() && b.normal.empty() && b.albedo.empty());
  EXPECT_EQ(a.stats.primary, b.stats.primary);
  EXPECT_EQ(a.stats.shadow, b.stats.shadow);
}

TEST(Whitted, SkippedShadowRaysWouldNotChangeTheLighting) {
  // Wherever light_needs_shadow_ray says no, raster::evaluate_lighting gives the same result
  // (bit for bit) for shadow factors 0, 0.5 and 1: random points, normals, materials and
  // point, spot and directional lights with attenuation. Where it says yes, the factor
  // usually matters (the test is not vacuous).
  Pcg32 rng(21);
  auto rv = [&](float lo, float hi) {
    return glm::vec3(rng.uniform_float(), rng.uniform_float(), rng.uniform_float()) * (hi - lo) + lo;
  };
  int skipped = 0, traced_and_mattered = 0;
  for (int i = 0; i < 20000; ++i) {
    raster::LightSource L;
    L.type = i % 3 == 0 ? raster::LightType::Point : i % 3 == 1 ? raster::LightType::Spot : raster::LightType::Directional;
    L.position = rv(-3, 3);
    L.direction = glm::normalize(rv(-1, 1));
    L.diffuse = rv(0, 1), L.specular = rv(0, 1);
    if (i % 4 == 0) L.attenuation = rv(0, 0.5f) + glm::vec3(i % 8 == 0 ? -1.0f : 0.0f, 0, 0);  // some never reach
    if (L.type == raster::LightType::Spot) L.cos_cutoff = std::cos(rng.uniform_float() * 1.5f), L.exponent = float(i % 5);
    const glm::vec3 p = rv(-2, 2), n = glm::normalize(rv(-1, 1));
    const raster::SurfaceMaterial m{rv(0, 0.3f), rv(0, 1), i % 2 ? rv(0, 1) : glm::vec3(0), glm::vec3(0), 1 + 100 * rng.uniform_float()};
    const raster::LightingInput in{p, n, p + glm::normalize(rv(-1, 1)) * 3.0f};
    const raster::LightSource lights[2] = {{.type = raster::LightType::Ambient, .diffuse = glm::vec3(0.1f)}, L};
    const raster::Reflection refl = i % 2 ? raster::Reflection::Phong : raster::Reflection::BlinnPhong;
    auto shade = [&](float s) {
      const float sh[2] = {1.0f, s};
      return raster::evaluate_lighting(in, m, lights, refl, sh).total();
    };
    const glm::vec3 c0 = shade(0.0f), c1 = shade(1.0f), ch = shade(0.5f);
    if (!light_needs_shadow_ray(L, p, n)) {
      ++skipped;
      EXPECT_EQ(c0, c1) << i;
      EXPECT_EQ(ch, c1) << i;
    } else {
      traced_and_mattered += c0 != c1;
    }
  }
  EXPECT_GT(skipped, 5000);
  EXPECT_GT(traced_and_mattered, 5000);
}

TEST(Whitted, NoAcneOnHugeAndTinyScenes) {
  // A lit plane seen at grazing-ish angles, scaled by 1e-4 and 1e4: every pixel lit (no
  // self-shadowing) and the same color at both scales.
  for (double scale : {1e-4, 1.0, 1e4}) {
    auto v = [&](double x) { return std::to_string(x * scale); };
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 32, "height": 32},
      "camera": {"eye": [0, )" + v(1) + ", " + v(3) + R"(], "target": [0, 0, 0]},
      "render": {"max_depth": 0},
      "lights": [{"type": "directional", "direction": [-0.3, -1, -0.2]}],
      "materials": {"m": {"ka": [0, 0, 0], "kd": [1, 1, 1]}},
      "objects": [{"sphere": {"center": [0, )" + v(0.5) + ", 0], \"radius\": " + v(0.5) + R"(}, "material": "m"},
                  {"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "m"}]})");
    RenderResult r = render_whitted(s, {.max_depth = 0});
    glm::vec3 l = glm::normalize(glm::vec3(0.3f, 1, 0.2f));
    // Plane pixels (normal +y) not in the sphere's shadow must be exactly n.l.
    int plane_pixels = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        if (std::abs(r.normal.at(x, y, 1) - 1.0f) > 1e-6f) continue;
        Ray cr = camera_ray(s.camera, 32, 32, x + 0.5, y + 0.5);
        glm::dvec3 p = glm::dvec3(cr.origin) + double(r.depth.at(x, y)) / glm::dot(glm::dvec3(cr.direction), glm::dvec3(s.camera.forward())) * glm::dvec3(cr.direction);
        // Shadow test against the sphere analytically (in double).
        glm::dvec3 c(0, 0.5 * scale, 0), d(l);
        double b = glm::dot(p - c, d), q = glm::dot(p - c, p - c) - 0.25 * scale * scale;
        bool shadowed = b * b - q > 0 && -b > 0;
        if (std::abs(b * b - q) < 1e-3 * scale * scale) continue;  // the penumbra line
        ++plane_pixels;
        EXPECT_NEAR(r.color.at(x, y, 0), shadowed ? 0.0f : l.y, 1e-5f) << "scale " << scale << " " << x << "," << y;
      }
    EXPECT_GT(plane_pixels, 100);
  }
}

}  // namespace
}  // namespace cgpipe::raytrace
