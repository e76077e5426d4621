// Whole-pipeline properties: coverage of closed meshes and tilings (overdraw AOV), the two
// rasterizers and the thread counts agree, visibility algorithms agree, the lighting at a
// pixel equals SPEC's equation evaluated by hand, perspective-correct texturing against an
// analytic ray-plane reference, near-plane clipping, mip level selection.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <map>
#include <limits>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/lighting.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "raster_test_scenes.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;
using testing::render;

int64_t count_differing(const ImageF& a, const ImageF& b, float tol = 0) {
  EXPECT_EQ(a.size(), b.size());
  int64_t n = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      bool d = false;
      for (int c = 0; c < a.channels(); ++c) d = d || std::fabs(a.at(x, y, c) - b.at(x, y, c)) > tol;
      n += d;
    }
  return n;
}

// Per-corner normals and uvs: one output vertex per distinct (position, normal, uv) index
// triple, numbered in order of first occurrence, and every triangle corner sees its own
// corner's attributes. Against a std::map over the corners; per-corner normals and uvs, each
// alone (the other per vertex), and a mesh small next to its corner count (the table grows).
TEST(Pipeline, PerCornerAttributesGiveOneVertexPerDistinctCornerKey) {
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(variant);
    const bool pn = variant != 2, pu = variant != 1;
    mesh::IndexedMesh m;
    constexpr int kN = 40;  // a kN x kN grid of vertices, two triangles a cell
    for (int y = 0; y < kN; ++y)
      for (int x = 0; x < kN; ++x) m.positions.push_back(glm::vec3(float(x), float(y), 0.1f * float((x * y) % 7)));
    for (int y = 0; y + 1 < kN; ++y)
      for (int x = 0; x + 1 < kN; ++x) {
        const uint32_t a = uint32_t(y * kN + x), b = a + 1, c = a + kN + 1, d = a + kN;
        m.add_face({a, b, c});
        m.add_face({a, c, d});
      }
    // Few distinct values, so corners share keys and vertices split along "seams"; some
    // vertices get a different key at every corner (the table grows past its first size).
    Pcg32 rng(12345);
    auto next = [&](uint32_t n) { return uint32_t(rng.uniform_int(0, int64_t(n) - 1)); };
    m.normals.binding = pn ? mesh::Binding::PerCorner : mesh::Binding::PerVertex;
    m.uvs.binding = pu ? mesh::Binding::PerCorner : mesh::Binding::PerVertex;
    for (int i = 0; i < 3; ++i) m.normals.values.push_back(glm::normalize(glm::vec3(float(i), 1.0f, 2.0f)));
    for (int i = 0; i < 64; ++i) m.uvs.values.push_back(glm::vec2(0.25f * float(i % 5), 1.0f - 0.125f * float(i)));
    if (!pn) m.normals.values.assign(m.positions.size(), m.normals.values[1]);
    if (!pu) m.uvs.values.assign(m.positions.size(), m.uvs.values[2]);
    for (uint32_t c = 0; c < m.num_corners(); ++c) {
      const uint32_t v = m.face_vertices[c];
      if (pn) m.normals.indices.push_back(v % 11 == 0 ? next(3) : v % 3);
      if (pu) m.uvs.indices.push_back(v % 13 == 0 ? next(5) : v % 7 == 0 ? next(64) : v % 5);
    }
    auto n_at = [&](uint32_t c) { return pn ? m.normals.indices[c] : 0u; };
    auto u_at = [&](uint32_t c) { return pu ? m.uvs.indices[c] : 0u; };
    scene::Object o;
    o.mesh = m;
    const std::vector<scene::Material> materials(1);
    const std::vector<RasterMesh> out = prepare_object_meshes(o, 0, materials);
    ASSERT_EQ(out.size(), 1u);
    const RasterMesh& r = out[0];
    // The reference numbering: first occurrence of each key in corner order.
    std::map<std::array<uint32_t, 3>, uint32_t> ids;
    std::vector<uint32_t> expect_vertex(m.num_corners());
    for (uint32_t c = 0; c < m.num_corners(); ++c) {
      const std::array<uint32_t, 3> k{m.face_vertices[c], n_at(c), u_at(c)};
      expect_vertex[c] = ids.emplace(k, uint32_t(ids.size())).first->second;
    }
    ASSERT_EQ(r.positions.size(), ids.size());
    ASSERT_LT(ids.size(), size_t(m.num_corners()));  // keys are shared
    ASSERT_GT(ids.size(), size_t(kN * kN));          // and vertices split
    if (pu) {  // past half the first table's slots (bit_ceil(2 kN^2)): the table grew
      ASSERT_GT(ids.size(), std::bit_ceil(size_t(2 * kN * kN)) / 2);
    }
    // (output corners follow the input's: triangles of one material, in face order)
    ASSERT_EQ(r.indices.size(), size_t(m.num_corners()));
    for (uint32_t c = 0; c < m.num_corners(); ++c) {
      EXPECT_EQ(r.indices[c], expect_vertex[c]) << c;
      const uint32_t v = r.indices[c];
      EXPECT_EQ(r.positions[v], m.positions[m.face_vertices[c]]) << c;
      EXPECT_EQ(r.uvs[v], m.uvs.at(c, m.face_vertices[c])) << c;
      EXPECT_LT(glm::length(r.normals[v] - m.normals.at(c, m.face_vertices[c])), 1e-6f) << c;
    }
  }
}

TEST(Pipeline, ClosedConvexMeshCoversEachPixelOnceFrontAndOnceBack) {
  scene::Scene s = base_scene(97, 81);
  s.camera.eye = {0.3f, 0.7f, 3.1f};
  s.objects.push_back(object_of(geodesic_sphere(3)));
  RasterOptions opt;
  opt.aovs = kAovOverdraw | kAovDepth;
  RasterImage culled = render(s, opt);
  opt.cull_backfaces = false;
  RasterImage both = render(s, opt);
  int64_t covered = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      float o1 = culled.overdraw.at(x, y), o2 = both.overdraw.at(x, y);
      ASSERT_TRUE(o1 == 0 || o1 == 1) << x << "," << y;
      ASSERT_EQ(o2, 2 * o1) << x << "," << y;  // every eye ray crosses a closed surface twice
      ASSERT_EQ(o1 == 1, std::isfinite(culled.depth.at(x, y)));
      covered += o1 == 1;
    }
  EXPECT_GT(covered, 2000);
}

// A grid of 31² cells (triangles of a few pixels) and one of 300² (triangles of a tenth of a
// pixel: most cover no pixel center and are dropped before binning, covers_a_center).
TEST(Pipeline, FullScreenJitteredGridHasNoCracksAndNoDoubleCoverage) {
  scene::Scene s0 = base_scene(123, 77);
  s0.camera.projection = scene::Projection::Orthographic;
  s0.camera.ortho_height = 2.0f;
  s0.camera.eye = {0, 0, 1};
  s0.camera.target = {0, 0, 0};
  for (const int G : {31, 300}) {
    scene::Scene s = s0;
    Pcg32 rng(11);
    mesh::IndexedMesh m;
    const float half_w = float(s.image.width) / float(s.image.height) + 0.1f, half_h = 1.1f;
    const float jitter = 0.04f * 31.0f / float(G);
    for (int j = 0; j <= G; ++j)
      for (int i = 0; i <= G; ++i) {
        bool inner = i > 0 && j > 0 && i < G && j < G;
        float jx = inner ? (rng.uniform_float() - 0.5f) * jitter : 0, jy = inner ? (rng.uniform_float() - 0.5f) * jitter : 0;
        m.positions.push_back({-half_w + 2 * half_w * i / G + jx, -half_h + 2 * half_h * j / G + jy, 0});
      }
    for (int j = 0; j < G; ++j)
      for (int i = 0; i < G; ++i) {
        uint32_t a = j * (G + 1) + i, b = a + 1, c = a + G + 1, d = c + 1;
        m.add_face({a, b, d});
        m.add_face({a, d, c});
      }
    s.objects.push_back(object_of(m));
    for (auto kind : {scene::RasterizerKind::Edge, scene::RasterizerKind::Scanline}) {
      RasterOptions opt;
      opt.rasterizer = kind;
      opt.aovs = kAovOverdraw;
      RasterImage img = render(s, opt);
      for (float v : img.overdraw.values()) ASSERT_EQ(v, 1.0f) << "grid " << G;
      // Every pixel center is covered once; the triangles set up are at most those covering one.
      EXPECT_EQ(img.stats.fragments, uint64_t(s.image.width) * uint64_t(s.image.height));
      if (G == 300) {
        EXPECT_LE(img.stats.setup, img.stats.fragments) << "grid " << G;
      }
    }
  }
}

scene::Scene busy_scene(int w, int h) {
  scene::Scene s = base_scene(w, h);
  s.camera.eye = {1.5f, 1.2f, 3.5f};
  s.materials.push_back({.name = "shiny", .kd = {0.7f, 0.3f, 0.2f}, .ks = glm::vec3(0.6f), .shininess = 40});
  s.lights.push_back({.type = scene::LightType::Point, .position = {2, 3, 2}, .attenuation = {1, 0.05f, 0.01f}});
  s.objects.push_back(object_of(geodesic_sphere(4), 1));
  s.objects.push_back(object_of(geodesic_sphere(2, 0.5f), 0, xform3d::translate({1.2f, 0.3f, 0.2f})));
  s.objects.push_back(object_of(quad_mesh({-3, -1, -3}, {-3, -1, 3}, {3, -1, 3}, {3, -1, -3})));
  s.objects.push_back(object_of(quad_mesh({-1, -1, -1.5f}, {1, -1, -1.5f}, {1, 1.2f, -1.5f}, {-1, 1.2f, -1.5f})));
  return s;
}

TEST(Pipeline, ScanlineAndEdgeFunctionImagesAreIdentical) {
  scene::Scene s = busy_scene(150, 110);
  for (auto shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
    RasterOptions a;
    a.shading = shading;
    a.aovs = kAovDepth | kAovOverdraw;
    RasterOptions b = a;
    b.rasterizer = scene::RasterizerKind::Scanline;
    RasterImage ia = render(s, a), ib = render(s, b);
    EXPECT_TRUE(ia.color == ib.color);
    EXPECT_TRUE(ia.overdraw == ib.overdraw);
    EXPECT_EQ(ia.stats.fragments, ib.stats.fragments);
  }
}

TEST(Pipeline, SameImageForOneAndTwoThreads) {
  scene::Scene s = busy_scene(200, 130);
  RasterOptions opt;
  opt.shading = scene::Shading::Phong;
  opt.cull_backfaces = false;
  opt.aovs = kAovDepth | kAovNormal | kAovOverdraw;
  opt.tile_size = 16;
  RasterImage one, two;
  {
    ThreadLimit limit(1);
    one = render(s, opt);
  }
  {
    ThreadLimit limit(2);
    two = render(s, opt);
  }
  EXPECT_TRUE(one.color == two.color);
  EXPECT_TRUE(one.depth == two.depth);
  EXPECT_TRUE(one.normal == two.normal);
  EXPECT_TRUE(one.overdraw == two.overdraw);
  // and for another tile size: tiles are a schedule, not a result
  opt.tile_size = 64;
  RasterImage big = render(s, opt);
  EXPECT_TRUE(one.color == big.color);
}

TEST(Pipeline, ZBufferPainterAndBspAgreeWithoutCyclicOverlap) {
  scene::Scene s = base_scene(140, 100);
  s.camera.eye = {0.6f, 0.4f, 4.0f};
  for (int k = 0; k < 4; ++k) {  // staggered parallel quads and spheres apart in depth
    float z = -1.5f + k * 0.9f, off = -0.6f + 0.4f * k;
    s.objects.push_back(object_of(quad_mesh({off - 0.8f, -0.8f, z}, {off + 0.8f, -0.7f, z}, {off + 0.8f, 0.8f, z},
                                            {off - 0.8f, 0.7f, z})));
  }
  s.objects.push_back(object_of(geodesic_sphere(2, 0.3f), 0, xform3d::translate({0.9f, 0.6f, 1.4f})));
  RasterOptions opt;
  opt.shading = scene::Shading::Flat;
  RasterImage z = render(s, opt);
  opt.visibility = scene::Visibility::Painter;
  RasterImage p = render(s, opt);
  opt.visibility = scene::Visibility::Bsp;
  RasterImage b = render(s, opt);
  EXPECT_EQ(count_differing(z.color, p.color), 0);
  // BSP pieces of split triangles are new triangles: their edges may round differently at a
  // handful of pixel centers lying within float precision of an original edge.
  EXPECT_LE(count_differing(z.color, b.color, 1e-4f), 3);
}

// The z-buffer's scene order takes the front end's fast loop for whole triangles inside the
// view volume (back faces culled, Gouraud); painter's order takes the general path for every
// triangle. Without cyclic overlap both draw the same image and set up the same triangles,
// with a mesh crossing the screen edge and one crossing the near plane (clipped, the general
// path inside the fast loop's chunks) and a tessellated sphere (many tiny triangles).
TEST(Pipeline, FastFrontEndMatchesTheGeneralPath) {
  scene::Scene s = base_scene(160, 110);
  s.camera.eye = {0.6f, 0.4f, 4.0f};
  s.camera.near = 0.5f;
  s.objects.push_back(object_of(quad_mesh({-3.0f, -1.2f, -2.0f}, {3.0f, -1.2f, -2.0f}, {3.0f, 1.5f, -2.0f},
                                          {-3.0f, 1.5f, -2.0f})));  // crosses the screen edges
  s.objects.push_back(object_of(quad_mesh({-2.0f, -1.0f, 6.0f}, {2.0f, -1.0f, 6.0f}, {2.0f, -1.0f, -1.5f},
                                          {-2.0f, -1.0f, -1.5f})));  // a floor reaching behind the eye
  s.objects.push_back(object_of(geodesic_sphere(5, 0.5f), 0, xform3d::translate({0.3f, 0.2f, 0.5f})));
  RasterOptions opt;
  opt.shading = scene::Shading::Gouraud;
  RasterImage z = render(s, opt);
  opt.visibility = scene::Visibility::Painter;
  RasterImage p = render(s, opt);
  EXPECT_EQ(count_differing(z.color, p.color), 0);
  EXPECT_GT(z.stats.clipped, 0u);
  EXPECT_GT(z.stats.culled, 1000u);
  EXPECT_EQ(z.stats.primitives, p.stats.primitives);
  EXPECT_EQ(z.stats.culled, p.stats.culled);
  EXPECT_EQ(z.stats.clipped, p.stats.clipped);
  EXPECT_EQ(z.stats.setup, p.stats.setup);
  EXPECT_EQ(z.stats.bin_entries, p.stats.bin_entries);
}

TEST(Pipeline, BspResolvesInterpenetratingQuadsLikeTheZBuffer) {
  scene::Scene s = base_scene(120, 90);
  s.camera.eye = {0.3f, 0.5f, 3.0f};
  s.objects.push_back(object_of(quad_mesh({-1, -1, -1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, -1})));
  s.objects.push_back(object_of(quad_mesh({-1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, 1})));
  s.materials.push_back({.name = "red", .kd = {1, 0, 0}});
  s.objects[1].material = 1;
  RasterOptions opt;
  opt.shading = scene::Shading::Flat;
  opt.cull_backfaces = false;
  RasterImage z = render(s, opt);
  opt.visibility = scene::Visibility::Bsp;
  RasterImage b = render(s, opt);
  opt.visibility = scene::Visibility::Painter;
  RasterImage p = render(s, opt);
  // Along the intersection line the z-buffer decides per pixel center, the BSP by the exact
  // split: a pixel column's worth may differ there, nothing else.
  EXPECT_LE(count_differing(z.color, b.color, 1e-4f), s.image.height);
  EXPECT_GT(count_differing(z.color, p.color, 1e-4f), 500);  // the painter's failure case
}

// SPEC section 3's equation, written out again in double precision.
glm::dvec3 spec_lighting(glm::dvec3 p, glm::dvec3 n, glm::dvec3 eye, const scene::Material& m,
                         const std::vector<scene::Light>& lights, bool blinn) {
  glm::dvec3 I = glm::dvec3(m.emission);
  glm::dvec3 La(0);
  for (auto& L : lights)
    if (L.type == scene::LightType::Ambient) La += glm::dvec3(L.ambient);
  I += glm::dvec3(m.ka) * La;
  glm::dvec3 v = glm::normalize(eye - p);
  for (auto& L : lights) {
    if (L.type == scene::LightType::Ambient) continue;
    glm::dvec3 l;
    double att = 1;
    if (L.type == scene::LightType::Directional) {
      l = -glm::dvec3(L.direction);
    } else {
      glm::dvec3 d = glm::dvec3(L.position) - p;
      double dist = glm::length(d);
      l = d / dist;
      att = 1.0 / (L.attenuation.x + L.attenuation.y * dist + L.attenuation.z * dist * dist);
    }
    double spot = 1;
    if (L.type == scene::LightType::Spot && L.cutoff < 180) {
      double c = glm::dot(-l, glm::dvec3(L.direction));
      spot = c >= std::cos(double(L.cutoff) * 3.14159265358979323846 / 180.0) ? std::pow(std::max(c, 0.0), double(L.exponent)) : 0.0;
    }
    double ndotl = glm::dot(n, l);
    double spec = 0;
    if (ndotl > 0) {
      double base = blinn ? std::max(glm::dot(n, glm::normalize(l + v)), 0.0)
                          : std::max(glm::dot(2 * ndotl * n - l, v), 0.0);
      spec = std::pow(base, double(m.shininess));
    }
    I += att * spot * (glm::dvec3(m.kd) * glm::dvec3(L.diffuse) * std::max(ndotl, 0.0) + glm::dvec3(m.ks) * glm::dvec3(L.specular) * spec);
  }
  return I;
}

TEST(Pipeline, PhongPixelsEqualTheSpecEquationByHand) {
  scene::Scene s = base_scene(64, 48);
  s.camera.eye = {0.2f, 0.1f, 3.0f};
  s.camera.target = {0, 0, 0};
  s.materials[0] = {.name = "m", .ka = {0.3f, 0.2f, 0.1f}, .kd = {0.6f, 0.5f, 0.4f}, .ks = {0.5f, 0.6f, 0.7f},
                    .emission = {0.01f, 0.02f, 0.0f}, .shininess = 12};
  s.lights.clear();
  s.lights.push_back({.type = scene::LightType::Ambient, .ambient = glm::vec3(0.1f), .diffuse = glm::vec3(0), .specular = glm::vec3(0)});
  s.lights.push_back({.type = scene::LightType::Point, .diffuse = {0.8f, 0.7f, 0.6f}, .specular = {1, 1, 1},
                      .position = {0.5f, 0.8f, 1.5f}, .attenuation = {1, 0.2f, 0.05f}});
  s.lights.push_back({.type = scene::LightType::Spot, .diffuse = {0.5f, 0.5f, 0.9f}, .position = {-0.3f, 0.2f, 2},
                      .direction = glm::normalize(glm::vec3(0.1f, -0.1f, -1)), .cutoff = 25, .exponent = 6});
  s.lights.push_back({.type = scene::LightType::Directional, .diffuse = {0.2f, 0.2f, 0.2f},
                      .direction = glm::normalize(glm::vec3(0.3f, -0.2f, -1))});
  s.objects.push_back(object_of(quad_mesh({-3, -3, 0}, {3, -3, 0}, {3, 3, 0}, {-3, 3, 0})));  // fills the view
  for (bool blinn : {true, false}) {
    RasterOptions opt;
    opt.shading = scene::Shading::Phong;
    opt.reflection = blinn ? scene::Reflection::BlinnPhong : scene::Reflection::Phong;
    RasterImage img = render(s, opt);
    glm::dmat4 inv = glm::inverse(glm::dmat4(s.camera.clip_from_world(s.aspect())));
    double worst = 0;
    for (int y = 1; y < s.image.height; y += 7)
      for (int x = 2; x < s.image.width; x += 9) {
        // the eye ray through the pixel center, intersected with z = 0
        double nx = (x + 0.5) / s.image.width * 2 - 1, ny = (y + 0.5) / s.image.height * 2 - 1;
        glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1), b = inv * glm::dvec4(nx, ny, 1, 1);
        glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
        glm::dvec3 hit = pa + (pb - pa) * (-pa.z / (pb.z - pa.z));
        glm::dvec3 want = spec_lighting(hit, {0, 0, 1}, glm::dvec3(s.camera.eye), s.materials[0], s.lights, blinn);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(want[c] - img.color.at(x, y, c)));
      }
    EXPECT_LT(worst, 2e-4) << (blinn ? "blinn-phong" : "phong");
  }
}

TEST(Lighting, EdgeCasesOfTheEquation) {
  SurfaceMaterial m{.ka = glm::vec3(0), .kd = glm::vec3(0.5f), .ks = glm::vec3(1), .ke = glm::vec3(0), .shininess = 0};
  LightSource d{.type = LightType::Directional, .direction = {0, 0, -1}};
  // light from the front: n·l = 1; shininess 0 gives spec = max(n·h, 0)^0 = 1
  auto r = evaluate_lighting({{0, 0, 0}, {0, 0, 1}, {0, 0, 5}}, m, std::span(&d, 1), Reflection::BlinnPhong);
  EXPECT_FLOAT_EQ(r.modulated.x, 0.5f);
  EXPECT_FLOAT_EQ(r.unmodulated.x, 1.0f);
  // light from behind: no diffuse and spec = 0 although 0^0 would be 1
  r = evaluate_lighting({{0, 0, 0}, {0, 0, -1}, {0, 0, 5}}, m, std::span(&d, 1), Reflection::Phong);
  EXPECT_EQ(r.modulated.x, 0.0f);
  EXPECT_EQ(r.unmodulated.x, 0.0f);
  // spot: outside the cone nothing, inside pow(cos, exponent)
  LightSource sp{.type = LightType::Spot, .position = {0, 0, 1}, .direction = {0, 0, -1}, .cos_cutoff = std::cos(0.2f), .exponent = 3};
  m.ks = glm::vec3(0);
  auto in = evaluate_lighting({{0.1f, 0, 0}, {0, 0, 1}, {0, 0, 5}}, m, std::span(&sp, 1), Reflection::Phong);
  auto out = evaluate_lighting({{0.5f, 0, 0}, {0, 0, 1}, {0, 0, 5}}, m, std::span(&sp, 1), Reflection::Phong);
  float c = 1.0f / std::sqrt(1.01f);
  EXPECT_NEAR(in.modulated.x, 0.5f * c * std::pow(c, 3.0f), 1e-6f);
  EXPECT_EQ(out.modulated.x, 0.0f);
  // shadow factor 0 removes the light
  float shadow = 0;
  r = evaluate_lighting({{0, 0, 0}, {0, 0, 1}, {0, 0, 5}}, m, std::span(&d, 1), Reflection::BlinnPhong, std::span(&shadow, 1));
  EXPECT_EQ(r.modulated.x, 0.0f);
}

// A checkerboard floor reaching behind the eye (so it crosses the near plane) against the
// analytic ray-plane intersection: texture coordinates are perspective-correct and the depth
// AOV is the eye-space distance along -z.
TEST(Pipeline, PerspectiveCorrectCheckerboardAndNearPlaneClipping) {
  scene::Scene s = base_scene(160, 120);
  s.camera.eye = {0.3f, 1.0f, 2.0f};
  s.camera.target = {0, 0, -4};
  s.camera.near = 0.5f;
  const float R = 20;
  mesh::IndexedMesh floor = quad_mesh({-R, 0, R}, {R, 0, R}, {R, 0, -R}, {-R, 0, -R});
  s.materials[0].kd_map = std::make_shared<scene::Texture>(scene::checker_texture(64, 16, glm::vec3(1), glm::vec3(0)));
  s.materials[0].sampler.filter = scene::Filter::Nearest;
  s.materials[0].ka = glm::vec3(0);
  s.materials[0].kd = glm::vec3(1);
  s.lights = {{.type = scene::LightType::Directional, .direction = {0, -1, 0}}};
  s.objects.push_back(object_of(floor));
  RasterOptions opt;
  opt.shading = scene::Shading::Phong;
  opt.aovs = kAovDepth;
  RasterImage img = render(s, opt);
  EXPECT_GT(img.stats.clipped, 0u);
  glm::dmat4 inv = glm::inverse(glm::dmat4(s.camera.clip_from_world(s.aspect())));
  glm::dmat4 view = glm::dmat4(s.camera.view_from_world());
  int checked = 0, wrong = 0, floor_pixels = 0;
  double worst_depth = 0;
  for (int y = 0; y < s.image.height; ++y)
    for (int x = 0; x < s.image.width; ++x) {
      double nx = (x + 0.5) / s.image.width * 2 - 1, ny = (y + 0.5) / s.image.height * 2 - 1;
      glm::dvec4 a = inv * glm::dvec4(nx, ny, -1, 1), b = inv * glm::dvec4(nx, ny, 1, 1);
      glm::dvec3 pa = glm::dvec3(a) / a.w, pb = glm::dvec3(b) / b.w;
      double t = -pa.y / (pb.y - pa.y);
      bool hits = t >= 0 && t <= 1;
      glm::dvec3 hit = pa + (pb - pa) * t;
      hits = hits && std::fabs(hit.x) < R && std::fabs(hit.z) < R;
      ASSERT_EQ(hits, std::isfinite(img.depth.at(x, y))) << x << "," << y;
      if (!hits) continue;
      ++floor_pixels;
      double eye_depth = -(view * glm::dvec4(hit, 1)).z;
      worst_depth = std::max(worst_depth, std::fabs(eye_depth - img.depth.at(x, y)) / eye_depth);
      double u = (hit.x + R) / (2 * R) * 16, v = (R - hit.z) / (2 * R) * 16;  // checks
      double fu = u - std::floor(u), fv = v - std::floor(v);
      if (std::min({fu, 1 - fu, fv, 1 - fv}) < 0.02 * (1 + eye_depth)) continue;  // near a check border
      bool white = (int(std::floor(u)) + int(std::floor(v))) % 2 == 0;
      ++checked;
      wrong += (img.color.at(x, y) > 0.5f) != white;
    }
  EXPECT_GT(floor_pixels, 8000);
  EXPECT_GT(checked, 4000);
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(worst_depth, 5e-4);  // float interpolation over a 40-unit floor
}

// Mip level selection: a 1-texel checker drawn texel-for-pixel is magnified (level 0, the
// exact pattern); drawn at half size it is minified by 2 (lambda = 1: level 1, all gray).
TEST(Pipeline, TrilinearPicksTheMipLevelFromQuadDerivatives) {
  for (int size : {64, 32}) {
    scene::Scene s = base_scene(size, size);
    s.camera.projection = scene::Projection::Orthographic;
    s.camera.ortho_height = 2;
    s.camera.eye = {0, 0, 1};
    s.materials[0].kd_map = std::make_shared<scene::Texture>(scene::checker_texture(64, 64, glm::vec3(1), glm::vec3(0)));
    s.materials[0].ka = glm::vec3(0);
    s.materials[0].kd = glm::vec3(1);
    s.lights = {{.type = scene::LightType::Directional, .direction = {0, 0, -1}}};
    s.objects.push_back(object_of(quad_mesh({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0})));
    RasterOptions opt;
    opt.shading = scene::Shading::Flat;
    RasterImage img = render(s, opt);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        float want = size == 64 ? ((x + y) % 2 == 0 ? 1.0f : 0.0f) : 0.5f;
        ASSERT_NEAR(img.color.at(x, y), want, 1e-5f) << size << ": " << x << "," << y;
      }
  }
}

TEST(Pipeline, MultisamplingResolvesCoverageFractions) {
  scene::Scene s = base_scene(40, 30);
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.eye = {0, 0, 1};
  s.materials[0] = {.name = "white", .ka = glm::vec3(0), .kd = glm::vec3(0), .emission = glm::vec3(1)};
  s.objects.push_back(object_of(quad_mesh({-0.9f, -0.95f, 0}, {0.8f, -0.6f, 0}, {0.3f, 0.9f, 0}, {-0.7f, 0.5f, 0})));
  for (int n : {2, 4, 8, 16}) {
    RasterOptions opt;
    opt.shading = scene::Shading::Flat;
    opt.aa = {scene::AaMethod::Msaa, n, scene::AaFilter::Box};
    RasterImage img = render(s, opt);
    int partial = 0;
    for (float v : img.color.values()) {
      float k = v * n;
      ASSERT_NEAR(k, std::round(k), 1e-4f);  // a multiple of 1/n
      partial += k > 0.5f && k < n - 0.5f;
    }
    EXPECT_GT(partial, 30) << n;
    EXPECT_EQ(msaa_sample_positions(n).size(), size_t(n));
  }
  // SSAA of a fully covered constant region equals the plain render there
  RasterOptions plain;
  plain.shading = scene::Shading::Flat;
  RasterImage p = render(s, plain);
  for (auto f : {scene::AaFilter::Box, scene::AaFilter::Tent, scene::AaFilter::Gaussian}) {
    RasterOptions o = plain;
    o.aa = {scene::AaMethod::Ssaa, 4, f};
    RasterImage a = render(s, o);
    EXPECT_NEAR(a.color.at(20, 15), p.color.at(20, 15), 1e-6f);
    EXPECT_NEAR(a.color.at(0, 29), 0.0f, 1e-6f);
  }
}

}  // namespace
}  // namespace cgpipe::raster

namespace cgpipe::raster {
namespace {

// Clipped and unclipped drawing of what lies inside the frustum are the same: a triangle with
// one corner on screen and two far off it, once with the far corners inside the guard band
// (not clipped) and once 8x farther along the same edge lines (clipped against the guard-band
// planes), covers the same pixels at the same depths.
TEST(Pipeline, GuardBandClippedAndUnclippedTrianglesCoverTheSamePixels) {
  const int W = 96, H = 64;
  auto render = [&](float far_px, RasterStats* stats) {
    scene::Scene s = base_scene(W, H);
    s.camera.projection = scene::Projection::Orthographic;
    s.camera.ortho_height = 2.0f;  // 1/32 world unit per pixel
    s.camera.eye = {0, 0, 4};
    s.camera.target = {0, 0, 0};
    s.camera.far = 10;
    s.materials[0].ka = s.materials[0].kd = glm::vec3(0);
    s.materials[0].emission = glm::vec3(1, 0.5f, 0.25f);
    const float u = far_px / 32.0f;  // world units
    const glm::vec3 a(0.3f, 0.2f, 0.5f);
    // Far corners along fixed directions from a, tilted in depth (z changes along them).
    const glm::vec3 d1 = glm::normalize(glm::vec3(-1.0f, -0.37f, -0.00001f)), d2 = glm::normalize(glm::vec3(-0.8f, 1.0f, 0.00002f));
    mesh::IndexedMesh m;
    m.positions = {a, a + u * d2, a + u * d1};
    m.add_face({0, 1, 2});
    s.objects.push_back(object_of(m));
    RasterScene rs(s);
    RasterOptions o = RasterOptions::from_settings(s.render);
    o.cull_backfaces = false;
    o.aovs = kAovDepth;
    RasterImage img = render_raster(rs, o, W, H);
    *stats = img.stats;
    return img;
  };
  RasterStats near_stats, far_stats;
  RasterImage inside = render(float(1 << 19), &near_stats);  // guard band: 2^20 pixels
  RasterImage beyond = render(float(1 << 22), &far_stats);
  EXPECT_EQ(near_stats.clipped, 0u);
  EXPECT_EQ(far_stats.clipped, 1u);
  int covered = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float da = inside.depth.pixel(x, y)[0], db = beyond.depth.pixel(x, y)[0];
      ASSERT_EQ(std::isfinite(da), std::isfinite(db)) << x << "," << y;
      if (!std::isfinite(da)) continue;
      ++covered;
      EXPECT_NEAR(da, db, 1e-4f) << x << "," << y;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(inside.color.pixel(x, y)[c], beyond.color.pixel(x, y)[c], 1e-6f);
    }
  EXPECT_GT(covered, W * H / 10);
  EXPECT_LT(covered, W * H * 9 / 10);
}

}  // namespace
}  // namespace cgpipe::raster
