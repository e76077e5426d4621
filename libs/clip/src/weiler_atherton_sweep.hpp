// Broad-phase searches for Weiler-Atherton clipping (private to libs/clip): all pairs of
// segments that meet (a uniform grid of bounding boxes, the "spatial hashing" broad phase;
// exact tests from weiler_atherton_exact.hpp), and for query points the segment directly
// below them (vertical ray shooting by a sweep over x).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "weiler_atherton_exact.hpp"

namespace cgpipe::clip::wa {

// A point at which segment `seg` has to be split.
struct Split {
  uint32_t seg;
  IPoint p;
};

// Appends to `out` the split points of every pair of segments that cross, touch or
// overlap, among the pairs where at least one segment has dirty[i] != 0 (pairs of clean
// segments are known not to meet). Segments have positive length. Returns true when some
// tested pair was collinear with overlapping boxes (so fragments may coincide).
bool find_splits(std::span<const ISegment> segs, std::span<const uint8_t> dirty,
                 std::vector<Split>& out);

inline constexpr uint32_t kNoSegment = 0xffffffffu;

// For each query point q, the index of the non-vertical segment first hit by a ray going
// down from q + (eps, -eps^2) (eps -> 0), or kNoSegment. The segments must not cross and
// no query point may lie inside a segment (endpoints are fine). A few queries scan the
// segments directly; many share one sweep over x.
std::vector<uint32_t> segments_below(std::span<const ISegment> segs,
                                     std::span<const IPoint> queries);

}  // namespace cgpipe::clip::wa
