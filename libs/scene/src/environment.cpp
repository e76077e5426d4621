// Environment lookups (texture.hpp): seamless cube-map filtering, equirectangular and sphere
// maps, and the dispatch over the three kinds.
//
// Seamless cube filtering follows OpenGL 4.6 core, section 8.13.1 (TEXTURE_CUBE_MAP_SEAMLESS):
// the face and its (s, t) come from table 8.19 (cube_face), the bilinear footprint of eq.
// 8.11 is formed in that face's texel grid without wrapping, and a footprint texel that falls
// one texel outside the face (the "border") is replaced by the texel of the neighbouring face
// that touches it across the edge. When a footprint texel is outside in both directions (a
// cube corner, where no face has it) it is the average of the three other footprint texels,
// the spec's recommended choice. Trilinear filtering does this at two levels of each face's
// own pyramid and blends as sample(Texture) does.
//
// The neighbour is found geometrically, which needs no edge table to get wrong: the texel
// center beyond the edge lies at distance e = 1/n (face-plane units, the plane being the
// [-1, 1]^2 square at distance 1) past the edge on the unfolded plane; folding the plane
// over the cube's edge puts it at distance e from the edge on the neighbour face, i.e. at the
// point (1 - e) * major_axis + edge_side_axis + (coordinate along the edge) * other_axis,
// which table 8.19 maps to the neighbour's texel center. Only out-of-face texels pay for
// this; a footprint inside one face is exactly sample_bilinear with CLAMP_TO_EDGE (the
// non-seamless lookup), bit for bit.
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cgpipe/scene/texture.hpp"

namespace cgpipe::scene {

namespace {

// The cube-space point m * major + sc * s_axis + tc * t_axis of face f: table 8.19 read
// backwards (m = 1 gives the face plane, where cube_face returns (sc, tc) again).
glm::vec3 face_point(CubeFace f, float m, float sc, float tc) {
  switch (f) {
    case CubeFace::PosX: return {m, -tc, -sc};
    case CubeFace::NegX: return {-m, -tc, sc};
    case CubeFace::PosY: return {sc, m, tc};
    case CubeFace::NegY: return {sc, -m, -tc};
    case CubeFace::PosZ: return {sc, -tc, m};
    case CubeFace::NegZ: return {-sc, -tc, -m};
  }
  return {m, 0.0f, 0.0f};
}

// Texel (i, j) (image indices, row 0 = bottom = t 1 of table 8.19) of level k of face f,
// where exactly one of i, j may be one step outside [0, n): then the neighbour's texel.
glm::vec3 edge_texel(const CubeMap& cube, CubeFace f, int k, int n, int i, int j) {
  const Texture& tex = cube.faces[size_t(f)];
  bool out_i = i < 0 || i >= n, out_j = j < 0 || j >= n;
  if (!out_i && !out_j) return tex.texel(k, i, j);
  // The texel center in the face's table-8.19 coordinates (t flipped from the image row).
  float inv = 1.0f / float(n);
  float sc = float(2 * i + 1) * inv - 1.0f;
  float tc = 1.0f - float(2 * j + 1) * inv;
  float e;  // how far past the edge, in face-plane units
  if (out_i) {
    e = std::fabs(sc) - 1.0f;
    sc = sc > 0.0f ? 1.0f : -1.0f;
  } else {
    e = std::fabs(tc) - 1.0f;
    tc = tc > 0.0f ? 1.0f : -1.0f;
  }
  CubeCoord c = cube_face(face_point(f, 1.0f - e, sc, tc));
  // c.st is that neighbour's texel center; floor picks it (half a texel of margin).
  int i2 = std::clamp(int(std::floor(c.st.x * float(n))), 0, n - 1);
  int j2 = std::clamp(int(std::floor((1.0f - c.st.y) * float(n))), 0, n - 1);
  return cube.faces[size_t(c.face)].texel(k, i2, j2);
}

// GL_LINEAR at level k of face f with seamless edges; st in image orientation (s, 1 - t).
glm::vec3 bilinear_seamless(const CubeMap& cube, CubeFace f, int k, glm::vec2 st) {
  const Texture& tex = cube.faces[size_t(f)];
  int n = tex.width(k);
  // The same arithmetic as sample_bilinear (s, t in [0, 1] here, so no reduction).
  double u = double(st.x) * n - 0.5, v = double(st.y) * n - 0.5;
  int i0 = int(std::floor(u)), j0 = int(std::floor(v));
  int i1 = i0 + 1, j1 = j0 + 1;
  if (i0 >= 0 && j0 >= 0 && i1 < n && j1 < n) return sample_bilinear(tex, k, st, Wrap::Clamp);
  float a = float(u - std::floor(u)), b = float(v - std::floor(v));
  bool oi0 = i0 < 0, oi1 = i1 >= n, oj0 = j0 < 0, oj1 = j1 >= n;
  glm::vec3 t00, t10, t01, t11;
  // At most one index per axis is outside (u in [-1/2, n - 1/2]); a texel outside in both
  // axes is the corner: filled in afterwards from the other three.
  bool c00 = oi0 && oj0, c10 = oi1 && oj0, c01 = oi0 && oj1, c11 = oi1 && oj1;
  if (!c00) t00 = edge_texel(cube, f, k, n, i0, j0);
  if (!c10) t10 = edge_texel(cube, f, k, n, i1, j0);
  if (!c01) t01 = edge_texel(cube, f, k, n, i0, j1);
  if (!c11) t11 = edge_texel(cube, f, k, n, i1, j1);
  const float third = 1.0f / 3.0f;
  if (c00) t00 = (t10 + t01 + t11) * third;
  if (c10) t10 = (t00 + t01 + t11) * third;
  if (c01) t01 = (t00 + t10 + t11) * third;
  if (c11) t11 = (t00 + t10 + t01) * third;
  return (1 - a) * (1 - b) * t00 + a * (1 - b) * t10 + (1 - a) * b * t01 + a * b * t11;
}

// GL_LINEAR on level k with separate wrap modes for s and t (OpenGL's TEXTURE_WRAP_S/T),
// the arithmetic of sample_bilinear.
glm::vec3 bilinear_wrap2(const Texture& tex, int k, glm::vec2 st, Wrap ws, Wrap wt) {
  int w = tex.width(k), h = tex.height(k);
  auto reduce = [](float x, Wrap wrap) {
    double d = std::isfinite(x) ? double(x) : 0.0;
    if (wrap == Wrap::Repeat) return d - std::floor(d);
    return std::clamp(d, -1.0, 2.0);  // Clamp (Mirror is not used here)
  };
  double u = reduce(st.x, ws) * w - 0.5, v = reduce(st.y, wt) * h - 0.5;
  double fu = std::floor(u), fv = std::floor(v);
  float a = float(u - fu), b = float(v - fv);
  int i0 = wrap_texel(int(fu), w, ws), i1 = wrap_texel(int(fu) + 1, w, ws);
  int j0 = wrap_texel(int(fv), h, wt), j1 = wrap_texel(int(fv) + 1, h, wt);
  return (1 - a) * (1 - b) * tex.texel(k, i0, j0) + a * (1 - b) * tex.texel(k, i1, j0) +
         (1 - a) * b * tex.texel(k, i0, j1) + a * b * tex.texel(k, i1, j1);
}

// sample(Texture)'s trilinear level selection (texture.hpp) over any per-level lookup.
template <typename Level>
glm::vec3 trilinear(int num_levels, float lambda, Level level) {
  if (!(lambda > 0.0f)) return level(0);  // NaN too
  int q = num_levels - 1;
  if (lambda >= float(q)) return level(q);
  int d1 = int(std::floor(lambda));
  float f = lambda - float(d1);
  glm::vec3 t1 = level(d1);
  if (f == 0.0f) return t1;
  glm::vec3 t2 = level(d1 + 1);
  return (1.0f - f) * t1 + f * t2;
}

glm::vec3 sample_map(const Texture& tex, glm::vec2 st, float lambda, Wrap ws, Wrap wt) {
  return trilinear(tex.num_levels(), lambda, [&](int k) { return bilinear_wrap2(tex, k, st, ws, wt); });
}

}  // namespace

glm::vec3 sample_seamless(const CubeMap& cube, glm::vec3 direction, float lambda) {
  CubeCoord c = cube_face(direction);
  // t = 0 is the face image's top row, our row n - 1 (as in sample(CubeMap)).
  glm::vec2 st{c.st.x, 1.0f - c.st.y};
  const Texture& tex = cube.faces[size_t(c.face)];
  return trilinear(tex.num_levels(), lambda, [&](int k) { return bilinear_seamless(cube, c.face, k, st); });
}

glm::vec2 equirect_coord(glm::vec3 d) {
  const float pi = std::numbers::pi_v<float>;
  float s = 0.5f + std::atan2(d.x, -d.z) / (2.0f * pi);
  float t = 0.5f + std::asin(std::clamp(d.y, -1.0f, 1.0f)) / pi;
  return {s, t};
}

glm::vec2 sphere_map_coord(glm::vec3 r) {
  float m = 2.0f * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0f) * (r.z + 1.0f));
  if (!(m > 0.0f)) return {1.0f, 0.5f};  // r = (0, 0, -1): the rim, any point of it
  return {r.x / m + 0.5f, r.y / m + 0.5f};
}

glm::vec3 sample_environment(const Environment& env, glm::vec3 direction, float lambda) {
  // Scaled by the largest component first, so huge finite directions do not overflow.
  if (!std::isfinite(direction.x) || !std::isfinite(direction.y) || !std::isfinite(direction.z))
    return glm::vec3(0.0f);
  float big = std::max({std::fabs(direction.x), std::fabs(direction.y), std::fabs(direction.z)});
  if (!(big > 0.0f)) return glm::vec3(0.0f);
  glm::vec3 d = direction / big;
  d /= glm::length(d);
  switch (env.kind) {
    case EnvironmentKind::Cube:
      return sample_seamless(env.cube, d, lambda);
    case EnvironmentKind::Equirect:
      // Longitude wraps around; latitude stops at the poles (no blending of the top row
      // with the bottom one).
      return sample_map(env.map, equirect_coord(d), lambda, Wrap::Repeat, Wrap::Clamp);
    case EnvironmentKind::Sphere:
      return sample_map(env.map, sphere_map_coord(d), lambda, Wrap::Clamp, Wrap::Clamp);
  }
  return glm::vec3(0.0f);
}

}  // namespace cgpipe::scene
