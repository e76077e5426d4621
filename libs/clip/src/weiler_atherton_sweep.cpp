// Broad phases for Weiler-Atherton clipping. find_splits bins the segments' bounding
// boxes into a uniform grid (cells about twice the mean segment extent, kept sparse by
// sorting (cell, segment) records) and tests, exactly, the pairs that share a cell and
// whose boxes overlap, each pair once: in the cell of the lowest corner of their box
// intersection. The cost is about the number of segment pairs that are close, so a
// vertical line meeting many edges (wiggly or spiky boundaries) costs nothing extra, as
// it did in an x-sweep with active lists. Pairs of clean segments (unchanged since the
// last round of snap rounding) are skipped, and so are cells without a dirty segment.
// segments_below shoots vertical rays with a sweep over x and an active list.
#include "weiler_atherton_sweep.hpp"

#include <algorithm>
#include <cstdint>

namespace cgpipe::clip::wa {

namespace {

struct Entry {
  int64_t key;
  uint32_t id;
};


void push_meeting(const Meeting& m, uint32_t s, uint32_t t, std::vector<Split>& out) {
  for (int k = 0; k < m.n_s; ++k) out.push_back({s, m.on_s[k]});
  for (int k = 0; k < m.n_t; ++k) out.push_back({t, m.on_t[k]});
}

}  // namespace

bool find_splits(std::span<const ISegment> segs, std::span<const uint8_t> dirty,
                 std::vector<Split>& out) {
  const size_t n = segs.size();
  if (n < 2) return false;
  struct Box {
    int64_t x0, y0, x1, y1;
  };
  std::vector<Box> box(n);
  Box all{INT64_MAX, INT64_MAX, INT64_MIN, INT64_MIN};
  double extent = 0;
  bool any_dirty = false;
  for (size_t i = 0; i < n; ++i) {
    const ISegment& s = segs[i];
    Box b{std::min(s.a.x, s.b.x), std::min(s.a.y, s.b.y), std::max(s.a.x, s.b.x),
          std::max(s.a.y, s.b.y)};
    box[i] = b;
    all = {std::min(all.x0, b.x0), std::min(all.y0, b.y0), std::max(all.x1, b.x1),
           std::max(all.y1, b.y1)};
    extent += double(std::max(b.x1 - b.x0, b.y1 - b.y0));
    any_dirty |= dirty[i] != 0;
  }
  if (!any_dirty) return false;

  // Uniform grid over the boxes: cells about twice the mean segment extent (at least
  // 2^-30 of the span, so cell indices fit 32 bits), coarsened while the segments would
  // cover more than a few cells each.
  const double span = double(std::max(all.x1 - all.x0, all.y1 - all.y0));
  double side = std::max({2 * extent / double(n), span * 0x1p-30, 1.0});
  double inv = 1 / side;
  // Monotone in the coordinate, which is all the pair de-duplication below relies on.
  auto cx = [&](int64_t x) { return uint64_t(double(x - all.x0) * inv); };
  auto cy = [&](int64_t y) { return uint64_t(double(y - all.y0) * inv); };
  double cells = 0;
  for (;;) {
    cells = 0;
    for (const Box& b : box)
      cells += double(cx(b.x1) - cx(b.x0) + 1) * double(cy(b.y1) - cy(b.y0) + 1);
    if (cells <= 8.0 * double(n) + 1024) break;
    side *= 2, inv = 1 / side;
  }

  struct Record {
    uint64_t cell;
    uint32_t seg;
  };
  std::vector<Record> rec;
  rec.reserve(size_t(cells));
  for (size_t i = 0; i < n; ++i) {
    const Box& b = box[i];
    for (uint64_t x = cx(b.x0), x1 = cx(b.x1); x <= x1; ++x)
      for (uint64_t y = cy(b.y0), y1 = cy(b.y1); y <= y1; ++y)
        rec.push_back({x << 32 | y, uint32_t(i)});
  }
  std::sort(rec.begin(), rec.end(), [](const Record& p, const Record& q) {
    return p.cell != q.cell ? p.cell < q.cell : p.seg < q.seg;
  });

  // Each pair of segments sharing a cell is tested once: in the cell holding the lowest
  // corner of the intersection of their boxes.
  bool collinear = false;
  for (size_t g = 0; g < rec.size();) {
    size_t e = g + 1;
    bool dirty_here = dirty[rec[g].seg] != 0;
    for (; e < rec.size() && rec[e].cell == rec[g].cell; ++e) dirty_here |= dirty[rec[e].seg] != 0;
    if (dirty_here) {
      const uint64_t here_x = rec[g].cell >> 32, here_y = rec[g].cell & 0xffffffffu;
      for (size_t i = g; i + 1 < e; ++i) {
        const uint32_t s = rec[i].seg;
        const Box bs = box[s];
        const bool ds = dirty[s] != 0;
        for (size_t j = i + 1; j < e; ++j) {
          const uint32_t t = rec[j].seg;
          if (!ds && !dirty[t]) continue;
          const Box& bt = box[t];
          if (bt.x0 > bs.x1 || bt.x1 < bs.x0 || bt.y0 > bs.y1 || bt.y1 < bs.y0) continue;
          if (cx(std::max(bs.x0, bt.x0)) != here_x || cy(std::max(bs.y0, bt.y0)) != here_y)
            continue;
          Meeting m = meet(segs[s], segs[t]);
          collinear |= m.collinear;
          if (m.n_s | m.n_t) push_meeting(m, s, t, out);
        }
      }
    }
    g = e;
  }
  return collinear;
}

namespace {

// y of segment (l, r), l.x < r.x, at x = X, as the fraction num / (r.x - l.x).
Int128 y_numerator(const ISegment& s, int64_t X) {
  return Int128(s.a.y) * (s.b.x - X) + Int128(s.b.y) * (X - s.a.x);
}

// True when segment p is above segment q just right of x = X (both span X, left to right).
bool higher(const ISegment& p, const ISegment& q, int64_t X) {
  Int128 dp = p.b.x - p.a.x, dq = q.b.x - q.a.x;
  Int128 lhs = y_numerator(p, X) * dq, rhs = y_numerator(q, X) * dp;
  if (lhs != rhs) return lhs > rhs;
  return Int128(p.b.y - p.a.y) * dq > Int128(q.b.y - q.a.y) * dp;
}

}  // namespace

namespace {

// Whether non-vertical segment s (left to right) spans x = X + eps below the ray start.
bool below_ray(const ISegment& s, const IPoint& q) {
  if (!(s.a.x <= q.x && q.x < s.b.x)) return false;
  int o = orient(s.a, s.b, q);
  return o > 0 || (o == 0 && s.b.y < s.a.y);
}

}  // namespace

std::vector<uint32_t> segments_below(std::span<const ISegment> segs,
                                     std::span<const IPoint> queries) {
  std::vector<uint32_t> result(queries.size(), kNoSegment);
  if (queries.size() <= 8) {
    for (size_t k = 0; k < queries.size(); ++k) {
      const IPoint q = queries[k];
      ISegment best_s{};
      for (size_t i = 0; i < segs.size(); ++i) {
        ISegment s = segs[i];
        if (s.a.x == s.b.x) continue;
        if (s.a.x > s.b.x) std::swap(s.a, s.b);
        if (below_ray(s, q) && (result[k] == kNoSegment || higher(s, best_s, q.x)))
          result[k] = uint32_t(i), best_s = s;
      }
    }
    return result;
  }
  // Non-vertical segments oriented left to right, by left x.
  std::vector<ISegment> lr;
  std::vector<uint32_t> original;
  std::vector<Entry> order;
  for (size_t i = 0; i < segs.size(); ++i) {
    ISegment s = segs[i];
    if (s.a.x == s.b.x) continue;
    if (s.a.x > s.b.x) std::swap(s.a, s.b);
    order.push_back({s.a.x, uint32_t(lr.size())});
    lr.push_back(s);
    original.push_back(uint32_t(i));
  }
  std::sort(order.begin(), order.end(),
            [](const Entry& p, const Entry& q) { return p.key < q.key; });

  std::vector<Entry> qorder(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) qorder[i] = {queries[i].x, uint32_t(i)};
  std::sort(qorder.begin(), qorder.end(),
            [](const Entry& p, const Entry& q) { return p.key < q.key; });

  std::vector<uint32_t> active;
  size_t next = 0;
  for (const Entry& qe : qorder) {
    const IPoint q = queries[qe.id];
    const int64_t X = q.x;
    while (next < order.size() && order[next].key <= X) active.push_back(order[next++].id);
    uint32_t best = kNoSegment;
    size_t keep = 0;
    for (size_t r = 0; r < active.size(); ++r) {
      const uint32_t id = active[r];
      const ISegment& s = lr[id];
      if (s.b.x <= X) continue;  // ends at or before the ray (x = X + eps)
      active[keep++] = id;
      if (below_ray(s, q) && (best == kNoSegment || higher(s, lr[best], X))) best = id;
    }
    active.resize(keep);
    if (best != kNoSegment) result[qe.id] = original[best];
  }
  return result;
}

}  // namespace cgpipe::clip::wa
