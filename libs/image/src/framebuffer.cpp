#include "cgpipe/image/framebuffer.hpp"

#include "cgpipe/core/error.hpp"

namespace cgpipe {

Framebuffer::Framebuffer(int width, int height, int color_channels) { resize(width, height, color_channels); }

void Framebuffer::resize(int width, int height, int color_channels) {
  if (color_channels != 3 && color_channels != 4)
    fail("framebuffer color has 3 or 4 channels, not {}", color_channels);
  color_.reset(width, height, color_channels, 0.0f);
  depth_.reset(width, height, 1, 1.0f);
  stencil_.reset(width, height, 1, 0);
}

void Framebuffer::clear_color(float r, float g, float b, float a) {
  const float v[4] = {r, g, b, a};
  const int nc = color_.channels();
  float* d = color_.data();
  for (size_t i = 0, n = color_.size(); i < n; i += size_t(nc))
    for (int c = 0; c < nc; ++c) d[i + size_t(c)] = v[c];
}

}  // namespace cgpipe
