// Tangent frames, bump / normal mapping and displacement (mapping.hpp) against independent
// definitions: the analytic dP/du of an affine uv map, the analytic tilt of a linear height
// ramp (and its wrapped / clamped edge texels worked out by hand), exact motion of planes,
// spheres and boxes under a constant height, and watertightness of a displaced closed cube
// checked by counting edges after welding by position.
#include "cgpipe/raster/mapping.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <tuple>
#include <utility>

#include "cgpipe/core/error.hpp"
#include "cgpipe/mesh/indexed_mesh.hpp"
#include "cgpipe/scene/primitives.hpp"

namespace cgpipe::raster {
namespace {

void expect_near(glm::vec3 a, glm::vec3 b, float tol, const char* what = "") {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// A RasterMesh as the pipeline builds it: attributes split at seams, one vertex per
// distinct corner, polygons fanned.
RasterMesh raster_mesh_of(const mesh::IndexedMesh& im) {
  mesh::IndexedMesh s = mesh::split_attribute_seams(im);
  RasterMesh m;
  m.positions = s.positions;
  for (uint32_t v = 0; v < s.num_vertices(); ++v) {
    m.normals.push_back(glm::normalize(s.normals.values[v]));
    m.uvs.push_back(s.uvs.present() ? s.uvs.values[v] : glm::vec2(0));
  }
  for (uint32_t f = 0; f < s.num_faces(); ++f) {
    auto face = s.face(mesh::FaceHandle(f));
    for (size_t k = 1; k + 1 < face.size(); ++k) m.indices.insert(m.indices.end(), {face[0], face[k], face[k + 1]});
  }
  return m;
}

// The unit square in the y = 0 plane facing +y, uv = (x, z).
RasterMesh plane_quad() {
  RasterMesh m;
  m.positions = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  m.uvs = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

scene::Texture constant_texture(float value, int w = 8, int h = 8) { return scene::Texture(ImageF(w, h, 1, value)); }

// Deterministic pseudo-random heights in [0, 1).
scene::Texture noise_texture(int size) {
  ImageF img(size, size, 1);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      double v = std::sin(i * 12.9898 + j * 78.233) * 43758.5453;
      img.at(i, j) = float(v - std::floor(v));
    }
  return scene::Texture(img);
}

double max_edge_length(const RasterMesh& m) {
  double best = 0;
  for (size_t i = 0; i < m.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k)
      best = std::max(best,
                      double(glm::length(m.positions[m.indices[i + k]] - m.positions[m.indices[i + (k + 1) % 3]])));
  return best;
}

// Welds by exact position: the index of each vertex's position class.
std::vector<uint32_t> weld(const RasterMesh& m, uint32_t& count) {
  std::map<std::tuple<float, float, float>, uint32_t> ids;
  std::vector<uint32_t> out;
  for (const auto& p : m.positions)
    out.push_back(ids.emplace(std::tuple(p.x, p.y, p.z), uint32_t(ids.size())).first->second);
  count = uint32_t(ids.size());
  return out;
}

// Closed and consistently oriented after welding: every directed edge once, its reverse once.
void expect_watertight(const RasterMesh& m) {
  uint32_t nw = 0;
  std::vector<uint32_t> w = weld(m, nw);
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t i = 0; i < m.indices.size(); i += 3)
    for (int k = 0; k < 3; ++k) ++directed[{w[m.indices[i + k]], w[m.indices[i + (k + 1) % 3]]}];
  int bad = 0;
  for (const auto& [e, c] : directed) {
    auto rev = directed.find({e.second, e.first});
    bad += c != 1 || rev == directed.end() || rev->second != 1;
  }
  EXPECT_EQ(bad, 0) << "of " << directed.size() << " directed edges";
}

// ---- tangents -----------------------------------------------------------------------

// A planar quad P(u, v) = O + u A + v B over a skewed uv quadrilateral.
struct AffineQuad {
  glm::vec3 o{0.3f, -0.2f, 0.5f}, a{1.2f, 0.4f, -0.3f}, b{0.2f, 0.9f, 0.5f};
  std::vector<glm::vec2> uv{{0.1f, 0.2f}, {0.9f, 0.15f}, {0.8f, 0.7f}, {0.05f, 0.95f}};
  std::vector<glm::vec3> positions() const {
    std::vector<glm::vec3> p;
    for (auto q : uv) p.push_back(o + q.x * a + q.y * b);
    return p;
  }
};

TEST(Tangents, PlanarQuadIsTheAnalyticDpDu) {
  AffineQuad q;
  const glm::vec3 n = glm::normalize(glm::cross(q.a, q.b));
  std::vector<glm::vec3> normals(4, n);
  std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  auto t = compute_tangents(q.positions(), normals, q.uv, idx);
  ASSERT_EQ(t.size(), 4u);
  const glm::vec3 want = glm::normalize(q.a);  // dP/du, already perpendicular to n
  const float want_w = glm::dot(glm::cross(n, want), q.b) < 0 ? -1.0f : 1.0f;
  EXPECT_EQ(want_w, 1.0f);
  for (auto v : t) {
    expect_near(glm::vec3(v), want, 1e-5f);
    EXPECT_EQ(v.w, want_w);
  }
}

TEST(Tangents, MirroredUvsFlipHandedness) {
  AffineQuad q;
  auto p = q.positions();
  std::vector<glm::vec2> mirrored;
  for (auto uv : q.uv) mirrored.push_back({1 - uv.x, uv.y});  // P = O + (1 - u') A + v B: dP/du' = -A
  const glm::vec3 n = glm::normalize(glm::cross(q.a, q.b));
  std::vector<glm::vec3> normals(4, n);
  std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
  auto t = compute_tangents(p, normals, mirrored, idx);
  const glm::vec3 want = -glm::normalize(q.a);
  for (auto v : t) {
    expect_near(glm::vec3(v), want, 1e-5f);
    EXPECT_EQ(v.w, glm::dot(glm::cross(n, want), q.b) < 0 ? -1.0f : 1.0f);
    EXPECT_EQ(v.w, -1.0f);
  }
}

TEST(Tangents, WeldedByValueNotByIndex) {
  // A bumpy fan (apex plus a ring) with per-vertex normals: every triangle offers a different
  // dP/du, so a vertex's tangent depends on all its triangles.
  std::vector<glm::vec3> p = {{0, 0.4f, 0}};
  std::vector<glm::vec2> uv = {{0.5f, 0.5f}};
  const int ring = 7;
  for (int i = 0; i < ring; ++i) {
    float a = 6.2831853f * float(i) / ring;
    p.push_back({std::cos(a), 0.1f * float(i % 3), std::sin(a)});
    uv.push_back({0.5f + 0.45f * std::cos(a + 0.2f), 0.5f + 0.4f * std::sin(a)});
  }
  std::vector<glm::vec3> n;
  for (auto q : p) n.push_back(glm::normalize(q + glm::vec3(0, 1.5f, 0)));
  std::vector<uint32_t> shared;
  for (int i = 0; i < ring; ++i) shared.insert(shared.end(), {0u, uint32_t(1 + (i + 1) % ring), uint32_t(1 + i)});
  auto ts = compute_tangents(p, n, uv, shared);
  // The same mesh as a soup: every corner its own vertex, equal values stored apart.
  std::vector<glm::vec3> sp, sn;
  std::vector<glm::vec2> suv;
  std::vector<uint32_t> sidx;
  for (uint32_t v : shared) {
    sidx.push_back(uint32_t(sp.size()));
    sp.push_back(p[v]);
    sn.push_back(n[v]);
    suv.push_back(uv[v]);
  }
  auto tsoup = compute_tangents(sp, sn, suv, sidx);
  for (size_t c = 0; c < shared.size(); ++c) {
    EXPECT_EQ(tsoup[c], ts[shared[c]]) << "corner " << c;  // bit for bit
  }
  for (size_t v = 0; v < p.size(); ++v) {
    EXPECT_NEAR(glm::length(glm::vec3(ts[v])), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(glm::vec3(ts[v]), n[v]), 0.0f, 1e-6f);
  }
}

TEST(Tangents, DegenerateInputsGiveFiniteUnitPerpendicularTangents) {
  // Triangle 0: all uvs equal; 1: collapsed positions; 2: zero normals; 3: NaN position.
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 2, 2}, {2, 2, 2}, {2, 2, 2},
                              {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {nan, 0, 0}, {1, 0, 3}, {0, 1, 3}};
  std::vector<glm::vec3> n = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}, {0, 1, 0}, {0, 1, 0},
                              {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  std::vector<glm::vec2> uv = {{0.3f, 0.3f}, {0.3f, 0.3f}, {0.3f, 0.3f}, {0, 0}, {1, 0}, {0, 1},
                               {0, 0},       {1, 0},       {0, 1},       {0, 0}, {1, 0}, {0, 1}};
  std::vector<uint32_t> idx = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  auto t = compute_tangents(p, n, uv, idx);
  for (size_t v = 0; v < p.size(); ++v) {
    glm::vec3 tv(t[v]);
    ASSERT_TRUE(std::isfinite(tv.x) && std::isfinite(tv.y) && std::isfinite(tv.z) && std::isfinite(t[v].w)) << v;
    EXPECT_NEAR(glm::length(tv), 1.0f, 1e-6f) << v;
    EXPECT_NEAR(glm::dot(tv, n[v]), 0.0f, 1e-6f) << v;
    EXPECT_TRUE(t[v].w == 1.0f || t[v].w == -1.0f) << v;
  }
  EXPECT_EQ(compute_tangents(p, n, uv, idx), t);  // deterministic
  std::vector<uint32_t> bad = {0, 1, 12};
  EXPECT_THROW(compute_tangents(p, n, uv, bad), Error);
  EXPECT_THROW(compute_tangents(p, std::span(n).first(3), uv, idx), Error);
}

// ---- bump and normal maps -------------------------------------------------------------

struct Frame {
  glm::vec3 n, t, b;
};
Frame tilted_frame() {
  glm::vec3 n = glm::normalize(glm::vec3(0.3f, 0.8f, 0.5f));
  glm::vec3 t = glm::normalize(glm::cross(glm::vec3(0, 0, 1), n));
  return {n, t, glm::cross(n, t)};
}

TEST(Bump, ConstantHeightReturnsNExactly) {
  scene::Texture tex = constant_texture(0.37f, 16, 8);
  Frame f = tilted_frame();
  const float lambdas[] = {0.0f, -3.0f, 1.5f, 40.0f, std::numeric_limits<float>::quiet_NaN()};
  for (scene::Wrap w : {scene::Wrap::Repeat, scene::Wrap::Clamp, scene::Wrap::Mirror})
    for (scene::Filter fl : {scene::Filter::Nearest, scene::Filter::Bilinear, scene::Filter::Trilinear})
      for (float lambda : lambdas)
        for (glm::vec2 st : {glm::vec2(0.5f, 0.5f), glm::vec2(0.0f, 1.0f), glm::vec2(-3.2f, 7.9f)}) {
          glm::vec3 r = bump_normal(tex, {w, fl}, st, lambda, 5.0f, f.n, f.t, f.b);
          EXPECT_EQ(r, f.n);
        }
}

// h = k s on a W-texel ramp: texel i holds k (i + 1/2) / W, which bilinear reproduces exactly
// in the interior (and so does every box-filtered mip level).
scene::Texture ramp_texture(int w, int h, float k, bool along_t) {
  ImageF img(w, h, 1);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      img.at(i, j) = along_t ? k * (float(j) + 0.5f) / float(h) : k * (float(i) + 0.5f) / float(w);
  return scene::Texture(img);
}

TEST(Bump, LinearRampGivesTheAnalyticTilt) {
  const float k = 3.0f, scale = 0.2f;
  Frame f = tilted_frame();
  scene::Texture rs = ramp_texture(64, 16, k, false), rt = ramp_texture(16, 64, k, true);
  const glm::vec3 want_s = glm::normalize(f.n - scale * k * f.t), want_t = glm::normalize(f.n - scale * k * f.b);
  for (glm::vec2 st : {glm::vec2(0.5f, 0.5f), glm::vec2(0.23f, 0.71f), glm::vec2(0.77f, 0.31f)}) {
    expect_near(bump_normal(rs, {scene::Wrap::Repeat, scene::Filter::Bilinear}, st, 0, scale, f.n, f.t, f.b), want_s,
                1e-4f, "s ramp");
    expect_near(bump_normal(rt, {scene::Wrap::Repeat, scene::Filter::Bilinear}, st, 0, scale, f.n, f.t, f.b), want_t,
                1e-4f, "t ramp");
    // Level 1 of the ramp is the same ramp at half resolution.
    expect_near(bump_normal(rs, {scene::Wrap::Repeat, scene::Filter::Trilinear}, st, 1.0f, scale, f.n, f.t, f.b),
                want_s, 1e-4f, "s ramp, level 1");
  }
}

TEST(Bump, WrapModesApplyAtTheEdge) {
  // At s = 1/2W (texel 0's center) the differences reach texel 1 and the texel left of 0.
  const int w = 32;
  const float k = 2.0f, scale = 0.1f;
  Frame f = tilted_frame();
  scene::Texture r = ramp_texture(w, 8, k, false);
  const glm::vec2 st(0.5f / w, 0.5f);
  // Clamp: the left neighbour is texel 0 again: dh/ds = (1.5 - 0.5) k / W / (2 / W) = k / 2.
  expect_near(bump_normal(r, {scene::Wrap::Clamp, scene::Filter::Bilinear}, st, 0, scale, f.n, f.t, f.b),
              glm::normalize(f.n - scale * (k / 2) * f.t), 1e-4f, "clamp");
  // Repeat: it is texel W-1: dh/ds = (1.5 - (W - 0.5)) k / W · W / 2 = k (2 - W) / 2.
  expect_near(bump_normal(r, {scene::Wrap::Repeat, scene::Filter::Bilinear}, st, 0, scale, f.n, f.t, f.b),
              glm::normalize(f.n - scale * (k * (2 - w) / 2) * f.t), 1e-4f, "repeat");
}

TEST(NormalMap, FlatTexelReturnsNAndATiltedOneRotates) {
  Frame f = tilted_frame();
  ImageF flat(4, 4, 3);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      flat.at(i, j, 0) = 0.5f;
      flat.at(i, j, 1) = 0.5f;
      flat.at(i, j, 2) = 1.0f;
    }
  scene::Texture tf(flat);
  for (glm::vec2 st : {glm::vec2(0.1f, 0.9f), glm::vec2(0.5f, 0.5f)})
    EXPECT_EQ(normal_map_normal(tf, {}, st, 0.7f, f.n, f.t, f.b), f.n);
  ImageF tilt(2, 2, 3);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) {
      tilt.at(i, j, 0) = 0.8f;  // m = (0.6, -0.2, 0.6)
      tilt.at(i, j, 1) = 0.4f;
      tilt.at(i, j, 2) = 0.8f;
    }
  expect_near(normal_map_normal(scene::Texture(tilt), {}, {0.3f, 0.3f}, 0, f.n, f.t, f.b),
              glm::normalize(0.6f * f.t - 0.2f * f.b + 0.6f * f.n), 1e-5f);
}

// ---- displacement -------------------------------------------------------------------

TEST(Displace, PlaneMovesByExactlyScaleTimesHeight) {
  RasterMesh m = plane_quad();
  m.tangents.assign(4, glm::vec4(1, 0, 0, 1));
  // Longest edge sqrt(2) (the diagonal) must reach 0.2: 2^L >= 7.07, L = 3 levels of 1:4.
  displace_mesh(m, constant_texture(0.5f), {}, 0.5f, 0.2f, 1'000'000);
  EXPECT_EQ(m.num_triangles(), 2u * 64u);
  EXPECT_TRUE(m.tangents.empty());
  EXPECT_LE(max_edge_length(m), 0.2);
  for (size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_EQ(m.positions[v].y, 0.25f);
    EXPECT_EQ(m.positions[v].x * 8, std::round(m.positions[v].x * 8));  // on the 1/8 grid
    expect_near(m.normals[v], {0, 1, 0}, 1e-6f);
  }
}

TEST(Displace, SphereMovesRadiallyByExactlyScaleTimesHeight) {
  RasterMesh base = raster_mesh_of(scene::tessellate(scene::Sphere{}, 16));
  const double e0 = max_edge_length(base);
  const float max_edge = float(0.6 * e0);  // one level: every chord halves
  RasterMesh sub = base, disp = base;
  displace_mesh(sub, constant_texture(0.0f), {}, 0.2f, max_edge, 1'000'000);  // subdivided, not moved
  displace_mesh(disp, constant_texture(0.5f), {}, 0.2f, max_edge, 1'000'000);
  ASSERT_EQ(sub.num_triangles(), 4 * base.num_triangles());
  ASSERT_EQ(disp.positions.size(), sub.positions.size());
  // Level-1 midpoints (pa + pb) / 2 have normal normalize(na + nb) = their own direction, so
  // every vertex moves outward along its position by 0.1.
  for (size_t v = 0; v < sub.positions.size(); ++v) {
    const glm::vec3 p = sub.positions[v], q = disp.positions[v];
    EXPECT_NEAR(glm::length(q) - glm::length(p), 0.1f, 2e-6f) << v;
    expect_near(glm::normalize(q), glm::normalize(p), 2e-6f);
    expect_near(disp.normals[v], glm::normalize(q), 0.1f);  // recomputed from the faces
  }
  expect_watertight(disp);
}

TEST(Displace, BoxMovesByTheMeanOfItsSplitNormals) {
  RasterMesh base = raster_mesh_of(scene::tessellate(scene::Box{}, 16));
  RasterMesh sub = base, disp = base;
  displace_mesh(sub, constant_texture(0.0f), {}, 0.25f, 0.5f, 1'000'000);
  displace_mesh(disp, constant_texture(1.0f), {}, 0.25f, 0.5f, 1'000'000);
  ASSERT_EQ(disp.positions.size(), sub.positions.size());
  // A vertex on k faces of [-1, 1]^3 has k copies (one per face normal): it moves by
  // 0.25 · (sum of those face normals) / k.
  for (size_t v = 0; v < sub.positions.size(); ++v) {
    const glm::vec3 p = sub.positions[v];
    glm::vec3 sum(0);
    int faces = 0;
    for (int a = 0; a < 3; ++a)
      if (std::fabs(p[a]) == 1.0f) {
        glm::vec3 e(0);
        e[a] = p[a];
        sum += e;
        ++faces;
      }
    ASSERT_GT(faces, 0);
    expect_near(disp.positions[v] - p, 0.25f * sum / float(faces), 1e-6f);
  }
  expect_watertight(disp);
}

TEST(Displace, ClosedCubeWithSeamsStaysWatertight) {
  RasterMesh base = raster_mesh_of(scene::tessellate(scene::Box{}, 16));
  expect_watertight(base);
  RasterMesh sub = base, disp = base;
  scene::Texture noise = noise_texture(16);
  displace_mesh(sub, noise, {}, 0.0f, 0.15f, 1'000'000);
  displace_mesh(disp, noise, {}, 0.1f, 0.15f, 1'000'000);
  ASSERT_EQ(disp.num_triangles(), sub.num_triangles());
  uint32_t n_sub = 0, n_disp = 0;
  weld(sub, n_sub);
  weld(disp, n_disp);
  EXPECT_EQ(n_disp, n_sub);  // no seam vertex was pulled apart
  // The seams really see different heights on their two sides (else the test proves little).
  int moved_off_normal = 0;
  for (size_t v = 0; v < sub.positions.size(); ++v) {
    glm::vec3 d = disp.positions[v] - sub.positions[v];
    ASSERT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
    moved_off_normal += glm::length(d - glm::dot(d, sub.normals[v]) * sub.normals[v]) > 1e-4f;
  }
  EXPECT_GT(moved_off_normal, 0);
  expect_watertight(disp);
  // Normals: area-weighted face normals summed over every vertex at the same position.
  uint32_t nw = 0;
  std::vector<uint32_t> w = weld(disp, nw);
  std::vector<glm::dvec3> acc(nw, glm::dvec3(0));
  for (size_t i = 0; i < disp.indices.size(); i += 3) {
    glm::dvec3 a(disp.positions[disp.indices[i]]), b(disp.positions[disp.indices[i + 1]]),
        c(disp.positions[disp.indices[i + 2]]);
    for (int k = 0; k < 3; ++k) acc[w[disp.indices[i + k]]] += glm::cross(b - a, c - a);
  }
  for (size_t v = 0; v < disp.positions.size(); ++v)
    expect_near(disp.normals[v], glm::vec3(glm::normalize(acc[w[v]])), 1e-5f, "normal");
}

TEST(Displace, SeamWithReversedVertexOrderSplitsIdentically) {
  // Two triangles sharing the diagonal p1-p2 through a seam: the right triangle has its own
  // copies of p1 and p2 (other uvs), stored in the opposite index order.
  const glm::vec3 p0(0.0f, 0.0f, 0.1f), p1(0.1f, 0.7f, 0.3f), p2(0.9f, 0.2f, 0.65f), p3(1.1f, 0.9f, 0.7f);
  RasterMesh seam;
  seam.positions = {p0, p1, p2, p2, p1, p3};
  seam.uvs = {{0, 0}, {0, 1}, {1, 0}, {0.3f, 0.1f}, {0.2f, 0.9f}, {0.9f, 0.8f}};
  seam.indices = {0, 2, 1, 3, 5, 4};
  RasterMesh joined;
  joined.positions = {p0, p1, p2, p3};
  joined.uvs = {{0, 0}, {0, 1}, {1, 0}, {0.9f, 0.8f}};
  joined.indices = {0, 2, 1, 2, 3, 1};
  for (RasterMesh* m : {&seam, &joined}) {
    m->normals.assign(m->positions.size(), glm::normalize(glm::cross(p2 - p0, p1 - p0)));
    displace_mesh(*m, noise_texture(8), {}, 0.05f, 0.05f, 1'000'000);
  }
  ASSERT_EQ(seam.num_triangles(), joined.num_triangles());
  ASSERT_GT(seam.num_triangles(), 100u);
  uint32_t n_seam = 0, n_joined = 0;
  weld(seam, n_seam);
  weld(joined, n_joined);
  EXPECT_EQ(n_seam, n_joined);  // every seam vertex has its twin at the same position
  EXPECT_GT(seam.positions.size(), n_seam);
}

TEST(Displace, EdgeTargetIsMetWithTheFewestLevels) {
  RasterMesh m = raster_mesh_of(scene::tessellate(scene::Box{}, 16));  // 2 x 2 unit cells per face
  const uint32_t t0 = m.num_triangles();
  ASSERT_EQ(t0, 6u * 2 * 2 * 2);
  // Longest edge sqrt(2): two levels leave 0.354 > 0.3, three 0.177.
  displace_mesh(m, constant_texture(0.0f), {}, 1.0f, 0.3f, 1'000'000);
  EXPECT_EQ(m.num_triangles(), t0 * 64);
  EXPECT_LE(max_edge_length(m), 0.3);
  EXPECT_GT(max_edge_length(m), 0.3 / 2);
}

TEST(Displace, TriangleBudgetIsNeverExceeded) {
  RasterMesh a = plane_quad();
  displace_mesh(a, constant_texture(0.2f), {}, 1.0f, 1e-4f, 100);  // 2, 8, 32; 128 would pass 100
  EXPECT_EQ(a.num_triangles(), 32u);
  RasterMesh b = plane_quad();
  displace_mesh(b, constant_texture(0.2f), {}, 1.0f, 0.0f, 512);  // max_edge 0: the budget decides
  EXPECT_EQ(b.num_triangles(), 512u);
  RasterMesh c = plane_quad();
  displace_mesh(c, constant_texture(0.2f), {}, 1.0f, 1e-4f, 1);  // already over: left as is
  EXPECT_EQ(c.num_triangles(), 2u);
  for (const auto& p : c.positions) EXPECT_FLOAT_EQ(p.y, 0.2f);
}

TEST(Displace, BadArgumentsAreErrors) {
  RasterMesh m = plane_quad();
  scene::Texture h = constant_texture(1.0f);
  EXPECT_THROW(displace_mesh(m, h, {}, std::numeric_limits<float>::infinity(), 0.1f, 100), Error);
  EXPECT_THROW(displace_mesh(m, h, {}, std::numeric_limits<float>::quiet_NaN(), 0.1f, 100), Error);
  EXPECT_THROW(displace_mesh(m, h, {}, 1.0f, std::numeric_limits<float>::quiet_NaN(), 100), Error);
  EXPECT_THROW(displace_mesh(m, scene::Texture(), {}, 1.0f, 0.1f, 100), Error);
  EXPECT_THROW(displace_mesh(m, constant_texture(1e30f), {}, 1e30f, 0.1f, 100), Error);  // offset overflows
  RasterMesh broken = plane_quad();
  broken.indices.push_back(9);
  EXPECT_THROW(displace_mesh(broken, h, {}, 1.0f, 0.1f, 100), Error);
  EXPECT_EQ(m.num_triangles(), 2u);  // untouched by the refused calls
}

TEST(Displace, DefaultEdgeIsTheDiagonalOver128) {
  RasterMesh m = raster_mesh_of(scene::tessellate(scene::Box{{-1, -2, 0}, {3, 1, 2}}, 8));
  EXPECT_NEAR(default_displacement_edge(m), std::sqrt(16.0f + 9.0f + 4.0f) / 128.0f, 1e-6f);
  EXPECT_EQ(default_displacement_edge(RasterMesh{}), 0.0f);
}

}  // namespace
}  // namespace cgpipe::raster
