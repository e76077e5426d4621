// The framebuffer of the raster pipeline: color, depth and stencil planes of one size, as
// in OpenGL's default framebuffer (glClear of GL_COLOR/DEPTH/STENCIL_BUFFER_BIT; depth
// cleared to 1 = far with glDepthRange 0..1). Row 0 is the bottom row, like Image<T>.
#pragma once

#include <cstdint>

#include "cgpipe/image/image.hpp"

namespace cgpipe {

class Framebuffer {
 public:
  Framebuffer() = default;
  // color_channels: 3 (RGB) or 4 (RGBA). Planes start cleared: color 0, depth 1, stencil 0.
  Framebuffer(int width, int height, int color_channels = 4);

  void resize(int width, int height, int color_channels = 4);

  int width() const { return color_.width(); }
  int height() const { return color_.height(); }
  int color_channels() const { return color_.channels(); }

  ImageF& color() { return color_; }
  const ImageF& color() const { return color_; }
  ImageF& depth() { return depth_; }
  const ImageF& depth() const { return depth_; }
  Image8& stencil() { return stencil_; }
  const Image8& stencil() const { return stencil_; }

  float* color_at(int x, int y) { return color_.pixel(x, y); }
  float& depth_at(int x, int y) { return depth_.at(x, y); }
  uint8_t& stencil_at(int x, int y) { return stencil_.at(x, y); }

  // Alpha is ignored by a 3-channel color plane.
  void clear_color(float r, float g, float b, float a = 1.0f);
  void clear_depth(float d = 1.0f) { depth_.fill(d); }
  void clear_stencil(uint8_t s = 0) { stencil_.fill(s); }

 private:
  ImageF color_;
  ImageF depth_;
  Image8 stencil_;
};

}  // namespace cgpipe
