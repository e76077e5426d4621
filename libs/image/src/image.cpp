#include "cgpipe/image/image.hpp"

#include "cgpipe/core/error.hpp"

namespace cgpipe {

void check_image_size(int64_t width, int64_t height, int64_t channels) {
  if (width <= 0 || height <= 0 || width > kMaxImageDim || height > kMaxImageDim)
    fail("image size {}x{} is out of range (1 to {} per side)", width, height, kMaxImageDim);
  if (width * height > kMaxImagePixels)
    fail("image size {}x{} has too many pixels (limit {})", width, height, kMaxImagePixels);
  if (channels < 1 || channels > 4) fail("image channel count {} is out of range (1 to 4)", channels);
}

}  // namespace cgpipe
