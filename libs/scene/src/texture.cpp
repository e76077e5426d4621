// Mip pyramids and OpenGL texture sampling (glspec 4.6, sections 8.13-8.14): how the formulas
// of the header are evaluated. Coordinates are reduced by their period in double before
// scaling, so huge s, t stay exact enough and never overflow an int.
#include "cgpipe/scene/texture.hpp"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/quantize.hpp"

namespace cgpipe::scene {

namespace {

ImageF to_rgb(const ImageF& image) {
  if (image.empty() || image.width() < 1 || image.height() < 1) fail("texture image is empty");
  ImageF rgb;
  if (image.channels() == 3) rgb = image;
  else if (image.channels() == 2) rgb = convert_channels(convert_channels(image, 1), 3);
  else rgb = convert_channels(image, 3);
  for (float v : rgb.values())
    if (!std::isfinite(v)) fail("texture has non-finite texels");
  return rgb;
}

ImageF downsample(const ImageF& src) {
  int w = std::max(1, src.width() / 2), h = std::max(1, src.height() / 2);
  ImageF dst(w, h, 3);
  int dx = src.width() > 1 ? 1 : 0, dy = src.height() > 1 ? 1 : 0;
  float norm = 1.0f / float((dx + 1) * (dy + 1));
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      int x0 = 2 * i * dx, y0 = 2 * j * dy;
      float* out = dst.pixel(i, j);
      for (int c = 0; c < 3; ++c) {
        float s = src.at(x0, y0, c);
        if (dx) s += src.at(x0 + 1, y0, c);
        if (dy) s += src.at(x0, y0 + 1, c);
        if (dx && dy) s += src.at(x0 + 1, y0 + 1, c);
        out[c] = s * norm;
      }
    }
  return dst;
}

// s reduced for the wrap mode: repeat by period 1, mirror by period 2 (both exact for the
// texel index they lead to); clamp needs no reduction beyond keeping it bounded.
double reduce(float s, Wrap wrap) {
  double d = std::isfinite(s) ? double(s) : 0.0;
  switch (wrap) {
    case Wrap::Repeat: return d - std::floor(d);
    case Wrap::Mirror: return d - 2.0 * std::floor(d * 0.5);
    case Wrap::Clamp: return std::clamp(d, -1.0, 2.0);
  }
  return d;
}

inline int floor_int(double x) { return int(std::floor(x)); }

}  // namespace

Texture::Texture(const ImageF& image) {
  levels_.push_back(to_rgb(image));
  while (levels_.back().width() > 1 || levels_.back().height() > 1)
    levels_.push_back(downsample(levels_.back()));
}

void decode_srgb(ImageF& image) {
  int c = image.channels();
  bool alpha = c == 2 || c == 4;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      float* p = image.pixel(x, y);
      for (int k = 0; k < (alpha ? c - 1 : c); ++k) p[k] = srgb_decode(p[k]);
    }
}

Texture read_texture(const std::string& path, bool srgb) {
  ImageF img = read_imagef(path);
  if (srgb) decode_srgb(img);
  try {
    return Texture(img);
  } catch (Error& e) {
    e.with_file(path);
    throw;
  }
}

int wrap_texel(int i, int size, Wrap wrap) {
  switch (wrap) {
    case Wrap::Repeat: {
      int m = i % size;
      return m < 0 ? m + size : m;
    }
    case Wrap::Clamp: return std::clamp(i, 0, size - 1);
    case Wrap::Mirror: {
      int p = 2 * size;
      int m = i % p;
      if (m < 0) m += p;
      int a = m - size;
      int mirror = a >= 0 ? a : -(1 + a);
      return (size - 1) - mirror;
    }
  }
  return 0;
}

glm::vec3 sample_nearest(const Texture& tex, int k, glm::vec2 st, Wrap wrap) {
  int w = tex.width(k), h = tex.height(k);
  int i = wrap_texel(floor_int(reduce(st.x, wrap) * w), w, wrap);
  int j = wrap_texel(floor_int(reduce(st.y, wrap) * h), h, wrap);
  return tex.texel(k, i, j);
}

glm::vec3 sample_bilinear(const Texture& tex, int k, glm::vec2 st, Wrap wrap) {
  int w = tex.width(k), h = tex.height(k);
  double u = reduce(st.x, wrap) * w - 0.5, v = reduce(st.y, wrap) * h - 0.5;
  double fu = std::floor(u), fv = std::floor(v);
  float a = float(u - fu), b = float(v - fv);
  int i0 = wrap_texel(int(fu), w, wrap), i1 = wrap_texel(int(fu) + 1, w, wrap);
  int j0 = wrap_texel(int(fv), h, wrap), j1 = wrap_texel(int(fv) + 1, h, wrap);
  return (1 - a) * (1 - b) * tex.texel(k, i0, j0) + a * (1 - b) * tex.texel(k, i1, j0) +
         (1 - a) * b * tex.texel(k, i0, j1) + a * b * tex.texel(k, i1, j1);
}

glm::vec3 sample(const Texture& tex, const Sampler& sampler, glm::vec2 st, float lambda) {
  switch (sampler.filter) {
    case Filter::Nearest: return sample_nearest(tex, 0, st, sampler.wrap);
    case Filter::Bilinear: return sample_bilinear(tex, 0, st, sampler.wrap);
    case Filter::Trilinear: break;
  }
  if (!(lambda > 0.0f)) return sample_bilinear(tex, 0, st, sampler.wrap);  // NaN too
  int q = tex.num_levels() - 1;
  if (lambda >= float(q)) return sample_bilinear(tex, q, st, sampler.wrap);
  int d1 = int(std::floor(lambda));
  float f = lambda - float(d1);
  glm::vec3 t1 = sample_bilinear(tex, d1, st, sampler.wrap);
  if (f == 0.0f) return t1;
  glm::vec3 t2 = sample_bilinear(tex, d1 + 1, st, sampler.wrap);
  return (1.0f - f) * t1 + f * t2;
}

glm::vec3 sample(const Texture& tex, const Sampler& sampler, glm::vec2 st) {
  return sample(tex, sampler, st, 0.0f);
}

float mip_lambda(glm::vec2 dst_dx, glm::vec2 dst_dy, int width, int height) {
  glm::vec2 size{float(width), float(height)};
  float rho = std::max(glm::length(dst_dx * size), glm::length(dst_dy * size));
  return std::log2(rho);
}

Texture checker_texture(int size, int checks, glm::vec3 a, glm::vec3 b) {
  if (size < 1 || checks < 1 || checks > size) fail("checker texture: bad size {} / checks {}", size, checks);
  ImageF img(size, size, 3);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i) {
      int ci = int(int64_t(i) * checks / size), cj = int(int64_t(j) * checks / size);
      glm::vec3 c = ((ci + cj) & 1) ? b : a;
      float* p = img.pixel(i, j);
      p[0] = c.x, p[1] = c.y, p[2] = c.z;
    }
  return Texture(img);
}

CubeCoord cube_face(glm::vec3 r) {
  float ax = std::fabs(r.x), ay = std::fabs(r.y), az = std::fabs(r.z);
  CubeFace face;
  float sc, tc, ma;
  if (ax >= ay && ax >= az) {
    ma = ax;
    if (r.x >= 0) face = CubeFace::PosX, sc = -r.z, tc = -r.y;
    else face = CubeFace::NegX, sc = r.z, tc = -r.y;
  } else if (ay >= az) {
    ma = ay;
    if (r.y >= 0) face = CubeFace::PosY, sc = r.x, tc = r.z;
    else face = CubeFace::NegY, sc = r.x, tc = -r.z;
  } else {
    ma = az;
    if (r.z >= 0) face = CubeFace::PosZ, sc = r.x, tc = -r.y;
    else face = CubeFace::NegZ, sc = -r.x, tc = -r.y;
  }
  if (!(ma > 0.0f) || !std::isfinite(ma)) return {CubeFace::PosX, {0.5f, 0.5f}};
  return {face, {0.5f * (sc / ma + 1.0f), 0.5f * (tc / ma + 1.0f)}};
}

CubeMap make_cube_map(std::array<ImageF, 6> faces) {
  static constexpr const char* kNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  CubeMap cube;
  for (int i = 0; i < 6; ++i) {
    const ImageF& f = faces[size_t(i)];
    if (f.empty()) fail("cube map face {} is empty", kNames[i]);
    if (f.width() != f.height()) fail("cube map face {} is not square ({}x{})", kNames[i], f.width(), f.height());
    if (f.width() != faces[0].width())
      fail("cube map face {} is {}x{}, face px is {}x{}: all faces must have one size", kNames[i], f.width(),
           f.height(), faces[0].width(), faces[0].height());
    cube.faces[size_t(i)] = Texture(f);
  }
  return cube;
}

glm::vec3 sample(const CubeMap& cube, glm::vec3 direction) {
  CubeCoord c = cube_face(direction);
  // t = 0 is the image file's top row, which is our row h - 1: flip t.
  return sample_bilinear(cube.faces[size_t(c.face)], 0, {c.st.x, 1.0f - c.st.y}, Wrap::Clamp);
}

}  // namespace cgpipe::scene
