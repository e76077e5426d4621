// Internal: walks the block structure of a raw DEFLATE stream (RFC 1951 section 3.2) without
// producing output, to find where its final block starts and where the stream ends (in bits).
// The PNG encoder uses it to join independently compressed row bands into one stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace cgpipe::detail {

struct DeflateLayout {
  uint64_t final_block_bit = 0;  // bit offset of the BFINAL bit of the last block
  uint64_t end_bit = 0;          // bit offset just past the end-of-block code of the last block
};

// Requires a valid stream (the output of libdeflate); a malformed stream is a contract
// violation (CGPIPE_CHECK), never an out-of-bounds read.
DeflateLayout deflate_layout(std::span<const uint8_t> stream);

}  // namespace cgpipe::detail
