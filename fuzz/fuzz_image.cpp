// Fuzz target for the image decoders (stb_image formats, our PPM/PGM and PFM readers):
// arbitrary bytes must decode or throw cgpipe::Error, never crash. Decoded 8-bit images are
// re-encoded as PNG and must decode back to the same pixels.
#include <cstdint>
#include <cstdlib>
#include <span>

#include "cgpipe/core/error.hpp"
#include "cgpipe/image/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::span<const uint8_t> bytes(data, size);
  try {
    cgpipe::Image8 img = cgpipe::decode_image8(bytes);
    if (img.size() <= (size_t(1) << 20)) {
      cgpipe::Image8 back = cgpipe::decode_image8(cgpipe::encode_png(img));
      if (!(back == img)) std::abort();  // our PNG writer or its decoder is wrong
    }
  } catch (const cgpipe::Error&) {
  }
  try {
    (void)cgpipe::decode_imagef(bytes);
  } catch (const cgpipe::Error&) {
  }
  return 0;
}
