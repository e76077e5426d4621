// A stable counting sort of the indices [0, n) by small integer keys, counted and scattered
// in consecutive parts on several threads (the textbook parallel radix-sort pass: each part
// places its items after the earlier parts' in every bucket, so the order is the serial one).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "cgpipe/core/parallel.hpp"

namespace cgpipe {

// Calls emit(i, position) once for every index i in [0, n), where position is i's place when
// the indices are sorted by key(i) < buckets, ties in index order; offsets (buckets + 1 entries)
// receives each key's first position and n at the end. key must be pure; emit may run
// concurrently for different i (each position is given once). The result does not depend on
// the thread count; one thread runs it as a single counting sort.
template <class Key, class Emit>
void stable_counting_sort(uint32_t n, uint32_t buckets, std::vector<uint32_t>& offsets, Key&& key, Emit&& emit) {
  offsets.resize(size_t(buckets) + 1);
  // Parts: one per thread (at most 8), each of at least a quarter as many items as buckets
  // (and 16K), so the extra histograms never outweigh the items.
  uint32_t parts = uint32_t(std::clamp(thread_count(), 1, 8));
  parts = uint32_t(std::max<uint64_t>(1, std::min<uint64_t>(parts, 4 * uint64_t(n) / (uint64_t(buckets) + (1u << 16)))));
  auto part_begin = [&](uint32_t p) { return uint32_t(uint64_t(n) * p / parts); };
  std::vector<std::vector<uint32_t>> next(parts);  // part p's count per key, then its next position
  parallel_for(parts, 1, [&](int64_t b, int64_t e) {
    for (int64_t p = b; p < e; ++p) {
      std::vector<uint32_t>& c = next[size_t(p)];
      c.assign(buckets, 0);
      for (uint32_t i = part_begin(uint32_t(p)), end = part_begin(uint32_t(p) + 1); i < end; ++i) ++c[key(i)];
    }
  });
  uint32_t at = 0;
  for (uint32_t k = 0; k < buckets; ++k) {
    offsets[k] = at;
    for (uint32_t p = 0; p < parts; ++p) {
      const uint32_t count = next[p][k];
      next[p][k] = at;
      at += count;
    }
  }
  offsets[buckets] = at;
  parallel_for(parts, 1, [&](int64_t b, int64_t e) {
    for (int64_t p = b; p < e; ++p) {
      uint32_t* c = next[size_t(p)].data();
      for (uint32_t i = part_begin(uint32_t(p)), end = part_begin(uint32_t(p) + 1); i < end; ++i) emit(i, c[key(i)]++);
    }
  });
}

}  // namespace cgpipe
