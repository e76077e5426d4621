// PNG encoder (PNG specification, 3rd edition / ISO 15948): 8-bit gray, gray+alpha, RGB
// and RGBA, one zlib stream in IDAT chunks.
//
// Speed: the filtered image is cut into bands of whole rows with a fixed byte budget (so the
// file does not depend on the thread count). Each band is filtered and compressed by
// libdeflate on its own, in parallel. libdeflate has no streaming API, so each band comes
// out as a complete raw DEFLATE stream whose last block is marked final. To chain them, a
// block walker (deflate_blocks.cpp) finds that last block; its BFINAL bit is cleared and the
// band is closed with an empty stored block (3 zero header bits, padding to a byte, then
// LEN=0000 NLEN=FFFF — what zlib's Z_SYNC_FLUSH emits). Every band therefore starts on a
// byte boundary, which keeps the byte alignment of any stored blocks inside it valid, and
// the bands are joined by plain concatenation. Matches never reach across bands, so the
// decoder's 32 KiB window never refers to another band's data: that is correct anyway.
#include <libdeflate.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#include "cgpipe/core/check.hpp"
#include "cgpipe/core/error.hpp"
#include "cgpipe/core/file.hpp"
#include "cgpipe/core/parallel.hpp"
#include "cgpipe/image/io.hpp"
#include "deflate_blocks.hpp"

namespace cgpipe {
namespace {

constexpr size_t kBandBytes = size_t(512) << 10;   // filtered bytes per compressed band
constexpr size_t kMaxIdatBytes = size_t(1) << 30;  // PNG chunks hold at most 2^31 - 1

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// Signed-byte magnitude, the cost the adaptive heuristic minimizes.
inline uint32_t cost(uint8_t v) { return v < 128 ? v : 256u - v; }

inline uint8_t paeth_predictor(int a, int b, int c) {
  int p = a + b - c;
  int pa = p > a ? p - a : a - p;
  int pb = p > b ? p - b : b - p;
  int pc = p > c ? p - c : c - p;
  if (pa <= pb && pa <= pc) return uint8_t(a);
  return pb <= pc ? uint8_t(b) : uint8_t(c);
}

// Filters one row of n bytes (bpp bytes per pixel) with filter type `type` (1..4) or 0
// into out, returning the heuristic cost. `prev` is the previous (raw) row, zeros for the first.
uint64_t filter_row(int type, const uint8_t* cur, const uint8_t* prev, size_t n, size_t bpp,
                    uint8_t* out) {
  uint64_t sum = 0;
  switch (type) {
    case 0:
      for (size_t i = 0; i < n; ++i) sum += cost(out[i] = cur[i]);
      break;
    case 1:
      for (size_t i = 0; i < bpp; ++i) sum += cost(out[i] = cur[i]);
      for (size_t i = bpp; i < n; ++i) sum += cost(out[i] = uint8_t(cur[i] - cur[i - bpp]));
      break;
    case 2:
      for (size_t i = 0; i < n; ++i) sum += cost(out[i] = uint8_t(cur[i] - prev[i]));
      break;
    case 3:
      for (size_t i = 0; i < bpp; ++i) sum += cost(out[i] = uint8_t(cur[i] - (prev[i] >> 1)));
      for (size_t i = bpp; i < n; ++i)
        sum += cost(out[i] = uint8_t(cur[i] - ((unsigned(cur[i - bpp]) + prev[i]) >> 1)));
      break;
    default:
      for (size_t i = 0; i < bpp; ++i) sum += cost(out[i] = uint8_t(cur[i] - prev[i]));
      for (size_t i = bpp; i < n; ++i)
        sum += cost(out[i] = uint8_t(cur[i] - paeth_predictor(cur[i - bpp], prev[i], prev[i - bpp])));
      break;
  }
  return sum;
}

void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v >> 24);
  p[1] = uint8_t(v >> 16);
  p[2] = uint8_t(v >> 8);
  p[3] = uint8_t(v);
}

void append_chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, size_t n) {
  CGPIPE_CHECK(n <= kMaxIdatBytes);
  size_t at = out.size();
  out.resize(at + 12 + n);
  uint8_t* p = out.data() + at;
  put_u32(p, uint32_t(n));
  std::memcpy(p + 4, type, 4);
  if (n) std::memcpy(p + 8, data, n);
  put_u32(p + 8 + n, libdeflate_crc32(0, p + 4, n + 4));
}

struct Band {
  int first_row = 0, rows = 0;  // file rows (top first)
  std::vector<uint8_t> stream;  // raw deflate, ready to concatenate
};

}  // namespace

std::vector<uint8_t> encode_png(const Image8& img, const PngOptions& opt) {
  if (img.empty()) fail("cannot encode an empty image as PNG");
  if (opt.level < 0 || opt.level > 12) fail("PNG compression level {} is out of range (0 to 12)", opt.level);
  const int w = img.width(), h = img.height(), c = img.channels();
  const size_t bpp = size_t(c);
  const size_t row_bytes = size_t(w) * bpp;
  const size_t stride = row_bytes + 1;  // filter type byte + filtered row

  // The filtered image (the zlib payload), filled band by band.
  std::vector<uint8_t> filtered(stride * size_t(h));
  const int rows_per_band = int(std::max<size_t>(1, kBandBytes / stride));
  std::vector<Band> bands(size_t((h + rows_per_band - 1) / rows_per_band));
  for (size_t b = 0; b < bands.size(); ++b) {
    bands[b].first_row = int(b) * rows_per_band;
    bands[b].rows = std::min(rows_per_band, h - bands[b].first_row);
  }

  parallel_for(int64_t(bands.size()), 1, [&](int64_t b0, int64_t b1) {
    std::unique_ptr<libdeflate_compressor, CompressorDeleter> comp(libdeflate_alloc_compressor(opt.level));
    if (!comp) throw std::bad_alloc();
    std::vector<uint8_t> zeros(row_bytes, 0);
    std::vector<uint8_t> scratch(opt.filter == PngFilter::Adaptive ? 2 * row_bytes : 0);
    for (int64_t bi = b0; bi < b1; ++bi) {
      Band& band = bands[size_t(bi)];
      for (int r = band.first_row; r < band.first_row + band.rows; ++r) {
        const uint8_t* cur = img.row(h - 1 - r);
        const uint8_t* prev = r == 0 ? zeros.data() : img.row(h - r);
        uint8_t* out = filtered.data() + size_t(r) * stride;
        int type = 0;
        switch (opt.filter) {
          case PngFilter::None: type = 0; break;
          case PngFilter::Sub: type = 1; break;
          case PngFilter::Up: type = 2; break;
          case PngFilter::Average: type = 3; break;
          case PngFilter::Paeth: type = 4; break;
          case PngFilter::Adaptive: type = -1; break;
        }
        if (type >= 0) {
          filter_row(type, cur, prev, row_bytes, bpp, out + 1);
        } else {
          // Try each filter into a scratch row, keep the cheapest in `out`.
          uint8_t* best = out + 1;
          uint8_t* trial = scratch.data();
          uint64_t best_cost = filter_row(0, cur, prev, row_bytes, bpp, best);
          type = 0;
          for (int t = 1; t <= 4; ++t) {
            uint64_t s = filter_row(t, cur, prev, row_bytes, bpp, trial);
            if (s < best_cost) {
              best_cost = s;
              type = t;
              std::memcpy(best, trial, row_bytes);
            }
          }
        }
        out[0] = uint8_t(type);
      }

      const uint8_t* in = filtered.data() + size_t(band.first_row) * stride;
      size_t in_n = size_t(band.rows) * stride;
      band.stream.resize(libdeflate_deflate_compress_bound(comp.get(), in_n) + 6);
      size_t n = libdeflate_deflate_compress(comp.get(), in, in_n, band.stream.data(), band.stream.size());
      CGPIPE_CHECK(n > 0);
      if (size_t(bi) + 1 == bands.size()) {
        band.stream.resize(n);
        continue;
      }
      // Not the last band: clear BFINAL, then close with an empty stored block.
      detail::DeflateLayout layout = detail::deflate_layout({band.stream.data(), n});
      uint8_t* s = band.stream.data();
      s[layout.final_block_bit >> 3] &= uint8_t(~(1u << (layout.final_block_bit & 7)));
      size_t end_byte = size_t(layout.end_bit >> 3);
      if (layout.end_bit & 7) s[end_byte] &= uint8_t((1u << (layout.end_bit & 7)) - 1);
      size_t stored_at = size_t((layout.end_bit + 3 + 7) >> 3);  // past BFINAL=0, BTYPE=00, padding
      for (size_t i = end_byte + ((layout.end_bit & 7) ? 1 : 0); i < stored_at; ++i) s[i] = 0;
      s[stored_at] = 0x00;
      s[stored_at + 1] = 0x00;
      s[stored_at + 2] = 0xFF;
      s[stored_at + 3] = 0xFF;
      band.stream.resize(stored_at + 4);
    }
  });

  // The zlib stream: header (deflate, 32K window, fastest), bands, Adler-32 of the payload.
  size_t z_size = 2 + 4;
  for (const Band& b : bands) z_size += b.stream.size();
  std::vector<uint8_t> z;
  z.reserve(z_size);
  z.push_back(0x78);
  z.push_back(0x01);
  for (const Band& b : bands) z.insert(z.end(), b.stream.begin(), b.stream.end());
  uint32_t adler = libdeflate_adler32(1, filtered.data(), filtered.size());
  z.resize(z.size() + 4);
  put_u32(z.data() + z.size() - 4, adler);

  std::vector<uint8_t> out;
  out.reserve(z.size() + 64 + 12 * (z.size() / kMaxIdatBytes));
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  out.resize(8);
  std::memcpy(out.data(), kSignature, 8);
  static constexpr uint8_t kColorType[5] = {0, 0, 4, 2, 6};  // by channel count
  uint8_t ihdr[13];
  put_u32(ihdr, uint32_t(w));
  put_u32(ihdr + 4, uint32_t(h));
  ihdr[8] = 8;               // bit depth
  ihdr[9] = kColorType[c];   // gray, gray+alpha, RGB, RGBA
  ihdr[10] = 0;              // deflate
  ihdr[11] = 0;              // adaptive filtering
  ihdr[12] = 0;              // no interlace
  append_chunk(out, "IHDR", ihdr, sizeof ihdr);
  for (size_t at = 0; at < z.size(); at += kMaxIdatBytes)
    append_chunk(out, "IDAT", z.data() + at, std::min(kMaxIdatBytes, z.size() - at));
  append_chunk(out, "IEND", nullptr, 0);
  return out;
}

void write_png(const std::string& path, const Image8& img, const PngOptions& opt) {
  std::vector<uint8_t> bytes;
  try {
    bytes = encode_png(img, opt);
  } catch (Error& e) {
    throw e.with_file(path);
  }
  write_file_atomic(path, bytes);
}

}  // namespace cgpipe
