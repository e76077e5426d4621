// A DEFLATE block walker: decodes Huffman symbols only to skip them (no output is
// written), so it costs a fraction of a real inflate. Canonical codes are decoded with one
// table of 2^max_len entries indexed by the next bits of the stream (LSB first, RFC 1951
// section 3.1.1: Huffman codes are packed starting with their most significant bit).
#include "deflate_blocks.hpp"

#include <array>
#include <cstring>
#include <vector>

#include "cgpipe/core/check.hpp"

namespace cgpipe::detail {
namespace {

class BitReader {
 public:
  explicit BitReader(std::span<const uint8_t> s) : s_(s) {}

  // The next n (<= 32) bits without consuming them; bits past the end read as zero.
  uint32_t peek(int n) const {
    size_t byte = size_t(pos_ >> 3);
    uint64_t word = 0;
    if (byte + 8 <= s_.size()) {
      std::memcpy(&word, s_.data() + byte, 8);  // little-endian hosts (x86, arm64)
    } else {
      for (size_t i = 0; i < 8 && byte + i < s_.size(); ++i) word |= uint64_t(s_[byte + i]) << (8 * i);
    }
    word >>= (pos_ & 7);
    return uint32_t(word & ((uint64_t(1) << n) - 1));
  }
  void skip(int n) {
    pos_ += uint64_t(n);
    CGPIPE_CHECK_MSG(pos_ <= uint64_t(s_.size()) * 8, "deflate stream overrun");
  }
  uint32_t read(int n) {
    uint32_t v = peek(n);
    skip(n);
    return v;
  }
  void align_to_byte() { pos_ = (pos_ + 7) & ~uint64_t(7); }
  uint64_t pos() const { return pos_; }

 private:
  std::span<const uint8_t> s_;
  uint64_t pos_ = 0;
};

constexpr int kMaxCodeLength = 15;

// Decoding table for one canonical Huffman code: entry = symbol << 4 | code length.
class HuffmanTable {
 public:
  void build(const uint8_t* lengths, int n) {
    std::array<int, kMaxCodeLength + 1> count{};
    max_len_ = 0;
    for (int i = 0; i < n; ++i) {
      ++count[lengths[i]];
      if (lengths[i] > max_len_) max_len_ = lengths[i];
    }
    count[0] = 0;
    if (max_len_ == 0) max_len_ = 1;  // a code with no symbols (allowed for distances)
    std::array<uint32_t, kMaxCodeLength + 2> next{};
    uint32_t code = 0;
    for (int len = 1; len <= kMaxCodeLength; ++len) {
      code = (code + uint32_t(count[len - 1])) << 1;
      next[len] = code;
    }
    size_t size = size_t(1) << max_len_;
    table_.assign(size, 0);
    for (int sym = 0; sym < n; ++sym) {
      int len = lengths[sym];
      if (len == 0) continue;
      uint32_t c = next[len]++;
      uint32_t rev = 0;
      for (int i = 0; i < len; ++i) rev |= ((c >> i) & 1u) << (len - 1 - i);
      for (size_t idx = rev; idx < size; idx += size_t(1) << len)
        table_[idx] = uint16_t((sym << 4) | len);
    }
  }
  int decode(BitReader& in) const {
    uint16_t e = table_[in.peek(max_len_)];
    CGPIPE_CHECK_MSG(e != 0, "invalid Huffman code in deflate stream");
    in.skip(e & 15);
    return e >> 4;
  }

 private:
  std::vector<uint16_t> table_;
  int max_len_ = 1;
};

// Extra bits of length symbols 257..285 and distance symbols 0..29 (RFC 1951 section 3.2.5).
int length_extra_bits(int sym) { return (sym < 265 || sym == 285) ? 0 : (sym - 261) / 4; }
int distance_extra_bits(int sym) { return sym < 4 ? 0 : sym / 2 - 1; }

void skip_symbols(BitReader& in, const HuffmanTable& litlen, const HuffmanTable& dist) {
  for (;;) {
    int sym = litlen.decode(in);
    if (sym < 256) continue;
    if (sym == 256) return;
    CGPIPE_CHECK_MSG(sym <= 285, "invalid length symbol in deflate stream");
    in.skip(length_extra_bits(sym));
    int d = dist.decode(in);
    CGPIPE_CHECK_MSG(d <= 29, "invalid distance symbol in deflate stream");
    in.skip(distance_extra_bits(d));
  }
}

}  // namespace

DeflateLayout deflate_layout(std::span<const uint8_t> stream) {
  BitReader in(stream);
  HuffmanTable litlen, dist;
  std::array<uint8_t, 288 + 32> lengths{};
  for (;;) {
    uint64_t header = in.pos();
    bool final_block = in.read(1) != 0;
    uint32_t type = in.read(2);
    if (type == 0) {  // stored
      in.align_to_byte();
      uint32_t len = in.read(16);
      uint32_t nlen = in.read(16);
      CGPIPE_CHECK_MSG((len ^ nlen) == 0xFFFFu, "bad stored block in deflate stream");
      in.skip(int(len) * 8);
    } else if (type == 1) {  // fixed Huffman codes (RFC 1951 section 3.2.6)
      for (int i = 0; i < 288; ++i) lengths[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
      litlen.build(lengths.data(), 288);
      for (int i = 0; i < 30; ++i) lengths[i] = 5;
      dist.build(lengths.data(), 30);
      skip_symbols(in, litlen, dist);
    } else {  // dynamic Huffman codes (RFC 1951 section 3.2.7)
      CGPIPE_CHECK_MSG(type == 2, "reserved block type in deflate stream");
      int hlit = int(in.read(5)) + 257;
      int hdist = int(in.read(5)) + 1;
      int hclen = int(in.read(4)) + 4;
      static constexpr std::array<uint8_t, 19> kOrder = {16, 17, 18, 0, 8,  7, 9,  6, 10, 5,
                                                         11, 4,  12, 3, 13, 2, 14, 1, 15};
      std::array<uint8_t, 19> cl{};
      for (int i = 0; i < hclen; ++i) cl[kOrder[size_t(i)]] = uint8_t(in.read(3));
      HuffmanTable cl_table;
      cl_table.build(cl.data(), 19);
      int n = 0;
      while (n < hlit + hdist) {
        int sym = cl_table.decode(in);
        int repeat = 0;
        uint8_t value = 0;
        if (sym < 16) {
          lengths[size_t(n++)] = uint8_t(sym);
          continue;
        } else if (sym == 16) {
          CGPIPE_CHECK_MSG(n > 0, "repeat without a previous length in deflate stream");
          value = lengths[size_t(n - 1)];
          repeat = 3 + int(in.read(2));
        } else if (sym == 17) {
          repeat = 3 + int(in.read(3));
        } else {
          repeat = 11 + int(in.read(7));
        }
        CGPIPE_CHECK_MSG(n + repeat <= hlit + hdist, "code lengths overrun in deflate stream");
        for (int i = 0; i < repeat; ++i) lengths[size_t(n++)] = value;
      }
      litlen.build(lengths.data(), hlit);
      dist.build(lengths.data() + hlit, hdist);
      skip_symbols(in, litlen, dist);
    }
    if (final_block) return {header, in.pos()};
  }
}

}  // namespace cgpipe::detail
