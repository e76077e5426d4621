// Image readers (stb_image for PNG/JPG/TGA/BMP/HDR/GIF/PSD; our own strict PPM/PGM and PFM)
// and the PPM/PFM writers. PNM: Poskanzer's netpbm formats (P5/P6, maxval 1..65535,
// 16-bit samples big-endian). PFM: Debevec's portable float map ("PF" RGB, "Pf" gray;
// negative scale = little-endian; rows stored bottom first).
#include <stb_image.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>
#include <string_view>

#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/image/io.hpp"
#include "cgpipe/image/quantize.hpp"

namespace cgpipe {
namespace {

std::span<const uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// Header tokens of PNM/PFM files: whitespace-separated, '#' comments to end of line (PNM).
class HeaderReader {
 public:
  HeaderReader(std::span<const uint8_t> b, bool comments) : b_(b), comments_(comments) {}

  static bool is_space(uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

  std::string_view token(const char* what) {
    for (;;) {
      while (pos_ < b_.size() && is_space(b_[pos_])) ++pos_;
      if (comments_ && pos_ < b_.size() && b_[pos_] == '#') {
        while (pos_ < b_.size() && b_[pos_] != '\n' && b_[pos_] != '\r') ++pos_;
        continue;
      }
      break;
    }
    size_t start = pos_;
    while (pos_ < b_.size() && !is_space(b_[pos_]) && pos_ - start < 64) ++pos_;
    if (start == pos_) fail("truncated header: {} missing", what);
    if (pos_ < b_.size() && !is_space(b_[pos_])) fail("bad header: {} is too long", what);
    return {reinterpret_cast<const char*>(b_.data() + start), pos_ - start};
  }

  int64_t integer(const char* what, int64_t lo, int64_t hi) {
    std::string_view t = token(what);
    int64_t v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) fail("bad header: {} '{}' is not an integer", what, t);
    if (v < lo || v > hi) fail("bad header: {} {} is out of range ({} to {})", what, v, lo, hi);
    return v;
  }

  double real(const char* what) {
    std::string_view t = token(what);
    double v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
      fail("bad header: {} '{}' is not a finite number", what, t);
    return v;
  }

  // The single whitespace byte that ends the header; returns the offset of the pixel data.
  size_t end_of_header() {
    if (pos_ >= b_.size()) fail("truncated file: no pixel data");
    ++pos_;
    return pos_;
  }

 private:
  std::span<const uint8_t> b_;
  bool comments_;
  size_t pos_ = 0;
};

bool is_pnm(std::span<const uint8_t> b) {
  return b.size() >= 3 && b[0] == 'P' && (b[1] == '5' || b[1] == '6') && HeaderReader::is_space(b[2]);
}
bool is_pfm(std::span<const uint8_t> b) {
  return b.size() >= 3 && b[0] == 'P' && (b[1] == 'F' || b[1] == 'f') && HeaderReader::is_space(b[2]);
}

struct Pnm {
  int w = 0, h = 0, c = 0, maxval = 0;
  const uint8_t* data = nullptr;  // samples, top row first
};

Pnm parse_pnm(std::span<const uint8_t> b) {
  Pnm p;
  p.c = b[1] == '5' ? 1 : 3;
  HeaderReader hr(b.subspan(2), true);
  p.w = int(hr.integer("width", 1, kMaxImageDim));
  p.h = int(hr.integer("height", 1, kMaxImageDim));
  p.maxval = int(hr.integer("maxval", 1, 65535));
  check_image_size(p.w, p.h, p.c);
  size_t at = 2 + hr.end_of_header();
  uint64_t need = uint64_t(p.w) * uint64_t(p.h) * uint64_t(p.c) * (p.maxval > 255 ? 2u : 1u);
  if (b.size() - at < need)
    fail("truncated file: {}x{} pixels need {} bytes of data, {} present", p.w, p.h, need, b.size() - at);
  p.data = b.data() + at;
  return p;
}

// Calls put(x, y, c, value in [0, maxval]) for every sample, validating sample <= maxval.
template <typename Put>
void for_each_pnm_sample(const Pnm& p, Put put) {
  const bool wide = p.maxval > 255;
  const uint8_t* s = p.data;
  for (int r = 0; r < p.h; ++r) {
    int y = p.h - 1 - r;
    for (int x = 0; x < p.w; ++x)
      for (int c = 0; c < p.c; ++c) {
        int v = wide ? (int(s[0]) << 8 | s[1]) : s[0];
        s += wide ? 2 : 1;
        if (v > p.maxval) fail("bad pixel data: sample {} exceeds maxval {} at row {}", v, p.maxval, r);
        put(x, y, c, v);
      }
  }
}

Image8 decode_pnm8(std::span<const uint8_t> b) {
  Pnm p = parse_pnm(b);
  Image8 img(p.w, p.h, p.c);
  if (p.maxval == 255) {
    const size_t row = size_t(p.w) * size_t(p.c);
    for (int r = 0; r < p.h; ++r) std::memcpy(img.row(p.h - 1 - r), p.data + size_t(r) * row, row);
    return img;
  }
  const double m = p.maxval;
  for_each_pnm_sample(p, [&](int x, int y, int c, int v) { img.at(x, y, c) = uint8_t(std::lround(v * 255.0 / m)); });
  return img;
}

ImageF decode_pnmf(std::span<const uint8_t> b) {
  Pnm p = parse_pnm(b);
  ImageF img(p.w, p.h, p.c);
  const float m = float(p.maxval);
  for_each_pnm_sample(p, [&](int x, int y, int c, int v) { img.at(x, y, c) = float(v) / m; });
  return img;
}

ImageF decode_pfm(std::span<const uint8_t> b) {
  const int channels = b[1] == 'F' ? 3 : 1;
  HeaderReader hr(b.subspan(2), false);
  int w = int(hr.integer("width", 1, kMaxImageDim));
  int h = int(hr.integer("height", 1, kMaxImageDim));
  double scale = hr.real("scale");
  if (scale == 0) fail("bad header: PFM scale must not be 0");
  check_image_size(w, h, channels);
  size_t at = 2 + hr.end_of_header();
  uint64_t need = uint64_t(w) * uint64_t(h) * uint64_t(channels) * 4;
  if (b.size() - at < need)
    fail("truncated file: {}x{} pixels need {} bytes of data, {} present", w, h, need, b.size() - at);
  const bool little = scale < 0;
  const bool swap = little != (std::endian::native == std::endian::little);
  ImageF img(w, h, channels);
  const uint8_t* s = b.data() + at;
  float* d = img.data();
  for (size_t i = 0; i < img.size(); ++i, s += 4) {  // rows bottom first, as in memory
    uint32_t u;
    std::memcpy(&u, s, 4);
    if (swap) u = (u >> 24) | ((u >> 8) & 0xFF00u) | ((u << 8) & 0xFF0000u) | (u << 24);
    std::memcpy(d + i, &u, 4);
  }
  return img;
}

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

// stb_image's dimensions, validated before it allocates anything.
void stb_info(std::span<const uint8_t> b, int& w, int& h, int& c) {
  if (b.size() > size_t(INT32_MAX)) fail("image file is too large");
  if (!stbi_info_from_memory(b.data(), int(b.size()), &w, &h, &c))
    fail("not a supported image file ({})", stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
  check_image_size(w, h, c);
  // No compressed format stb reads expands more than about 11000:1 (GIF: a 12-bit LZW code
  // for a 4096-byte string, each index becoming 4 bytes), so a file far smaller than its
  // claimed pixels cannot be valid: refuse before stb allocates for them.
  const uint64_t claimed = uint64_t(w) * uint64_t(h) * uint64_t(c);
  if (claimed > uint64_t(16384) * b.size() + (uint64_t(1) << 20))
    fail("image header claims {}x{} pixels, more than its {} bytes can hold", w, h, b.size());
}

template <typename T>
void copy_flipped(Image<T>& img, const T* top_first) {
  const size_t row = size_t(img.width()) * size_t(img.channels());
  for (int r = 0; r < img.height(); ++r) std::memcpy(img.row(img.height() - 1 - r), top_first + size_t(r) * row, row * sizeof(T));
}

[[noreturn]] void stb_fail() {
  const char* why = stbi_failure_reason();
  fail("cannot decode image: {}", why ? why : "unknown error");
}

ImageF decode_stb_f(std::span<const uint8_t> b) {
  int w, h, c;
  stb_info(b, w, h, c);
  const int n = int(b.size());
  ImageF img;
  if (stbi_is_hdr_from_memory(b.data(), n)) {
    std::unique_ptr<float, StbFree> px(stbi_loadf_from_memory(b.data(), n, &w, &h, &c, 0));
    if (!px) stb_fail();
    img.reset(w, h, c);
    copy_flipped(img, px.get());
  } else if (stbi_is_16_bit_from_memory(b.data(), n)) {
    std::unique_ptr<uint16_t, StbFree> px(stbi_load_16_from_memory(b.data(), n, &w, &h, &c, 0));
    if (!px) stb_fail();
    img.reset(w, h, c);
    std::vector<float> top(img.size());
    for (size_t i = 0; i < top.size(); ++i) top[i] = float(px.get()[i]) / 65535.0f;
    copy_flipped(img, top.data());
  } else {
    std::unique_ptr<uint8_t, StbFree> px(stbi_load_from_memory(b.data(), n, &w, &h, &c, 0));
    if (!px) stb_fail();
    img.reset(w, h, c);
    std::vector<float> top(img.size());
    for (size_t i = 0; i < top.size(); ++i) top[i] = float(px.get()[i]) / 255.0f;
    copy_flipped(img, top.data());
  }
  return img;
}

Image8 decode_stb_8(std::span<const uint8_t> b) {
  int w, h, c;
  stb_info(b, w, h, c);
  // HDR and 16-bit files: through floats, quantized as SPEC.md says (round(clamp(c)·255)).
  if (stbi_is_hdr_from_memory(b.data(), int(b.size())) || stbi_is_16_bit_from_memory(b.data(), int(b.size())))
    return to_8bit(decode_stb_f(b));
  std::unique_ptr<uint8_t, StbFree> px(stbi_load_from_memory(b.data(), int(b.size()), &w, &h, &c, 0));
  if (!px) stb_fail();
  Image8 img(w, h, c);
  copy_flipped(img, px.get());
  return img;
}

}  // namespace

Image8 decode_image8(std::span<const uint8_t> bytes) {
  if (bytes.empty()) fail("empty image file");
  if (is_pnm(bytes)) return decode_pnm8(bytes);
  if (is_pfm(bytes)) return to_8bit(decode_pfm(bytes));
  return decode_stb_8(bytes);
}

ImageF decode_imagef(std::span<const uint8_t> bytes) {
  if (bytes.empty()) fail("empty image file");
  if (is_pnm(bytes)) return decode_pnmf(bytes);
  if (is_pfm(bytes)) return decode_pfm(bytes);
  return decode_stb_f(bytes);
}

Image8 read_image8(const std::string& path) {
  std::string bytes = read_file(path);
  try {
    return decode_image8(as_bytes(bytes));
  } catch (Error& e) {
    throw e.with_file(path);
  }
}

ImageF read_imagef(const std::string& path) {
  std::string bytes = read_file(path);
  try {
    return decode_imagef(as_bytes(bytes));
  } catch (Error& e) {
    throw e.with_file(path);
  }
}

std::vector<uint8_t> encode_ppm(const Image8& img) {
  if (img.empty()) fail("cannot write an empty image as PPM");
  if (img.channels() != 1 && img.channels() != 3)
    fail("PPM/PGM holds 1 or 3 channels, the image has {}", img.channels());
  std::string header = fmt::format("P{}\n{} {}\n255\n", img.channels() == 1 ? 5 : 6, img.width(), img.height());
  const size_t row = size_t(img.width()) * size_t(img.channels());
  std::vector<uint8_t> out(header.size() + row * size_t(img.height()));
  std::memcpy(out.data(), header.data(), header.size());
  for (int r = 0; r < img.height(); ++r)
    std::memcpy(out.data() + header.size() + size_t(r) * row, img.row(img.height() - 1 - r), row);
  return out;
}

std::vector<uint8_t> encode_pfm(const ImageF& img) {
  if (img.empty()) fail("cannot write an empty image as PFM");
  if (img.channels() != 1 && img.channels() != 3)
    fail("PFM holds 1 or 3 channels, the image has {}", img.channels());
  const bool little = std::endian::native == std::endian::little;
  std::string header = fmt::format("P{}\n{} {}\n{}\n", img.channels() == 1 ? 'f' : 'F', img.width(),
                                   img.height(), little ? "-1.0" : "1.0");
  std::vector<uint8_t> out(header.size() + img.size() * 4);
  std::memcpy(out.data(), header.data(), header.size());
  std::memcpy(out.data() + header.size(), img.data(), img.size() * 4);  // bottom row first
  return out;
}

void write_ppm(const std::string& path, const Image8& img) {
  std::vector<uint8_t> bytes;
  try {
    bytes = encode_ppm(img);
  } catch (Error& e) {
    throw e.with_file(path);
  }
  write_file_atomic(path, bytes);
}

void write_pfm(const std::string& path, const ImageF& img) {
  std::vector<uint8_t> bytes;
  try {
    bytes = encode_pfm(img);
  } catch (Error& e) {
    throw e.with_file(path);
  }
  write_file_atomic(path, bytes);
}

void write_image(const std::string& path, const Image8& img) {
  std::string ext = file_extension(path);
  if (ext == "png") return write_png(path, img);
  if (ext == "ppm" || ext == "pgm") return write_ppm(path, img);
  throw Error(fmt::format("unknown image extension '.{}' (use .png, .ppm or .pgm)", ext), path);
}

}  // namespace cgpipe
