// The pipeline's fast paths against independent definitions. The tiny-triangle loop against
// the brute-force top-left rule (an orthographic pixel-exact camera, vertices on the half-pixel
// lattice so that samples on edges and vertices are common). Deferred tiles
// (RasterOptions::deferred) against the forward pipeline as the reference (two
// independent paths: the forward pass's span and tiny-triangle loops, the deferred one's depth
// spans and color spans):
// bit-identical colors for stacks of quads drawn back to front and front to back, coincident
// surfaces (depth ties: the first drawn must win, as with a strict-less depth test),
// interpenetrating tilted triangles, a sphere, flat and Gouraud, one and two threads; and the
// fragment count shows the deferred path (and its reversed visibility pass) was taken. The
// AVX2 depth-box kernel (depth passes, deferred visibility) against the portable loops: the
// same depths, objects and images bit for bit.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <bit>

#include "cgpipe/core/parallel.hpp"
#include "cgpipe/core/rng.hpp"
#include "cgpipe/core/transform3d.hpp"
#include "cgpipe/raster/pipeline.hpp"
#include "cgpipe/scene/texture.hpp"
#include "raster_test_scenes.hpp"
#include "../src/depth_kernel.hpp"

namespace cgpipe::raster {
namespace {

using testing::base_scene;
using testing::geodesic_sphere;
using testing::object_of;
using testing::quad_mesh;
using testing::render;

// Half-pixel lattice coordinates (hx, hy) in fixed point (8 sub-pixel bits), counter-clockwise.
void ccw_fixed_point(const int64_t hx[3], const int64_t hy[3], int64_t x[3], int64_t y[3]) {
  for (int k = 0; k < 3; ++k) {
    x[k] = hx[k] * 128;
    y[k] = hy[k] * 128;
  }
  if ((x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]) < 0) {
    std::swap(x[1], x[2]);
    std::swap(y[1], y[2]);
  }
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
    std::string name = std::to_string(s.materials.size());  // not "m" + ...: GCC 12 -Wrestrict false positive
    s.materials.push_back({.name = name.insert(0, 1, 'm'), .ka = kd, .kd = kd});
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
  // and a dense one (sub-pixel triangles: the forward pass's tiny-triangle path)
  s.objects.push_back(object_of(geodesic_sphere(6, 0.35f), material({0.2f, 0.8f, 0.9f}),
                                xform3d::translate({-0.6f, 0.3f, -0.7f})));
  return s;
}

// SPEC.md section 1's coverage rule, written out (as in test_rasterizer.cpp): every edge
// function > 0, or = 0 on a left or top edge, for a counter-clockwise triangle.
bool covered_by_definition(const int64_t x[3], const int64_t y[3], int64_t sx, int64_t sy) {
  for (int i = 0; i < 3; ++i) {
    const int64_t ax = x[i], ay = y[i], bx = x[(i + 1) % 3], by = y[(i + 1) % 3];
    const int64_t cross = (bx - ax) * (sy - ay) - (by - ay) * (sx - ax);
    if (cross > 0) continue;
    if (cross < 0) return false;
    const int64_t nx = -(by - ay), ny = bx - ax;  // inward normal
    if (!(nx > 0 || (nx == 0 && ny < 0))) return false;
  }
  return true;
}

TEST(FastPaths, TinyTrianglesFollowTheTopLeftRule) {
  // World units are pixels: a 64x64 image seen orthographically, all of it exact in floats.
  scene::Scene s = base_scene(64, 64);
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.ortho_height = 64;
  s.camera.eye = {32, 32, 5};
  s.camera.target = {32, 32, 0};
  Pcg32 rng(8080);
  int covered_total = 0, on_edge = 0;
  for (int iter = 0; iter < 400; ++iter) {
    // (half pixels; some boxes cross the image border, some vertices lie outside it)
    const int64_t cx = rng.uniform_int(0, 64) * 2, cy = rng.uniform_int(0, 64) * 2;
    int64_t hx[3], hy[3];
    do {
      for (int k = 0; k < 3; ++k) {
        hx[k] = cx + rng.uniform_int(-3, 3);
        hy[k] = cy + rng.uniform_int(-3, 3);
      }
    } while ((hx[1] - hx[0]) * (hy[2] - hy[0]) - (hy[1] - hy[0]) * (hx[2] - hx[0]) == 0);
    mesh::IndexedMesh m;
    for (int k = 0; k < 3; ++k) m.positions.push_back({0.5f * float(hx[k]), 0.5f * float(hy[k]), 0.0f});
    m.add_face({0, 1, 2});
    m.normals.binding = mesh::Binding::PerVertex;
    m.normals.values.assign(3, glm::vec3(0, 0, 1));
    s.objects.assign(1, object_of(m));
    // Culling back faces, Gouraud takes the front end's own loop for whole triangles (its
    // box and pixel-center test in registers); a clockwise triangle then draws nothing.
    const bool front = (hx[1] - hx[0]) * (hy[2] - hy[0]) - (hy[1] - hy[0]) * (hx[2] - hx[0]) > 0;
    for (int variant = 0; variant < 4; ++variant) {
      const bool cull = variant >= 2;
      RasterOptions opt;
      opt.shading = variant % 2 ? scene::Shading::Gouraud : scene::Shading::Flat;
      opt.cull_backfaces = cull;
      opt.deferred = DeferredTiles::Never;
      const RasterImage img = render(s, opt);
      int64_t x[3], y[3];
      ccw_fixed_point(hx, hy, x, y);
      for (int py = 0; py < 64; ++py)
        for (int px = 0; px < 64; ++px) {
          const bool want = (front || !cull) && covered_by_definition(x, y, px * 256 + 128, py * 256 + 128);
          const bool got = img.color.at(px, py, 0) > 0 || img.color.at(px, py, 1) > 0 || img.color.at(px, py, 2) > 0;
          ASSERT_EQ(want, got) << "triangle " << iter << " pixel " << px << "," << py;
          covered_total += want;
          bool edge = false;
          for (int i = 0; i < 3; ++i) {
            const int64_t ax = x[i], ay = y[i], bx = x[(i + 1) % 3], by = y[(i + 1) % 3];
            edge = edge || (bx - ax) * (py * 256 + 128 - ay) - (by - ay) * (px * 256 + 128 - ax) == 0;
          }
          on_edge += edge;
        }
    }
  }
  EXPECT_GT(covered_total, 500);
  EXPECT_GT(on_edge, 500);  // the rule's cases were exercised
}

// render_depth's three row loops (tiny boxes, narrow boxes with fused coverage, wide rows
// from the scanline span) against the brute-force rule: depth < 1 exactly where covered.
TEST(FastPaths, DepthPassCoverageFollowsTheTopLeftRule) {
  const int W = 128;
  const glm::mat4 clip_from_world = glm::ortho(0.0f, float(W), 0.0f, float(W), -1.0f, 1.0f);  // exact: pixels
  Pcg32 rng(5151);
  int covered_total = 0, on_edge = 0;
  for (int iter = 0; iter < 300; ++iter) {
    const int64_t size = iter % 3 == 0 ? 3 : iter % 3 == 1 ? 40 : 160;  // half pixels
    int64_t hx[3], hy[3];
    do {
      for (int k = 0; k < 3; ++k) {
        hx[k] = rng.uniform_int(-20, 2 * W + 20 - size) ;
        hy[k] = rng.uniform_int(-20, 2 * W + 20 - size);
      }
      for (int k = 1; k < 3; ++k) {
        hx[k] = hx[0] + rng.uniform_int(-size, size);
        hy[k] = hy[0] + rng.uniform_int(-size, size);
      }
    } while ((hx[1] - hx[0]) * (hy[2] - hy[0]) - (hy[1] - hy[0]) * (hx[2] - hx[0]) == 0);
    scene::Scene s = base_scene(W, W);
    mesh::IndexedMesh m;
    for (int k = 0; k < 3; ++k) m.positions.push_back({0.5f * float(hx[k]), 0.5f * float(hy[k]), 0.25f});
    m.add_face({0, 1, 2});
    s.objects.push_back(object_of(m));
    const RasterScene rs(s);
    const DepthImage d = render_depth(rs, clip_from_world, W, W, {});
    int64_t x[3], y[3];
    ccw_fixed_point(hx, hy, x, y);
    for (int py = 0; py < W; ++py)
      for (int px = 0; px < W; ++px) {
        const int64_t sx = px * 256 + 128, sy = py * 256 + 128;
        const bool want = covered_by_definition(x, y, sx, sy);
        ASSERT_EQ(want, d.at(px, py) < 1.0f) << "triangle " << iter << " pixel " << px << "," << py;
        covered_total += want;
        for (int i = 0; i < 3; ++i)
          on_edge += (x[(i + 1) % 3] - x[i]) * (sy - y[i]) - (y[(i + 1) % 3] - y[i]) * (sx - x[i]) == 0;
      }
  }
  EXPECT_GT(covered_total, 20000);
  EXPECT_GT(on_edge, 1000);
}

// The AVX2 kernel (when the CPU has it) against the portable loops it replaces: render_depth
// with objects and a polygon offset, at a size where large triangles' edge values exceed 32
// bits (the kernel must decline them) and small ones do not, and deferred tiles (the
// reversed visibility pass with its depth ties): every value equal.
TEST(FastPaths, DepthKernelMatchesThePortableLoops) {
  if (!detail::depth_box_kernel_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  struct Restore {
    ~Restore() { detail::set_depth_box_kernel(true); }
  } restore;
  const scene::Scene s = layered_scene(true, 31);
  const RasterScene rs(s);
  const glm::mat4 clip = rs.camera.clip_from_world(1.0f);
  for (int size : {97, 2500}) {
    const DepthPassOptions opt{.offset_factor = 1.5f, .offset_units = 2.0f, .want_object = true};
    detail::set_depth_box_kernel(true);
    const DepthImage a = render_depth(rs, clip, size, size, opt);
    detail::set_depth_box_kernel(false);
    const DepthImage b = render_depth(rs, clip, size, size, opt);
    ASSERT_EQ(a.depth.size(), b.depth.size());
    size_t drawn = 0;
    for (size_t i = 0; i < a.depth.size(); ++i) {
      ASSERT_EQ(std::bit_cast<uint32_t>(a.depth[i]), std::bit_cast<uint32_t>(b.depth[i])) << size << " pixel " << i;
      ASSERT_EQ(a.object[i], b.object[i]) << size << " pixel " << i;
      drawn += a.depth[i] < 1.0f;
    }
    EXPECT_GT(drawn, a.depth.size() / 2);
  }
  for (bool b2f : {true, false}) {
    const scene::Scene l = layered_scene(b2f, 41);
    RasterOptions opt;
    opt.deferred = DeferredTiles::Always;
    detail::set_depth_box_kernel(true);
    const RasterImage a = render(l, opt);
    detail::set_depth_box_kernel(false);
    const RasterImage b = render(l, opt);
    const size_t n = size_t(a.color.width()) * size_t(a.color.height()) * 3;
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(a.color.data()[i], b.color.data()[i]) << "b2f " << b2f << " value " << i;
  }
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
        if (b2f) {
          EXPECT_LT(2 * b.stats.fragments, a.stats.fragments);
        }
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
