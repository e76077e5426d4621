// Textures as OpenGL samples them: a mip pyramid of linear RGB float levels built by 2x2 box
// filtering (level sizes by the non-power-of-two rule, max(1, floor(size / 2))), wrap modes
// REPEAT / CLAMP_TO_EDGE / MIRRORED_REPEAT, filters NEAREST / LINEAR / LINEAR_MIPMAP_LINEAR
// with the level picked from lambda; cube maps by the face table. The OpenGL 4.6 core
// specification, sections 8.13 (cube map face selection, table 8.19) and 8.14 (texture
// minification: wrap table 8.20, equations 8.9-8.11; mipmapping 8.14.3).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <string>
#include <vector>

#include "cgpipe/image/image.hpp"

namespace cgpipe::scene {

// Texture wrap modes (SPEC "wrap"): GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT.
enum class Wrap { Repeat, Clamp, Mirror };
// Texture filters (SPEC "filter"): "nearest" = GL_NEAREST on level 0; "bilinear" = GL_LINEAR
// on level 0; "trilinear" = minification GL_LINEAR_MIPMAP_LINEAR, magnification GL_LINEAR
// (so lambda <= 0 samples level 0 bilinearly: OpenGL's c = 0 for this pair).
enum class Filter { Nearest, Bilinear, Trilinear };

struct Sampler {
  Wrap wrap = Wrap::Repeat;
  Filter filter = Filter::Trilinear;
};

// A mip pyramid: level 0 is the image (3 channels, linear RGB, row 0 = bottom = v 0), level
// k+1 has size max(1, floor(w_k / 2)) x max(1, floor(h_k / 2)); each of its texels is the
// average of the 2x2 block (2i..2i+1, 2j..2j+1) of level k (1x2 or 2x1 once a side is 1; the
// last row/column of an odd-sized level has no child of its own and is dropped, as with a
// plain 2x2 box). The pyramid ends at 1x1. Immutable once built.
class Texture {
 public:
  Texture() = default;
  // From any image: 1 channel is gray (replicated), 2 is gray + alpha, 3 RGB, 4 RGBA (alpha
  // ignored, SPEC section 3). The values are used as given (decode sRGB before, see
  // decode_srgb). Throws cgpipe::Error for an empty image or non-finite texels.
  explicit Texture(const ImageF& image);

  bool empty() const { return levels_.empty(); }
  int num_levels() const { return int(levels_.size()); }
  int width(int level = 0) const { return levels_[size_t(level)].width(); }
  int height(int level = 0) const { return levels_[size_t(level)].height(); }
  const ImageF& level(int k) const { return levels_[size_t(k)]; }
  // Texel (i, j) of level k, no wrapping (0 <= i < width(k), 0 <= j < height(k)).
  glm::vec3 texel(int k, int i, int j) const {
    const float* p = levels_[size_t(k)].pixel(i, j);
    return {p[0], p[1], p[2]};
  }

 private:
  std::vector<ImageF> levels_;
};

// Decodes sRGB-encoded values to linear in place (all channels but alpha): the
// "kd_map_encoding": "srgb" of SPEC section 3.
void decode_srgb(ImageF& image);

// Reads a texture file through read_imagef (8-bit files as byte / 255), decoding sRGB when
// `srgb` is set, and builds its pyramid. Throws cgpipe::Error(path) on failure.
Texture read_texture(const std::string& path, bool srgb);

// The wrap functions of OpenGL table 8.20 on an integer texel coordinate i for a level of
// `size` texels: repeat i mod size; clamp to [0, size-1]; mirrored repeat
// (size-1) - mirror((i mod 2size) - size) with mirror(a) = a >= 0 ? a : -(1+a).
int wrap_texel(int i, int size, Wrap wrap);

// GL_NEAREST on level k: texel (wrap(floor(u)), wrap(floor(v))) with u = s * w_k, v = t * h_k.
glm::vec3 sample_nearest(const Texture& tex, int k, glm::vec2 st, Wrap wrap);
// GL_LINEAR on level k: i0 = wrap(floor(u - 1/2)), i1 = wrap(i0 + 1), alpha = frac(u - 1/2),
// the same in v, and the bilinear blend of the four texels (texel centers at (i + 1/2) / w).
glm::vec3 sample_bilinear(const Texture& tex, int k, glm::vec2 st, Wrap wrap);

// Samples with the sampler's filter at level-of-detail lambda (log2 of the screen-space
// footprint in level-0 texels, computed by the caller: SPEC section 3's
// lambda = log2 max(|d(u,v)/dx|, |d(u,v)/dy|) with u, v in texels). Nearest and bilinear
// ignore lambda (level 0). Trilinear: lambda <= 0 is magnification (bilinear, level 0);
// otherwise d1 = floor(lambda), d2 = d1 + 1, both clamped to the last level q, and the
// result (1 - frac(lambda)) tau(d1) + frac(lambda) tau(d2) with tau bilinear (lambda >= q
// gives level q alone). NaN lambda is taken as 0. s, t outside [0, 1] wrap; non-finite s or
// t are taken as 0. `tex` must not be empty.
glm::vec3 sample(const Texture& tex, const Sampler& sampler, glm::vec2 st, float lambda);
// The same with lambda = 0 (level 0: magnification), for callers without derivatives.
glm::vec3 sample(const Texture& tex, const Sampler& sampler, glm::vec2 st);

// SPEC's lambda from the screen-space derivatives of (s, t) (in [0,1] texture units) and the
// level-0 size: log2 max(|(ds/dx w, dt/dx h)|, |(ds/dy w, dt/dy h)|) (OpenGL eq. 8.6 with
// the exact rho). Zero derivatives give -inf (magnification).
float mip_lambda(glm::vec2 dst_dx, glm::vec2 dst_dy, int width, int height);

// A procedural checkerboard: size x size texels, `checks` x `checks` squares, color a at
// texel (0, 0) alternating with b. size >= 1, 1 <= checks <= size.
Texture checker_texture(int size, int checks, glm::vec3 a, glm::vec3 b);

// ---- cube maps (environment) --------------------------------------------------------
// Faces in OpenGL's order: GL_TEXTURE_CUBE_MAP_POSITIVE_X + i.
enum class CubeFace { PosX = 0, NegX, PosY, NegY, PosZ, NegZ };

// The face and its (s, t) in [0, 1] for a direction (need not be unit, must not be zero),
// by table 8.19: the major axis is the coordinate of largest magnitude (ties go to x, then
// y, then z), then s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2 with
//   +x: sc = -rz, tc = -ry    -x: sc = +rz, tc = -ry
//   +y: sc = +rx, tc = +rz    -y: sc = +rx, tc = -rz
//   +z: sc = +rx, tc = -ry    -z: sc = -rx, tc = -ry
struct CubeCoord {
  CubeFace face;
  glm::vec2 st;
};
CubeCoord cube_face(glm::vec3 direction);

// Six square faces of one size (px nx py ny pz nz). As in OpenGL with face images uploaded
// in file order (the convention of every skybox set), t = 0 is the TOP row of the face's
// image file; sampling flips accordingly.
struct CubeMap {
  std::array<Texture, 6> faces;
};

// Builds and checks a cube map: six non-empty square faces of equal size, else
// cgpipe::Error naming the face.
CubeMap make_cube_map(std::array<ImageF, 6> faces);

// Bilinear (GL_LINEAR, level 0) lookup in the face the direction selects, clamped to that
// face's edges (OpenGL without GL_TEXTURE_CUBE_MAP_SEAMLESS).
glm::vec3 sample(const CubeMap& cube, glm::vec3 direction);

// Seamless cube-map filtering (GL_TEXTURE_CUBE_MAP_SEAMLESS, OpenGL 4.6 section 8.13.1): the
// bilinear footprint of a lookup near a face edge takes its texels across the edge from the
// neighbouring face (the texel touching the edge there, as the faces meet on the cube); at a
// cube corner the footprint's fourth texel, which no face has, is the mean of the other three
// (the spec's recommended choice). Level of detail lambda (log2 of the footprint in level-0
// face texels) as sample(Texture) with trilinear filtering: lambda <= 0 or NaN is level 0,
// else the blend of levels floor(lambda) and floor(lambda) + 1 of the faces' pyramids
// (clamped to the last level). A footprint inside one face gives exactly the per-face result
// (sample(cube, direction) at level 0; sample(face, {Clamp, Trilinear}, {s, 1 - t}, lambda)).
// Allocation-free.
glm::vec3 sample_seamless(const CubeMap& cube, glm::vec3 direction, float lambda = 0.0f);

// ---- environments (SPEC "environment") ------------------------------------------------
// A distant environment seen along a world-space direction: a cube map, an equirectangular
// (latitude-longitude) map, or a sphere map (OpenGL's GL_SPHERE_MAP image, taken as seen
// from world +z looking down -z).
enum class EnvironmentKind { Cube, Equirect, Sphere };
struct Environment {
  EnvironmentKind kind = EnvironmentKind::Cube;
  CubeMap cube;  // kind Cube
  Texture map;   // kind Equirect or Sphere
};

// The equirectangular map's (s, t) for a unit direction: s = 1/2 + atan2(x, -z) / (2 pi)
// (s = 1/2 looks down -z, increasing toward +x), t = 1/2 + asin(y) / pi (t = 1: +y, the top
// row of the file).
glm::vec2 equirect_coord(glm::vec3 unit_direction);
// The sphere map's (s, t) for a unit direction r (OpenGL 4.6 compatibility profile, eq. 12.4,
// with the world as eye space): m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), s = rx / m + 1/2,
// t = ry / m + 1/2. r = (0, 0, -1) is the map's outer rim, (0, 0, 1) its center.
glm::vec2 sphere_map_coord(glm::vec3 unit_direction);

// The environment along `direction` (need not be unit; zero or non-finite gives black):
// cube maps seamless; equirect maps GL_LINEAR with REPEAT in s (longitude wraps) and
// CLAMP_TO_EDGE in t (the poles' rows are not blended with each other); sphere maps
// CLAMP_TO_EDGE in both; all at level of detail lambda as sample(Texture) with trilinear
// filtering (lambda <= 0: the full-resolution level).
glm::vec3 sample_environment(const Environment& env, glm::vec3 direction, float lambda = 0.0f);

}  // namespace cgpipe::scene
