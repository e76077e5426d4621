// The priority queue of QEM edge collapse (simplify_qem.cpp): an addressable 4-ary min-heap
// (Johnson, "Priority queues with update and finding minimum spanning trees", 1975: d-ary
// heaps) holding each queued edge once.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace cgpipe::geometry::detail {

// Addressable min-heap of the queued edges, one entry per edge, keyed by (cost, edge) packed
// into 64 bits: a non-negative float orders as its bit pattern, so comparing keys compares
// costs first, then edge indices (a strict, deterministic order). Re-queuing an edge moves its
// entry instead of adding one, and deleted edges leave, so the heap only shrinks: the
// millions of stale entries a lazy heap pops (four of five pops on a 1M-triangle mesh) never
// exist. Four children per node halve the depth of a binary heap and keep siblings in one or
// two cache lines.
class EdgeQueue {
 public:
  static constexpr uint32_t kAbsent = 0xffffffffu;

  static uint64_t key(double cost, uint32_t edge) {
    float c = float(cost);
    if (!(c > 0)) c = 0;  // +0, never -0 or NaN (costs are clamped sums of squares anyway)
    return uint64_t(std::bit_cast<uint32_t>(c)) << 32 | edge;
  }
  void resize(uint32_t edges) { where_.assign(edges, kAbsent); }
  // Bulk load: entries are appended (each edge once), then heapify() orders them in linear time.
  void append(uint64_t k) {
    where_[uint32_t(k)] = uint32_t(heap_.size());
    heap_.push_back(k);
  }
  void heapify() {
    if (heap_.size() < 2) return;
    for (size_t i = (heap_.size() - 2) / 4 + 1; i-- > 0;) sift_down(uint32_t(i), heap_[i]);
  }
  bool empty() const { return heap_.empty(); }
  size_t size() const { return heap_.size(); }
  bool contains(uint32_t edge) const { return where_[edge] != kAbsent; }
  // Hints that an edge's set() or erase() is coming: start loading its slot index, then (once
  // that has arrived) its heap entry.
  void prefetch_slot(uint32_t edge) const { __builtin_prefetch(&where_[edge]); }
  void prefetch_entry(uint32_t edge) const {
    uint32_t i = where_[edge];
    if (i != kAbsent) __builtin_prefetch(&heap_[i]);
  }
  // Queues the edge of key k with that key, or moves it there when it is queued already.
  void set(uint64_t k) {
    uint32_t e = uint32_t(k);
    uint32_t i = where_[e];
    if (i == kAbsent) {
      i = uint32_t(heap_.size());
      heap_.push_back(k);
      sift_up(i, k);
    } else if (k < heap_[i]) {
      sift_up(i, k);
    } else {
      sift_down(i, k);
    }
  }
  void erase(uint32_t edge) {
    uint32_t i = where_[edge];
    if (i == kAbsent) return;
    where_[edge] = kAbsent;
    uint64_t last = heap_.back();
    heap_.pop_back();
    if (i == heap_.size()) return;
    if (last < heap_[i])
      sift_up(i, last);
    else
      sift_down(i, last);
  }
  // Removes and returns the edge with the smallest key (requires !empty()).
  uint32_t pop() {
    uint32_t e = uint32_t(heap_[0]);
    erase(e);
    return e;
  }

 private:
  void place(uint32_t i, uint64_t k) {
    heap_[i] = k;
    where_[uint32_t(k)] = i;
  }
  void sift_up(uint32_t i, uint64_t k) {
    while (i > 0) {
      uint32_t parent = (i - 1) / 4;
      if (heap_[parent] <= k) break;
      place(i, heap_[parent]);
      i = parent;
    }
    place(i, k);
  }
  void sift_down(uint32_t i, uint64_t k) {
    size_t n = heap_.size();
    for (;;) {
      size_t c = 4 * size_t(i) + 1;
      if (c >= n) break;
      size_t best = c;
      uint64_t bk = heap_[c];
      size_t end = std::min(c + 4, n);
      for (size_t j = c + 1; j < end; ++j)
        if (heap_[j] < bk) {
          bk = heap_[j];
          best = j;
        }
      if (k <= bk) break;
      place(i, bk);
      i = uint32_t(best);
    }
    place(i, k);
  }
  std::vector<uint64_t> heap_;
  std::vector<uint32_t> where_;  // per edge: its slot in heap_, kAbsent when not queued
};

}  // namespace cgpipe::geometry::detail
