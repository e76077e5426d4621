// Bump, normal and displacement maps and environment-mapped materials in the ray tracers,
// against independent definitions: constant maps change no pixel (Whitted and path tracer);
// a bump-mapped plane's shading normal is the analytic normal of its height gradient
// (normalize(N - scale (dh/ds T + dh/dt B)) with T, B the world directions of increasing u
// and v); Whitted and the raster Phong renderer agree on a bump-mapped quad (same visibility,
// colour and normal within a stated tolerance); the depth AOV of displaced objects equals the
// rasterizer's; an environment-mapped mirror shows the environment as the rasterizer does;
// the analytic primitives' tangent frames (surface_derivatives) are the finite differences of
// their uv; NEE and BSDF sampling agree on a displaced emitter (the lights are the triangles
// traced).
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <memory>

#include "cgpipe/core/rng.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/raytrace/intersect.hpp"
#include "cgpipe/raytrace/pathtrace.hpp"
#include "cgpipe/raytrace/whitted.hpp"
#include "cgpipe/scene/primitives.hpp"
#include "test_scene_helpers.hpp"

namespace cgpipe::raytrace {
namespace {

using testing::scene_from_json;

std::shared_ptr<const scene::Texture> texture(const ImageF& img) { return std::make_shared<const scene::Texture>(img); }

// Height h = a s + b t at the texel centers (bilinear filtering keeps it linear inside).
std::shared_ptr<const scene::Texture> ramp(int size, float a, float b) {
  ImageF img(size, size, 1);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) img.at(i, j) = a * (i + 0.5f) / size + b * (j + 0.5f) / size;
  return texture(img);
}

// Smooth bumps: a sum of two sines, periodic over the texture.
std::shared_ptr<const scene::Texture> waves(int size) {
  ImageF img(size, size, 1);
  const double k = 2 * M_PI / size;
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i)
      img.at(i, j) = float(0.5 + 0.25 * std::sin(2 * k * (i + 0.5)) + 0.25 * std::cos(3 * k * (j + 0.5)));
  return texture(img);
}

// Deterministic pseudo-random heights in [0, 1).
std::shared_ptr<const scene::Texture> noise(int size) {
  ImageF img(size, size, 1);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      double v = std::sin(i * 12.9898 + j * 78.233) * 43758.5453;
      img.at(i, j) = float(v - std::floor(v));
    }
  return texture(img);
}

// The square [-1, 1] x {0} x [-1, 1] facing +y, u along +x and v along -z, as a mesh object.
scene::Object quad_object(int material, const glm::mat4& world_from_object) {
  scene::Object o;
  o.kind = scene::ObjectKind::Mesh;
  o.material = material;
  o.world_from_object = world_from_object;
  mesh::IndexedMesh& m = o.mesh;
  m.positions = {{-1, 0, 1}, {1, 0, 1}, {1, 0, -1}, {-1, 0, -1}};
  m.add_face({0, 1, 2});
  m.add_face({0, 2, 3});
  m.normals.binding = mesh::Binding::PerVertex;
  m.normals.values.assign(4, glm::vec3(0, 1, 0));
  m.uvs.binding = mesh::Binding::PerVertex;
  m.uvs.values = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return o;
}

const char* kShapes = R"({
  "image": {"width": 64, "height": 48},
  "camera": {"eye": [0.4, 2.5, 6], "target": [0, 0.3, 0], "fov_y": 45},
  "render": {"max_depth": 2, "spp": 4},
  "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [2, 5, 3]}],
  "materials": {"m": {"kd": [0.7, 0.6, 0.5], "ks": [0.5, 0.5, 0.5], "shininess": 30, "reflect": 0.2}},
  "objects": [{"plane": {"point": [0, -1, 0], "normal": [0, 1, 0]}, "material": "m"},
              {"sphere": {"center": [-1.6, 0, 0], "radius": 0.7}, "material": "m"},
              {"box": {"min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}, "material": "m",
               "transform": [{"rotate": {"axis": [0, 1, 0], "angle": 30}}]},
              {"torus": {"center": [1.6, 0, 0], "axis": [0, 0.6, 0.8], "major": 0.6, "minor": 0.25}, "material": "m"},
              {"cylinder": {"base": [0, -1, -2], "axis": [0, 1, 0], "radius": 0.4, "height": 1.5}, "material": "m"},
              {"csg": {"op": "difference", "a": {"box": {"min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
                       "b": {"sphere": {"radius": 0.65}}}, "material": "m",
               "transform": [{"translate": [1.5, 0, 1.5]}]}]})";

TEST(RayMapping, ConstantBumpAndFlatNormalMapsChangeNoPixel) {
  scene::Scene plain = scene_from_json(kShapes);
  const int m = plain.find_material("m");
  plain.objects.push_back(quad_object(m, glm::translate(glm::mat4(1), glm::vec3(0, -0.5, 2))));
  scene::Scene bumped = plain, normal_mapped = plain;
  bumped.materials[size_t(m)].bump_map = texture(ImageF(16, 16, 1, 0.37f));
  bumped.materials[size_t(m)].bump_scale = 5;
  ImageF flat(8, 8, 3);
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i < 8; ++i) flat.at(i, j, 0) = 0.5f, flat.at(i, j, 1) = 0.5f, flat.at(i, j, 2) = 1.0f;
  normal_mapped.materials[size_t(m)].normal_map = texture(flat);
  // Nearest: the texel itself (bilinear weights summing to 1 - 1 ulp would tilt n by 6e-8).
  normal_mapped.materials[size_t(m)].sampler.filter = scene::Filter::Nearest;
  const RenderResult w0 = render_whitted(plain, WhittedOptions::from_settings(plain.render));
  for (const scene::Scene* s : {&bumped, &normal_mapped}) {
    const RenderResult w = render_whitted(*s, WhittedOptions::from_settings(s->render));
    EXPECT_TRUE(w.color == w0.color);
    EXPECT_TRUE(w.normal == w0.normal);
    EXPECT_TRUE(w.depth == w0.depth);
  }
  const RenderResult p0 = render_pathtrace(plain, PathtraceOptions::from_settings(plain.render));
  const RenderResult p1 = render_pathtrace(bumped, PathtraceOptions::from_settings(bumped.render));
  EXPECT_TRUE(p0.color == p1.color);
  EXPECT_TRUE(p0.normal == p1.normal);
}

// The Whitted normal AOV over an orthographic view of a surface, against want(hit point);
// `inside(p)` picks the points where the texture gradient is the ramp's (not its clamped
// edge). Returns the count of pixels checked.
template <class Want, class Inside>
int check_normals(const scene::Scene& s, Want want, Inside inside, float tol) {
  const RenderResult r = render_whitted(s, {.max_depth = 0});
  int checked = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      if (!std::isfinite(r.depth.at(x, y))) continue;
      const Ray cr = camera_ray(s.camera, s.image.width, s.image.height, x + 0.5, y + 0.5);
      const glm::vec3 p = cr.origin + r.depth.at(x, y) / glm::dot(cr.direction, s.camera.forward()) * cr.direction;
      if (!inside(p)) continue;
      const glm::vec3 w = want(p);
      ++checked;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.normal.at(x, y, c), w[c], tol) << x << "," << y;
    }
  return checked;
}

TEST(RayMapping, BumpedPlaneNormalIsTheAnalyticGradientNormal) {
  const float a = 0.3f, b = -0.2f, scale = 0.5f;
  const int size = 64;
  const float margin = 2.0f / size;  // central differences reach one texel out
  // (1) A mesh quad, rotated and moved: T = R x, B = -R z, N = R y.
  {
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 48, "height": 48},
      "camera": {"eye": [0.3, 4, 1.5], "target": [0.3, 0.5, 0], "projection": "orthographic", "ortho_height": 3},
      "materials": {"m": {"filter": "bilinear", "wrap": "clamp"}}})");
    const int m = s.find_material("m");
    s.materials[size_t(m)].bump_map = ramp(size, a, b);
    s.materials[size_t(m)].bump_scale = scale;
    const glm::mat4 world = glm::rotate(glm::translate(glm::mat4(1), glm::vec3(0.3f, 0.5f, 0)), glm::radians(25.0f),
                                        glm::normalize(glm::vec3(1, 0, 1)));
    s.objects.push_back(quad_object(m, world));
    const glm::mat3 R(world);
    const glm::vec3 T = R * glm::vec3(1, 0, 0), B = R * glm::vec3(0, 0, -1), N = R * glm::vec3(0, 1, 0);
    const glm::mat4 object_from_world = glm::inverse(world);
    auto uv = [&](glm::vec3 p) {
      glm::vec3 q = glm::vec3(object_from_world * glm::vec4(p, 1));
      return glm::vec2((q.x + 1) / 2, (1 - q.z) / 2);
    };
    const int n = check_normals(
        s, [&](glm::vec3) { return glm::normalize(N - scale * (a * T + b * B)); },
        [&](glm::vec3 p) {
          glm::vec2 st = uv(p);
          return st.x > margin && st.x < 1 - margin && st.y > margin && st.y < 1 - margin;
        },
        2e-5f);
    EXPECT_GT(n, 250);
  }
  // (2) The analytic plane: u, v along the plane frame's first two axes (primitives.hpp).
  {
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 48, "height": 48},
      "camera": {"eye": [0.5, 3, 1.5], "target": [0.5, 0, 0.5], "projection": "orthographic", "ortho_height": 1.6},
      "materials": {"m": {"filter": "bilinear", "wrap": "clamp"}},
      "objects": [{"plane": {"point": [0, 0, 0], "normal": [0.2, 1, 0.1]}, "material": "m"}]})");
    const int m = s.find_material("m");
    s.materials[size_t(m)].bump_map = ramp(size, a, b);
    s.materials[size_t(m)].bump_scale = scale;
    const glm::vec3 N = glm::normalize(glm::vec3(0.2f, 1, 0.1f));
    const glm::mat3 f = scene::frame_from_axis(N);
    const glm::vec3 T = glm::normalize(f[0] - N * glm::dot(N, f[0])), B = glm::cross(N, T);
    const int n = check_normals(
        s, [&](glm::vec3) { return glm::normalize(N - scale * (a * T + b * B)); },
        [&](glm::vec3 p) {
          const float u = glm::dot(p, T), v = glm::dot(p, B);
          return u > margin && u < 1 - margin && v > margin && v < 1 - margin;
        },
        2e-5f);
    EXPECT_GT(n, 250);
  }
}

TEST(RayMapping, WhittedAgreesWithRasterPhongOnABumpedQuad) {
  for (bool normal_map : {false, true}) {
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 80, "height": 60},
      "camera": {"eye": [0.3, 1.6, 2.4], "target": [0, 0, 0], "fov_y": 50},
      "render": {"shading": "phong", "cull_backfaces": false, "max_depth": 0},
      "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [1, 2, 1.5]}],
      "materials": {"m": {"kd": [0.7, 0.6, 0.5], "ks": [0.6, 0.6, 0.6], "shininess": 20, "filter": "bilinear"}}})");
    const int m = s.find_material("m");
    if (normal_map) {
      ImageF img(32, 32, 3);
      for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 32; ++i) {
          glm::vec3 n = glm::normalize(glm::vec3(0.4f * std::sin(0.4f * i), 0.3f * std::cos(0.5f * j), 1.0f));
          for (int c = 0; c < 3; ++c) img.at(i, j, c) = 0.5f * (n[c] + 1);
        }
      s.materials[size_t(m)].normal_map = texture(img);
    } else {
      s.materials[size_t(m)].bump_map = waves(32);
      s.materials[size_t(m)].bump_scale = 0.05f;
    }
    s.objects.push_back(quad_object(m, glm::rotate(glm::mat4(1), glm::radians(10.0f), glm::vec3(0, 0, 1))));
    const RenderResult rt = render_whitted(s, WhittedOptions::from_settings(s.render));
    raster::RasterScene rs(s);
    raster::RasterOptions ro = raster::RasterOptions::from_settings(s.render);
    ro.aovs = raster::kAovDepth | raster::kAovNormal;
    const raster::RasterImage ri = raster::render_raster(rs, ro, s.image.width, s.image.height);
    int both = 0;
    float worst = 0;
    for (int y = 0; y < s.image.height; ++y)
      for (int x = 0; x < s.image.width; ++x) {
        const bool a = std::isfinite(rt.depth.at(x, y)), b = std::isfinite(ri.depth.at(x, y));
        ASSERT_EQ(a, b) << "primary visibility differs at " << x << "," << y;
        if (!a) continue;
        ++both;
        // The rasterizer snaps vertices to 1/256 pixel, so its attributes at a pixel center
        // are those of a point up to ~1/256 pixel away: colours and normals agree to 2e-3
        // (the waves change by < 0.1 per pixel here).
        for (int c = 0; c < 3; ++c) {
          EXPECT_NEAR(rt.color.at(x, y, c), ri.color.at(x, y, c), 2e-3f) << x << "," << y;
          EXPECT_NEAR(rt.normal.at(x, y, c), ri.normal.at(x, y, c), 2e-3f) << x << "," << y;
          worst = std::max(worst, std::abs(rt.color.at(x, y, c) - ri.color.at(x, y, c)));
        }
      }
    EXPECT_GT(both, 1000);
    std::printf("normal_map %d: max colour difference %g over %d pixels\n", int(normal_map), double(worst), both);
  }
}

TEST(RayMapping, DisplacedDepthAovMatchesRaster) {
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 96, "height": 72},
    "camera": {"eye": [0.5, 1.2, 4], "target": [0, 0, 0], "fov_y": 45, "near": 0.1, "far": 50},
    "render": {"cull_backfaces": false, "max_depth": 0},
    "lights": [{"type": "point", "position": [2, 4, 2]}],
    "materials": {"bumpy": {"displacement_scale": 0.15}},
    "objects": [{"sphere": {"center": [-0.6, 0, 0], "radius": 0.8}, "material": "bumpy", "tessellation": 24},
                {"box": {"min": [0.3, -0.6, -0.6], "max": [1.5, 0.6, 0.6]}, "material": "bumpy"},
                {"sphere": {"center": [0, -1, -1], "radius": 0.5}, "tessellation": 16}]})");
  s.objects[2].kind = scene::ObjectKind::Mesh;  // an undisplaced mesh as well
  s.objects[2].shape = std::monostate{};
  const scene::Scene flat = s;
  s.materials[size_t(s.find_material("bumpy"))].displacement_map = noise(16);
  const RenderResult rt = render_whitted(s, WhittedOptions::from_settings(s.render));
  const RenderResult undisplaced = render_whitted(flat, WhittedOptions::from_settings(flat.render));
  raster::RasterScene rs(s);
  raster::RasterOptions ro = raster::RasterOptions::from_settings(s.render);
  ro.aovs = raster::kAovDepth;
  const raster::RasterImage ri = raster::render_raster(rs, ro, s.image.width, s.image.height);
  int both = 0, one = 0, moved = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      const float a = rt.depth.at(x, y), b = ri.depth.at(x, y);
      if (std::abs(a - undisplaced.depth.at(x, y)) > 0.01f || std::isfinite(a) != std::isfinite(undisplaced.depth.at(x, y)))
        ++moved;
      if (std::isfinite(a) && std::isfinite(b)) {
        // As DepthAovMatchesRasterOnAMeshScene: the depth change over 1/64 pixel plus rounding,
        // skipping pixels next to a depth discontinuity.
        float grad = 0;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
          if (rt.depth.contains(x + dx, y + dy) && std::isfinite(rt.depth.at(x + dx, y + dy)))
            grad = std::max(grad, std::abs(rt.depth.at(x + dx, y + dy) - a));
        if (grad > 0.05f * a) continue;
        ++both;
        EXPECT_NEAR(a, b, 2e-6f * b + grad / 64) << x << "," << y;
      } else if (std::isfinite(a) != std::isfinite(b)) {
        ++one;
      }
    }
  EXPECT_GT(both, 1500);
  EXPECT_LE(one, 3) << "pixel centers on silhouettes";
  EXPECT_GT(moved, 500) << "the displacement must show";
}

TEST(RayMapping, EnvironmentMappedMirrorShowsTheEnvironmentAsTheRasterizer) {
  // A smooth equirect environment (periodic in longitude, no seam), a tessellated sphere as a
  // mesh (both renderers see the same triangles), no lights: raster colour = w · env(r),
  // Whitted = w · trace(r), the reflected ray escaping the convex sphere; w = reflect, or 1
  // when it is 0.
  scene::Environment env;
  env.kind = scene::EnvironmentKind::Equirect;
  ImageF img(64, 32, 3);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) {
      const double a = 2 * M_PI * (i + 0.5) / 64;
      img.at(i, j, 0) = float(0.5 + 0.4 * std::cos(a));
      img.at(i, j, 1) = float(0.5 + 0.4 * std::sin(a));
      img.at(i, j, 2) = float((j + 0.5) / 32);
    }
  env.map = scene::Texture(img);
  for (float reflect : {0.0f, 0.6f}) {
    scene::Scene s = scene_from_json(R"({
      "image": {"width": 64, "height": 48},
      "camera": {"eye": [0.3, 0.8, 3.5], "target": [0, 0, 0], "fov_y": 45},
      "render": {"shading": "phong", "max_depth": 1},
      "materials": {"chrome": {"ka": [0, 0, 0], "kd": [0, 0, 0], "environment": true}},
      "objects": [{"sphere": {"radius": 1}, "material": "chrome", "tessellation": 48}]})");
    s.environment = env;
    s.materials[size_t(s.find_material("chrome"))].reflect = reflect;
    s.objects[0].kind = scene::ObjectKind::Mesh;
    s.objects[0].shape = std::monostate{};
    const RenderResult rt = render_whitted(s, WhittedOptions::from_settings(s.render));
    raster::RasterScene rs(s);
    raster::RasterOptions ro = raster::RasterOptions::from_settings(s.render);
    ro.aovs = raster::kAovDepth;
    const raster::RasterImage ri = raster::render_raster(rs, ro, s.image.width, s.image.height);
    const float w = reflect > 0 ? reflect : 1.0f;
    int surface = 0;
    float worst = 0;
    for (int y = 1; y + 1 < s.image.height; ++y)
      for (int x = 1; x + 1 < s.image.width; ++x) {
        const bool hit = std::isfinite(rt.depth.at(x, y));
        ASSERT_EQ(hit, std::isfinite(ri.depth.at(x, y))) << x << "," << y;
        bool edge = false;  // next to the silhouette, r turns fast: skipped
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
          edge = edge || std::isfinite(rt.depth.at(x + dx, y + dy)) != hit;
        if (edge) continue;
        surface += hit;
        for (int c = 0; c < 3; ++c) {
          // Background pixels: both show env along the view ray; surface: w · env(r) where
          // the rasterizer's attributes come from up to 1/256 pixel away.
          EXPECT_NEAR(rt.color.at(x, y, c), ri.color.at(x, y, c), hit ? 3e-3f * w : 1e-4f) << x << "," << y;
          if (hit) worst = std::max(worst, std::abs(rt.color.at(x, y, c) - ri.color.at(x, y, c)));
        }
      }
    EXPECT_GT(surface, 700);
    std::printf("reflect %g: max colour difference on the sphere %g\n", double(reflect), double(worst));
  }
}

// uv of the surface point nearest to q along -n (from outside), by intersect().
template <class Shape>
bool uv_below(const Shape& shape, glm::dvec3 q, glm::dvec3 n, double lift, glm::dvec2& uv) {
  SurfaceHit h;
  if (!intersect(shape, q + lift * n, -n, 0.0, 2 * lift, h)) return false;
  uv = h.uv;
  return true;
}

template <class Shape>
void expect_derivatives_match_uv(const Shape& shape, double size, const char* name) {
  Pcg32 rng(42);
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    // A random ray from a sphere around the shape toward a random point near its center.
    const glm::dvec3 dir = glm::normalize(glm::dvec3(rng.uniform_double() - 0.5, rng.uniform_double() - 0.5,
                                                     rng.uniform_double() - 0.5));
    const glm::dvec3 o = 4 * size * dir;
    const glm::dvec3 target = 0.3 * size * glm::dvec3(rng.uniform_double() - 0.5, rng.uniform_double() - 0.5,
                                                      rng.uniform_double() - 0.5);
    SurfaceHit h;
    if (!intersect(shape, o, glm::normalize(target - o), 0.0, 1e9, h)) continue;
    const SurfaceDerivatives sd = surface_derivatives(shape, h.point, h.normal);
    if (glm::length(sd.dpdu) < 1e-3 * size || glm::length(sd.dpdv) < 1e-3 * size) continue;  // near a pole
    // Upright as seen from outside.
    EXPECT_GT(glm::dot(glm::cross(h.normal, sd.dpdu), sd.dpdv), 0) << name;
    EXPECT_NEAR(glm::dot(sd.dpdu, h.normal), 0, 1e-9 * size) << name;
    EXPECT_NEAR(glm::dot(sd.dpdv, h.normal), 0, 1e-9 * size) << name;
    // Central differences of uv along dp/du and dp/dv: (1, 0) and (0, 1).
    const double e = 1e-4;
    glm::dvec2 up, um, vp, vm;
    if (!uv_below(shape, h.point + e * sd.dpdu, h.normal, 1e-2 * size, up) ||
        !uv_below(shape, h.point - e * sd.dpdu, h.normal, 1e-2 * size, um) ||
        !uv_below(shape, h.point + e * sd.dpdv, h.normal, 1e-2 * size, vp) ||
        !uv_below(shape, h.point - e * sd.dpdv, h.normal, 1e-2 * size, vm))
      continue;
    const glm::dvec2 du = (up - um) / (2 * e), dv = (vp - vm) / (2 * e);
    if (glm::length(du) > 10 || glm::length(dv) > 10) continue;  // across the u seam or an edge
    ++checked;
    EXPECT_NEAR(du.x, 1, 1e-3) << name;
    EXPECT_NEAR(du.y, 0, 1e-3) << name;
    EXPECT_NEAR(dv.x, 0, 1e-3) << name;
    EXPECT_NEAR(dv.y, 1, 1e-3) << name;
  }
  EXPECT_GT(checked, 150) << name;
}

TEST(RayMapping, PrimitiveTangentFramesAreTheDerivativesOfTheirUv) {
  expect_derivatives_match_uv(scene::Sphere{glm::vec3(0.1f, -0.2f, 0.3f), 1.3f}, 1.3, "sphere");
  expect_derivatives_match_uv(scene::Box{glm::vec3(-1, -0.5f, -0.8f), glm::vec3(0.7f, 1, 0.9f)}, 1, "box");
  expect_derivatives_match_uv(scene::Cylinder{glm::vec3(0, -0.8f, 0), glm::vec3(0.3f, 1, 0.2f), 0.7f, 1.6f}, 1,
                              "cylinder");
  expect_derivatives_match_uv(scene::Torus{glm::vec3(0), glm::vec3(0.2f, 0.3f, 1), 1.0f, 0.4f}, 1, "torus");
  expect_derivatives_match_uv(scene::Plane{glm::vec3(0.2f, 0, 0), glm::vec3(0.1f, 1, 0.3f)}, 1, "plane");
}

TEST(RayMapping, NeeAndBsdfSamplingAgreeOnADisplacedEmitter) {
  // A displaced emissive sphere over a diffuse floor: next-event estimation samples the
  // triangles that are traced, so it agrees with BSDF sampling (which finds them by tracing).
  scene::Scene s = scene_from_json(R"({
    "image": {"width": 8, "height": 8, "background": [0, 0, 0]},
    "camera": {"eye": [0, 0.3, 1.5], "target": [0, 0, 0.8], "fov_y": 40},
    "materials": {"floor": {"kd": [0.6, 0.5, 0.4]},
                  "lamp": {"kd": [0, 0, 0], "emission": [4, 3.5, 3], "displacement_scale": 0.15}},
    "objects": [{"plane": {"point": [0, 0, 0], "normal": [0, 1, 0]}, "material": "floor"},
                {"sphere": {"center": [0.3, 0.5, -0.4], "radius": 0.25}, "material": "lamp", "tessellation": 12}]})");
  s.materials[size_t(s.find_material("lamp"))].displacement_map = noise(8);
  const TraceScene ts(s);
  auto run = [&](LightSampling ls) {
    double sum = 0, sum2 = 0;
    const int runs = 8;
    for (uint64_t seed = 1; seed <= uint64_t(runs); ++seed) {
      PathtraceOptions opt;
      opt.spp = 64;
      opt.max_depth = 0;
      opt.light_sampling = ls;
      opt.seed = seed * 7919 + uint64_t(ls);
      const RenderResult r = render_pathtrace(ts, s, opt);
      double m = 0;
      for (float v : r.color.values()) m += v;
      m /= double(r.color.values().size());
      sum += m;
      sum2 += m * m;
    }
    const double mean = sum / runs, var = (sum2 / runs - mean * mean) * runs / (runs - 1);
    return std::pair{mean, std::sqrt(std::max(0.0, var) / runs)};
  };
  const auto [nee, nee_se] = run(LightSampling::NeeOnly);
  const auto [bsdf, bsdf_se] = run(LightSampling::BsdfOnly);
  const auto [mis, mis_se] = run(LightSampling::Mis);
  EXPECT_GT(mis, 0.01);
  EXPECT_NEAR(nee, bsdf, 4 * std::hypot(nee_se, bsdf_se));
  EXPECT_NEAR(mis, bsdf, 4 * std::hypot(mis_se, bsdf_se));
  std::printf("displaced lamp: NEE %g +- %g, BSDF %g +- %g, MIS %g +- %g\n", nee, nee_se, bsdf, bsdf_se, mis, mis_se);
}

}  // namespace
}  // namespace cgpipe::raytrace
